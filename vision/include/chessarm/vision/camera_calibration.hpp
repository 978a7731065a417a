#pragma once
/// Intrinsic camera calibration from images of a printed target (Zhang, "A Flexible New
/// Technique for Camera Calibration", IEEE TPAMI 22(11), 2000, as implemented by
/// cv::calibrateCamera), with corners from cv::findChessboardCorners + cv::cornerSubPix, or
/// from a ChArUco board (OpenCV 4.6 contrib aruco: cv::aruco::detectMarkers +
/// refineDetectedMarkers + interpolateCornersCharuco; Garrido-Jurado et al., "Automatic
/// generation and detection of highly reliable fiducial markers under occlusion", Pattern
/// Recognition 47(6), 2014), which also works when part of the board is hidden or out of view.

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

enum class PatternKind { kChessboard, kCharuco };

/// A planar target. Text forms:
/// - "chessboard:COLSxROWS:SQUARE_M": COLS x ROWS inner corners (OpenCV's patternSize) and the
///   square side in metres, e.g. "chessboard:9x6:0.025".
/// - "charuco:SQUARESXxSQUARESY:SQUARE_M:MARKER_M[:DICT]": a ChArUco board of SQUARESX x
///   SQUARESY squares (cv::aruco::CharucoBoard::create's squaresX, squaresY), square and marker
///   sides in metres, and an OpenCV predefined dictionary name (default DICT_5X5_100), e.g.
///   "charuco:7x5:0.04:0.03".
///
/// Target frame T: chessboard: origin at the first inner corner, x along the columns, y along
/// the rows; ChArUco: OpenCV's board frame, origin at the board's outer top-left corner as
/// CharucoBoard::draw prints it, x to the right, y down the printed image. z into the paper.
struct CalibrationPattern {
  PatternKind kind = PatternKind::kChessboard;
  int cols = 9;            ///< chessboard: inner corners per row; ChArUco: squares along x_T
  int rows = 6;            ///< chessboard: inner corners per column; ChArUco: squares along y_T
  double square_m = 0.025; ///< square side [m]
  double marker_m = 0.0;   ///< ChArUco marker side [m] (0 < marker_m < square_m)
  std::string dictionary = "DICT_5X5_100";  ///< ChArUco: cv::aruco predefined dictionary name

  static Expected<CalibrationPattern, CalibrationError> parse(std::string_view text);
  /// Chessboard: inner corners in T [m] (z = 0), row-major, the order findChessboardCorners
  /// reports them. ChArUco: the (cols-1) x (rows-1) chessboard corners in T by ChArUco id
  /// (id = row * (cols - 1) + col), as CharucoBoard::chessboardCorners.
  std::vector<cv::Point3f> object_points() const;
  /// "chessboard 9x6" or "ChArUco 7x5" (used in reports and errors).
  std::string name() const;
};

/// The printable image of a ChArUco pattern (cv::aruco::CharucoBoard::draw: the real marker
/// bits, one-bit marker border), `px_per_square` pixels per square, no margin: image pixel
/// edges times square_m / px_per_square are T coordinates [m] (see PlanarTarget).
/// @throws std::invalid_argument if the pattern is not ChArUco or px_per_square < 10.
cv::Mat charuco_board_image(const CalibrationPattern& pattern, int px_per_square);

/// One input image (BGR or grey) with a name used in reports (usually the file name).
struct CalibrationImage {
  std::string name;
  cv::Mat image;
};

struct CalibrationOptions {
  int min_views = 3;             ///< calibration needs at least this many images with the pattern
  /// ChArUco: an image is used with at least this many interpolated corners, not all on one
  /// line; both patterns: a view keeps at least this many after the outlier pass. A view's homography (the pose initialisation in cv::calibrateCamera) needs 4
  /// non-collinear points; 6 leaves redundancy so one poor corner cannot carry a view.
  int min_charuco_corners = 6;
  bool fix_principal_point = false;
  bool zero_tangential = false;  ///< fix p1 = p2 = 0
  bool fix_k3 = false;           ///< estimate only k1, k2 (and p1, p2)
};

/// Per-image outcome.
struct CalibrationView {
  std::string name;
  bool used = false;       ///< pattern found and used
  std::string reason;      ///< why not used (e.g. "chessboard 9x6 not found")
  int points = 0;          ///< corners used (the whole grid for a chessboard)
  int markers = 0;         ///< ChArUco: markers detected
  int dropped = 0;         ///< corners dropped as outliers (covered or mislocated corners)
  double rms_px = 0.0;     ///< RMS reprojection error of this image [px] (used images only)
  Eigen::Isometry3d X_CT = Eigen::Isometry3d::Identity();  ///< target pose in C (used only)
};

struct CalibrationResult {
  CameraModel camera;
  double rms_px = 0.0;  ///< overall RMS reprojection error [px] (cv::calibrateCamera's return)
  /// RMS of the first calibration, over every corner found, before any was dropped [px].
  double rms_all_px = 0.0;
  /// The outlier pass stopped at its cap (a fifth of all corners dropped) with corners above
  /// its limit left in: the set does not fit the model, look at it.
  bool drops_capped = false;
  std::vector<CalibrationView> views;
  int used_views() const;
};

/// Finds the pattern in every image, rejects (and reports) images without it, and calibrates
/// K and distortion (k1 k2 p1 p2 k3) over the rest. Both patterns: corners reprojecting worse
/// than max(1 px, 5 x the median) are dropped and the calibration repeated (at most 3
/// calibrations, at most a fifth of all corners dropped), see CalibrationView::dropped,
/// CalibrationResult::rms_all_px and drops_capped. @throws std::invalid_argument if options.min_charuco_corners < 4.
Expected<CalibrationResult, CalibrationError> calibrate_camera(
    const std::vector<CalibrationImage>& images, const CalibrationPattern& pattern,
    const CalibrationOptions& options = {});

}  // namespace chessarm::vision
