// Joint mapping, parameter tables, fault parsing, point-to-point trajectories.
#include <doctest/doctest.h>

#include <chrono>
#include <stdexcept>
#include <utility>

#include "chessarm/arm/driver/serial_transport.hpp"
#include "chessarm/arm/kinematics.hpp"
#include "chessarm/arm/robot_model.hpp"
#include "driver_test_util.hpp"

using namespace chessarm;
using namespace chessarm::arm;
using namespace chessarm::arm::driver;
using namespace chessarm::arm::driver::test;

TEST_CASE("Ar4Params: REST_MOTOR_STEPS correspond to joint ~0 (ar4.md §1.5)") {
  for (Ar4Model m : {Ar4Model::kMk1, Ar4Model::kMk2, Ar4Model::kMk3}) {
    const Ar4Params& p = ar4_params(m);
    std::array<double, 6> act{};
    for (int i = 0; i < 6; ++i) {
      const auto k = static_cast<std::size_t>(i);
      act[k] = p.rest_motor_steps[k] / p.steps_per_deg[k] * p.enc_dir[k];
    }
    const Eigen::VectorXd q = actuator_deg_to_joint(m, act);
    // MK1/MK2 J6 rest is -0.6 deg (derived in ar4.md §1.5). RFW gives MK2 the MK1 rest steps
    // (7049 for J4) although MK2's J4 has 49.78 steps/deg: 7049 / 49.78 - 165 = -23.39 deg, a
    // firmware quirk the emulator keeps. Everything else is within 0.03 deg of 0.
    for (int i = 0; i < 6; ++i) {
      double expected = 0.0, tol = 0.03;
      if (i == 5 && m != Ar4Model::kMk3) expected = -0.6, tol = 0.1;
      if (i == 3 && m == Ar4Model::kMk2) expected = 7049 / 49.77777777 - 165;
      CHECK(std::abs(q[i] / kDeg - expected) < tol);
    }
  }
}

TEST_CASE("Ar4Params: mapping round-trips and mirrors J1") {
  const Eigen::VectorXd q = deg(30, -10, 20, -40, 50, -60);
  const auto act = joint_to_actuator_deg(Ar4Model::kMk2, q);
  CHECK(act[0] == doctest::Approx(-30 - 170));
  CHECK(act[3] == doctest::Approx(-40 + 165));
  CHECK((actuator_deg_to_joint(Ar4Model::kMk2, act) - q).cwiseAbs().maxCoeff() < 1e-12);
  const auto v = joint_vel_to_actuator_deg_s(Ar4Model::kMk3, q);
  CHECK(v[0] == doctest::Approx(-30));
  CHECK(v[1] == doctest::Approx(-10));
}

TEST_CASE("Ar4Params: limits table (ar4.md §1.3, §1.4)") {
  const JointLimits l1 = ar4_joint_limits(Ar4Model::kMk1), l3 = ar4_joint_limits(Ar4Model::kMk3);
  CHECK(l1.upper[3] / kDeg == doctest::Approx(165));
  CHECK(l3.upper[3] / kDeg == doctest::Approx(180));
  CHECK(l3.lower[1] / kDeg == doctest::Approx(-42));
  CHECK(l3.upper[2] / kDeg == doctest::Approx(52));
  CHECK(l3.velocity[0] / kDeg == doctest::Approx(60));
  CHECK(l3.acceleration[5] / kDeg == doctest::Approx(30));
  CHECK_THROWS_WITH_AS(parse_ar4_model("mk7"), "arm.model = 'mk7': must be one of mk1, mk2, mk3",
                       std::invalid_argument);
  CHECK(parse_protocol("annin-6") == Protocol::kAnnin6);
  CHECK_THROWS_AS(parse_protocol("grbl"), std::invalid_argument);
}

TEST_CASE("Fault: parse and print") {
  const Fault f = parse_fault("delay:300@12");
  CHECK(f.kind == Fault::Kind::kDelay);
  CHECK(f.delay_ms == 300);
  CHECK(f.after_command == 12);
  CHECK(to_string(f) == "delay:300@12");
  CHECK(parse_fault("stall:6").joint == 6);
  CHECK(parse_fault("estop").after_command == 0);
  CHECK_THROWS_WITH_AS(parse_fault("stall:9@3"),
                       "fault 'stall:9@3': argument '9' must be an integer in [1, 6]",
                       std::invalid_argument);
  CHECK_THROWS_AS(parse_fault("explode"), std::invalid_argument);
  CHECK_THROWS_AS(parse_fault("drop@x"), std::invalid_argument);
}

