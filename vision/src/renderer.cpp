#include "chessarm/vision/renderer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>
#include <string>

#include "chessarm/vision/tag36h11.hpp"
#include "solids.hpp"

namespace chessarm::vision {
namespace {

std::string num(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

void require(bool ok, const std::string& field, double value, const std::string& rule) {
  if (!ok) throw std::invalid_argument("render." + field + " = " + num(value) + ": " + rule);
}

// Colours (BGR albedo, 0..1): a green-and-buff tournament board in a brown wooden frame, so
// ivory pieces are brighter than the light squares and black pieces darker than the dark ones.
const cv::Vec3f kLightSquare(0.50f, 0.64f, 0.72f);
const cv::Vec3f kDarkSquare(0.30f, 0.50f, 0.34f);
const cv::Vec3f kBorder(0.16f, 0.25f, 0.36f);
const cv::Vec3f kTagBlack(0.04f, 0.04f, 0.04f);
const cv::Vec3f kTagWhite(0.93f, 0.93f, 0.93f);
const cv::Vec3f kTable(0.40f, 0.42f, 0.44f);
const cv::Vec3f kTray(0.22f, 0.22f, 0.24f);
const cv::Vec3f kWall(0.30f, 0.30f, 0.31f);
const cv::Vec3f kPaperGrey(0.45f, 0.47f, 0.48f);
// Fixed exposure: albedo 1 lit head-on by the default light (0.45) plus the default ambient
// (0.7) gives 255.
constexpr float kExposure = 1.0f / 1.15f;
constexpr double kTexel = 0.0005;     // board texture resolution [m]
constexpr int kMaxTexels = 2900;       // 255 x 2901^2 > 2^31 would overflow the summed-area table
constexpr double kShadowRes = 0.002;  // shadow map resolution [m]
constexpr double kShadowMargin = 0.35;

struct TagCells {
  board::TagPlacement tag;
  TagPattern pattern;
  double cos_yaw, sin_yaw;
};

cv::Vec3f board_colour(const board::BoardGeometry& g, const std::vector<TagCells>& tags,
                       double x, double y) {
  for (const TagCells& t : tags) {
    const double dx = x - t.tag.p_BM.x, dy = y - t.tag.p_BM.y;
    const double c = t.cos_yaw, s = t.sin_yaw;
    const double mx = c * dx + s * dy, my = -s * dx + c * dy;  // in tag frame M
    const double cell = t.tag.size_m / 8.0;
    const int col = static_cast<int>(std::floor(mx / cell + 5.0));
    const int row = static_cast<int>(std::floor(5.0 - my / cell));  // row 0 at +y_M (top)
    if (col >= 0 && col < 10 && row >= 0 && row < 10) {
      return t.pattern.white[row][col] ? kTagWhite : kTagBlack;
    }
  }
  const double sx = x - g.border_width_m, sy = y - g.border_width_m;
  const double side = 8.0 * g.square_size_m;
  if (sx >= 0.0 && sy >= 0.0 && sx < side && sy < side) {
    const int f = static_cast<int>(sx / g.square_size_m), r = static_cast<int>(sy / g.square_size_m);
    return ((f + r) % 2 == 0) ? kDarkSquare : kLightSquare;  // a1 is dark
  }
  return kBorder;
}

// Integral of the texture over [0, x] x [0, y] (x, y in texels, albedo * 255) from its
// summed-area table `sat` ((n+1) x (n+1), CV_32SC3, cv::integral). Exact: for a texture that is
// constant over each texel the integral is bilinear inside each texel, so bilinear
// interpolation between the table's entries reproduces it.
inline cv::Vec3d texture_integral(const cv::Mat& sat, double x, double y) {
  const int n = sat.cols - 1;
  x = std::clamp(x, 0.0, static_cast<double>(n));
  y = std::clamp(y, 0.0, static_cast<double>(n));
  const int i = std::min(static_cast<int>(x), n - 1), j = std::min(static_cast<int>(y), n - 1);
  const double ax = x - i, ay = y - j;
  const cv::Vec3i* r0 = sat.ptr<cv::Vec3i>(j) + i;
  const cv::Vec3i* r1 = sat.ptr<cv::Vec3i>(j + 1) + i;
  cv::Vec3d out;
  for (int c = 0; c < 3; ++c) {
    out[c] = (1 - ay) * ((1 - ax) * r0[0][c] + ax * r0[1][c]) +
             ay * ((1 - ax) * r1[0][c] + ax * r1[1][c]);
  }
  return out;
}

// Mean albedo (0..1) of the surface texture over the box [x - hx, x + hx] x [y - hy, y + hy]
// [m] of the plane: the pixel's footprint, so that a pixel integrates the light over its area as
// a sensor does. A point sample would not: an edge's sub-pixel position would be lost to the
// pixel grid (for an edge along a pixel row, the whole edge at once), and the tag corners
// measured on the render would be off by up to ~0.5 px in a pattern fixed by the camera pose
// (docs/vision_render.md, "Board"). The box is at least one texel wide (the footprint of a
// bilinear lookup, which is the texel box filtered once more).
inline cv::Vec3f sample_footprint(const cv::Mat& sat, double res, double x, double y, double hx,
                                  double hy) {
  hx = std::max(hx, 0.5 * res);
  hy = std::max(hy, 0.5 * res);
  const double n = sat.cols - 1;
  const double x0 = std::clamp((x - hx) / res, 0.0, n), x1 = std::clamp((x + hx) / res, 0.0, n);
  const double y0 = std::clamp((y - hy) / res, 0.0, n), y1 = std::clamp((y + hy) / res, 0.0, n);
  const double area = (x1 - x0) * (y1 - y0);  // >= 1/4 texel^2 for a point on the board
  const cv::Vec3d s = texture_integral(sat, x1, y1) - texture_integral(sat, x0, y1) -
                      texture_integral(sat, x1, y0) + texture_integral(sat, x0, y0);
  const double k = 1.0 / (255.0 * area);
  return {static_cast<float>(s[0] * k), static_cast<float>(s[1] * k),
          static_cast<float>(s[2] * k)};
}

struct ShadowMap {
  double x0 = 0, y0 = 0;
  cv::Mat lit;  // CV_32F, 1 = fully lit
  float at(double x, double y) const {
    const auto fx = static_cast<float>((x - x0) / kShadowRes - 0.5);
    const auto fy = static_cast<float>((y - y0) / kShadowRes - 0.5);
    const int i = static_cast<int>(std::floor(fx)), j = static_cast<int>(std::floor(fy));
    if (i < 0 || j < 0 || i >= lit.cols - 1 || j >= lit.rows - 1) return 1.0f;
    const float ax = fx - static_cast<float>(i), ay = fy - static_cast<float>(j);
    const auto* r0 = lit.ptr<float>(j);
    const auto* r1 = lit.ptr<float>(j + 1);
    return (r0[i] * (1 - ax) + r0[i + 1] * ax) * (1 - ay) + (r1[i] * (1 - ax) + r1[i + 1] * ax) * ay;
  }
};

std::string geometry_key(const board::BoardGeometry& g) {
  std::ostringstream s;
  s.precision(17);
  s << g.square_size_m << ' ' << g.border_width_m << ' ' << g.tag_family;
  for (const auto& t : g.tags) s << ' ' << t.id << ' ' << t.size_m << ' ' << t.p_BM.x << ' ' << t.p_BM.y << ' ' << t.yaw_rad;
  return s.str();
}

bool same_camera(const CameraModel& a, const CameraModel& b) {
  return a.width_px == b.width_px && a.height_px == b.height_px && a.fx == b.fx && a.fy == b.fy &&
         a.cx == b.cx && a.cy == b.cy && a.skew == b.skew && a.distortion == b.distortion;
}

struct PixelBox {
  int u0, u1, v0, v1;  // inclusive-exclusive
};

PixelBox project_box(const std::array<Eigen::Vector3d, 8>& corners_B, const CameraModel& cam,
                     const Eigen::Isometry3d& X_CB) {
  double u0 = 1e18, u1 = -1e18, v0 = 1e18, v1 = -1e18;
  for (const auto& c : corners_B) {
    const auto uv = cam.project(X_CB * c);
    if (!uv) return {0, cam.width_px, 0, cam.height_px};
    u0 = std::min(u0, uv->x());
    u1 = std::max(u1, uv->x());
    v0 = std::min(v0, uv->y());
    v1 = std::max(v1, uv->y());
  }
  const double m = 4.0;
  const auto clampi = [](double v, int hi) {
    return static_cast<int>(std::clamp(v, 0.0, static_cast<double>(hi)));
  };
  return {clampi(std::floor(u0 - m), cam.width_px), clampi(std::ceil(u1 + m) + 1, cam.width_px),
          clampi(std::floor(v0 - m), cam.height_px), clampi(std::ceil(v1 + m) + 1, cam.height_px)};
}

}  // namespace

void RenderOptions::validate() const {
  require(light_dir_B.allFinite() && light_dir_B.z() > 0.0, "light_dir_B.z", light_dir_B.z(),
          "the light must come from above the board (z > 0, finite)");
  require(std::isfinite(light_intensity) && light_intensity >= 0.0, "light_intensity",
          light_intensity, "must be finite and >= 0");
  require(std::isfinite(ambient) && ambient >= 0.0, "ambient", ambient, "must be finite and >= 0");
  require(std::isfinite(gradient) && gradient >= 0.0 && gradient < 1.0, "gradient", gradient,
          "must be in [0, 1)");
  require(std::isfinite(shadow_softness_m) && shadow_softness_m >= 0.0 && shadow_softness_m <= 0.1,
          "shadow_softness_m", shadow_softness_m, "must be in [0, 0.1] m");
  require(std::isfinite(noise_sigma) && noise_sigma >= 0.0 && noise_sigma <= 100.0, "noise_sigma",
          noise_sigma, "must be in [0, 100] grey levels");
  require(std::isfinite(blur_sigma_px) && blur_sigma_px >= 0.0 && blur_sigma_px <= 20.0,
          "blur_sigma_px", blur_sigma_px, "must be in [0, 20] px");
  require(supersample >= 1 && supersample <= 4, "supersample", supersample, "must be 1, 2, 3 or 4");
}

std::vector<Eigen::Vector3d> ChessboardTarget::corners_T() const {
  std::vector<Eigen::Vector3d> c;
  for (int r = 0; r < inner_rows; ++r) {
    for (int k = 0; k < inner_cols; ++k) c.emplace_back(k * square_m, r * square_m, 0.0);
  }
  return c;
}

namespace {

struct RayTable {
  CameraModel camera;
  std::vector<cv::Vec2f> rays;  // undistorted normalized (x, y) per pixel, row-major
};

struct RenderCache {
  std::vector<RayTable> ray_tables;  // most recently used last, at most kMaxRayTables
  static constexpr size_t kMaxRayTables = 3;
  std::string board_key;
  cv::Mat board_tex;  // CV_8UC3, albedo * 255
  cv::Mat board_sat;  // its summed-area table, CV_32SC3, (n+1) x (n+1) (255 n^2 < 2^31)

