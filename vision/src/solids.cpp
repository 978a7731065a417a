#include "solids.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "chessarm/vision/board_pose.hpp"

namespace chessarm::vision::detail {
namespace {

constexpr double kEps = 1e-9;

Eigen::Matrix3d rot_x(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).matrix(); }
Eigen::Matrix3d rot_y(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).matrix(); }
Eigen::Matrix3d rot_z(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).matrix(); }

// Builds segments from a closed profile polyline (z, r) starting on the axis at the bottom.
void add_profile(Solid* s, const std::vector<std::array<double, 2>>& pts) {
  for (size_t i = 0; i + 1 < pts.size(); ++i) {
    double z0 = pts[i][0], r0 = pts[i][1], z1 = pts[i + 1][0], r1 = pts[i + 1][1];
    if (z1 < z0) {
      std::swap(z0, z1);
      std::swap(r0, r1);
    }
    if (z0 == z1 && r0 == r1) continue;
    s->segments.push_back({z0, r0, z1, r1});
  }
}

bool hit_segment(const Segment& g, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                 double t_min, double t_max, Hit* hit) {
  if (g.z0 == g.z1) {  // annulus in the plane z = z0
    if (std::abs(d.z()) < kEps) return false;
    const double t = (g.z0 - o.z()) / d.z();
    if (!(t > t_min && t < t_max)) return false;
    const double x = o.x() + t * d.x(), y = o.y() + t * d.y();
    const double rho2 = x * x + y * y;
    const double ra = std::min(g.r0, g.r1), rb = std::max(g.r0, g.r1);
    if (rho2 < ra * ra || rho2 > rb * rb) return false;
    hit->t = t;
    hit->n_L = {0.0, 0.0, d.z() > 0.0 ? -1.0 : 1.0};
    return true;
  }
  // x^2 + y^2 = (r0 + k (z - z0))^2 along o + t d.
  const double k = (g.r1 - g.r0) / (g.z1 - g.z0);
  const double a0 = g.r0 + k * (o.z() - g.z0), a1 = k * d.z();
  const double A = d.x() * d.x() + d.y() * d.y() - a1 * a1;
  const double B = 2.0 * (o.x() * d.x() + o.y() * d.y() - a0 * a1);
  const double C = o.x() * o.x() + o.y() * o.y() - a0 * a0;
  double roots[2];
  int n = 0;
  if (std::abs(A) < 1e-14) {
    if (std::abs(B) < 1e-14) return false;
    roots[n++] = -C / B;
  } else {
    const double disc = B * B - 4.0 * A * C;
    if (disc < 0.0) return false;
    const double sq = std::sqrt(disc);
    const double q = -0.5 * (B + (B >= 0.0 ? sq : -sq));  // stable quadratic roots
    double t1 = q / A, t2 = (q != 0.0) ? C / q : t1;
    if (t1 > t2) std::swap(t1, t2);
    roots[n++] = t1;
    roots[n++] = t2;
  }
  for (int i = 0; i < n; ++i) {
    const double t = roots[i];
    if (!(t > t_min && t < t_max)) continue;
    const double z = o.z() + t * d.z();
    if (z < g.z0 || z > g.z1) continue;
    const double r = g.r0 + k * (z - g.z0);
    if (r < 0.0) continue;
    const double x = o.x() + t * d.x(), y = o.y() + t * d.y();
    hit->t = t;
    hit->n_L = {x, y, -k * r};
    return true;
  }
  return false;
}

bool hit_ellipsoid(const Ellipsoid& e, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                   double t_min, double t_max, Hit* hit) {
  const Eigen::Vector3d uo = e.M * (o - e.c_L), ud = e.M * d;
  const double A = ud.squaredNorm(), B = 2.0 * uo.dot(ud), C = uo.squaredNorm() - 1.0;
  const double disc = B * B - 4.0 * A * C;
  if (disc < 0.0 || A < 1e-18) return false;
  const double sq = std::sqrt(disc);
  for (const double t : {(-B - sq) / (2.0 * A), (-B + sq) / (2.0 * A)}) {
    if (t > t_min && t < t_max) {
      hit->t = t;
      hit->n_L = e.M.transpose() * (uo + t * ud);
      return true;
    }
  }
  return false;
}

