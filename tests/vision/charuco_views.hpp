#pragma once
// Rendered views of a ChArUco calibration board for the calibration tests (tests/vision and the
// CLI test in tests/app): OpenCV's own board drawing as the renderer's planar target, seen
// through the sim camera with its distortion, some views partly out of the image or covered.
#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "chessarm/vision/camera_calibration.hpp"
#include "chessarm/vision/renderer.hpp"

namespace chessarm::test {

using vision::CalibrationPattern;
using vision::CameraModel;
using vision::PlanarTarget;

// The ChArUco test board: 7 x 5 squares of 40 mm with 30 mm DICT_5X5_100 markers (0.28 x 0.20 m).
inline const char* const kCharuco = "charuco:7x5:0.04:0.03";

// The printed board as the renderer's planar target: OpenCV's own drawing, 100 px per square,
// with a 20 mm white margin.
inline PlanarTarget charuco_target(const CalibrationPattern& p) {
  return PlanarTarget{vision::charuco_board_image(p, 100), p.square_m / 100.0, 0.02};
}

struct CharucoView {
  Eigen::Isometry3d X_CT;
  bool partial = false;   // part of the board outside the image
  bool covered = false;   // an occluder painted over the middle of the board
};

// 12 poses X_CT of the 0.28 x 0.20 m board 0.36-0.5 m from the 640 x 360 camera: 6 fully in
// view, 4 with a third to a half of the board outside the image (toward each image edge, where
// the distortion is largest), 2 with its middle covered.
inline std::vector<CharucoView> charuco_views() {
  const Eigen::Vector3d centre_T(0.14, 0.10, 0.0);
  struct P {
    double ax, ay, x, y, z;
    bool partial, covered;
  };
  const P p[] = {{0.0, 0.0, 0.0, 0.0, 0.42, false, false},   {0.5, 0.0, 0.05, 0.02, 0.45, false, false},
                 {-0.45, 0.2, -0.05, -0.02, 0.42, false, false}, {0.1, 0.55, 0.04, -0.03, 0.48, false, false},
                 {0.4, -0.4, -0.06, 0.03, 0.5, false, false},  {-0.35, -0.35, 0.03, 0.04, 0.46, false, false},
                 {0.2, 0.3, 0.22, 0.03, 0.42, true, false},    {-0.3, 0.1, -0.23, -0.02, 0.42, true, false},
                 {0.3, -0.2, 0.02, 0.14, 0.38, true, false},   {-0.2, 0.3, -0.03, -0.14, 0.38, true, false},
                 {0.25, 0.25, 0.0, 0.0, 0.40, false, true},    {-0.3, -0.2, 0.02, 0.0, 0.44, false, true}};
  std::vector<CharucoView> out;
  for (const P& v : p) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = (Eigen::AngleAxisd(v.ax, Eigen::Vector3d::UnitX()) *
                  Eigen::AngleAxisd(v.ay, Eigen::Vector3d::UnitY()))
                     .matrix();
    X.translation() = Eigen::Vector3d(v.x, v.y, v.z) - X.linear() * centre_T;
    out.push_back({X, v.partial, v.covered});
  }
  return out;
}

// Renders the view; a covered view gets a skin-coloured blob (something held in front of the
// board) over the board's middle, 1.6 squares in radius.
inline cv::Mat render_charuco_view(const PlanarTarget& target, const CameraModel& cam,
                            const CharucoView& v, uint64_t seed) {
  vision::RenderOptions o;
  o.supersample = 2;
  o.noise_sigma = 1.5;
  o.seed = seed;
  cv::Mat img = vision::render_planar_target(target, cam, v.X_CT, o);
  if (v.covered) {
    const auto c = cam.project(v.X_CT * Eigen::Vector3d(0.14, 0.10, 0.0));
    const auto e = cam.project(v.X_CT * Eigen::Vector3d(0.14 + 0.064, 0.10, 0.0));
    const int r = static_cast<int>((*e - *c).norm());
    cv::ellipse(img, cv::Point(static_cast<int>(c->x()), static_cast<int>(c->y())),
                cv::Size(r, r * 3 / 4), 20.0, 0.0, 360.0, cv::Scalar(110, 140, 190), cv::FILLED,
                cv::LINE_AA);
  }
  return img;
}

}  // namespace chessarm::test