  // Per-pixel viewing rays. Exact undistortion (CameraModel::ray) runs on a grid every
  // kStep pixels and is interpolated bilinearly in between: the distortion model is smooth, so
  // the interpolation error is ~(kStep/f)^2 |d''| / 8, about 1e-5 px for the sim camera.
  const std::vector<cv::Vec2f>& rays_for(const CameraModel& cam) {
    for (size_t i = 0; i < ray_tables.size(); ++i) {
      if (same_camera(ray_tables[i].camera, cam)) {
        std::rotate(ray_tables.begin() + static_cast<long>(i),
                    ray_tables.begin() + static_cast<long>(i) + 1, ray_tables.end());
        return ray_tables.back().rays;
      }
    }
    if (ray_tables.size() == kMaxRayTables) ray_tables.erase(ray_tables.begin());
    RayTable t;
    t.camera = cam;
    constexpr int kStep = 8;
    const int W = cam.width_px, H = cam.height_px;
    const int gw = (W - 1) / kStep + 2, gh = (H - 1) / kStep + 2;
    std::vector<Eigen::Vector2d> grid(static_cast<size_t>(gw) * gh);
    for (int j = 0; j < gh; ++j) {
      for (int i = 0; i < gw; ++i) {
        const Eigen::Vector3d d = cam.ray({double(i * kStep), double(j * kStep)});
        grid[static_cast<size_t>(j) * gw + i] = d.head<2>();
      }
    }
    t.rays.resize(static_cast<size_t>(W) * H);
    for (int v = 0; v < H; ++v) {
      const int j = v / kStep;
      const double b = double(v - j * kStep) / kStep;
      for (int u = 0; u < W; ++u) {
        const int i = u / kStep;
        const double a = double(u - i * kStep) / kStep;
        const Eigen::Vector2d* g0 = &grid[static_cast<size_t>(j) * gw + i];
        const Eigen::Vector2d* g1 = g0 + gw;
        const Eigen::Vector2d r =
            (g0[0] * (1 - a) + g0[1] * a) * (1 - b) + (g1[0] * (1 - a) + g1[1] * a) * b;
        t.rays[static_cast<size_t>(v) * W + u] =
            cv::Vec2f(static_cast<float>(r.x()), static_cast<float>(r.y()));
      }
    }
    ray_tables.push_back(std::move(t));
    return ray_tables.back().rays;
  }