// Clips (*t0, *t1) to the part of o + t d inside the axis-aligned box (slab method); false when
// nothing is left. `entry_axis`, when given: the axis whose slab bounds the clipped entry *t0
// (-1 when none does: the entry is the given *t0).
bool slab(const Eigen::AlignedBox3d& box, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
          double* t0, double* t1, int* entry_axis = nullptr) {
  double lo = *t0, hi = *t1;
  int axis = -1;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-15) {
      if (o[a] < box.min()[a] || o[a] > box.max()[a]) return false;
      continue;
    }
    const double inv = 1.0 / d[a];
    double ta = (box.min()[a] - o[a]) * inv, tb = (box.max()[a] - o[a]) * inv;
    if (ta > tb) std::swap(ta, tb);
    if (ta > lo) {
      lo = ta;
      axis = a;
    }
    hi = std::min(hi, tb);
    if (lo > hi) return false;
  }
  *t0 = lo;
  *t1 = hi;
  if (entry_axis) *entry_axis = axis;
  return true;
}

// Entry into the axis-aligned box along o + t d with t in (t_min, t_max), and the outward
// normal of the face entered.
bool hit_box(const Eigen::AlignedBox3d& box, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
             double t_min, double t_max, Hit* hit) {
  double lo = -std::numeric_limits<double>::infinity(), hi = t_max;
  int axis = -1;
  if (!slab(box, o, d, &lo, &hi, &axis)) return false;
  if (axis < 0 || !(lo > t_min && lo < t_max)) return false;
  hit->t = lo;
  hit->n_L = Eigen::Vector3d::Zero();
  hit->n_L[axis] = d[axis] > 0.0 ? -1.0 : 1.0;
  return true;
}

}  // namespace

bool Solid::intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min,
                      double t_max, Hit* hit) const {
  double lo = t_min, hi = t_max;
  if (!slab(box_L, o, d, &lo, &hi)) return false;
  bool any = false;
  Hit h{};
  double best = t_max;
  // Only segments whose z range the ray crosses inside the box can be hit.
  const double za = o.z() + lo * d.z(), zb = o.z() + hi * d.z();
  const double zmin = std::min(za, zb) - 1e-9, zmax = std::max(za, zb) + 1e-9;
  for (const Segment& g : segments) {
    if (g.z1 < zmin || g.z0 > zmax) continue;
    if (hit_segment(g, o, d, t_min, best, &h)) {
      best = h.t;
      *hit = h;
      any = true;
    }
  }
  for (const Ellipsoid& e : ellipsoids) {
    if (hit_ellipsoid(e, o, d, t_min, best, &h)) {
      best = h.t;
      *hit = h;
      any = true;
    }
  }
  for (const Eigen::AlignedBox3d& b : boxes) {
    if (hit_box(b, o, d, t_min, best, &h)) {
      best = h.t;
      *hit = h;
      any = true;
    }
  }
  return any;
}

void Solid::finish() {
  X_LB = X_BL.inverse();
  box_L.setEmpty();
  for (const Segment& g : segments) {
    const double r = std::max(g.r0, g.r1);
    box_L.extend(Eigen::Vector3d(-r, -r, g.z0));
    box_L.extend(Eigen::Vector3d(r, r, g.z1));
  }
  for (const Ellipsoid& e : ellipsoids) {
    // Extent of an ellipsoid along axis i: sqrt(sum_j (R S)_ij^2), and R S = M^-1.
    const Eigen::Matrix3d RS = e.M.inverse();
    const Eigen::Vector3d ext = RS.cwiseAbs2().rowwise().sum().cwiseSqrt();
    box_L.extend(e.c_L - ext);
    box_L.extend(e.c_L + ext);
  }
  for (const Eigen::AlignedBox3d& b : boxes) box_L.extend(b);
}

std::array<Eigen::Vector3d, 8> Solid::box_corners_B() const {
  std::array<Eigen::Vector3d, 8> c;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d p((i & 1) ? box_L.max().x() : box_L.min().x(),
                            (i & 2) ? box_L.max().y() : box_L.min().y(),
                            (i & 4) ? box_L.max().z() : box_L.min().z());
    c[i] = X_BL * p;
  }
  return c;
}

void add_ellipsoid(Solid* s, const Eigen::Vector3d& c_L, const Eigen::Vector3d& radii,
                   const Eigen::Matrix3d& R_L) {
  Ellipsoid e;
  e.c_L = c_L;
  e.M = radii.cwiseInverse().asDiagonal() * R_L.transpose();
  s->ellipsoids.push_back(e);
}

