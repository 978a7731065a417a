#pragma once
// Colour sampling shared by the square reading (squares.cpp) and the lying-piece test
// (lying.cpp). Internal to the vision module (not installed).

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "chessarm/board/geometry.hpp"
#include "chessarm/vision/camera_model.hpp"
#include "chessarm/vision/squares.hpp"

namespace chessarm::vision::squares_detail {

// A black piece may look up to this much brighter than its prototype at no cost: lacquer
// reflects the light (a neutral specular highlight on a near-zero albedo) and a lit top is
// brighter than the reference's bases. Measured: lit tops and highlights of black pieces
// read 1.5-2.9x the black prototype in the generated set, while ivory in self-shadow stays
// above ~3x it, and the remaining overlap is settled by chromaticity (ivory vs neutral).
constexpr double kBlackHighlight = 2.5;

inline bool is_light(int index) { return ((index & 7) + (index >> 3)) % 2 == 1; }  // a1 is dark

// Feature distance between a sample colour x and a prototype p (both BGR, normalised):
// chromaticity difference (x / sum(x)) scaled to "grey levels", plus the brightness ratio
// in log units. `shadow_ok`: being up to 2.5x darker than the prototype is free (a cast
// shadow keeps chromaticity and lowers brightness -- an empty square in a piece's shadow).
// `highlight_ok` > 1: being up to that factor brighter is free (a black piece's specular
// highlight or lit top).
inline double distance(const cv::Vec3d& x, const cv::Vec3d& p, bool shadow_ok, double highlight_ok = 1.0) {
  const double sx = std::max(1.0, x[0] + x[1] + x[2]);
  const double sp = std::max(1.0, p[0] + p[1] + p[2]);
  double dc = 0;
  for (int k = 0; k < 3; ++k) dc += std::pow(x[k] / sx - p[k] / sp, 2);
  dc = std::sqrt(dc) * 1000.0;
  double lr = std::log(sx / sp);
  if (shadow_ok && lr < 0) lr = std::min(0.0, lr + std::log(2.5));
  if (highlight_ok > 1 && lr > 0) lr = std::max(0.0, lr - std::log(highlight_ok));
  const double db = std::abs(lr) * 100.0;
  return std::sqrt(dc * dc + db * db);
}

inline cv::Vec3d bilinear(const cv::Mat& img, double u, double v) {
  const int x0 = static_cast<int>(std::floor(u)), y0 = static_cast<int>(std::floor(v));
  const double fx = u - x0, fy = v - y0;
  const auto at = [&](int x, int y) {
    const auto& p = img.at<cv::Vec3b>(y, x);
    return cv::Vec3d(p[0], p[1], p[2]);
  };
  return (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x0 + 1, y0)) +
         fy * ((1 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1));
}

inline bool inside(const cv::Mat& img, const cv::Point2d& p) {
  return p.x >= 0 && p.y >= 0 && p.x < img.cols - 1 && p.y < img.rows - 1;
}


// Brightness gain of the light over the image, from the board border (never occupied): an
// affine model a + b u + c v of the border's grey level, fitted with 3 rounds of MAD outlier
// rejection (pieces leaning over the border, tags), returned as model / mean(model).
struct Gain {
  double a = 1, b = 0, c = 0, mean = 1;
  double at(double u, double v) const {
    return std::clamp((a + b * u + c * v) / mean, 0.2, 5.0);
  }
};

Gain fit_gain(const cv::Mat& img, const CameraModel& camera, const Eigen::Isometry3d& X_CB,
              const board::BoardGeometry& g);

// The dominant colour of one square class: the sample with the most others within `radius`.
cv::Vec3d mode_colour(const std::vector<cv::Vec3d>& xs, double radius);

// The colour prototypes of one frame at a known occupancy: the dominant colour of the known
// empty light and dark squares, and the white and black pieces' colours (the reference's, or
// estimated from the board's when it learned none).
struct ColourPrototypes {
  cv::Vec3d light, dark, white, black;
  // x is nearer the `colour` piece's prototype than the other piece's and than either empty
  // square's: a pixel that shows a piece of that colour.
  bool shows_piece(const cv::Vec3d& x, board::Color colour) const {
    const double dw = distance(x, white, true), db = distance(x, black, false, kBlackHighlight);
    const double de = std::min(distance(x, light, true), distance(x, dark, true));
    const double own = colour == board::Color::kWhite ? dw : db;
    const double other = colour == board::Color::kWhite ? db : dw;
    return own < other && own < de;
  }
};

// std::nullopt when the reference knows no empty square of one class.
std::optional<ColourPrototypes> colour_prototypes(const SquareReference& ref);

// Throws std::invalid_argument unless `image` is 8-bit BGR of the camera's size.
void check_image(const cv::Mat& image, const CameraModel& camera);

// make_reference for a known occupancy (also used by lying_scores; defined in squares.cpp).
SquareReference learn_reference(const cv::Mat& image, const CameraModel& camera,
                                const Eigen::Isometry3d& X_CB,
                                const board::BoardGeometry& geometry, const SquarePieces& pieces,
                                const SquareOptions& options);

}  // namespace chessarm::vision::squares_detail