TEST_CASE("make_point_to_point: synchronized, within limits, exact end points") {
  const JointLimits l = ar4_joint_limits(Ar4Model::kMk3);
  const Eigen::VectorXd q0 = deg(0, 10, 0, 0, 0, 0), q1 = deg(90, -20, 30, 100, 5, -150);
  for (double f : {1.0, 0.5, 0.1}) {
    const JointTrajectory t = make_point_to_point(q0, q1, l, f, 0.01);
    REQUIRE(check_limits(t, l));
    CHECK((t.points.front().q - q0).norm() == 0.0);
    CHECK((t.points.back().q - q1).norm() == 0.0);
    CHECK(t.points.back().qd.norm() == 0.0);
    // The slowest joint (J6, 150 deg) needs the full speed/accel fraction: triangle or trapezoid.
    const double v = f * 60, a = f * 30, d = 150;
    const double T = d > v * v / a ? d / v + v / a : 2 * std::sqrt(d / a);
    CHECK(t.duration() == doctest::Approx(T).epsilon(1e-9));
  }
  CHECK_THROWS_AS(make_point_to_point(q0, q1, l, 1.5), std::invalid_argument);
  CHECK(make_point_to_point(q0, q0, l, 1.0).points.size() == 1);
}

TEST_CASE("Ar4Params: the driver's limit table equals RobotModel::ar4(variant).limits()") {
  const std::pair<Ar4Model, Ar4Variant> pairs[] = {{Ar4Model::kMk1, Ar4Variant::kMk1},
                                                   {Ar4Model::kMk2, Ar4Variant::kMk2},
                                                   {Ar4Model::kMk3, Ar4Variant::kMk3}};
  for (const auto& [m, v] : pairs) {
    const JointLimits a = ar4_joint_limits(m);
    const JointLimits b = RobotModel::ar4(v).limits();
    CHECK((a.lower - b.lower).cwiseAbs().maxCoeff() < 1e-9);
    CHECK((a.upper - b.upper).cwiseAbs().maxCoeff() < 1e-9);
    CHECK((a.velocity - b.velocity).cwiseAbs().maxCoeff() < 1e-9);
    CHECK((a.acceleration - b.acceleration).cwiseAbs().maxCoeff() < 1e-9);
  }
}

TEST_CASE("Annin emulator: position string XYZ equals the RobotModel's flange FK") {
  // Two independent implementations: the emulator's DH chain (ar4.md §1.1) and arm-kin's
  // product-of-exponentials model.
  const RobotModel model = RobotModel::ar4(Ar4Variant::kMk3);
  EmulatorOptions eo;
  eo.protocol = Protocol::kAnnin6;
  eo.with_gripper = false;
  eo.initial_q = deg(20, 10, -30, 40, 60, -50);
  FirmwareEmulator emu(eo);
  auto arm = make_arm_driver(Protocol::kAnnin6);
  REQUIRE(arm->connect(emu.device_path(), {}));
  SerialTransport t;
  arm->disconnect();
  REQUIRE(t.open(emu.device_path(), {}));
  REQUIRE(t.write("RP\n"));
  auto line = t.read_line(std::chrono::milliseconds(500));
  REQUIRE(line);
  const auto g = line->find('G'), h = line->find('H'), i = line->find('I'), j = line->find('J');
  REQUIRE((g != std::string::npos && h != std::string::npos && i != std::string::npos && j != std::string::npos));
  const Eigen::Vector3d p_mm(std::stod(line->substr(g + 1, h - g - 1)),
                             std::stod(line->substr(h + 1, i - h - 1)),
                             std::stod(line->substr(i + 1, j - i - 1)));
  // FK of the joints the string reports (quantized to motor steps, 3 decimals).
  Eigen::VectorXd q_rep(6);
  for (int k = 0; k < 6; ++k) {
    const auto a = line->find(static_cast<char>('A' + k));
    const auto b = line->find(static_cast<char>('A' + k + 1));
    q_rep[k] = std::stod(line->substr(a + 1, b - a - 1)) * kDeg;
  }
  CHECK((q_rep - *eo.initial_q).cwiseAbs().maxCoeff() < 0.01 * kDeg);
  const Eigen::Vector3d p_fk = fk(model, q_rep).translation() * 1000.0;
  CHECK((p_mm - p_fk).norm() < 0.005);
}
