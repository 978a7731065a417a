// Annin official firmware 6.x protocol: the real driver against the emulator over a real pty.
#include <doctest/doctest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "chessarm/arm/driver/serial_transport.hpp"
#include "driver_test_util.hpp"

using namespace chessarm;
using namespace chessarm::arm;
using namespace chessarm::arm::driver;
using namespace chessarm::arm::driver::test;
using namespace std::chrono_literals;

namespace {

EmulatorOptions annin(double scale = 20.0, Ar4Model model = Ar4Model::kMk3) {
  return emulator_options(Protocol::kAnnin6, scale, model);
}

ConnectOptions slow_ok() {
  ConnectOptions co;
  co.blocking_timeout = 10s;
  return co;
}

}  // namespace

TEST_CASE("Annin6: RP position string: joints, FK of Annin's DH, flags, \\r\\n terminator") {
  FirmwareEmulator emu(annin(1.0));
  SerialTransport t;
  REQUIRE(t.open(emu.device_path(), {}));
  REQUIRE(t.write("RP\n"));
  auto r = t.read_until("\r\n", 500ms);
  REQUIRE(r);
  // q = 0: flange at (327.83, 0, 474.77) mm (ar4.md §1.1 check values, MK3 d6 = 41 mm).
  double x = 0, y = 0, z = 0;
  REQUIRE(std::sscanf(r->c_str(), "A0.000B0.000C0.000D0.000E0.000F0.000G%lfH%lfI%lf", &x, &y, &z) == 3);
  CHECK(x == doctest::Approx(327.83).epsilon(1e-4));
  CHECK(y == doctest::Approx(0.0).scale(1).epsilon(1e-3));
  CHECK(z == doctest::Approx(474.77).epsilon(1e-4));
  CHECK(r->find("M0NOP0.00Q0.00R0.00\r\n") != std::string::npos);
}

TEST_CASE("Annin6: connect (RP), blocking RJ move, read_state, home, park") {
  Rig rig = connected_rig(annin(), slow_ok());
  CHECK(rig.arm->firmware().protocol == Protocol::kAnnin6);
  const Eigen::VectorXd goal = deg(30, 20, -30, 45, 90, -60);
  auto m = rig.arm->move_joints(goal, 1.0);
  REQUIRE_MESSAGE(m, (m ? "" : m.error().message));
  // The reply came only after the move: the arm is there when move_joints returns.
  CHECK((rig.emu->joint_positions() - goal).cwiseAbs().maxCoeff() < 0.01 * kDeg);
  auto st = rig.arm->read_state();
  REQUIRE(st);
  CHECK((st->q - goal).cwiseAbs().maxCoeff() < 0.01 * kDeg);
  const auto log = rig.emu->received_log();
  REQUIRE(log.size() >= 2);
  const std::string& rj = log[log.size() - 2];  // then the RP of read_state
  CHECK(rj.rfind("RJA30.000B20.000C-30.000D45.000E90.000F-60.000J7", 0) == 0);
  CHECK(rj.find("Sp25.0Ac10Dc10Rm80WFLm000000") != std::string::npos);
  REQUIRE(rig.arm->park());
  CHECK((rig.emu->joint_positions() - deg(0, 0, -89, 0, 0, 0)).cwiseAbs().maxCoeff() < 0.01 * kDeg);
  REQUIRE(rig.arm->home());
  CHECK(rig.emu->joint_positions().cwiseAbs().maxCoeff() < 0.01 * kDeg);
}

TEST_CASE("Annin6: LL calibration from power-on ends at (0,0,0,0,90,0) with true readings") {
  EmulatorOptions eo = annin(200.0);
  eo.start_calibrated = false;
  eo.initial_q = deg(10, 5, -5, 20, 30, -40);
  Rig rig = connected_rig(eo, slow_ok());
  auto before = rig.arm->read_state();
  REQUIRE(before);
  CHECK(before->q.cwiseAbs().maxCoeff() < 1e-9);  // counters start at 0 wherever the arm is
  REQUIRE(rig.arm->calibrate());
  auto after = rig.arm->read_state();
  REQUIRE(after);
  CHECK((after->q - rig.emu->joint_positions()).cwiseAbs().maxCoeff() < 0.01 * kDeg);
  CHECK((after->q - deg(0, 0, 0, 0, 90, 0)).cwiseAbs().maxCoeff() < 0.01 * kDeg);
  const auto log = rig.emu->received_log();
  CHECK(std::find(log.begin(), log.end(), "LLA1B1C1D1E1F1G0H0I0J0K0L0M0N0O0P0Q0R0") != log.end());
}

