#include "lying_shape.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "chessarm/vision/board_pose.hpp"
#include "solids.hpp"

namespace chessarm::vision::lying_detail {
namespace {

using board::PieceType;
using board::Square;
using detail::pixel_box;

constexpr double kInf = std::numeric_limits<double>::infinity();
// Pixels are sampled on every kStride-th row and column.
constexpr int kStride = 2;

// The ray parameter of the nearest hit of a ray (from o_B along d_B) with s; infinity when none.
double hit_t(const detail::Solid& s, const Eigen::Vector3d& o_B, const Eigen::Vector3d& d_B) {
  detail::Hit h{};
  if (!s.intersect(s.X_LB * o_B, s.X_LB.linear() * d_B, 1e-7, 1e3, &h)) return kInf;
  return h.t;
}

}  // namespace

double ShapeFit::gain() const {
  return area > 0 ? (standing - lying) / area : std::numeric_limits<double>::quiet_NaN();
}

ShapeFit fit_shape(const cv::Mat& image, const CameraModel& camera, const Eigen::Isometry3d& X_CB,
                   const board::BoardGeometry& geometry, const SquarePieces& pieces,
                   Square square, double search_m,
                   const std::function<bool(int u, int v)>& shows) {
  const board::Piece piece = *pieces[static_cast<size_t>(square.index())];
  const board::PieceDimensions& dims = geometry.piece(piece.type);
  const double H = dims.height_m, R = 0.5 * dims.base_diameter_m;
  const board::Point3 c = geometry.p_BS(square);
  const auto solid = [&](double x, double y, bool upright, double yaw) {
    return detail::make_piece(PhysicalPiece{piece, x, y, upright, yaw}, dims);
  };

  // The window every placement can reach: the square's surroundings out to a lying piece's
  // top, up to the piece's height.
  const double reach = R + H + search_m;
  std::vector<cv::Point3d> corners;
  for (const double dx : {-reach, reach}) {
    for (const double dy : {-reach, reach}) {
      for (const double z : {0.0, H}) corners.emplace_back(c.x + dx, c.y + dy, z);
    }
  }
  const auto corner_px = project_B(corners, X_CB, camera);
  if (corner_px.size() != corners.size()) return {};
  std::vector<cv::Point2f> cf(corner_px.begin(), corner_px.end());
  const cv::Rect window =
      cv::boundingRect(cf) & cv::Rect(0, 0, image.cols - 1, image.rows - 1);
  if (window.area() <= 0) return {};

  // Every other piece, standing on its square centre.
  struct Fixed {
    detail::Solid solid;
    cv::Rect box;
  };
  std::vector<Fixed> fixed;
  for (int i = 0; i < 64; ++i) {
    const auto& p = pieces[static_cast<size_t>(i)];
    if (!p || i == square.index()) continue;
    detail::Solid f = detail::solid_at(*p, geometry.p_BS(Square(i)), geometry);
    const cv::Rect box = pixel_box(f, camera, X_CB) & window;
    if (box.area() > 0) fixed.push_back({std::move(f), box});
  }

  // Per sampled pixel of the window: its ray, the depth of the nearest other piece along it,
  // and whether it shows the piece's colour.
  const Eigen::Isometry3d X_BC = X_CB.inverse();
  const Eigen::Vector3d o_B = X_BC.translation();
  const int cols = (window.width + kStride - 1) / kStride;
  const int rows = (window.height + kStride - 1) / kStride;
  struct Pixel {
    Eigen::Vector3d d_B;
    double fixed_t;
    bool seen;
  };
  std::vector<Pixel> px(static_cast<size_t>(cols) * static_cast<size_t>(rows));
  double absent = 0;  // mismatches with the piece gone: every seen pixel no other piece covers
  for (int r = 0; r < rows; ++r) {
    for (int k = 0; k < cols; ++k) {
      const int u = window.x + k * kStride, v = window.y + r * kStride;
      Pixel& p = px[static_cast<size_t>(r) * static_cast<size_t>(cols) + static_cast<size_t>(k)];
      p.d_B = X_BC.linear() * camera.ray(Eigen::Vector2d(u, v));
      p.fixed_t = kInf;
      for (const Fixed& f : fixed) {
        if (f.box.contains(cv::Point(u, v))) p.fixed_t = std::min(p.fixed_t, hit_t(f.solid, o_B, p.d_B));
      }
      p.seen = shows(u, v);
      absent += (p.seen && p.fixed_t == kInf) ? 1.0 : 0.0;
    }
  }

  // Mismatched pixels with the piece placed as `s`; `area`, when given, counts its pixels.
  const auto cost = [&](const detail::Solid& s, double* area) {
    const cv::Rect box = pixel_box(s, camera, X_CB) & window;
    double out = absent;
    const int r0 = (box.y - window.y + kStride - 1) / kStride;
    const int k0 = (box.x - window.x + kStride - 1) / kStride;
    for (int r = r0; r < rows && window.y + r * kStride < box.y + box.height; ++r) {
      for (int k = k0; k < cols && window.x + k * kStride < box.x + box.width; ++k) {
        const Pixel& p = px[static_cast<size_t>(r) * static_cast<size_t>(cols) + static_cast<size_t>(k)];
        const double t = hit_t(s, o_B, p.d_B);
        if (t == kInf) continue;
        if (area) *area += 1;
        if (t >= p.fixed_t) continue;
        // The piece in front: it shows its colour here; it was counted as absent if seen.
        out += (p.seen ? 0.0 : 1.0) - ((p.seen && p.fixed_t == kInf) ? 1.0 : 0.0);
      }
    }
    return out;
  };

  ShapeFit fit;
  fit.standing = kInf;
  fit.lying = kInf;
  // Standing: every offset of the search's 2 mm grid; a knight's head at eight yaws.
  const int steps = static_cast<int>(std::floor(search_m / 0.002 + 1e-9));
  const int yaws = piece.type == PieceType::kKnight ? 8 : 1;
  for (int y = 0; y < yaws; ++y) {
    const double yaw = detail::home_yaw(piece.color) + 2 * M_PI * y / yaws;
    for (int ix = -steps; ix <= steps; ++ix) {
      for (int iy = -steps; iy <= steps; ++iy) {
        const double dx = 0.002 * ix, dy = 0.002 * iy;
        if (std::hypot(dx, dy) > search_m + 1e-9) continue;
        double* area = (ix == 0 && iy == 0 && y == 0) ? &fit.area : nullptr;
        fit.standing = std::min(fit.standing, cost(solid(c.x + dx, c.y + dy, true, yaw), area));
      }
    }
  }
  // Lying at 24 yaws, the base from half the height behind the square centre (the middle on
  // it) to one base radius ahead of it (tipped over the base's rim; a third of it: propped on
  // the neighbour it fell against).
  constexpr int kLyingYaws = 24;
  for (int y = 0; y < kLyingYaws; ++y) {
    const double yaw = 2 * M_PI * y / kLyingYaws - M_PI;
    for (const double t : {-0.5 * H, -0.25 * H, 0.0, R / 3, 2 * R / 3, R}) {
      const double e = cost(solid(c.x + t * std::cos(yaw), c.y + t * std::sin(yaw), false, yaw), nullptr);
      if (e < fit.lying) {
        fit.lying = e;
        fit.yaw_rad = yaw;
      }
    }
  }
  return fit;
}

}  // namespace chessarm::vision::lying_detail