  // The board texture's summed-area table (the texture itself is kept in board_tex).
  const cv::Mat& texture_for(const board::BoardGeometry& g) {
    const std::string key = geometry_key(g);
    if (key == board_key && !board_sat.empty()) return board_sat;
    if (g.tag_family != "tag36h11") {
      throw std::invalid_argument("board.tag_family = " + g.tag_family +
                                  ": the renderer draws tag36h11 only");
    }
    std::vector<TagCells> tags;
    for (const auto& t : g.tags) {
      tags.push_back({t, tag36h11_pattern(t.id), std::cos(t.yaw_rad), std::sin(t.yaw_rad)});
    }
    const double L = g.outer_size_m();
    const int n = static_cast<int>(std::ceil(L / kTexel));
    if (n > kMaxTexels) {  // the CV_32S summed-area table holds 255 n^2 < 2^31
      throw std::invalid_argument("board outer size " + std::to_string(L) +
                                  " m: the renderer draws boards up to " +
                                  std::to_string(kMaxTexels * kTexel) + " m");
    }
    cv::Mat tex(n, n, CV_8UC3);
    cv::parallel_for_(cv::Range(0, n), [&](const cv::Range& r) {
      for (int j = r.start; j < r.end; ++j) {
        auto* row = tex.ptr<cv::Vec3b>(j);
        for (int i = 0; i < n; ++i) {
          cv::Vec3f acc(0, 0, 0);
          for (int s = 0; s < 4; ++s) {  // 2 x 2 supersampling inside the texel
            const double x = (i + 0.25 + 0.5 * (s & 1)) * kTexel;
            const double y = (j + 0.25 + 0.5 * (s >> 1)) * kTexel;
            acc += board_colour(g, tags, x, y);
          }
          row[i] = cv::Vec3b(cv::saturate_cast<uint8_t>(acc[0] * 63.75f),
                             cv::saturate_cast<uint8_t>(acc[1] * 63.75f),
                             cv::saturate_cast<uint8_t>(acc[2] * 63.75f));
        }
      }
    });
    board_tex = tex;
    cv::integral(tex, board_sat, CV_32S);
    board_key = key;
    return board_sat;
  }

