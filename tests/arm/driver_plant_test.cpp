// The emulator's plant (docs/arm_driver.md "Plant: lost steps"): a motion the stepper drives
// can make reaches its target with no step lost; the same motion with weaker drives (torque
// scale below the load the first run measured) loses steps in whole electrical cycles, the
// encoders show where the arm really is, and the driver stops on the difference. Real
// driver, real pty, real emulator on the simulation clock (as `chessarm play`).
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "chessarm/arm/driver/gripper.hpp"
#include "chessarm/arm/stepper.hpp"
#include "driver_test_util.hpp"

using namespace chessarm;
using namespace chessarm::arm;
using namespace chessarm::arm::driver;
using namespace chessarm::arm::driver::test;
using namespace std::chrono_literals;

namespace {

Rig plant_rig(Protocol protocol, const PlantOptions& plant, bool record_joint_samples = false,
              bool with_gripper = false) {
  EmulatorOptions eo = emulator_options(protocol, protocol == Protocol::kRos21 ? 3.0 : 20.0);
  eo.with_gripper = with_gripper;
  eo.simulation_clock = true;
  eo.plant = plant;
  eo.record_joint_samples = record_joint_samples;
  ConnectOptions co;
  co.blocking_timeout = 10s;
  return connected_rig(eo, co);
}

// A move that lifts the arm forward (J2 and J3 carry the arm's weight) at 0.85 of the limits.
const Eigen::VectorXd kGoal = deg(20, 40, 25, 10, 15, -20);
JointTrajectory heavy_move() {
  return make_point_to_point(Eigen::VectorXd::Zero(6), kGoal, ar4_joint_limits(Ar4Model::kMk3),
                             0.85);
}

// One electrical cycle (4 full steps of a 200-step motor) of joint k at the joint [rad].
double cycle_rad(int k) {
  return 7.2 * kDeg / ar4_stepper_limits().joints[static_cast<std::size_t>(k)].ratio;
}

// "J1 0.01 J2 0.05 ..." for the failure messages.
template <class T>
std::string text(const std::array<T, 6>& v) {
  std::string s;
  for (std::size_t k = 0; k < 6; ++k) s += " J" + std::to_string(k + 1) + " " + std::to_string(v[k]);
  return s;
}

int peak_joint(const PlantReport& r) {
  return static_cast<int>(std::max_element(r.peak_load.begin(), r.peak_load.end()) -
                          r.peak_load.begin());
}

// The ROS run of heavy_move() with the default plant: its report (no step lost asserted).
PlantReport measure_ros() {
  Rig rig = plant_rig(Protocol::kRos21, {});
  auto r = rig.arm->stream(heavy_move(), ar4_joint_limits(Ar4Model::kMk3), {});
  REQUIRE_MESSAGE(r, (r ? "" : r.error().message));
  return rig.emu->plant_report();
}

// measure_ros() once for the test cases that compare with it (the jaws hold nothing).
const PlantReport& base_report() {
  static const PlantReport r = measure_ros();
  return r;
}

}  // namespace

TEST_CASE("Plant: a motion within the drives' torque reaches its target with no step lost") {
  Rig rig = plant_rig(Protocol::kRos21, {});
  StreamOptions so;
  auto r = rig.arm->stream(heavy_move(), ar4_joint_limits(Ar4Model::kMk3), so);
  const PlantReport p = rig.emu->plant_report();
  const std::string p_losses_text = text(p.losses);
  CAPTURE(p_losses_text);
  const std::string p_peak_load_text = text(p.peak_load);
  CAPTURE(p_peak_load_text);
  REQUIRE_MESSAGE(r, (r ? "" : r.error().message));
  for (int k = 0; k < 6; ++k) {
    CAPTURE(k);
    const auto i = static_cast<std::size_t>(k);
    CHECK(p.losses[i] == 0);
    CHECK(p.slip_rad[i] == 0.0);  // every rotor on its step counter
    CHECK_FALSE(p.out_of_step[i]);
    CHECK(p.peak_load[i] < 0.5);  // the planner's safety factor 2 holds in the plant too
  }
  // The plant evaluated the dynamics: lifting the arm loads J2 (gravity) measurably.
  CHECK(p.peak_load[1] > 0.02);
  // The arm is where the steps put it, and the encoders (JP) say so.
  const Eigen::VectorXd truth = rig.emu->joint_positions();
  CHECK((truth - kGoal).cwiseAbs().maxCoeff() < so.goal_tolerance_rad);
  auto st = rig.arm->read_state();
  REQUIRE(st);
  CHECK((st->q - truth).cwiseAbs().maxCoeff() < 0.03 * kDeg);  // one motor step
}

