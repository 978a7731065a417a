// Camera calibration on rendered images of a printed chessboard with a known camera.
#include <doctest/doctest.h>

#include <cmath>

#include "chessarm/vision/camera_calibration.hpp"
#include "chessarm/vision/renderer.hpp"

using namespace chessarm::vision;

namespace {

// The shipped sim camera at half resolution (fast to render and search), so the ground truth is
// exactly known.
CameraModel truth() {
  CameraModel c;
  c.width_px = 1280;
  c.height_px = 720;
  c.fx = 920;
  c.fy = 920;
  c.cx = 636.2;
  c.cy = 362.8;
  c.distortion = {-0.08, 0.12, 0.0005, -0.0003, -0.05};
  return c.scaled(0.5);
}

// Target poses X_CT: the board tilted by up to ~35 degrees about both axes, 0.35-0.5 m away,
// moved around the image so the corners also cover the periphery (where distortion shows).
std::vector<Eigen::Isometry3d> views(const ChessboardTarget& t) {
  std::vector<Eigen::Isometry3d> out;
  const Eigen::Vector3d centre_T(0.5 * (t.inner_cols - 1) * t.square_m,
                                 0.5 * (t.inner_rows - 1) * t.square_m, 0.0);
  const double tilts[][2] = {{0.0, 0.0},  {0.5, 0.0},  {-0.5, 0.1}, {0.0, 0.55}, {0.1, -0.55},
                             {0.4, 0.4},  {-0.4, 0.4}, {0.4, -0.4}, {-0.35, -0.45}, {0.2, 0.3},
                             {-0.2, -0.2}, {0.3, -0.1}};
  const double shifts[][3] = {{0, 0, 0.40},       {0.06, 0.03, 0.42},  {-0.07, -0.03, 0.38},
                              {0.05, -0.05, 0.45}, {-0.05, 0.05, 0.40}, {0.09, 0.05, 0.48},
                              {-0.1, 0.05, 0.5},   {0.1, -0.06, 0.5},   {-0.09, -0.06, 0.47},
                              {0.0, 0.04, 0.36},   {0.0, -0.04, 0.36},  {0.12, 0.0, 0.5}};
  for (int i = 0; i < 12; ++i) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = (Eigen::AngleAxisd(tilts[i][0], Eigen::Vector3d::UnitX()) *
                  Eigen::AngleAxisd(tilts[i][1], Eigen::Vector3d::UnitY()))
                     .matrix();
    X.translation() = Eigen::Vector3d(shifts[i][0], shifts[i][1], shifts[i][2]) - X.linear() * centre_T;
    out.push_back(X);
  }
  return out;
}

}  // namespace

TEST_CASE("CalibrationPattern: parses chessboard:COLSxROWS:SQUARE and names what is wrong") {
  const auto p = CalibrationPattern::parse("chessboard:9x6:0.025");
  REQUIRE(p.has_value());
  CHECK(p->cols == 9);
  CHECK(p->rows == 6);
  CHECK(p->square_m == 0.025);
  CHECK(p->object_points().size() == 54);
  CHECK(p->object_points()[10].x == doctest::Approx(0.025));
  CHECK(p->object_points()[10].y == doctest::Approx(0.025));
  const auto msg = [](const char* text) { return CalibrationPattern::parse(text).error().message; };
  const std::string hint = " (expected chessboard:COLSxROWS:SQUARE_M, e.g. chessboard:9x6:0.025)";
  CHECK(msg("circles:4x11:0.02") ==
        "pattern 'circles:4x11:0.02': unknown pattern kind 'circles' (supported: chessboard)" + hint);
  CHECK(msg("chessboard:9by6:0.025") == "pattern 'chessboard:9by6:0.025': size '9by6' is not COLSxROWS" + hint);
  CHECK(msg("chessboard:9x6:-1") == "pattern 'chessboard:9x6:-1': square size -1 m must be in (0, 1) m" + hint);
  CHECK(msg("chessboard:9x6") == "pattern 'chessboard:9x6': missing the square size" + hint);
  CHECK(msg("chessboard:7x7:0.02") ==
        "pattern 'chessboard:7x7:0.02': a square pattern is rotationally ambiguous; use different "
        "COLS and ROWS" + hint);
  CHECK(CalibrationPattern::parse("chessboard:2x6:0.02").error().code == CalibrationErrorCode::kBadPattern);
}