Solid make_piece(const PhysicalPiece& p, const board::PieceDimensions& dims) {
  Solid s;
  const double H = dims.height_m, R = 0.5 * dims.base_diameter_m;
  // Neck radius: the grasp diameter, kept inside a plausible range of the base.
  const double rn = std::clamp(0.5 * dims.grasp_diameter_m, 0.3 * R, 0.85 * R);
  using board::PieceType;
  // Profiles (z, r) of Staunton-like pieces, as fractions of the height and base radius;
  // hand-drawn, not measured. Each starts on the axis at the bottom and closes on the axis.
  switch (p.piece.type) {
    case PieceType::kPawn:
      add_profile(&s, {{0, 0}, {0, R}, {0.10 * H, R}, {0.16 * H, 0.8 * R}, {0.55 * H, rn},
                       {0.56 * H, 0.62 * R}, {0.62 * H, 0.62 * R}, {0.63 * H, rn},
                       {0.66 * H, rn}, {0.66 * H, 0}});
      add_ellipsoid(&s, {0, 0, 0.8 * H}, {0.52 * R, 0.52 * R, 0.2 * H});
      break;
    case PieceType::kRook:
      add_profile(&s, {{0, 0}, {0, R}, {0.10 * H, R}, {0.16 * H, 0.84 * R}, {0.72 * H, 0.7 * R},
                       {0.78 * H, 0.82 * R}, {H, 0.82 * R}, {H, 0.55 * R}, {0.93 * H, 0.55 * R},
                       {0.93 * H, 0}});
      break;
    case PieceType::kKnight:
      add_profile(&s, {{0, 0}, {0, R}, {0.10 * H, R}, {0.16 * H, 0.84 * R}, {0.45 * H, 0.62 * R},
                       {0.45 * H, 0}});
      // Head: a neck leaning forward (+y) and a snout pointing forward.
      add_ellipsoid(&s, {0, 0.1 * R, 0.66 * H}, {0.42 * R, 0.62 * R, 0.3 * H}, rot_x(-0.35));
      add_ellipsoid(&s, {0, 0.55 * R, 0.82 * H}, {0.32 * R, 0.62 * R, 0.12 * H}, rot_x(0.35));
      add_ellipsoid(&s, {0, -0.15 * R, 0.93 * H}, {0.14 * R, 0.2 * R, 0.07 * H});  // ears
      break;
    case PieceType::kBishop:
      add_profile(&s, {{0, 0}, {0, R}, {0.10 * H, R}, {0.16 * H, 0.8 * R}, {0.58 * H, rn},
                       {0.59 * H, 0.62 * R}, {0.64 * H, 0.62 * R}, {0.65 * H, rn},
                       {0.68 * H, rn}, {0.68 * H, 0}});
      add_ellipsoid(&s, {0, 0, 0.8 * H}, {0.5 * R, 0.5 * R, 0.15 * H});
      add_ellipsoid(&s, {0, 0, 0.965 * H}, {0.035 * H, 0.035 * H, 0.035 * H});
      break;
    case PieceType::kQueen:
      add_profile(&s, {{0, 0}, {0, R}, {0.10 * H, R}, {0.16 * H, 0.82 * R}, {0.62 * H, rn},
                       {0.63 * H, 0.62 * R}, {0.68 * H, 0.62 * R}, {0.69 * H, rn},
                       {0.86 * H, 0.74 * R}, {0.9 * H, 0.74 * R}, {0.9 * H, 0}});
      add_ellipsoid(&s, {0, 0, 0.94 * H}, {0.06 * H, 0.06 * H, 0.06 * H});
      break;
    case PieceType::kKing:
      add_profile(&s, {{0, 0}, {0, R}, {0.10 * H, R}, {0.16 * H, 0.84 * R}, {0.62 * H, rn},
                       {0.63 * H, 0.64 * R}, {0.68 * H, 0.64 * R}, {0.69 * H, rn},
                       {0.82 * H, 0.66 * R}, {0.86 * H, 0.66 * R}, {0.86 * H, 0}});
      add_ellipsoid(&s, {0, 0, 0.93 * H}, {0.09 * R, 0.09 * R, 0.07 * H});   // cross, upright
      add_ellipsoid(&s, {0, 0, 0.94 * H}, {0.3 * R, 0.09 * R, 0.025 * H});   // cross, bar
      break;
  }
  const bool white = p.piece.color == board::Color::kWhite;
  s.albedo = white ? std::array<float, 3>{0.86f, 0.93f, 0.97f}   // ivory (BGR)
                   : std::array<float, 3>{0.075f, 0.07f, 0.07f};  // black lacquer
  s.specular = white ? 0.15f : 0.35f;
  s.shininess = white ? 12.0f : 40.0f;

  s.X_BL.setIdentity();
  if (p.upright) {
    s.X_BL.linear() = rot_z(p.yaw_rad);
    s.X_BL.translation() = Eigen::Vector3d(p.x_m, p.y_m, 0.0);
  } else {
    // Lying on its side: local z along (cos yaw, sin yaw, 0), resting on the base rim.
    s.X_BL.linear() = rot_z(p.yaw_rad) * rot_y(std::numbers::pi / 2);
    s.X_BL.translation() = Eigen::Vector3d(p.x_m, p.y_m, R);
  }
  s.finish();
  return s;
}

