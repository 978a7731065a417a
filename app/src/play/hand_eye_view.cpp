#include "play/hand_eye_view.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "chessarm/common/assert.hpp"
#include "chessarm/vision/tags.hpp"

namespace chessarm::app {
namespace {

using planner::Shape;

// Nearest intersection t > 0 of the ray o + t d with a shape centred in its frame S (o, d in
// S), and the outward normal there. Ericson, "Real-Time Collision Detection" (2005), §5.3.
struct Hit {
  double t = std::numeric_limits<double>::infinity();
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  void take(double t_new, const Eigen::Vector3d& n_new) {
    if (t_new > 0 && t_new < t) {
      t = t_new;
      n = n_new;
    }
  }
};

void hit_sphere(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& c,
                double r, Hit& hit) {
  const Eigen::Vector3d m = o - c;
  const double a = d.squaredNorm(), b = m.dot(d), cc = m.squaredNorm() - r * r;
  const double disc = b * b - a * cc;
  if (disc < 0) return;
  const double t = (-b - std::sqrt(disc)) / a;
  hit.take(t, m + t * d);
}

// The side of the cylinder about z of radius r, |z| <= half_length.
void hit_tube(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double r, double half_length,
              Hit& hit) {
  const double a = d.x() * d.x() + d.y() * d.y();
  if (a < 1e-18) return;
  const double b = o.x() * d.x() + o.y() * d.y();
  const double c = o.x() * o.x() + o.y() * o.y() - r * r;
  const double disc = b * b - a * c;
  if (disc < 0) return;
  const double t = (-b - std::sqrt(disc)) / a;
  const Eigen::Vector3d p = o + t * d;
  if (std::abs(p.z()) <= half_length) hit.take(t, Eigen::Vector3d(p.x(), p.y(), 0));
}

void hit_caps(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double r, double half_length,
              Hit& hit) {
  if (std::abs(d.z()) < 1e-18) return;
  for (const double side : {-1.0, 1.0}) {
    const double t = (side * half_length - o.z()) / d.z();
    const Eigen::Vector3d p = o + t * d;
    if (p.x() * p.x() + p.y() * p.y() <= r * r) hit.take(t, Eigen::Vector3d(0, 0, side));
  }
}

void hit_box(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& half,
             Hit& hit) {
  double t_in = -std::numeric_limits<double>::infinity();
  double t_out = std::numeric_limits<double>::infinity();
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-18) {
      if (std::abs(o[i]) > half[i]) return;
      continue;
    }
    double t0 = (-half[i] - o[i]) / d[i], t1 = (half[i] - o[i]) / d[i];
    if (t0 > t1) std::swap(t0, t1);
    if (t0 > t_in) {
      t_in = t0;
      n = Eigen::Vector3d::Zero();
      n[i] = d[i] > 0 ? -1.0 : 1.0;
    }
    t_out = std::min(t_out, t1);
    if (t_in > t_out) return;
  }
  hit.take(t_in, n);
}

Hit intersect(const Shape& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  Hit hit;
  const double r = s.dims.x(), half_length = 0.5 * s.dims.y();
  switch (s.kind) {
    case Shape::Kind::kBox:
      hit_box(o, d, 0.5 * s.dims, hit);
      break;
    case Shape::Kind::kCapsule:
      hit_tube(o, d, r, half_length, hit);
      hit_sphere(o, d, Eigen::Vector3d(0, 0, -half_length), r, hit);
      hit_sphere(o, d, Eigen::Vector3d(0, 0, half_length), r, hit);
      break;
    case Shape::Kind::kCylinder:
      hit_tube(o, d, r, half_length, hit);
      hit_caps(o, d, r, half_length, hit);
      break;
    case Shape::Kind::kSphere:
      hit_sphere(o, d, Eigen::Vector3d::Zero(), r, hit);
      break;
  }
  return hit;
}

// Half extents of the shape's bounding box in S.
Eigen::Vector3d half_extents(const Shape& s) {
  const double r = s.dims.x(), half_length = 0.5 * s.dims.y();
  switch (s.kind) {
    case Shape::Kind::kBox:
      return 0.5 * s.dims;
    case Shape::Kind::kCapsule:
      return {r, r, half_length + r};
    case Shape::Kind::kCylinder:
      return {r, r, half_length};
    case Shape::Kind::kSphere:
      return {r, r, r};
  }
  return Eigen::Vector3d::Zero();
}

