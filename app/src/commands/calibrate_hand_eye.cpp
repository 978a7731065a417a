// chessarm calibrate hand-eye: camera-to-base X_RC (eye-to-hand) and board-to-base X_RB.
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "calib/hand_eye.hpp"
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
                   "(cv::calibrateRobotWorldHandEye) methods; the best is saved with its "
                   "residuals. Then the board pose X_RB = X_RC X_CB from the camera.\n"
                   "Runs on the simulated arm and camera (known ground truth); on hardware "
                   "this build is not able to run the procedure yet (it needs the same pose "
                   "generation seeded by a rough camera position, see docs/hand_eye.md).");
  p.option("config", "FILE", "YAML configuration")
      .option("out", "FILE", "where to save X_RC", "calibration/hand_eye.yaml")
      .option("poses", "N", "poses to measure", "20")
      .option("noise", "SIGMA", "simulated sensor noise [grey levels]")
      .option("seed", "N", "pose selection seed", "7")
      .option("speed", "X", "simulation speed")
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
  auto r = run_hand_eye_flow(**arm, world, pcfg, *cam, X_RC_true, ro, start, ho, log);
  if (!r) {
    std::cerr << "error: hand-eye calibration: " << r.error().message << "\n";
    return 1;
  }
  // Board pose from the camera with the calibrated X_RC.
  SimCamera camera(world, *cam, X_CB_true, ro);
  Eyes eyes(camera, *cam, pcfg.board);
  auto view = eyes.wait_stable(20);
  if (!view) {
    std::cerr << "error: board: " << view.error().message << "\n";
    return 1;
  }
  const Eigen::Isometry3d X_RB = r->X_RC * view->pose.X_CB;
  const auto [rc_t, rc_r] = pose_difference(r->X_RC, X_RC_true);
  const auto [rb_t, rb_r] = pose_difference(X_RB, pcfg.X_RB);
  if (p.has("json")) {
    nlohmann::json j;
    j["samples"] = r->samples;
    for (const HandEyeSolution& s : r->solutions) {
      const auto [dt, dr] = pose_difference(s.X_RC, X_RC_true);
      j["methods"].push_back({{"method", s.method},
                              {"residual_translation_m", s.residual_translation_m},
                              {"residual_rotation_rad", s.residual_rotation_rad},
                              {"truth_translation_error_m", dt},
                              {"truth_rotation_error_rad", dr}});
    }
    j["best"] = r->solutions.front().method;
    j["X_RC_error"] = {{"translation_m", rc_t}, {"rotation_rad", rc_r}};
    j["X_RB_error"] = {{"translation_m", rb_t}, {"rotation_rad", rb_r}};
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << "best method: " << r->solutions.front().method << "\n"
              << "X_RC error vs truth: " << rc_t * 1e3 << " mm, " << rc_r * 180 / M_PI << " deg\n"
              << "X_RB (camera + X_RC) error vs truth: " << rb_t * 1e3 << " mm, "
              << rb_r * 180 / M_PI << " deg (" << view->pose.tags_used.size() << " tags)\n";
  }
  return 0;
}

}  // namespace chessarm::app