TEST_CASE("Annin6: stream() as blocking RJ segments ends at the plan") {
  Rig rig = connected_rig(annin(20.0), slow_ok());
  const JointLimits limits = ar4_joint_limits(Ar4Model::kMk3);
  const Eigen::VectorXd q1 = deg(-20, 10, 10, 0, 30, 15);
  auto traj = make_point_to_point(Eigen::VectorXd::Zero(6), q1, limits, 1.0);
  auto r = rig.arm->stream(traj, limits, {});
  REQUIRE_MESSAGE(r, (r ? "" : r.error().message));
  CHECK(r->cycles == static_cast<int>(std::ceil(traj.duration() / 0.25 - 1e-9)));
  CHECK((rig.emu->joint_positions() - q1).cwiseAbs().maxCoeff() < 0.01 * kDeg);
  CHECK(r->final_error_rad < 0.01 * kDeg);
}

TEST_CASE("Annin6: limit-violating trajectory refused before any byte, firmware EL reply") {
  Rig rig = connected_rig(annin(20.0), slow_ok());
  const JointLimits limits = ar4_joint_limits(Ar4Model::kMk3);
  JointLimits loose = limits;
  loose.lower[2] = -2.0;
  const auto rx = rig.emu->received_bytes();
  auto traj = make_point_to_point(Eigen::VectorXd::Zero(6), deg(0, 0, -100, 0, 0, 0), loose, 1.0);
  auto r = rig.arm->stream(traj, limits, {});
  REQUIRE_FALSE(r);
  CHECK(r.error().code == DriverErrorCode::kTrajectoryRejected);
  CHECK(r.error().message.find("J3") != std::string::npos);
  CHECK(rig.emu->received_bytes() == rx);
  // The firmware's own check answers EL with one flag per axis.
  rig.arm->disconnect();
  SerialTransport t;
  REQUIRE(t.open(rig.emu->device_path(), {}));
  REQUIRE(t.write("RJA0B0C-100D0E0F0J70J80J90Sp25Ac10Dc10Rm80WNLm000000\n"));
  auto el = t.read_line(500ms);
  REQUIRE(el);
  CHECK(*el == "EL001000000");
}

TEST_CASE("Annin6: E-stop during a move -> EB flag -> kEstop") {
  Rig rig = connected_rig(annin(5.0), slow_ok());
  rig.emu->inject(Fault{Fault::Kind::kEstop, rig.emu->received_lines() + 1, 0, 1});
  auto m = rig.arm->move_joints(deg(40, 0, 0, 0, 0, 0), 1.0);
  REQUIRE_FALSE(m);
  CHECK(m.error().code == DriverErrorCode::kEstop);
  CHECK(m.error().message.find("EB") != std::string::npos);
  CHECK(std::abs(rig.emu->joint_positions()[0]) < 1e-9);  // latched before the move began
  rig.emu->release_estop();
  CHECK(rig.arm->reset_estop());
}

TEST_CASE("Annin6: a stalled joint -> EC collision flag -> kCollision naming the joint") {
  Rig rig = connected_rig(annin(20.0), slow_ok());
  rig.emu->inject(parse_fault("stall:2@" + std::to_string(rig.emu->received_lines() + 1)));
  auto m = rig.arm->move_joints(deg(0, 20, 0, 0, 0, 0), 1.0);
  REQUIRE_FALSE(m);
  CHECK(m.error().code == DriverErrorCode::kCollision);
  CHECK(m.error().message.find("J2") != std::string::npos);
  CHECK(m.error().message.find("EC010000") != std::string::npos);
}

TEST_CASE("Annin6: garbled and missing replies are specific errors") {
  ConnectOptions co = slow_ok();
  co.reply_timeout = 100ms;
  Rig rig = connected_rig(annin(20.0), co);
  rig.emu->inject(parse_fault("garble@" + std::to_string(rig.emu->received_lines() + 1)));
  auto a = rig.arm->read_state();
  REQUIRE_FALSE(a);
  CHECK(a.error().code == DriverErrorCode::kGarbled);
  rig.emu->inject(parse_fault("drop@" + std::to_string(rig.emu->received_lines() + 1)));
  auto b = rig.arm->read_state();
  REQUIRE_FALSE(b);
  CHECK(b.error().code == DriverErrorCode::kTimeout);
  CHECK(rig.arm->read_state());
}