TEST_CASE("Plant: weaker drives lose steps in whole cycles, the encoders show it, the driver stops") {
  const PlantReport& base = base_report();
  const int j = peak_joint(base);
  const double peak = base.peak_load[static_cast<std::size_t>(j)];
  REQUIRE(peak > 0.05);

  SUBCASE("torque scale 1.4 x the measured peak load: still no step lost") {
    PlantOptions po;
    po.torque_scale = 1.4 * peak;
    Rig rig = plant_rig(Protocol::kRos21, po);
    auto r = rig.arm->stream(heavy_move(), ar4_joint_limits(Ar4Model::kMk3), {});
    const PlantReport p = rig.emu->plant_report();
    const std::string p_losses_text = text(p.losses);
    CAPTURE(p_losses_text);
    const std::string p_peak_load_text = text(p.peak_load);
    CAPTURE(p_peak_load_text);
    const std::string base_peak_load_text = text(base.peak_load);
    CAPTURE(base_peak_load_text);
    REQUIRE_MESSAGE(r, (r ? "" : r.error().message));
    for (int k = 0; k < 6; ++k) CHECK(p.losses[static_cast<std::size_t>(k)] == 0);
    CHECK(p.peak_load[static_cast<std::size_t>(j)] < 1.0);
  }
  SUBCASE("torque scale 0.5 x the peak load: steps lost, kTrackingError, arm stopped") {
    PlantOptions po;
    po.torque_scale = 0.5 * peak;
    Rig rig = plant_rig(Protocol::kRos21, po, true);
    auto r = rig.arm->stream(heavy_move(), ar4_joint_limits(Ar4Model::kMk3), {});
    REQUIRE_FALSE(r);
    CHECK(r.error().code == DriverErrorCode::kTrackingError);
    CHECK(r.error().message.find("arm stopped (zero velocity)") != std::string::npos);
    // Settle: the stop ramps the step trains down (the world runs while the host asks), the
    // rotors pull back into step.
    // (JV reads 0 for a joint out of step: its rotor stands.)
    auto settled = [&] {
      const PlantReport p = rig.emu->plant_report();
      return std::none_of(p.out_of_step.begin(), p.out_of_step.end(), [](bool b) { return b; });
    };
    auto st = rig.arm->read_state();
    for (int n = 0; n < 500 && st && (st->qd.cwiseAbs().maxCoeff() > 0.0 || !settled()); ++n) {
      std::this_thread::sleep_for(5ms);
      st = rig.arm->read_state();
    }
    REQUIRE(st);
    CHECK(st->qd.cwiseAbs().maxCoeff() == 0.0);
    const PlantReport p = rig.emu->plant_report();
    const Eigen::VectorXd truth = rig.emu->joint_positions();
    CAPTURE(r.error().message);
    CHECK(p.losses[static_cast<std::size_t>(j)] > 0);
    bool named = false;
    for (int k = 0; k < 6; ++k) {
      CAPTURE(k);
      const auto i = static_cast<std::size_t>(k);
      if (p.losses[i] == 0) {
        CHECK(p.slip_rad[i] == 0.0);
        continue;
      }
      named = named || r.error().message.find("J" + std::to_string(k + 1) + " is") !=
                           std::string::npos;
      CHECK_FALSE(p.out_of_step[i]);
      CHECK(p.slip_cycles[i] != 0);
      // Whole electrical cycles off the step counter.
      CHECK(std::abs(p.slip_rad[i] - static_cast<double>(p.slip_cycles[i]) * cycle_rad(k)) < 1e-9);
      // JP reads the encoders: the true joint, not the counter (truth - slip).
      CHECK(std::abs(st->q[k] - truth[k]) < 0.03 * kDeg);
      CHECK(std::abs(st->q[k] - (truth[k] - p.slip_rad[i])) > 0.5 * cycle_rad(k));
    }
    CHECK(named);  // the driver's error names a joint that lost steps
    // The joint samples a simulated world follows are the rotors' joints, steps lost included:
    // the last one (at rest) is the truth, not the step counter.
    const std::vector<JointSample> s = rig.emu->take_joint_samples();
    REQUIRE_FALSE(s.empty());
    CHECK((s.back().q - truth).cwiseAbs().maxCoeff() < 1e-9);
    const auto lost = static_cast<std::size_t>(j);
    CHECK(std::abs(s.back().q[j] - (truth[j] - p.slip_rad[lost])) > 0.5 * cycle_rad(j));
  }
}