// Pixel rectangle [u0, u1] x [v0, v1] that holds the projection of the box of half extents
// `half` at X_CS: 27 points of the box (corners, edge and face centres) projected through the
// lens, plus 4 px for the curvature distortion gives its edges; the whole image when part of
// the box is behind or near the camera: a body crossing the camera's plane has an image
// unbounded toward the edges, which the points in front of it do not bound (it would take
// clipping the box at the near plane). Never the case in the hand-eye poses (camera ~1 m away).
cv::Rect image_bounds(const vision::CameraModel& camera, const Eigen::Isometry3d& X_CS,
                      const Eigen::Vector3d& half) {
  const cv::Rect all(0, 0, camera.width_px, camera.height_px);
  double u0 = 1e18, v0 = 1e18, u1 = -1e18, v1 = -1e18;
  for (int i = 0; i < 27; ++i) {
    const int sx = i % 3 - 1, sy = i / 3 % 3 - 1, sz = i / 9 - 1;
    const Eigen::Vector3d p_S(sx * half.x(), sy * half.y(), sz * half.z());
    const Eigen::Vector3d p_C = X_CS * p_S;
    if (p_C.z() < 0.02) return all;
    const auto uv = camera.project(p_C);
    if (!uv) return all;
    u0 = std::min(u0, uv->x());
    u1 = std::max(u1, uv->x());
    v0 = std::min(v0, uv->y());
    v1 = std::max(v1, uv->y());
  }
  const auto lo = [](double x) { return static_cast<int>(std::floor(std::max(x - 4, -1e6))); };
  const auto hi = [](double x) { return static_cast<int>(std::ceil(std::min(x + 4, 1e6))); };
  return cv::Rect(cv::Point(lo(u0), lo(v0)), cv::Point(hi(u1) + 1, hi(v1) + 1)) & all;
}

bool same_lens(const vision::CameraModel& a, const vision::CameraModel& b) {
  return a.width_px == b.width_px && a.height_px == b.height_px && a.fx == b.fx &&
         a.fy == b.fy && a.cx == b.cx && a.cy == b.cy && a.skew == b.skew &&
         a.distortion == b.distortion;
}

}  // namespace

ArmPainter::ArmPainter(const arm::RobotModel& model, const planner::GripperGeometry& gripper)
    : model_(model), bodies_(planner::ar4_collision_bodies(model, gripper)) {}

const cv::Mat& ArmPainter::rays(const vision::CameraModel& camera) {
  if (rays_.empty() || !same_lens(camera, rays_camera_)) {
    rays_.create(camera.height_px, camera.width_px, CV_32FC2);
    for (int v = 0; v < camera.height_px; ++v) {
      for (int u = 0; u < camera.width_px; ++u) {
        const Eigen::Vector3d r = camera.ray({u, v});
        rays_.at<cv::Vec2f>(v, u) = {static_cast<float>(r.x()), static_cast<float>(r.y())};
      }
    }
    rays_camera_ = camera;
  }
  return rays_;
}

cv::Mat ArmPainter::paint(cv::Mat& image, const vision::CameraModel& camera,
                          const Eigen::Isometry3d& X_CR, const Eigen::VectorXd& q,
                          double finger_opening_m) {
  CHESSARM_ASSERT(image.type() == CV_8UC3 && image.size() == camera.size());
  const cv::Mat& ray = rays(camera);
  cv::Mat depth(image.size(), CV_32F, cv::Scalar(std::numeric_limits<double>::infinity()));
  const std::vector<Eigen::Isometry3d> X_RS =
      planner::robot_body_poses(model_, bodies_, q, finger_opening_m);
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    const planner::RobotBody& body = bodies_[i];
    const Eigen::Isometry3d X_CS = X_CR * X_RS[i];
    const Eigen::Isometry3d X_SC = X_CS.inverse();
    const Eigen::Vector3d o_S = X_SC.translation();
    const Eigen::Matrix3d& R_SC = X_SC.linear();
    // Links light grey, the gripper (and the flange it is bolted to) dark.
    const double albedo = body.group >= model_.dof() ? 0.28 : 0.62;
    const cv::Rect box = image_bounds(camera, X_CS, half_extents(body.shape));
    for (int v = box.y; v < box.y + box.height; ++v) {
      for (int u = box.x; u < box.x + box.width; ++u) {
        const auto& xy = ray.at<cv::Vec2f>(v, u);
        const Eigen::Vector3d d_C(xy[0], xy[1], 1.0);
        const Hit hit = intersect(body.shape, o_S, R_SC * d_C);
        auto& z = depth.at<float>(v, u);
        if (!(hit.t < z)) continue;  // the ray's z is 1: t is the depth
        z = static_cast<float>(hit.t);
        const double facing = std::abs((X_CS.linear() * hit.n).normalized().dot(d_C.normalized()));
        const auto g = cv::saturate_cast<uchar>(255.0 * albedo * (0.35 + 0.65 * facing));
        image.at<cv::Vec3b>(v, u) = {g, g, g};
      }
    }
  }
  return depth;
}

