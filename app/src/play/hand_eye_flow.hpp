#pragma once
/// The hand-eye calibration procedure (eye-to-hand, see calib/hand_eye.hpp): the arm carries
/// a calibration AprilTag through poses chosen for good conditioning (large rotations about
/// different axes, spread positions, tag facing the camera), each reached by a checked joint
/// motion; the camera measures the tag; X_RC is solved by every method and the best saved.
///
/// In simulation the camera image is the renderer's view of the world with the tag drawn at
/// its true pose (ray-cast per pixel through the lens model), so the detector, PnP and the
/// solvers run on images exactly as with a real camera, and the result can be compared with
/// the simulated ground truth.

#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "calib/hand_eye.hpp"
#include "calib/hand_eye_refine.hpp"
#include "chessarm/board/position.hpp"
#include "chessarm/planner/planner.hpp"
#include "chessarm/vision/camera_model.hpp"
#include "chessarm/vision/renderer.hpp"
#include "play/arm_link.hpp"
#include "sim/world.hpp"

namespace chessarm::app {

struct HandEyeFlowOptions {
  std::string out_path;        ///< where to save the result ("" = do not save)
  int poses = 20;              ///< poses to measure
  int tag_id = 100;            ///< calibration tag (not one of the board's)
  double tag_size_m = 0.08;    ///< black-border side of the calibration tag
  /// Tag on the tool: a plate held flat in the fingers, centre `tag_offset_m` beyond the TCP
  /// along z_G, printed face toward -z_G (up when the gripper points down).
  double tag_offset_m = 0.01;
  unsigned seed = 7;
  /// Refine the closed-form solutions by LM on the corners' reprojection error (the saved
  /// result is then "reprojection-lm"); false keeps the best closed-form method.
  bool refine = true;
};

/// What the camera measured of the calibration tag, against the simulation's truth.
struct TagCornerStats {
  /// Mean of (detected - true projection) over all corners [px], undistorted image: a
  /// detector's pixel-centre convention shows here (apriltag's corners are offset by about
  /// +0.5 px unless corrected, docs/vision_perception.md).
  Eigen::Vector2d mean_offset_px = Eigen::Vector2d::Zero();
  double rms_px = 0;  ///< RMS of |detected - true projection| [px]
  double max_px = 0;  ///< worst corner [px]
};

struct HandEyeFlowResult {
  Eigen::Isometry3d X_RC = Eigen::Isometry3d::Identity();  ///< the saved estimate [m]
  /// Every closed-form method (calib/hand_eye.hpp) and, first, "reprojection-lm": the
  /// maximum-likelihood refinement of the best of them (calib/hand_eye_refine.hpp).
  std::vector<HandEyeSolution> solutions;
  /// Per entry of `solutions`: RMS corner reprojection error of its X_RC, X_ET [px].
  std::vector<double> reprojection_rms_px;
  std::optional<HandEyeRefinement> refinement;  ///< empty if the refinement failed
  TagCornerStats corners;                       ///< detected corners vs truth (simulation)
  int samples = 0;
};

/// Runs the procedure in simulation (`world` and the true camera pose X_RC_true are needed to
/// draw the images). Leaves the arm at the last pose.
Expected<HandEyeFlowResult, HandEyeError> run_hand_eye_flow(
    ArmLink& arm, sim::World& world, const planner::PlannerConfig& config,
    const vision::CameraModel& camera, const Eigen::Isometry3d& X_RC_true,
    const vision::RenderOptions& render, const board::Position& position,
    const HandEyeFlowOptions& options, std::ostream& log);

/// Draws an AprilTag of `family`/`id`, side `size_m`, at pose X_CT into `image` (ray cast
/// through the camera model, 2x2 supersampling, white plate one cell around the quiet zone).
void draw_tag(cv::Mat& image, const vision::CameraModel& camera, const Eigen::Isometry3d& X_CT,
              const std::string& family, int id, double size_m);

/// A single tag seen in an image.
struct TagMeasurement {
  Eigen::Isometry3d X_CT = Eigen::Isometry3d::Identity();  ///< tag in camera (IPPE + LM) [m]
  std::array<Eigen::Vector2d, 4> corners_px{};  ///< undistorted corners, tags.hpp order [px]
};

/// Measures a single tag's pose X_CT from an image (detection + IPPE + LM refinement).
std::optional<TagMeasurement> measure_tag(const cv::Mat& image, const vision::CameraModel& camera,
                                          int id, double size_m);

}  // namespace chessarm::app