TEST_CASE("Plant: a piece held at the widest grasp loads the drives until the jaws open") {
  // The rook's grasp of the default board (18 mm: 9 mm of jaw travel, SV0P22), the widest the
  // planner commands: the plant counts the piece there (a 1 kg piece, so that J2 shows it).
  PlantOptions po;
  po.closed_payload = Payload::point(1.0, {0.0, 0.0, 0.0642});
  Rig rig = plant_rig(Protocol::kRos21, po, false, true);
  GripperDriver g;
  auto c = g.connect(rig.emu->gripper_device_path(), {});
  REQUIRE_MESSAGE(c, (c ? "" : c.error().message));
  CHECK_FALSE(rig.emu->gripper_state().holding);  // nothing at power-on
  REQUIRE(servo_command_deg(g.options(), 0.009) == 22);
  REQUIRE(g.command(GripperCommand::width(0.009)));
  CHECK(rig.emu->gripper_state().holding);
  auto r = rig.arm->stream(heavy_move(), ar4_joint_limits(Ar4Model::kMk3), {});
  REQUIRE_MESSAGE(r, (r ? "" : r.error().message));
  const PlantReport held = rig.emu->plant_report();
  const std::string held_text = text(held.peak_load);
  CAPTURE(held_text);
  const std::string base_text = text(base_report().peak_load);
  CAPTURE(base_text);
  CHECK(held.peak_load[1] > 1.5 * base_report().peak_load[1]);  // J2 lifts the piece
  // A release opens the jaws at least 2 finger clearances (8 mm) wider: 13 mm, SV0P32 or 33.
  REQUIRE(g.command(GripperCommand::width(0.013)));
  CHECK_FALSE(rig.emu->gripper_state().holding);
  REQUIRE(g.command(GripperCommand::close()));
  CHECK(rig.emu->gripper_state().holding);
}

TEST_CASE("Plant: Annin firmware -- lost steps raise the EC collision flag, kCollision") {
  const Eigen::VectorXd goal = deg(0, 40, 25, 0, 0, 0);
  double peak = 0.0;
  int j = 0;
  {
    Rig rig = plant_rig(Protocol::kAnnin6, {});
    auto m = rig.arm->move_joints(goal, 1.0);
    REQUIRE_MESSAGE(m, (m ? "" : m.error().message));
    const PlantReport p = rig.emu->plant_report();
    for (int k = 0; k < 6; ++k) CHECK(p.losses[static_cast<std::size_t>(k)] == 0);
    j = peak_joint(p);
    peak = p.peak_load[static_cast<std::size_t>(j)];
  }
  REQUIRE(peak > 0.05);
  PlantOptions po;
  po.torque_scale = 0.3 * peak;
  Rig rig = plant_rig(Protocol::kAnnin6, po);
  auto m = rig.arm->move_joints(goal, 1.0);
  const PlantReport p = rig.emu->plant_report();
  const std::string p_losses_text = text(p.losses);
  CAPTURE(p_losses_text);
  const std::string p_slip_cycles_text = text(p.slip_cycles);
  CAPTURE(p_slip_cycles_text);
  REQUIRE_FALSE(m);
  CHECK(m.error().code == DriverErrorCode::kCollision);
  CAPTURE(m.error().message);
  // The firmware's EC flags (encoder >= 50 steps off the counter) are on joints that lost steps.
  const auto at = m.error().message.find("EC");
  REQUIRE(at != std::string::npos);
  REQUIRE(m.error().message.size() >= at + 8);
  int flagged = 0;
  for (int k = 0; k < 6; ++k) {
    if (m.error().message[at + 2 + static_cast<std::size_t>(k)] != '1') continue;
    ++flagged;
    CHECK(p.losses[static_cast<std::size_t>(k)] > 0);
  }
  CHECK(flagged > 0);
}

TEST_CASE("Plant: off, the weakest drives follow every step, bad options are named") {
  PlantOptions po;
  po.enabled = false;
  po.torque_scale = 1e-6;
  Rig rig = plant_rig(Protocol::kRos21, po);
  auto r = rig.arm->stream(heavy_move(), ar4_joint_limits(Ar4Model::kMk3), {});
  REQUIRE_MESSAGE(r, (r ? "" : r.error().message));
  CHECK(rig.emu->plant_report().losses[1] == 0);

  auto refused = [](const PlantOptions& bad, const std::string& what) {
    EmulatorOptions eo = emulator_options(Protocol::kRos21, 1.0);
    eo.plant = bad;
    try {
      FirmwareEmulator emu(eo);
      FAIL("accepted " << what);
    } catch (const std::invalid_argument& e) {
      CHECK(std::string(e.what()).find(what) != std::string::npos);
    }
  };
  PlantOptions b;
  b.torque_scale = 0.0;
  refused(b, "emulator.plant.torque_scale = 0");
  b = {};
  b.pull_in_rpm = -1.0;
  refused(b, "emulator.plant.pull_in_rpm");
  b = {};
  b.payload.mass_kg = -2.0;
  refused(b, "emulator.plant.payload");
  b = {};
  b.holding_servo_deg = 200.0;
  refused(b, "emulator.plant.holding_servo_deg = 200");
}
