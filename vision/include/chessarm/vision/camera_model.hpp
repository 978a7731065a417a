#pragma once
/// Pinhole camera with OpenCV lens distortion: intrinsics K, distortion coefficients and image
/// size, read and written as OpenCV FileStorage YAML.
///
/// Frames (DESIGN.md): camera C is OpenCV's, x right, y down, z forward (optical axis), origin
/// at the centre of projection. Pixels: (u, v) with u to the right, v down, (0, 0) the centre
/// of the top-left pixel (OpenCV convention). Lengths in metres.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "chessarm/common/expected.hpp"

namespace chessarm::vision {

enum class CameraErrorCode {
  kFileNotFound,   ///< the file does not exist or cannot be opened
  kParseError,     ///< not an OpenCV FileStorage document
  kMissingField,   ///< a required key is absent
  kInvalidValue,   ///< a key is present but its value breaks a rule (message names the rule)
  kWriteFailed,    ///< the file could not be written
};

using CameraError = Error<CameraErrorCode>;

/// Intrinsics + distortion of one camera.
///
/// The distortion model is OpenCV's (calib3d "Detailed description"): with normalized
/// coordinates (x, y) = (X/Z, Y/Z), r^2 = x^2 + y^2,
///   x' = x (1 + k1 r^2 + k2 r^4 + k3 r^6) / (1 + k4 r^2 + k5 r^4 + k6 r^6)
///        + 2 p1 x y + p2 (r^2 + 2 x^2)
///   y' = y (...) / (...) + p1 (r^2 + 2 y^2) + 2 p2 x y
///   u = fx x' + cx,  v = fy y' + cy.
/// Coefficient order (k1, k2, p1, p2[, k3[, k4, k5, k6]]): 0, 4, 5 or 8 coefficients are
/// supported; the thin-prism and tilted models (12/14) are rejected.
struct CameraModel {
  int width_px = 0;
  int height_px = 0;
  double fx = 0.0;  ///< focal length [px]
  double fy = 0.0;  ///< focal length [px]
  double cx = 0.0;  ///< principal point [px]
  double cy = 0.0;  ///< principal point [px]
  double skew = 0.0;  ///< K(0,1); 0 for every modern sensor
  std::vector<double> distortion;  ///< OpenCV order, see above

  /// Throws std::invalid_argument naming the field, value and rule (fx > 0, principal point
  /// inside the image, 0/4/5/8 finite coefficients, ...).
  void validate() const;

  cv::Size size() const { return {width_px, height_px}; }
  /// The 3x3 camera matrix K.
  cv::Matx33d K() const;
  /// Distortion coefficients as the 1xN row OpenCV expects (empty Mat if none).
  cv::Mat dist_coeffs() const;

  /// Builds a model from K, distortion and size (as returned by cv::calibrateCamera).
  /// @throws std::invalid_argument like validate()
  static CameraModel from_opencv(const cv::Matx33d& K, const cv::Mat& dist, cv::Size size);

  /// Applies the distortion model to normalized (undistorted) coordinates x/z, y/z.
  Eigen::Vector2d distort(const Eigen::Vector2d& xy) const;
  /// Inverse of distort() by fixed-point iteration (to 1e-12 or 50 iterations); valid inside
  /// the region where the model is monotonic (the whole image for ordinary lenses).
  Eigen::Vector2d undistort(const Eigen::Vector2d& xy_distorted) const;

  /// Projects a point in the camera frame C [m] to pixels; nullopt when p_C.z() <= 0.
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& p_C) const;
  /// Projects a point p_B given in board frame B [m] seen from camera pose X_CB (board in C).
  std::optional<Eigen::Vector2d> project(const Eigen::Isometry3d& X_CB,
                                         const Eigen::Vector3d& p_B) const;
  /// The viewing ray through pixel (u, v): a direction in C with z = 1 (undistorted).
  Eigen::Vector3d ray(const Eigen::Vector2d& uv) const;

  /// Returns a copy for an image scaled by `factor` (intrinsics scaled about the pixel-centre
  /// convention: c' = factor (c + 0.5) - 0.5); distortion is unchanged.
  CameraModel scaled(double factor) const;

  /// Reads OpenCV FileStorage YAML/XML with keys image_width, image_height, camera_matrix
  /// (3x3), distortion_coefficients (1xN or Nx1, N in {0,4,5,8}); optional camera_name.
  /// The model is validated; every error names the file and the key.
  static Expected<CameraModel, CameraError> load(const std::string& path);
  /// Writes the same format (deterministic: no timestamp), readable by load().
  Status<CameraError> save(const std::string& path) const;

  std::string name;  ///< optional camera_name
};

}  // namespace chessarm::vision
