#include <algorithm>
#include <cmath>

#include <opencv2/core.hpp>

#include "chessarm/vision/board_pose.hpp"
#include "square_sampling.hpp"

namespace chessarm::vision::squares_detail {

Gain fit_gain(const cv::Mat& img, const CameraModel& camera, const Eigen::Isometry3d& X_CB,
              const board::BoardGeometry& g) {
  const double w = g.border_width_m, L = g.outer_size_m(), m = w / 2;
  std::vector<cv::Point3d> pts;
  const double step = 0.008;
  auto near_tag = [&](double x, double y) {
    for (const auto& t : g.tags) {
      if (std::hypot(x - t.p_BM.x, y - t.p_BM.y) < 0.8 * t.size_m) return true;
    }
    return false;
  };
  for (double s = m; s <= L - m + 1e-9; s += step) {
    for (const auto& p : {cv::Point2d(s, m), cv::Point2d(s, L - m), cv::Point2d(m, s),
                          cv::Point2d(L - m, s)}) {
      if (!near_tag(p.x, p.y)) pts.emplace_back(p.x, p.y, 0);
    }
  }
  const auto px = project_B(pts, X_CB, camera);
  std::vector<double> u, v, y;
  for (const auto& p : px) {
    if (!inside(img, p)) continue;
    const cv::Vec3d c = bilinear(img, p.x, p.y);
    u.push_back(p.x);
    v.push_back(p.y);
    y.push_back(c[0] + c[1] + c[2]);
  }
  Gain gain;
  if (y.size() < 12) return gain;
  std::vector<bool> use(y.size(), true);
  for (int round = 0; round < 3; ++round) {
    cv::Mat A(0, 3, CV_64F), rhs(0, 1, CV_64F);
    for (size_t i = 0; i < y.size(); ++i) {
      if (!use[i]) continue;
      A.push_back(cv::Mat((cv::Mat_<double>(1, 3) << 1.0, u[i], v[i])));
      rhs.push_back(y[i]);
    }
    if (A.rows < 6) break;
    cv::Mat sol;
    cv::solve(A, rhs, sol, cv::DECOMP_SVD);
    gain.a = sol.at<double>(0);
    gain.b = sol.at<double>(1);
    gain.c = sol.at<double>(2);
    std::vector<double> res;
    for (size_t i = 0; i < y.size(); ++i) {
      res.push_back(std::abs(y[i] - (gain.a + gain.b * u[i] + gain.c * v[i])));
    }
    std::vector<double> sorted = res;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2),
                     sorted.end());
    const double mad = sorted[sorted.size() / 2];
    for (size_t i = 0; i < y.size(); ++i) use[i] = res[i] <= 3.0 * 1.4826 * mad + 6.0;
  }
  double sum = 0;
  int n = 0;
  for (size_t i = 0; i < y.size(); ++i) {
    sum += gain.a + gain.b * u[i] + gain.c * v[i];
    ++n;
  }
  gain.mean = sum / n;
  if (!(gain.mean > 1.0)) gain = Gain{};
  return gain;
}

cv::Vec3d mode_colour(const std::vector<cv::Vec3d>& xs, double radius) {
  size_t best = 0;
  int best_n = -1;
  for (size_t i = 0; i < xs.size(); ++i) {
    int n = 0;
    for (const auto& y : xs) n += distance(xs[i], y, false) < radius ? 1 : 0;
    if (n > best_n) best_n = n, best = i;
  }
  // Average the cluster for a less noisy prototype.
  cv::Vec3d acc(0, 0, 0);
  int n = 0;
  for (const auto& y : xs) {
    if (distance(xs[best], y, false) < radius) acc += y, ++n;
  }
  return n > 0 ? acc / n : xs[best];
}

std::optional<ColourPrototypes> colour_prototypes(const SquareReference& ref) {
  std::vector<cv::Vec3d> light, dark;
  for (int i = 0; i < 64; ++i) {
    const auto k = static_cast<size_t>(i);
    if (ref.known_empty[k]) (is_light(i) ? light : dark).push_back(ref.empty_colour[k]);
  }
  if (light.empty() || dark.empty()) return std::nullopt;
  ColourPrototypes p;
  p.light = mode_colour(light, 25.0);
  p.dark = mode_colour(dark, 25.0);
  const double light_sum = p.light[0] + p.light[1] + p.light[2];
  const double dark_sum = p.dark[0] + p.dark[1] + p.dark[2];
  p.white = ref.white_colour ? *ref.white_colour
                             : cv::Vec3d(0.30, 0.335, 0.365) * (1.15 * light_sum);
  p.black = ref.black_colour ? *ref.black_colour : cv::Vec3d(1, 1, 1) * (0.25 * dark_sum / 3);
  return p;
}

void check_image(const cv::Mat& image, const CameraModel& camera) {
  if (image.empty() || image.type() != CV_8UC3) {
    throw std::invalid_argument("observe_squares: image must be a non-empty 8-bit BGR image");
  }
  if (image.cols != camera.width_px || image.rows != camera.height_px) {
    throw std::invalid_argument("observe_squares: image is " + std::to_string(image.cols) + "x" +
                                std::to_string(image.rows) + " but the camera model is " +
                                std::to_string(camera.width_px) + "x" +
                                std::to_string(camera.height_px));
  }
}

}  // namespace chessarm::vision::squares_detail
