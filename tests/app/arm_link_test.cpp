#include <doctest/doctest.h>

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
