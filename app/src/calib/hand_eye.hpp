#pragma once
/// Hand-eye calibration for the fixed camera looking at the arm (eye-to-hand): the arm holds
/// an AprilTag and moves it through poses chosen for good conditioning, the camera measures
/// the tag in each, and the camera pose in the robot base X_RC is solved with OpenCV
/// (calibrateHandEye: Tsai, Park, Horaud, Andreff, Daniilidis; calibrateRobotWorldHandEye:
/// Shah, Li) and saved with its residuals.
///
/// Frames: R robot base, E flange, G tool (TCP), C camera (OpenCV), T calibration tag
/// (origin at its centre, x right and y up in the printed picture, z out of the printed face).
///
///   X_RE_i (forward kinematics) * X_ET  =  X_RC * X_CT_i (tag seen by the camera)
///
/// Eye-to-hand use of OpenCV's eye-in-hand solvers: calibrateHandEye is given the inverted
/// arm poses (base expressed in the flange, X_ER) and returns camera-to-base instead of
/// camera-to-gripper (OpenCV calib3d docs, "eye-to-hand").

#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "chessarm/common/expected.hpp"

namespace chessarm::app {

struct HandEyeSample {
  Eigen::Isometry3d X_RE;  ///< flange in base, from forward kinematics [m]
  Eigen::Isometry3d X_CT;  ///< tag in camera, from the image [m]
};

struct HandEyeSolution {
  std::string method;                   ///< "tsai", "park", ..., "shah", "li"
  Eigen::Isometry3d X_RC = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_ET = Eigen::Isometry3d::Identity();  ///< tag on the flange (by-product)
  double residual_translation_m = 0.0;  ///< RMS of X_RE_i X_ET vs X_RC X_CT_i [m]
  double residual_rotation_rad = 0.0;   ///< RMS rotation angle of the same [rad]
};

enum class HandEyeErrorCode {
  kTooFewSamples,  ///< too few poses measured
  kSolveFailed,    ///< a solver or the arm failed
  kIo,             ///< the calibration file
  kNoBoard,        ///< the board (for the rough camera pose) was not found
  kTagNotSeen,     ///< the camera did not see the calibration tag in most poses
};
using HandEyeError = Error<HandEyeErrorCode>;

/// Solves X_RC by every method; sorted best residual first. Needs >= 3 samples with
/// rotations about non-parallel axes (10+ recommended).
Expected<std::vector<HandEyeSolution>, HandEyeError> solve_hand_eye(
    const std::vector<HandEyeSample>& samples);

/// The calibration file (OpenCV FileStorage YAML): X_RC as a 4x4 matrix [m], the method,
/// residuals, sample count, and (simulation) the error against the ground truth.
struct HandEyeFile {
  Eigen::Isometry3d X_RC = Eigen::Isometry3d::Identity();
  std::string method;
  double residual_translation_m = 0.0;
  double residual_rotation_rad = 0.0;
  int samples = 0;
  std::optional<double> truth_translation_error_m;
  std::optional<double> truth_rotation_error_rad;
};
Status<HandEyeError> save_hand_eye(const std::string& path, const HandEyeFile& file);
Expected<HandEyeFile, HandEyeError> load_hand_eye(const std::string& path);

/// Translation [m] and rotation angle [rad] between two poses.
std::pair<double, double> pose_difference(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b);

}  // namespace chessarm::app