cv::Rect pixel_box(const Solid& s, const CameraModel& camera, const Eigen::Isometry3d& X_CB) {
  std::vector<cv::Point3d> pts;
  for (const auto& p : s.box_corners_B()) pts.emplace_back(p.x(), p.y(), p.z());
  const auto px = project_B(pts, X_CB, camera);
  if (px.size() != pts.size()) return {};
  std::vector<cv::Point2f> pf(px.begin(), px.end());
  const cv::Rect r = cv::boundingRect(pf) + cv::Size(2, 2);
  return r & cv::Rect(0, 0, camera.width_px, camera.height_px);
}

Solid make_hand(const Occluder& o) {
  Solid s;
  const double k = o.scale;
  // Local frame: x to the hand's right, y along the fingers, z up (palm facing down).
  add_ellipsoid(&s, {0, 0, 0}, k * Eigen::Vector3d(0.042, 0.048, 0.016));  // palm
  const double xs[4] = {-0.027, -0.009, 0.009, 0.027};
  const double lens[4] = {0.030, 0.038, 0.040, 0.036};
  for (int i = 0; i < 4; ++i) {
    add_ellipsoid(&s, k * Eigen::Vector3d(xs[i], 0.045 + lens[i], -0.008),
                  k * Eigen::Vector3d(0.0085, lens[i], 0.008), rot_x(-0.25));
  }
  add_ellipsoid(&s, k * Eigen::Vector3d(0.05, 0.012, -0.004), k * Eigen::Vector3d(0.01, 0.032, 0.009),
                rot_z(-0.7));  // thumb
  // Forearm, rising toward the person (-y).
  add_ellipsoid(&s, k * Eigen::Vector3d(0, -0.16, 0.05), k * Eigen::Vector3d(0.034, 0.13, 0.03),
                rot_x(-0.35));
  s.albedo = {0.52f, 0.62f, 0.82f};  // skin (BGR)
  s.specular = 0.05f;
  s.shininess = 8.0f;
  s.X_BL.setIdentity();
  s.X_BL.linear() = rot_z(o.yaw_rad);
  s.X_BL.translation() = o.p_B_palm;
  s.finish();
  return s;
}

Solid make_body(const SceneBody& b, const std::string& what) {
  const bool box = b.kind == SceneBody::Kind::kBox;
  const bool round = b.kind == SceneBody::Kind::kCapsule || b.kind == SceneBody::Kind::kCylinder;
  const bool dims_ok = box ? (b.dims.array() > 0.0).all()
                           : b.dims.x() > 0.0 && (!round || b.dims.y() > 0.0);
  if (!b.dims.allFinite() || !dims_ok || !b.X_BS.matrix().allFinite() ||
      !(b.albedo >= 0.0 && b.albedo <= 1.0)) {
    throw std::invalid_argument(what + ": dimensions must be finite and > 0, the pose finite "
                                       "and the albedo in [0, 1]");
  }
  Solid s;
  const double r = b.dims.x(), h = 0.5 * b.dims.y();
  switch (b.kind) {
    case SceneBody::Kind::kBox:
      s.boxes.emplace_back(-0.5 * b.dims, 0.5 * b.dims);
      break;
    case SceneBody::Kind::kCapsule:
      s.segments.push_back({-h, r, h, r});
      add_ellipsoid(&s, {0, 0, -h}, Eigen::Vector3d::Constant(r));
      add_ellipsoid(&s, {0, 0, h}, Eigen::Vector3d::Constant(r));
      break;
    case SceneBody::Kind::kCylinder:
      s.segments.push_back({-h, r, h, r});
      s.segments.push_back({-h, 0.0, -h, r});
      s.segments.push_back({h, 0.0, h, r});
      break;
    case SceneBody::Kind::kSphere:
      add_ellipsoid(&s, {0, 0, 0}, Eigen::Vector3d::Constant(r));
      break;
  }
  const auto a = static_cast<float>(b.albedo);
  s.albedo = {a, a, a};
  s.specular = 0.08f;
  s.shininess = 12.0f;
  s.X_BL = b.X_BS;
  s.finish();
  return s;
}

}  // namespace chessarm::vision::detail
