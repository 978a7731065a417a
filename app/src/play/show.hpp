#pragma once
/// `chessarm play --show DIR`: per ply, what the program saw and what the arm did, as PNGs.

#include <string>

#include "chessarm/planner/planner.hpp"
#include "chessarm/vision/camera_model.hpp"
#include "play/eyes.hpp"

namespace chessarm::app {

/// ply_NNN_camera.png: the frame with the tags used, the board grid and the reading of every
/// square; for arm plies also ply_NNN_path.png (the planned TCP path over the frame) and
/// ply_NNN_joints.png (joint positions and velocities over time, limits dashed).
void show_person_ply(const std::string& dir, int ply, const Sighting& view,
                     const vision::CameraModel& camera, const board::BoardGeometry& geometry);
void show_arm_ply(const std::string& dir, int ply, const Sighting& view,
                  const vision::CameraModel& camera, const planner::PlannerConfig& config,
                  const planner::MovePlan& plan);

/// Joint positions (top) and velocities (bottom) of a trajectory, limits as dashed lines.
cv::Mat plot_trajectory(const arm::JointTrajectory& trajectory, const arm::JointLimits& limits,
                        int width = 1200, int height = 700);

}  // namespace chessarm::app