TEST_CASE("Calibration: recovers the intrinsics of the rendering camera and rejects blank images") {
  const CameraModel cam = truth();
  const ChessboardTarget target{9, 6, 0.025};
  std::vector<CalibrationImage> images;
  RenderOptions o;
  o.supersample = 2;
  o.noise_sigma = 1.5;
  int k = 0;
  for (const Eigen::Isometry3d& X_CT : views(target)) {
    o.seed = static_cast<uint64_t>(k);
    images.push_back({"view" + std::to_string(k++), render_chessboard_target(target, cam, X_CT, o)});
  }
  // Two images without the target: one facing away (grey background), one blank.
  Eigen::Isometry3d away = Eigen::Isometry3d::Identity();
  away.translation() = Eigen::Vector3d(0, 0, -0.5);
  images.push_back({"away", render_chessboard_target(target, cam, away, o)});
  images.push_back({"blank", cv::Mat(cam.size(), CV_8UC3, cv::Scalar(128, 128, 128))});

  const auto pattern = CalibrationPattern::parse("chessboard:9x6:0.025");
  REQUIRE(pattern.has_value());
  const auto result = calibrate_camera(images, *pattern);
  REQUIRE_MESSAGE(result.has_value(), result.error().message);
  CHECK(result->used_views() == 12);
  CHECK_FALSE(result->views[12].used);
  CHECK(result->views[12].reason == "chessboard 9x6 not found");
  CHECK_FALSE(result->views[13].used);
  CHECK(result->rms_px < 0.25);
  for (int i = 0; i < 12; ++i) CHECK(result->views[i].rms_px < 0.4);
  const CameraModel& est = result->camera;
  CHECK(std::abs(est.fx - cam.fx) / cam.fx < 0.005);
  CHECK(std::abs(est.fy - cam.fy) / cam.fy < 0.005);
  CHECK(std::abs(est.cx - cam.cx) < 2.0);
  CHECK(std::abs(est.cy - cam.cy) < 2.0);
  // The distortion is recovered where the views put corners (the middle 70 % of the image;
  // outside it the polynomial is extrapolated): projections agree there to ~1 px, where
  // ignoring the distortion would be off by ~6 px.
  double worst = 0.0;
  for (double u = 0.15 * cam.width_px; u <= 0.85 * cam.width_px; u += 16) {
    for (double v = 0.15 * cam.height_px; v <= 0.85 * cam.height_px; v += 16) {
      const Eigen::Vector3d r = cam.ray({u, v});
      worst = std::max(worst, (*est.project(r) - Eigen::Vector2d(u, v)).norm());
    }
  }
  CHECK(worst < 1.5);
  // The recovered target poses match the rendered ones.
  const auto poses = views(target);
  for (int i = 0; i < 12; ++i) {
    CHECK((result->views[i].X_CT.translation() - poses[i].translation()).norm() < 0.005);
  }
}

TEST_CASE("Calibration: too few usable views and mismatched sizes are errors") {
  const CameraModel cam = truth();
  const ChessboardTarget target{9, 6, 0.025};
  const auto pattern = *CalibrationPattern::parse("chessboard:9x6:0.025");
  std::vector<CalibrationImage> images;
  const auto poses = views(target);
  images.push_back({"a.png", render_chessboard_target(target, cam, poses[0])});
  images.push_back({"b.png", cv::Mat(cam.size(), CV_8UC3, cv::Scalar(0, 0, 0))});
  const auto few = calibrate_camera(images, pattern);
  REQUIRE_FALSE(few.has_value());
  CHECK(few.error().code == CalibrationErrorCode::kTooFewViews);
  CHECK(few.error().message == "chessboard 9x6 found in 1 of 2 images; need at least 3");
  images.push_back({"c.png", cv::Mat(100, 100, CV_8UC3, cv::Scalar(0, 0, 0))});
  const auto mixed = calibrate_camera(images, pattern);
  REQUIRE_FALSE(mixed.has_value());
  CHECK(mixed.error().code == CalibrationErrorCode::kImageSizeMismatch);
  CHECK(mixed.error().message == "image c.png is 100x100 but a.png is 640x360");
  CHECK(calibrate_camera({}, pattern).error().code == CalibrationErrorCode::kNoImages);
}
