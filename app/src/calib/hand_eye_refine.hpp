#pragma once
/// Maximum-likelihood refinement of an eye-to-hand calibration: X_RC (camera in the robot base)
/// and X_ET (tag on the flange) by Levenberg-Marquardt on the reprojection error of every tag
/// corner in every pose, started from a closed-form AX = XB / AX = ZB solution
/// (calib/hand_eye.hpp).
///
/// Why: the closed-form solvers take one tag pose X_CT per image. The pose of a single tag from
/// its four corners is poor in depth and in the tilt about the tag's in-plane axes (a 0.1 px
/// corner error is ~0.1 deg of tilt for an 80 mm tag at 0.65 m), and the solvers weight those
/// errors as if they were as good as the in-plane ones. The reprojection error of the corners
/// is what the camera really measures; minimising it over all poses jointly is the
/// maximum-likelihood estimate for Gaussian corner noise (Strobl and Hirzinger, "Optimal
/// hand-eye calibration", IROS 2006; Tabb and Ahmad Yousef, "Solving the robot-world hand-eye(s)
/// calibration problem with iterative methods", MVA 2017, the "reprojection error" cost).
///
/// Model of corner k of pose i (pinhole, corners already undistorted into the ideal image of K):
///
///   u_ik = pi(K, X_RC^-1 * X_RE_i * X_ET * c_k),   c_k in the tag frame T (tags.hpp order:
///   0 (-h,-h), 1 (h,-h), 2 (h,h), 3 (-h,h), z = 0, h = tag side / 2).
///
/// Frames as in hand_eye.hpp: R base, E flange, C camera (OpenCV), T tag.

#include <Eigen/Geometry>
#include <array>
#include <vector>

#include "calib/hand_eye.hpp"
#include "chessarm/board/geometry.hpp"
#include "chessarm/vision/tags.hpp"

namespace chessarm::app {

/// One pose of the calibration: the flange from forward kinematics and the tag's corners.
struct HandEyeCorners {
  Eigen::Isometry3d X_RE;                   ///< flange in base [m]
  std::array<Eigen::Vector2d, 4> corners_px;  ///< undistorted (ideal pinhole of K) [px], tags.hpp order
};

struct HandEyeRefineOptions {
  int max_iterations = 100;
  /// Poses whose RMS corner error exceeds max(outlier_factor x median, outlier_floor_px) after
  /// a first fit are dropped and the fit repeated once (a misdetected corner, a tag seen
  /// during a shake).
  double outlier_factor = 4.0;
  double outlier_floor_px = 1.0;
};

struct HandEyeRefinement {
  Eigen::Isometry3d X_RC = Eigen::Isometry3d::Identity();  ///< camera in base [m]
  Eigen::Isometry3d X_ET = Eigen::Isometry3d::Identity();  ///< tag on the flange [m]
  double rms_px = 0.0;            ///< RMS corner reprojection error of the poses kept [px]
  double initial_rms_px = 0.0;    ///< the same for the initial guess (all poses) [px]
  std::vector<double> pose_rms_px;  ///< per input pose [px] (also for dropped ones)
  std::vector<bool> used;           ///< per input pose: kept in the final fit
  int iterations = 0;               ///< LM iterations, both passes
  /// 1-sigma uncertainty of X_RC from the Gauss-Newton covariance sigma^2 (J^T J)^-1 with
  /// sigma^2 the residual variance: translation [m] and rotation [rad], the RMS over the axes'
  /// standard deviations times sqrt(3) (a length, comparable to the truth errors).
  double sigma_translation_m = 0.0;
  double sigma_rotation_rad = 0.0;
};

/// Refines X_RC and X_ET from the initial guess by Levenberg-Marquardt (Nielsen's damping
/// update, Madsen, Nielsen and Tingleff, "Methods for non-linear least squares problems",
/// 2nd ed., 2004, Algorithm 3.16), analytic Jacobian, local perturbations on the right
/// (X = X0 Exp(xi)).
/// @param K  camera matrix of the ideal (undistorted) image [px]
/// @param tag_size_m  black-border side of the tag [m]
/// @returns kTooFewSamples below 3 poses, kSolveFailed if a corner falls behind the camera or
/// the normal equations are singular (all rotations about one axis).
Expected<HandEyeRefinement, HandEyeError> refine_hand_eye(
    const std::vector<HandEyeCorners>& poses, const Eigen::Matrix3d& K, double tag_size_m,
    const Eigen::Isometry3d& X_RC0, const Eigen::Isometry3d& X_ET0,
    const HandEyeRefineOptions& options = {});

/// RMS corner reprojection error [px] of X_RC, X_ET over `poses` (a solution's quality in the
/// camera's own unit; used to compare the closed-form methods with the refinement).
double hand_eye_reprojection_rms_px(const std::vector<HandEyeCorners>& poses,
                                    const Eigen::Matrix3d& K, double tag_size_m,
                                    const Eigen::Isometry3d& X_RC, const Eigen::Isometry3d& X_ET);

/// RMS translation [m] and rotation [rad] of X_RE_i X_ET against X_RC X_CT_i over `samples`
/// (the pose-consistency residual of calib/hand_eye.hpp, for a solution from elsewhere).
std::pair<double, double> hand_eye_pose_residuals(const std::vector<HandEyeSample>& samples,
                                                  const Eigen::Isometry3d& X_RC,
                                                  const Eigen::Isometry3d& X_ET);

/// The board pose from several frames of the fixed camera: one Levenberg-Marquardt fit of X_CB
/// (cv::solvePnPRefineLM) to the corners of every board tag in every frame, started from
/// `X_CB0` (e.g. one frame's vision::locate_board). The board and the camera are still, only
/// the sensor noise differs between frames, so the corner noise averages down with the number
/// of frames. X_RB = X_RC X_CB then follows from the hand-eye calibration.
/// @param frames  detections with undistorted corners (TagDetector::detect with K and dist)
/// @param K       camera matrix of the undistorted image [px]
/// @param[out] rms_px  RMS corner reprojection error of the fit [px] (optional)
/// @returns kSolveFailed with fewer than 8 board-tag corners in all.
Expected<Eigen::Isometry3d, HandEyeError> fit_board_pose(
    const std::vector<vision::TagDetections>& frames, const board::BoardGeometry& geometry,
    const Eigen::Matrix3d& K, const Eigen::Isometry3d& X_CB0, double* rms_px = nullptr);

/// The tag's corners in T in the detector's order [m] (see the top of this file).
std::array<Eigen::Vector3d, 4> tag_corners_T(double tag_size_m);

}  // namespace chessarm::app
