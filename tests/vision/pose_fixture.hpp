#pragma once
// Shared helpers for the perception tests: a simulated 1280x720 camera, camera poses around
// the board, and rendering a position through the real renderer.

#include <Eigen/Geometry>
#include <string>
#include <opencv2/core.hpp>

#include "chessarm/board/geometry.hpp"
#include "chessarm/board/position.hpp"
#include "chessarm/vision/camera_model.hpp"
#include "chessarm/vision/renderer.hpp"
#include "chessarm/vision/scene.hpp"

namespace chessarm::vision::testing {

/// The shipped default sim camera, read from assets/cameras/sim_1280x720.yaml (1280x720,
/// f = 920 px, principal point off centre, mild barrel distortion).
inline CameraModel shipped_sim_camera() {
  return CameraModel::load(std::string(CHESSARM_SOURCE_DIR) + "/assets/cameras/sim_1280x720.yaml")
      .value();
}

/// 1280x720, ~70 deg horizontal field of view, mild barrel distortion.
inline CameraModel sim_camera(bool distortion = true) {
  CameraModel c;
  c.width_px = 1280;
  c.height_px = 720;
  c.fx = c.fy = 900.0;
  c.cx = 639.5;
  c.cy = 359.5;
  if (distortion) c.distortion = {-0.08, 0.02, 0.0, 0.0, 0.0};
  return c;
}

/// Camera above the person's side at `height_m`, `back_m` in front of the board centre, offset
/// sideways by `side_m`, looking at the board centre.
inline Eigen::Isometry3d camera_pose(const board::BoardGeometry& g, double height_m,
                                     double back_m, double side_m = 0.0) {
  const double h = 0.5 * g.outer_size_m();
  return look_at({h + side_m, h - back_m, height_m}, {h, h, 0.0});
}

inline cv::Mat render_position(const board::Position& p, const CameraModel& cam,
                               const Eigen::Isometry3d& X_CB, const RenderOptions& opt = {},
                               const board::BoardGeometry& g = {}) {
  return render(SceneDescription::from_position(p, g), cam, X_CB, opt);
}

inline board::Position fen(const char* text) { return board::Position::from_fen(text).value(); }

/// The play loop's simulated camera (assets/config/default.yaml sim.camera_eye_B / target_B).
inline Eigen::Isometry3d play_view() { return look_at({0.195, 0.115, 0.80}, {0.195, 0.195, 0.0}); }
/// An oblique pose of the accuracy sweep's range (0.65 m high, 0.22 m toward the person, 0.10 m
/// sideways: the lowest, furthest corner of it).
inline Eigen::Isometry3d oblique_view() { return look_at({0.095, -0.025, 0.65}, {0.195, 0.195, 0.0}); }

}  // namespace chessarm::vision::testing
