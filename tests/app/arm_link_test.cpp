#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "chessarm/arm/driver/firmware_emulator.hpp"
#include "chessarm/planner/planner.hpp"
#include "chessarm/planner/recovery.hpp"
#include "config/app_config.hpp"
#include "play/arm_link.hpp"

using namespace chessarm;

TEST_CASE("ArmLink: a planned joint motion with a large wrist rotation streams on the emulator") {
  app::AppConfig cfg = app::AppConfig::defaults();
  cfg.arm.speed = 1.0;
  std::ostringstream log;
  auto link = app::ArmLink::open(cfg, cfg.planner.model, nullptr, log);
  REQUIRE_MESSAGE(link.has_value(), (link ? "" : link.error().message));
  auto q0 = (*link)->q();
  REQUIRE(q0.has_value());
  auto home = planner::home_configuration(cfg.planner);
  REQUIRE(home.has_value());
  Eigen::VectorXd goal = *home;
  goal[5] += 1.2;
  goal[3] -= 0.6;
  auto traj = planner::plan_joint_motion(cfg.planner, board::Position::start(), *q0, goal);
  REQUIRE_MESSAGE(traj.has_value(), (traj ? "" : traj.error().message));
  arm::driver::StreamOptions so;
  double worst = 0;
  int worst_joint = 0;
  double worst_t = 0;
  so.on_cycle = [&](const arm::driver::StreamCycle& c) {
    Eigen::Index j;
    const double e = (c.q_plan - c.q_measured).cwiseAbs().maxCoeff(&j);
    if (e > worst) {
      worst = e;
      worst_joint = static_cast<int>(j) + 1;
      worst_t = c.t;
    }
  };
  auto r = (*link)->driver().stream(*traj, cfg.planner.model.limits(), so);
  INFO("worst tracking error " << worst * 180 / M_PI << " deg on J" << worst_joint << " at t = "
                               << worst_t << " of " << traj->duration());
  REQUIRE_MESSAGE(r.has_value(), (r ? "" : r.error().message));
  CHECK(r->final_error_rad < 0.01);
}

TEST_CASE("ArmLink: the simulated plant holds the piece from each grasp to its release") {
  // The planner closes on grasp_diameter_m and releases at that plus 2 finger clearances
  // (planner/src/transfer.hpp open_width); the emulator's plant must carry the piece between.
  auto check = [](app::AppConfig cfg) {
    cfg.arm.speed = 20.0;  // the servo's travel wait
    std::ostringstream log;
    auto link = app::ArmLink::open(cfg, cfg.planner.model, nullptr, log);
    REQUIRE_MESSAGE(link.has_value(), (link ? "" : link.error().message));
    const arm::driver::FirmwareEmulator* emu = (*link)->emulator();
    REQUIRE(emu != nullptr);
    CHECK_FALSE(emu->gripper_state().holding);
    double widest = 0.0;
    for (const auto& d : cfg.planner.board.pieces) widest = std::max(widest, d.grasp_diameter_m);
    for (const auto& d : cfg.planner.board.pieces) {
      CAPTURE(d.grasp_diameter_m);
      REQUIRE((*link)->gripper(d.grasp_diameter_m, true));
      CHECK(emu->gripper_state().holding);
      const double release = std::min(cfg.planner.gripper.max_opening_m,
                                      d.grasp_diameter_m + 2 * cfg.planner.finger_clearance_m);
      if (release <= widest) continue;  // narrower than another piece's grasp (docs/arm_driver.md)
      REQUIRE((*link)->gripper(release, false));
      CHECK_FALSE(emu->gripper_state().holding);
    }
  };
  SUBCASE("the default board: its widest grasp, the rook's 18 mm, at 22 deg") {
    check(app::AppConfig::defaults());
  }
  SUBCASE("a wider king, 22 mm: the rule follows the configuration") {
    app::AppConfig cfg = app::AppConfig::defaults();
    auto& king = cfg.planner.board.pieces[static_cast<std::size_t>(board::PieceType::kKing)];
    king.grasp_diameter_m = 0.022;
    check(cfg);
  }
}
