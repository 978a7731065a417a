#pragma once
/// Intrinsic camera calibration from images of a printed target (Zhang, "A Flexible New
/// Technique for Camera Calibration", IEEE TPAMI 22(11), 2000, as implemented by
/// cv::calibrateCamera), with corners from cv::findChessboardCorners + cv::cornerSubPix.

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "chessarm/common/expected.hpp"
#include "chessarm/vision/camera_model.hpp"

namespace chessarm::vision {

enum class CalibrationErrorCode {
  kBadPattern,        ///< the pattern text does not parse or breaks a rule
  kNoImages,          ///< no image given
  kImageSizeMismatch, ///< the images do not all have the same size
  kTooFewViews,       ///< fewer usable images than the minimum (pattern found in too few)
  kSolverFailed,      ///< cv::calibrateCamera threw or returned a non-finite result
};

using CalibrationError = Error<CalibrationErrorCode>;

/// A planar target. Text form: "chessboard:COLSxROWS:SQUARE_M" with COLS x ROWS inner corners
/// (OpenCV's patternSize) and the square side in metres, e.g. "chessboard:9x6:0.025".
struct CalibrationPattern {
  int cols = 9;            ///< inner corners per row
  int rows = 6;            ///< inner corners per column
  double square_m = 0.025; ///< square side [m]

  static Expected<CalibrationPattern, CalibrationError> parse(std::string_view text);
  /// Inner corners in the target frame T [m] (z = 0), row-major, the order
  /// findChessboardCorners reports them.
  std::vector<cv::Point3f> object_points() const;
};

/// One input image (BGR or grey) with a name used in reports (usually the file name).
struct CalibrationImage {
  std::string name;
  cv::Mat image;
};

struct CalibrationOptions {
  int min_views = 3;             ///< calibration needs at least this many images with the pattern
  bool fix_principal_point = false;
  bool zero_tangential = false;  ///< fix p1 = p2 = 0
  bool fix_k3 = false;           ///< estimate only k1, k2 (and p1, p2)
};

/// Per-image outcome.
struct CalibrationView {
  std::string name;
  bool used = false;       ///< pattern found and used
  std::string reason;      ///< why not used (e.g. "chessboard 9x6 not found")
  double rms_px = 0.0;     ///< RMS reprojection error of this image [px] (used images only)
  Eigen::Isometry3d X_CT = Eigen::Isometry3d::Identity();  ///< target pose in C (used only)
};

struct CalibrationResult {
  CameraModel camera;
  double rms_px = 0.0;  ///< overall RMS reprojection error [px] (cv::calibrateCamera's return)
  std::vector<CalibrationView> views;
  int used_views() const;
};

/// Finds the pattern in every image, rejects (and reports) images without it, and calibrates
/// K and distortion (k1 k2 p1 p2 k3) over the rest.
Expected<CalibrationResult, CalibrationError> calibrate_camera(
    const std::vector<CalibrationImage>& images, const CalibrationPattern& pattern,
    const CalibrationOptions& options = {});

}  // namespace chessarm::vision