  // The sensor: exposure gain (with the optional gradient) and noise, float image -> 8 bit.
  // Sensor noise: each row adds a window of a fixed pool of standard normal samples (generated
  // once with a fixed seed), starting at an offset drawn from cv::RNG(seed) -- per-pixel
  // N(0, sigma^2) for practical purposes at a fraction of the cost of 3 normals per pixel.
  struct Sensor {
    std::vector<float> gain;
    std::vector<int> offsets;
    const float* pool = nullptr;
    float sigma = 0.0f;

    Sensor(int w, int h, const RenderOptions& o) : gain(w), offsets(h, 0) {
      for (int u = 0; u < w; ++u) {
        gain[u] = static_cast<float>(255.0 * (1.0 + o.gradient * (2.0 * (u + 0.5) / w - 1.0)));
      }
      const std::vector<float>& p = noise_pool();
      pool = p.data();
      sigma = static_cast<float>(o.noise_sigma);
      if (o.noise_sigma > 0.0) {
        cv::RNG rng(o.seed);
        const int span = static_cast<int>(p.size()) - 3 * w;
        for (int& off : offsets) off = static_cast<int>(rng.uniform(0, span));
      }
    }
    void row(const cv::Vec3f* in_px, uint8_t* dst, int v) const {
      const float* in = &in_px[0][0];
      const float* nz = pool + offsets[v];
      const int w = static_cast<int>(gain.size());
      for (int u = 0; u < w; ++u) {
        for (int c = 0; c < 3; ++c) {
          const int i = 3 * u + c;
          dst[i] = cv::saturate_cast<uint8_t>(in[i] * gain[u] + sigma * nz[i]);
        }
      }
    }
  };

  cv::Mat finish(cv::Mat img, const CameraModel& camera_out, const RenderOptions& o) const {
    if (img.size() != camera_out.size()) {
      cv::resize(img, img, camera_out.size(), 0, 0, cv::INTER_AREA);
    }
    if (o.blur_sigma_px > 0.0) cv::GaussianBlur(img, img, cv::Size(0, 0), o.blur_sigma_px);
    const Sensor sensor(img.cols, img.rows, o);
    cv::Mat out(img.size(), CV_8UC3);
    for (int v = 0; v < img.rows; ++v) sensor.row(img.ptr<cv::Vec3f>(v), out.ptr<uint8_t>(v), v);
    return out;
  }

