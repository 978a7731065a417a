#pragma once
/// What the simulated camera sees of the arm during hand-eye calibration, on top of the
/// renderer's world: the arm's collision bodies (planner::ar4_collision_bodies, the geometry
/// the planner checks) as flat-shaded solids with a depth buffer, and the calibration tag
/// plate drawn against that depth, so an arm body nearer the camera along a pixel's ray hides
/// the tag there -- as the wrist and fingers would hide it from a real camera.
///
/// Frames: C camera (OpenCV), R robot base, T tag (x right, y up in the printed image, z_T out
/// of the printed face). Depth is z in C [m] (the camera's rays have z = 1).
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "chessarm/arm/robot_model.hpp"
#include "chessarm/planner/scene.hpp"
#include "chessarm/vision/camera_model.hpp"

namespace chessarm::app {

/// How much of a drawn tag's black-bordered square the camera saw (2x2 samples per pixel).
struct TagVisibility {
  int samples = 0;  ///< samples on the tag square, printed face toward the camera
  int hidden = 0;   ///< of those, behind an arm body
  double visible_fraction() const {
    return samples > 0 ? 1.0 - static_cast<double>(hidden) / samples : 0.0;
  }
};

/// Draws the arm into camera images. Keeps the camera's per-pixel rays between frames. Not
/// thread-safe: one per camera thread.
class ArmPainter {
 public:
  ArmPainter(const arm::RobotModel& model, const planner::GripperGeometry& gripper);

  /// Paints the bodies at joints q [rad] with the fingers `finger_opening_m` apart, seen from
  /// X_CR (base R in camera C) [m], over `image` (BGR CV_8UC3 of camera.size()): per pixel the
  /// nearest body along the ray through the pixel centre, grey by the angle between its
  /// surface and the ray. Nothing is hidden behind the world the renderer drew (the arm is
  /// above the table and the board). Returns the depth per pixel (CV_32F, z in C [m], +inf
  /// where no body is).
  cv::Mat paint(cv::Mat& image, const vision::CameraModel& camera, const Eigen::Isometry3d& X_CR,
                const Eigen::VectorXd& q, double finger_opening_m);

 private:
  const cv::Mat& rays(const vision::CameraModel& camera);

  arm::RobotModel model_;
  std::vector<planner::RobotBody> bodies_;
  cv::Mat rays_;  // CV_32FC2: x/z, y/z of each pixel centre's ray (undistorted)
  vision::CameraModel rays_camera_;
};

/// Draws an AprilTag of `family`/`id`, side `size_m`, at pose X_CT into `image` (ray cast
/// through the camera model, 2x2 supersampling, white plate one cell around the quiet zone);
/// seen from behind (z_T away from the camera) the plate is drawn blank. With
/// `occluder_depth` (CV_32F of the image size, z in C [m], e.g. ArmPainter::paint) a sample
/// farther than the occluder at its pixel is not drawn. Returns what was seen of the tag.
TagVisibility draw_tag(cv::Mat& image, const vision::CameraModel& camera,
                       const Eigen::Isometry3d& X_CT, const std::string& family, int id,
                       double size_m, const cv::Mat& occluder_depth = cv::Mat());

}  // namespace chessarm::app
