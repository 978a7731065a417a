// chessarm calibrate hand-eye: camera-to-base X_RC (eye-to-hand) and board-to-base X_RB.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "calib/hand_eye.hpp"
#include "calib/hand_eye_refine.hpp"
#include "chessarm/planner/planner.hpp"
#include "chessarm/vision/scene.hpp"
#include "cli/args.hpp"
#include "commands/commands.hpp"
#include "config/app_config.hpp"
#include "play/arm_link.hpp"
#include "play/camera_source.hpp"
#include "play/eyes.hpp"
#include "play/hand_eye_flow.hpp"

namespace chessarm::app {

int run_calibrate_hand_eye(const Args& args) {
  cli::ArgParser p("chessarm calibrate hand-eye",
                   "Eye-to-hand calibration: the arm carries an AprilTag (tag36h11) through poses "
                   "chosen for good conditioning, the fixed camera measures it, and the camera "
                   "pose in the robot base X_RC is solved by the Tsai, Park, Horaud, Andreff, "
                   "Daniilidis (cv::calibrateHandEye) and Shah, Li "
                   "(cv::calibrateRobotWorldHandEye) methods, then refined by Levenberg-Marquardt on "
                   "the reprojection error of the tag corners over all poses; the result is "
                   "saved with its residuals. Then the board pose X_RB = X_RC X_CB from the camera.\n"
                   "Runs on the simulated arm and camera (known ground truth); on hardware "
                   "this build is not able to run the procedure yet (it needs the same pose "
                   "generation seeded by a rough camera position, see docs/play.md).");
  p.option("config", "FILE", "YAML configuration")
      .option("out", "FILE", "where to save X_RC", "calibration/hand_eye.yaml")
      .option("poses", "N", "poses to measure", "20")
      .option("noise", "SIGMA", "simulated sensor noise [grey levels]")
      .option("seed", "N", "pose selection seed", "7")
      .option("speed", "X", "simulation speed")
      .option("board-frames", "N", "frames fitted together for the board pose X_RB", "10")
      .flag("json", "machine-readable result");
  p.parse(args);
  AppConfig cfg = p.has("config") ? AppConfig::load(*p.get("config")) : AppConfig::defaults();
  if (auto v = p.get_double("noise")) cfg.sim.noise_sigma = *v;
  if (auto v = p.get_double("speed")) cfg.arm.speed = *v;
  cfg.validate();
  if (!cfg.arm.serial.empty() || !cfg.camera.source.empty()) {
    std::cerr << "error: calibrate hand-eye runs on the simulated arm and camera only in this "
                 "build (see --help)\n";
    return 1;
  }
  std::ostream& log = p.has("json") ? std::cerr : std::cout;
  planner::PlannerConfig pcfg = cfg.planner;
  auto cam = vision::CameraModel::load(resolve_data_path(cfg.camera.calibration));
  if (!cam) {
    std::cerr << "error: camera calibration: " << cam.error().message << "\n";
    return 2;
  }
  const board::Position start = board::Position::start();
  sim::World world(pcfg.board, pcfg.X_RB, pcfg.model, cfg.sim.seed);
  world.reset(start);
  auto arm = ArmLink::open(cfg, pcfg.model, &world, log);
  if (!arm) {
    std::cerr << "error: " << arm.error().message << "\n";
    return 1;
  }
  const Eigen::Isometry3d X_CB_true = sim_camera_pose(cfg);
  const Eigen::Isometry3d X_RC_true = pcfg.X_RB * X_CB_true.inverse();
  vision::RenderOptions ro;
  ro.noise_sigma = cfg.sim.noise_sigma;
  ro.seed = cfg.sim.seed;
  HandEyeFlowOptions ho;
  ho.out_path = *p.get("out");
  ho.poses = static_cast<int>(*p.get_int("poses"));
  ho.seed = static_cast<unsigned>(*p.get_int("seed"));
  if (ho.poses < 3) throw cli::UsageError("--poses must be >= 3");
  if (*p.get_int("board-frames") < 1) throw cli::UsageError("--board-frames must be >= 1");
  auto r = run_hand_eye_flow(**arm, world, pcfg, *cam, X_RC_true, ro, start, ho, log);
  if (!r) {
    std::cerr << "error: hand-eye calibration: " << r.error().message << "\n";
    return 1;
  }
  // Board pose from the camera with the calibrated X_RC: one frame's pose (vision), then one
  // fit to the board tags' corners of `board_frames` frames.
  SimCamera camera(world, *cam, X_CB_true, ro);
  Eyes eyes(camera, *cam, pcfg.board);
  auto view = eyes.wait_stable(20);
  if (!view) {
    std::cerr << "error: board: " << view.error().message << "\n";
    return 1;
  }
  const int board_frames = static_cast<int>(*p.get_int("board-frames"));
  std::vector<vision::TagDetections> frames = {view->detections};
  while (static_cast<int>(frames.size()) < board_frames) {
    auto s = eyes.look();
    if (!s) {
      std::cerr << "error: board: " << s.error().message << "\n";
      return 1;
    }
    frames.push_back(s->detections);
  }
  Eigen::Matrix3d K;
  K << cam->fx, cam->skew, cam->cx, 0, cam->fy, cam->cy, 0, 0, 1;
  double board_rms_px = 0;
  // What the detector measured of the board tags against the truth (undistorted image).
  Eigen::Vector2d board_offset = Eigen::Vector2d::Zero();
  double board_sq = 0;
  int board_n = 0;
  for (const vision::TagDetections& f : frames) {
    for (const vision::TagDetection& d : f.accepted) {
      for (const board::TagPlacement& t : pcfg.board.tags) {
        if (t.id != d.id) continue;
        const auto c_B = board::BoardGeometry::tag_corners_B(t);
        for (std::size_t k = 0; k < 4; ++k) {
          const Eigen::Vector3d uvw = K * (X_CB_true * Eigen::Vector3d(c_B[k].x, c_B[k].y, c_B[k].z));
          const Eigen::Vector2d e = Eigen::Vector2d(d.corners_undistorted_px[k].x,
                                                    d.corners_undistorted_px[k].y) -
                                    uvw.head<2>() / uvw.z();
          board_offset += e;
          board_sq += e.squaredNorm();
          ++board_n;
        }
      }
    }
  }
  if (board_n > 0) {
    board_offset /= board_n;
    board_sq = std::sqrt(board_sq / board_n);
  }
  auto X_CB = fit_board_pose(frames, pcfg.board, K, view->pose.X_CB, &board_rms_px);
  if (!X_CB) {
    std::cerr << "error: " << X_CB.error().message << "\n";
    return 1;
  }
  const Eigen::Isometry3d X_RB = r->X_RC * *X_CB;
  const Eigen::Isometry3d X_RB_one = r->X_RC * view->pose.X_CB;
  const auto [rc_t, rc_r] = pose_difference(r->X_RC, X_RC_true);
  const auto [rb_t, rb_r] = pose_difference(X_RB, pcfg.X_RB);
  const auto [rb1_t, rb1_r] = pose_difference(X_RB_one, pcfg.X_RB);
  // As the play loop uses it: the board lies flat on the table, keep position and heading.
  Eigen::Isometry3d X_RB_flat = Eigen::Isometry3d::Identity();
  X_RB_flat.linear() = Eigen::AngleAxisd(std::atan2(X_RB.linear()(1, 0), X_RB.linear()(0, 0)),
                                         Eigen::Vector3d::UnitZ())
                           .toRotationMatrix();
  X_RB_flat.translation() = X_RB.translation();
  const auto [rbf_t, rbf_r] = pose_difference(X_RB_flat, pcfg.X_RB);
  const TagCornerStats& cs = r->corners;
  if (p.has("json")) {
    nlohmann::json j;
    j["samples"] = r->samples;
    for (std::size_t i = 0; i < r->solutions.size(); ++i) {
      const HandEyeSolution& s = r->solutions[i];
      const auto [dt, dr] = pose_difference(s.X_RC, X_RC_true);
      j["methods"].push_back({{"method", s.method},
                              {"residual_translation_m", s.residual_translation_m},
                              {"residual_rotation_rad", s.residual_rotation_rad},
                              {"reprojection_rms_px", r->reprojection_rms_px[i]},
                              {"truth_translation_error_m", dt},
                              {"truth_rotation_error_rad", dr}});
    }
    j["best"] = r->solutions.front().method;
    if (r->refinement) {
      const HandEyeRefinement& f = *r->refinement;
      j["refinement"] = {{"initial_rms_px", f.initial_rms_px},
                         {"rms_px", f.rms_px},
                         {"iterations", f.iterations},
                         {"poses_used", std::count(f.used.begin(), f.used.end(), true)},
                         {"sigma_translation_m", f.sigma_translation_m},
                         {"sigma_rotation_rad", f.sigma_rotation_rad}};
    }
    j["tag_corners_vs_truth"] = {{"mean_offset_px", {cs.mean_offset_px.x(), cs.mean_offset_px.y()}},
                                 {"rms_px", cs.rms_px},
                                 {"max_px", cs.max_px}};
    j["X_RC_error"] = {{"translation_m", rc_t}, {"rotation_rad", rc_r}};
    j["X_RB_error"] = {{"translation_m", rb_t}, {"rotation_rad", rb_r}};
    j["X_RB_flat_error"] = {{"translation_m", rbf_t}, {"rotation_rad", rbf_r}};
    j["X_RB_single_frame_error"] = {{"translation_m", rb1_t}, {"rotation_rad", rb1_r}};
    j["board"] = {{"frames", frames.size()}, {"rms_px", board_rms_px},
                  {"tags", view->pose.tags_used.size()},
                  {"corners_vs_truth", {{"mean_offset_px", {board_offset.x(), board_offset.y()}},
                                        {"rms_px", board_sq}}}};
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << "best method: " << r->solutions.front().method << "\n"
              << "tag corners vs truth: mean offset (" << cs.mean_offset_px.x() << ", "
              << cs.mean_offset_px.y() << ") px, RMS " << cs.rms_px << " px; board tags: ("
              << board_offset.x() << ", " << board_offset.y() << ") px, RMS " << board_sq << " px\n"
              << "X_RC error vs truth: " << rc_t * 1e3 << " mm, " << rc_r * 180 / M_PI << " deg\n"
              << "X_RB (camera + X_RC) error vs truth: " << rb_t * 1e3 << " mm, "
              << rb_r * 180 / M_PI << " deg (" << view->pose.tags_used.size() << " tags, "
              << frames.size() << " frames, " << board_rms_px << " px; one frame: "
              << rb1_t * 1e3 << " mm, " << rb1_r * 180 / M_PI << " deg)\n"
              << "X_RB flattened to the table (as play uses it): " << rbf_t * 1e3 << " mm, "
              << rbf_r * 180 / M_PI << " deg\n";
  }
  return 0;
}

}  // namespace chessarm::app