  static const std::vector<float>& noise_pool() {
    static const std::vector<float> pool = [] {
      std::vector<float> p(1 << 20);
      cv::RNG rng(0x5eed);
      cv::Mat m(1, static_cast<int>(p.size()), CV_32F, p.data());
      rng.fill(m, cv::RNG::NORMAL, 0.0, 1.0);
      return p;
    }();
    return pool;
  }
};

}  // namespace

struct Renderer::Impl : RenderCache {};

Renderer::Renderer() : impl_(std::make_unique<Impl>()) {}
Renderer::~Renderer() = default;

cv::Mat Renderer::render(const SceneDescription& scene, const CameraModel& camera_in,
                         const Eigen::Isometry3d& X_CB, const RenderOptions& o) {
  camera_in.validate();
  o.validate();
  const board::BoardGeometry& g = scene.geometry;
  g.validate();
  const Eigen::Isometry3d X_BC = X_CB.inverse();
  const Eigen::Vector3d p_BC = X_BC.translation();
  if (!(p_BC.z() > 0.0)) {
    throw std::invalid_argument("render.X_CB: camera at z_B = " + num(p_BC.z()) +
                                " m: must be above the board surface (z > 0)");
  }
  const CameraModel cam = o.supersample > 1 ? camera_in.scaled(o.supersample) : camera_in;
  const std::vector<cv::Vec2f>& rays = impl_->rays_for(cam);
  const cv::Mat& sat = impl_->texture_for(g);

  // Solids: pieces and the hand.
  std::vector<detail::Solid> solids;
  solids.reserve(scene.pieces.size() + 1);
  for (const PhysicalPiece& p : scene.pieces) {
    if (!std::isfinite(p.x_m) || !std::isfinite(p.y_m) || !std::isfinite(p.yaw_rad)) {
      throw std::invalid_argument("render.scene: piece " + p.piece.name() +
                                  " has a non-finite position or yaw");
    }
    solids.push_back(detail::make_piece(p, g.piece(p.piece.type)));
  }
  if (scene.occluder) {
    const Occluder& oc = *scene.occluder;
    if (!oc.p_B_palm.allFinite() || !(oc.scale > 0.0) || !std::isfinite(oc.yaw_rad)) {
      throw std::invalid_argument("render.scene.occluder: position and yaw must be finite and "
                                  "scale > 0");
    }
    solids.push_back(detail::make_hand(oc));
  }
  const Eigen::Vector3d L = o.light_dir_B.normalized();
  const auto I = static_cast<float>(o.light_intensity), amb = static_cast<float>(o.ambient);

  // Shadow map on the surface plane z = 0.
  const double Lb = g.outer_size_m();
  ShadowMap shadow;
  shadow.x0 = -kShadowMargin;
  shadow.y0 = -kShadowMargin;
  const int ns = static_cast<int>(std::ceil((Lb + 2 * kShadowMargin) / kShadowRes));
  shadow.lit = cv::Mat(ns, ns, CV_32F, cv::Scalar(1.0f));
  if (o.shadows && !solids.empty()) {
    for (const detail::Solid& s : solids) {
      double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
      for (const Eigen::Vector3d& c : s.box_corners_B()) {
        const double zc = std::max(c.z(), 0.0);
        for (const Eigen::Vector3d& q : {Eigen::Vector3d(c - (zc / L.z()) * L), c}) {
          x0 = std::min(x0, q.x());
          x1 = std::max(x1, q.x());
          y0 = std::min(y0, q.y());
          y1 = std::max(y1, q.y());
        }
      }
      const int i0 = std::max(0, static_cast<int>((x0 - shadow.x0) / kShadowRes));
      const int i1 = std::min(ns, static_cast<int>((x1 - shadow.x0) / kShadowRes) + 2);
      const int j0 = std::max(0, static_cast<int>((y0 - shadow.y0) / kShadowRes));
      const int j1 = std::min(ns, static_cast<int>((y1 - shadow.y0) / kShadowRes) + 2);
      const Eigen::Vector3d d_L = s.X_LB.linear() * L;
      for (int j = j0; j < j1; ++j) {
        auto* row = shadow.lit.ptr<float>(j);
        for (int i = i0; i < i1; ++i) {
          if (row[i] == 0.0f) continue;
          const Eigen::Vector3d p(shadow.x0 + (i + 0.5) * kShadowRes,
                                  shadow.y0 + (j + 0.5) * kShadowRes, 0.0);
          detail::Hit h{};
          if (s.intersect(s.X_LB * p, d_L, 1e-7, 1e3, &h)) row[i] = 0.0f;
        }
      }
    }
    const double sigma = o.shadow_softness_m / kShadowRes;
    if (sigma > 0.05) cv::GaussianBlur(shadow.lit, shadow.lit, cv::Size(0, 0), sigma);
  }

  // Tray and reserve areas: dark plates on the surface plane, bounding their slots.
  std::vector<Eigen::AlignedBox2d> plates;
  const double pad = 0.5 * g.square_size_m;
  if (!g.tray_slots_B.empty()) {
    Eigen::AlignedBox2d b;
    for (const auto& p : g.tray_slots_B) b.extend(Eigen::Vector2d(p.x, p.y));
    plates.emplace_back(b.min() - Eigen::Vector2d(pad, pad), b.max() + Eigen::Vector2d(pad, pad));
  }
  if (!g.reserve_slots.empty()) {
    Eigen::AlignedBox2d b;
    for (const auto& p : g.reserve_slots) b.extend(Eigen::Vector2d(p.p_B.x, p.p_B.y));
    plates.emplace_back(b.min() - Eigen::Vector2d(pad, pad), b.max() + Eigen::Vector2d(pad, pad));
  }

  std::vector<PixelBox> boxes;
  boxes.reserve(solids.size());
  for (const detail::Solid& s : solids) boxes.push_back(project_box(s.box_corners_B(), cam, X_CB));

  const int W = cam.width_px, H = cam.height_px;
  // Without supersampling or blur each finished row goes straight through the sensor model
  // (no full-size float image: the row stays in cache).
  const bool direct = o.supersample == 1 && o.blur_sigma_px == 0.0;
  cv::Mat img = direct ? cv::Mat() : cv::Mat(H, W, CV_32FC3);
  cv::Mat out = direct ? cv::Mat(H, W, CV_8UC3) : cv::Mat();
  const std::optional<RenderCache::Sensor> sensor =
      direct ? std::optional<RenderCache::Sensor>(std::in_place, W, H, o) : std::nullopt;
  const Eigen::Matrix3f R_BC = X_BC.linear().cast<float>();
  const Eigen::Vector3d o_B = p_BC;
  const double thick = g.thickness_m;
  const auto Lz = static_cast<float>(L.z());
  const Eigen::Vector3f Lf = L.cast<float>();
  std::vector<Eigen::Vector3d> o_L(solids.size());
  for (size_t k = 0; k < solids.size(); ++k) o_L[k] = solids[k].X_LB * o_B;

  cv::parallel_for_(cv::Range(0, H), [&](const cv::Range& range) {
    std::vector<double> depth(W);
    std::vector<cv::Vec3f> row_buffer(direct ? W : 0);
    for (int v = range.start; v < range.end; ++v) {
      cv::Vec3f* row = direct ? row_buffer.data() : img.ptr<cv::Vec3f>(v);
      const cv::Vec2f* ray_row = rays.data() + static_cast<size_t>(v) * W;
      for (int u = 0; u < W; ++u) {
        const Eigen::Vector3f d = R_BC * Eigen::Vector3f(ray_row[u][0], ray_row[u][1], 1.0f);
        cv::Vec3f c = kWall;
        float light = amb + I * 0.5f;
        double t = std::numeric_limits<double>::infinity();
        if (d.z() < -1e-7f) {
          t = -o_B.z() / d.z();
          const double x = o_B.x() + t * d.x(), y = o_B.y() + t * d.y();
          if (x >= 0.0 && y >= 0.0 && x <= Lb && y <= Lb) {
            // The pixel's footprint on the surface, from where the rays of the next pixel to
            // the right and of the one below meet it (half of each step, both axes).
            const int un = u + 1 < W ? u + 1 : std::max(u - 1, 0);
            const int vn = v + 1 < H ? v + 1 : std::max(v - 1, 0);
            const cv::Vec2f& ru = ray_row[un];
            const cv::Vec2f& rv = rays[static_cast<size_t>(vn) * W + u];
            const Eigen::Vector3f d_u = R_BC * Eigen::Vector3f(ru[0], ru[1], 1.0f);
            const Eigen::Vector3f d_v = R_BC * Eigen::Vector3f(rv[0], rv[1], 1.0f);
            double hx = 0.0, hy = 0.0;
            for (const Eigen::Vector3f* dp : {&d_u, &d_v}) {
              const Eigen::Vector3f& dn = *dp;
              if (!(dn.z() < -1e-7f)) continue;
              const double tn = -o_B.z() / dn.z();
              hx += 0.5 * std::abs(o_B.x() + tn * dn.x() - x);
              hy += 0.5 * std::abs(o_B.y() + tn * dn.y() - y);
            }
            c = sample_footprint(sat, kTexel, x, y, hx, hy);
            light = amb + I * Lz * shadow.at(x, y);
          } else {
            bool on_plate = false;
            for (const auto& pl : plates) on_plate |= pl.contains(Eigen::Vector2d(x, y));
            if (on_plate) {
              c = kTray;
              light = amb + I * Lz * shadow.at(x, y);
            } else {
              t = (-thick - o_B.z()) / d.z();
              const double xt = o_B.x() + t * d.x(), yt = o_B.y() + t * d.y();
              if (xt >= 0.0 && yt >= 0.0 && xt <= Lb && yt <= Lb) {
                c = kBorder * 0.8f;  // the board's side face
                light = amb + I * 0.25f;
              } else {
                c = kTable;
                light = amb + I * Lz * shadow.at(xt, yt);
              }
            }
          }
        }
        row[u] = c * (light * kExposure);
        depth[u] = t;
      }
      for (size_t k = 0; k < solids.size(); ++k) {
        const PixelBox& b = boxes[k];
        if (v < b.v0 || v >= b.v1) continue;
        const detail::Solid& s = solids[k];
        const Eigen::Matrix3d R_LB = s.X_LB.linear();
        for (int u = b.u0; u < b.u1; ++u) {
          const Eigen::Vector3d d =
              X_BC.linear() * Eigen::Vector3d(ray_row[u][0], ray_row[u][1], 1.0);
          detail::Hit h{};
          if (!s.intersect(o_L[k], R_LB * d, 1e-6, depth[u], &h)) continue;
          depth[u] = h.t;
          Eigen::Vector3f n = (s.X_BL.linear() * h.n_L).normalized().cast<float>();
          const Eigen::Vector3f df = d.normalized().cast<float>();
          if (n.dot(df) > 0.0f) n = -n;
          const float ndl = std::max(0.0f, n.dot(Lf));
          const Eigen::Vector3f hv = (Lf - df).normalized();
          const float spec =
              ndl > 0.0f ? s.specular * I * std::pow(std::max(0.0f, n.dot(hv)), s.shininess) : 0.0f;
          const float lit = (amb + I * ndl) * kExposure;
          row[u] = cv::Vec3f(s.albedo[0] * lit + spec, s.albedo[1] * lit + spec,
                             s.albedo[2] * lit + spec);
        }
      }
      if (direct) sensor->row(row, out.ptr<uint8_t>(v), v);
    }
  });
  return direct ? out : impl_->finish(img, camera_in, o);
}

cv::Mat render(const SceneDescription& scene, const CameraModel& camera,
               const Eigen::Isometry3d& X_CB, const RenderOptions& options) {
  thread_local Renderer renderer;
  return renderer.render(scene, camera, X_CB, options);
}

namespace {

// Ray-casts the plane z_T = 0 of a printed target at X_CT: `paper(x_T, y_T, &albedo)` says
// whether the point is on the sheet and its albedo there; elsewhere the grey background.
// Uniform light; the same supersampling/blur/noise as render().
template <class Paper>
cv::Mat render_target_plane(const CameraModel& camera_in, const Eigen::Isometry3d& X_CT,
                            const RenderOptions& o, const Paper& paper) {
  const CameraModel cam = o.supersample > 1 ? camera_in.scaled(o.supersample) : camera_in;
  thread_local RenderCache cache;
  const std::vector<cv::Vec2f>& rays = cache.rays_for(cam);
  const Eigen::Isometry3d X_TC = X_CT.inverse();
  const Eigen::Matrix3d R_TC = X_TC.linear();
  const Eigen::Vector3d o_T = X_TC.translation();
  const auto level = static_cast<float>((o.ambient + o.light_intensity) * kExposure);
  const int W = cam.width_px, H = cam.height_px;
  cv::Mat img(H, W, CV_32FC3);
  cv::parallel_for_(cv::Range(0, H), [&](const cv::Range& range) {
    for (int v = range.start; v < range.end; ++v) {
      auto* row = img.ptr<cv::Vec3f>(v);
      for (int u = 0; u < W; ++u) {
        const cv::Vec2f& r = rays[static_cast<size_t>(v) * W + u];
        const Eigen::Vector3d d = R_TC * Eigen::Vector3d(r[0], r[1], 1.0);
        cv::Vec3f c = kPaperGrey;
        if (std::abs(d.z()) > 1e-12) {
          const double t = -o_T.z() / d.z();
          if (t > 0) {
            const double x = o_T.x() + t * d.x(), y = o_T.y() + t * d.y();
            cv::Vec3f albedo;
            if (paper(x, y, &albedo)) c = albedo;
          }
        }
        row[u] = c * level;
      }
    }
  });
  return cache.finish(img, camera_in, o);
}

}  // namespace

cv::Mat render_chessboard_target(const ChessboardTarget& target, const CameraModel& camera_in,
                                 const Eigen::Isometry3d& X_CT, const RenderOptions& o) {
  camera_in.validate();
  o.validate();
  if (target.inner_cols < 2 || target.inner_rows < 2 || !(target.square_m > 0.0)) {
    throw std::invalid_argument("chessboard target: needs >= 2 x 2 inner corners and square_m > 0");
  }
  const double sq = target.square_m;
  // Squares span [-sq, cols*sq] x [-sq, rows*sq]; white paper one square beyond that.
  const double x_lo = -2 * sq, x_hi = (target.inner_cols + 1) * sq;
  const double y_lo = -2 * sq, y_hi = (target.inner_rows + 1) * sq;
  return render_target_plane(camera_in, X_CT, o, [&](double x, double y, cv::Vec3f* c) {
    if (!(x >= x_lo && x <= x_hi && y >= y_lo && y <= y_hi)) return false;
    *c = kTagWhite;
    if (x >= -sq && x < target.inner_cols * sq && y >= -sq && y < target.inner_rows * sq) {
      const int a = static_cast<int>(std::floor(x / sq)) + 1;
      const int b = static_cast<int>(std::floor(y / sq)) + 1;
      if ((a + b) % 2 == 0) *c = kTagBlack;
    }
    return true;
  });
}

cv::Mat render_planar_target(const PlanarTarget& target, const CameraModel& camera_in,
                             const Eigen::Isometry3d& X_CT, const RenderOptions& o) {
  camera_in.validate();
  o.validate();
  if (target.image.empty() || target.image.type() != CV_8UC1) {
    throw std::invalid_argument("planar target: image must be a non-empty CV_8UC1 (grey) image");
  }
  require(std::isfinite(target.texel_m) && target.texel_m > 0.0, "planar_target.texel_m",
          target.texel_m, "must be > 0 m");
  require(std::isfinite(target.margin_m) && target.margin_m >= 0.0, "planar_target.margin_m",
          target.margin_m, "must be >= 0 m");
  const cv::Mat& im = target.image;
  const double w = im.cols * target.texel_m, h = im.rows * target.texel_m, m = target.margin_m;
  return render_target_plane(camera_in, X_CT, o, [&](double x, double y, cv::Vec3f* c) {
    if (!(x >= -m && x <= w + m && y >= -m && y <= h + m)) return false;
    *c = kTagWhite;
    if (x < 0.0 || x >= w || y < 0.0 || y >= h) return true;
    // Bilinear between pixel centres ((i + 0.5) texel_m), clamped at the image border.
    const double fx = x / target.texel_m - 0.5, fy = y / target.texel_m - 0.5;
    const int i0 = static_cast<int>(std::floor(fx)), j0 = static_cast<int>(std::floor(fy));
    const double ax = fx - i0, ay = fy - j0;
    const auto at = [&](int i, int j) {
      return static_cast<double>(
          im.at<uint8_t>(std::clamp(j, 0, im.rows - 1), std::clamp(i, 0, im.cols - 1)));
    };
    const double g = ((1 - ax) * (1 - ay) * at(i0, j0) + ax * (1 - ay) * at(i0 + 1, j0) +
                      (1 - ax) * ay * at(i0, j0 + 1) + ax * ay * at(i0 + 1, j0 + 1)) / 255.0;
    *c = kTagBlack + (kTagWhite - kTagBlack) * static_cast<float>(g);
    return true;
  });
}

std::vector<Eigen::Isometry3d> calibration_views(const ChessboardTarget& target,
                                                 const CameraModel& camera, int n, uint64_t seed) {
  camera.validate();
  if (n < 0) throw std::invalid_argument("calibration_views: n = " + std::to_string(n) + ": must be >= 0");
  const double sq = target.square_m;
  const double w = (target.inner_cols + 3) * sq, h = (target.inner_rows + 3) * sq;  // paper
  const Eigen::Vector3d centre_T(0.5 * (target.inner_cols - 1) * sq,
                                 0.5 * (target.inner_rows - 1) * sq, 0.0);
  const std::array<Eigen::Vector3d, 4> paper = {
      Eigen::Vector3d(-2 * sq, -2 * sq, 0), Eigen::Vector3d((target.inner_cols + 1) * sq, -2 * sq, 0),
      Eigen::Vector3d((target.inner_cols + 1) * sq, (target.inner_rows + 1) * sq, 0),
      Eigen::Vector3d(-2 * sq, (target.inner_rows + 1) * sq, 0)};
  cv::RNG rng(seed);
  std::vector<Eigen::Isometry3d> views;
  const double W = camera.width_px, H = camera.height_px;
  int attempts = 0;
  while (static_cast<int>(views.size()) < n) {
    if (++attempts > 2000 * (n + 1)) {
      throw std::invalid_argument("calibration_views: a " + std::to_string(w) + " x " +
                                  std::to_string(h) + " m target does not fit this camera's view");
    }
    const double frac = rng.uniform(0.4, 0.75);
    const double z = camera.fx * std::max(w, h * W / H) / (frac * W);
    const Eigen::Vector3d dir =
        camera.ray({rng.uniform(0.25, 0.75) * W, rng.uniform(0.25, 0.75) * H});
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = (Eigen::AngleAxisd(rng.uniform(-0.6, 0.6), Eigen::Vector3d::UnitX()) *
                  Eigen::AngleAxisd(rng.uniform(-0.6, 0.6), Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(rng.uniform(-0.3, 0.3), Eigen::Vector3d::UnitZ()))
                     .matrix();
    X.translation() = dir * z - X.linear() * centre_T;
    bool inside = true;
    for (const Eigen::Vector3d& c : paper) {
      const auto uv = camera.project(X * c);
      inside = inside && uv && uv->x() > 10 && uv->y() > 10 && uv->x() < W - 10 && uv->y() < H - 10;
    }
    if (inside) views.push_back(X);
  }
  return views;
}

}  // namespace chessarm::vision