TagVisibility draw_tag(cv::Mat& image, const vision::CameraModel& camera,
                       const Eigen::Isometry3d& X_CT, const std::string& family, int id,
                       double size_m, const cv::Mat& occluder_depth) {
  TagVisibility seen;
  const cv::Mat pattern = vision::tag_pattern(family, id);  // 10x10 incl. quiet zone
  const int cells = pattern.rows;
  const double cell = size_m / (cells - 2);
  const double half_plate = cell * (cells / 2.0 + 1.0);
  const double half_tag = 0.5 * size_m;
  CHESSARM_ASSERT(occluder_depth.empty() ||
                  (occluder_depth.type() == CV_32F && occluder_depth.size() == image.size()));
  // Bounding box of the plate in the image.
  double u0 = 1e9, v0 = 1e9, u1 = -1e9, v1 = -1e9;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d p_T((i & 1 ? 1 : -1) * half_plate, (i & 2 ? 1 : -1) * half_plate, 0);
    auto uv = camera.project(X_CT * p_T);
    if (!uv) return seen;
    u0 = std::min(u0, uv->x());
    u1 = std::max(u1, uv->x());
    v0 = std::min(v0, uv->y());
    v1 = std::max(v1, uv->y());
  }
  const int iu0 = std::max(0, static_cast<int>(u0) - 2);
  const int iu1 = std::min(image.cols - 1, static_cast<int>(u1) + 2);
  const int iv0 = std::max(0, static_cast<int>(v0) - 2);
  const int iv1 = std::min(image.rows - 1, static_cast<int>(v1) + 2);
  const Eigen::Vector3d n = X_CT.linear().col(2);
  const Eigen::Vector3d o = X_CT.translation();
  const Eigen::Matrix3d Rt = X_CT.linear().transpose();
  const double shade = 0.55 + 0.4 * std::abs(n.z());
  for (int v = iv0; v <= iv1; ++v) {
    for (int u = iu0; u <= iu1; ++u) {
      const float nearest =
          occluder_depth.empty() ? std::numeric_limits<float>::infinity()
                                 : occluder_depth.at<float>(v, u);
      double acc = 0;
      int hits = 0;
      for (int s = 0; s < 4; ++s) {
        const Eigen::Vector3d r = camera.ray({u - 0.25 + 0.5 * (s & 1), v - 0.25 + 0.5 * (s >> 1)});
        const double den = n.dot(r);
        if (std::abs(den) < 1e-9) continue;
        const double t = n.dot(o) / den;  // = the depth: r.z() is 1
        if (t <= 0) continue;
        const Eigen::Vector3d p = Rt * (t * r - o);
        if (std::abs(p.x()) > half_plate || std::abs(p.y()) > half_plate) continue;
        const bool front = den < 0;  // the ray meets the printed face
        const bool hidden = nearest < t;
        if (front && std::abs(p.x()) <= half_tag && std::abs(p.y()) <= half_tag) {
          ++seen.samples;
          if (hidden) ++seen.hidden;
        }
        if (hidden) continue;
        const int col = static_cast<int>(std::floor(p.x() / cell + cells / 2.0));
        const int row = static_cast<int>(std::floor(cells / 2.0 - p.y() / cell));
        const double value = front && col >= 0 && col < cells && row >= 0 && row < cells
                                 ? pattern.at<uchar>(row, col)
                                 : 255.0;
        acc += value;
        ++hits;
      }
      if (hits == 0) continue;
      const double g = acc / 4.0 * shade + (4 - hits) / 4.0 * image.at<cv::Vec3b>(v, u)[1];
      const auto c = cv::saturate_cast<uchar>(g);
      image.at<cv::Vec3b>(v, u) = {c, c, c};
    }
  }
  return seen;
}

}  // namespace chessarm::app
