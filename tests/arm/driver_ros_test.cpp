// ROS firmware 2.1.0 protocol: the real driver against the emulator over a real pty.
#include <doctest/doctest.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <thread>

#include "chessarm/arm/driver/serial_transport.hpp"
#include "driver_test_util.hpp"

using namespace chessarm;
using namespace chessarm::arm;
using namespace chessarm::arm::driver;
using namespace chessarm::arm::driver::test;
using namespace std::chrono_literals;

namespace {

EmulatorOptions ros(double scale = 4.0, Ar4Model model = Ar4Model::kMk3) {
  return emulator_options(Protocol::kRos21, scale, model);
}

/// The emulator at power-on, fast (x300) for the calibration routines: the encoders read 0
/// wherever the arm is, and the arm is off zero.
EmulatorOptions power_on(Ar4Model model) {
  EmulatorOptions o = ros(300.0, model);
  o.start_calibrated = false;
  o.initial_q = deg(12, 5, -7, 20, 15, -30);
  return o;
}

/// A connected rig whose blocking routines (JC, PK) may take 20 s of simulated time.
Rig blocking_rig(const EmulatorOptions& eo) {
  ConnectOptions co;
  co.blocking_timeout = 20s;
  return connected_rig(eo, co);
}

// Raw access to the emulator, as a host that speaks the wire protocol by hand.
std::string ask(SerialTransport& t, const std::string& line) {
  REQUIRE(t.write(line));
  auto r = t.read_line(500ms);
  REQUIRE_MESSAGE(r, (r ? "" : r.error().message));
  return *r;
}

// "JPA<d>B<d>...F<d>" with exactly six decimals per value (Arduino String(x, 6)).
std::array<double, 6> parse_jp(const std::string& jp) {
  std::array<double, 6> v{};
  REQUIRE(jp.rfind("JP", 0) == 0);
  // (sscanf's %lf would read "180.000000E105" as an exponent: split on the letters.)
  for (int i = 0; i < 6; ++i) {
    const auto a = jp.find(static_cast<char>('A' + i), 2);
    REQUIRE(a != std::string::npos);
    const auto b = i == 5 ? jp.size() : jp.find(static_cast<char>('A' + i + 1), a);
    REQUIRE(b != std::string::npos);
    v[static_cast<std::size_t>(i)] = std::stod(jp.substr(a + 1, b - a - 1));
  }
  std::size_t dot = 0;
  int decimals_ok = 0;
  while ((dot = jp.find('.', dot + 1)) != std::string::npos) {
    std::size_t k = dot + 1;
    while (k < jp.size() && std::isdigit(static_cast<unsigned char>(jp[k]))) ++k;
    decimals_ok += (k - dot - 1) == 6;
  }
  CHECK(decimals_ok == 6);
  return v;
}

}  // namespace

TEST_CASE("Ros21: handshake reports version and model") {
  for (Ar4Model m : {Ar4Model::kMk1, Ar4Model::kMk2, Ar4Model::kMk3}) {
    Rig rig = connected_rig(ros(1.0, m));
    CHECK(rig.arm->firmware().version == "2.1.0");
    CHECK(rig.arm->firmware().model == to_string(m));
    CHECK(rig.emu->received_log().front() == std::string("STA2.1.0B") + to_string(m));
  }
}

TEST_CASE("Ros21: exact wire formats of ST, JP, MT/MV (ES), RE, unknown headers") {
  FirmwareEmulator emu(ros(1.0));
  SerialTransport t;
  REQUIRE(t.open(emu.device_path(), {}));
  CHECK(ask(t, "STA2.1.0Bmk3\n") == "STA1B2.1.0C1Dmk3");
  // Home pose of MK3 in actuator degrees: offsets {170,-42,-89,-180,-105,-180}, J1 mirrored.
  const auto home = parse_jp(ask(t, "JP\n"));
  const double home_act[] = {-170, 42, 89, 180, 105, 180};
  for (int i = 0; i < 6; ++i) CHECK(std::abs(home[static_cast<std::size_t>(i)] - home_act[i]) < 0.02);
  CHECK(ask(t, "JV\n") == "JVA0.000000B0.000000C0.000000D0.000000E0.000000F0.000000");
  CHECK(ask(t, "MTA-170.000000B42.000000C89.000000D180.000000E105.000000F180.000000\n") == "ES0");
  CHECK(ask(t, "RE\n") == "ES0");
  // Above 60 deg/s the firmware clips and says so on a DB line, then answers ES.
  CHECK(ask(t, "MVA90.000000B0C0D0E0F0\n") == "DB: joint A speed 90.000000 > 60.000000, clipping.");
  CHECK(ask(t, "") == "ES0");
  CHECK(ask(t, "MVA0B0C0D0E0F0\n") == "ES0");
  // A missing joint letter and the > 380 deg check.
  CHECK(ask(t, "MTA1B2C3\n") == "ER: panic, missing joint D");
  CHECK(ask(t, "") == "ES0");
  CHECK(ask(t, "MTA400B42C89D180E105F180\n") == "ER: panic, joint A value 400.000000 out of range");
  CHECK(ask(t, "") == "ES0");
  // Unknown headers get no reply at all.
  REQUIRE(t.write("XX\n"));
  auto r = t.read_line(100ms);
  REQUIRE_FALSE(r);
  CHECK(r.error().code == DriverErrorCode::kTimeout);
}

TEST_CASE("Ros21: joint convention: Annin radians <-> actuator degrees on the wire") {
  EmulatorOptions eo = ros(1.0);
  eo.initial_q = deg(30, 10, -20, 40, 50, 60);
  FirmwareEmulator emu(eo);
  SerialTransport t;
  REQUIRE(t.open(emu.device_path(), {}));
  CHECK(ask(t, "STA2.1.0Bmk3\n") == "STA1B2.1.0C1Dmk3");
  // ROS J1 = -Annin J1; actuator = ROS joint - offset (ar4.md §3.1, §1.2). Quantized to steps.
  const auto act = parse_jp(ask(t, "JP\n"));
  const double expected[] = {-200, 52, 69, 220, 155, 240};
  for (int i = 0; i < 6; ++i) CHECK(std::abs(act[static_cast<std::size_t>(i)] - expected[i]) < 0.02);
  t.close();
  auto arm = make_arm_driver(Protocol::kRos21);
  REQUIRE(arm->connect(emu.device_path(), {}));
  auto st = arm->read_state();
  REQUIRE(st);
  CHECK((st->q - *eo.initial_q).cwiseAbs().maxCoeff() < 0.03 * kDeg);
}

TEST_CASE("Ros21: a wrong model puts the firmware in its error state, repeating ER every 1000 ms") {
  FirmwareEmulator emu(ros(10.0));
  SerialTransport t;
  REQUIRE(t.open(emu.device_path(), {}));
  CHECK(ask(t, "STA2.1.0Bmk9\n") == "STA1B2.1.0C0D");
  CHECK(emu.in_error_state());
  const auto t0 = std::chrono::steady_clock::now();
  CHECK(ask(t, "JP\n") == "ER: Unrecoverable error state entered. Please reset.");
  CHECK(ask(t, "") == "ER: Unrecoverable error state entered. Please reset.");
  // 1000 ms of firmware time at 10x = ~100 ms wall between the lines.
  CHECK(std::chrono::steady_clock::now() - t0 >= 60ms);
  t.close();
  // The driver names the state.
  auto arm = make_arm_driver(Protocol::kRos21);
  auto s = arm->connect(emu.device_path(), {});
  REQUIRE_FALSE(s);
  CHECK(s.error().code == DriverErrorCode::kFirmwareError);
  CHECK(s.error().message.find("Unrecoverable error state") != std::string::npos);
}

TEST_CASE("Ros21: any command before ST is an error state, a version mismatch is refused") {
  {
    FirmwareEmulator emu(ros(10.0));
    SerialTransport t;
    REQUIRE(t.open(emu.device_path(), {}));
    REQUIRE(t.write("JP\n"));
    auto r = t.read_line(500ms);
    REQUIRE(r);
    CHECK(*r == "ER: Unrecoverable error state entered. Please reset.");
    emu.reset();
    t.flush_input();
    CHECK_FALSE(emu.in_error_state());
    CHECK(ask(t, "STA2.1.0Bmk3\n") == "STA1B2.1.0C1Dmk3");
  }
  {
    FirmwareEmulator emu(ros(10.0));
    SerialTransport t;
    REQUIRE(t.open(emu.device_path(), {}));
    CHECK(ask(t, "STA2.0.0Bmk3\n") == "STA0B2.1.0C1Dmk3");
    CHECK(emu.in_error_state());
  }
  {
    // The real firmware keeps the \r of a \r\n terminator in the model name.
    FirmwareEmulator emu(ros(10.0));
    SerialTransport t;
    REQUIRE(t.open(emu.device_path(), {}));
    CHECK(ask(t, "STA2.1.0Bmk3\r\n") == "STA1B2.1.0C0D");
  }
}

TEST_CASE("Ros21: a silent device gives a clear timeout, not a hang") {
  FirmwareEmulator emu(ros(1.0));
  emu.inject(Fault{Fault::Kind::kDelay, 0, 5000, 1});
  auto arm = make_arm_driver(Protocol::kRos21);
  ConnectOptions co;
  co.reply_timeout = 50ms;
  const auto t0 = std::chrono::steady_clock::now();
  auto s = arm->connect(emu.device_path(), co);
  REQUIRE_FALSE(s);
  CHECK(s.error().code == DriverErrorCode::kTimeout);
  CHECK(s.error().message.find("does not answer the ST handshake") != std::string::npos);
  CHECK(std::chrono::steady_clock::now() - t0 < 2s);
}

TEST_CASE("Ros21: streamed trajectory ends at the plan, >= 100 Hz, one write per cycle") {
  // Real time (time scale 1): velocity streaming is sensitive to a starved host loop, and the
  // test machine is shared.
  Rig rig = connected_rig(ros(1.0));
  const JointLimits limits = ar4_joint_limits(Ar4Model::kMk3);
  const Eigen::VectorXd q1 = deg(10, -5, 8, 15, -10, 20);
  // 0.8 of the limits leaves the feedback some acceleration beyond the plan's (docs/arm_driver.md).
  const JointTrajectory traj = make_point_to_point(Eigen::VectorXd::Zero(6), q1, limits, 0.8);
  REQUIRE(check_limits(traj, limits));
  int cycles = 0;
  StreamOptions so;
  so.on_cycle = [&](const StreamCycle&) { ++cycles; };
  auto r = rig.arm->stream(traj, limits, so);
  REQUIRE_MESSAGE(r, (r ? "" : r.error().message));
  CHECK(r->final_error_rad < so.goal_tolerance_rad);
  CHECK((rig.emu->joint_positions() - q1).cwiseAbs().maxCoeff() < so.goal_tolerance_rad);
  CHECK(r->max_tracking_error_rad < 2.0 * kDeg);
  CHECK(cycles == r->cycles);
  // Set-points at >= 100 Hz of trajectory time (the wall rate is time_scale times higher).
  CHECK(r->cycles >= static_cast<int>(traj.duration() * 100 * 0.9));
  // Every cycle = MV (or MT while settling) + JP.
  const auto log = rig.emu->received_log();
  int mv = 0, jp = 0;
  for (const auto& l : log) {
    mv += l.rfind("MV", 0) == 0 || l.rfind("MT", 0) == 0;
    jp += l == "JP";
  }
  CHECK(mv == r->cycles);
  CHECK(jp == r->cycles + 1);  // + the start check
}

TEST_CASE("Ros21: a firmware ramping at 4x JOINT_MAX_ACCEL follows a trajectory at 4x the acceleration limits, the normal one falls behind") {
  JointLimits fast = ar4_joint_limits(Ar4Model::kMk3);
  fast.acceleration *= 4.0;
  const JointTrajectory traj =
      make_point_to_point(Eigen::VectorXd::Zero(6), deg(20, -10, 15, 0, 0, 0), fast, 0.8);
  auto run = [&](double scale) {
    Status<DriverError> s;
    Rig rig = make_rig(ros(2.0), &s);
    REQUIRE(s);
    rig.emu->set_accel_scale(scale);
    StreamOptions so;
    so.firmware_accel_scale = scale;
    return rig.arm->stream(traj, fast, so);
  };
  const auto flung = run(4.0);
  REQUIRE_MESSAGE(flung, (flung ? std::string() : flung.error().message));
  CHECK(flung->max_tracking_error_rad < 1.5 * kDeg);
  // At 30 deg/s^2 the firmware lags the 120 deg/s^2 ramps beyond the 3 deg tolerance.
  const auto normal = run(1.0);
  REQUIRE_FALSE(normal);
  CHECK(normal.error().code == DriverErrorCode::kTrackingError);
  CHECK_THROWS_AS(make_rig(ros(2.0)).emu->set_accel_scale(0.0), std::invalid_argument);
}

TEST_CASE("Ros21: limit-violating trajectories are refused before any byte is sent") {
  Rig rig = connected_rig(ros(4.0));
  const JointLimits limits = ar4_joint_limits(Ar4Model::kMk3);
  JointLimits loose = limits;
  loose.upper[1] = 2.0;
  loose.velocity *= 3;
  const std::uint64_t rx = rig.emu->received_bytes(), tx = rig.arm->bytes_written();
  SUBCASE("position") {
    auto traj = make_point_to_point(Eigen::VectorXd::Zero(6), deg(0, 95, 0, 0, 0, 0), loose, 0.3);
    auto r = rig.arm->stream(traj, limits);
    REQUIRE_FALSE(r);
    CHECK(r.error().code == DriverErrorCode::kTrajectoryRejected);
    CHECK(r.error().message.find("J2") != std::string::npos);
  }
  SUBCASE("velocity") {
    // 150 deg at 30 deg/s^2 peaks at 67 deg/s > 60 deg/s (accelerations stay legal).
    JointLimits fast = limits;
    fast.velocity *= 3;
    auto traj = make_point_to_point(Eigen::VectorXd::Zero(6), deg(150, 0, 0, 0, 0, 0), fast, 1.0);
    auto r = rig.arm->stream(traj, limits);
    REQUIRE_FALSE(r);
    CHECK(r.error().code == DriverErrorCode::kTrajectoryRejected);
    CHECK(r.error().message.find("velocity") != std::string::npos);
  }
  SUBCASE("goal of move_joints") {
    auto r = rig.arm->move_joints(deg(175, 0, 0, 0, 0, 0), 0.5);
    REQUIRE_FALSE(r);
    CHECK(r.error().code == DriverErrorCode::kTrajectoryRejected);
    CHECK(r.error().message.find("J1") != std::string::npos);
  }
  std::this_thread::sleep_for(20ms);
  CHECK(rig.emu->received_bytes() == rx);
  CHECK(rig.arm->bytes_written() == tx);
}

TEST_CASE("Ros21: a trajectory that does not start where the arm is gets refused") {
  Rig rig = connected_rig(ros(4.0));
  const JointLimits limits = ar4_joint_limits(Ar4Model::kMk3);
  auto traj = make_point_to_point(deg(10, 0, 0, 0, 0, 0), deg(20, 0, 0, 0, 0, 0), limits, 1.0);
  auto r = rig.arm->stream(traj, limits);
  REQUIRE_FALSE(r);
  CHECK(r.error().code == DriverErrorCode::kTrackingError);
  CHECK(r.error().message.find("not at the trajectory's start: J1") != std::string::npos);
  CHECK((rig.emu->joint_positions()).cwiseAbs().maxCoeff() < 1e-9);
}

TEST_CASE("Ros21: calibration JC from power-on references the encoders") {
  const EmulatorOptions eo = power_on(Ar4Model::kMk3);
  Rig rig = blocking_rig(eo);
  auto before = rig.arm->read_state();
  REQUIRE(before);
  CHECK((before->q - rig.emu->joint_positions()).cwiseAbs().maxCoeff() > 1.0 * kDeg);
  auto c = rig.arm->calibrate();
  REQUIRE_MESSAGE(c, (c ? "" : c.error().message));
  // Back at REST_MOTOR_STEPS (~ joint 0) and the reading now matches the truth.
  auto after = rig.arm->read_state();
  REQUIRE(after);
  CHECK((after->q - rig.emu->joint_positions()).cwiseAbs().maxCoeff() < 0.05 * kDeg);
  CHECK(after->q.cwiseAbs().maxCoeff() < 0.1 * kDeg);
  const auto log = rig.emu->received_log();
  CHECK(std::find(log.begin(), log.end(), "JC1012345") != log.end());
}

TEST_CASE("Ros21: JM calibrates only the masked joints, JM/JC argument errors are ER lines") {
  const EmulatorOptions eo = power_on(Ar4Model::kMk2);
  Rig rig = blocking_rig(eo);
  REQUIRE(rig.arm->calibrate_joints({false, true, false, false, false, false}));
  auto st = rig.arm->read_state();
  REQUIRE(st);
  const Eigen::VectorXd truth = rig.emu->joint_positions();
  CHECK(std::abs(st->q[1] - truth[1]) < 0.05 * kDeg);
  CHECK(std::abs(st->q[0] - truth[0]) > 1.0 * kDeg);  // J1 still unreferenced
  CHECK(std::abs(truth[0] - 12 * kDeg) < 1e-9);       // and did not move
  SerialTransport t;
  rig.arm->disconnect();
  REQUIRE(t.open(rig.emu->device_path(), {}));
  CHECK(ask(t, "JM012000\n") == "ER: Mask must contain only 0 or 1.");
  CHECK(ask(t, "JM000000\n") == "ER: Mask selects no joints.");
  CHECK(ask(t, "JC012\n") == "ER: Invalid sequence length.");
  CHECK(ask(t, "JC9012345\n") == "ER: Invalid calibration sequence.");
}

TEST_CASE("Ros21: a joint that never reaches its switch fails calibration with the firmware's ER") {
  EmulatorOptions eo = ros(300.0);
  eo.faults.push_back(parse_fault("stall:3@2"));
  Rig rig = blocking_rig(eo);
  auto c = rig.arm->calibrate();
  REQUIRE_FALSE(c);
  CHECK(c.error().code == DriverErrorCode::kCalibrationFailed);
  CHECK(c.error().message.find("ER: Failed to move to limit switches.") != std::string::npos);
}

TEST_CASE("Ros21: park (PK) then home then reconnect" * doctest::test_suite("slow")) {
  Rig rig = blocking_rig(ros(2.0));
  REQUIRE(rig.arm->park());
  CHECK((rig.emu->joint_positions() - deg(0, 0, -90, 0, 0, 0)).cwiseAbs().maxCoeff() < 0.05 * kDeg);
  rig.arm->disconnect();
  REQUIRE(rig.arm->reconnect());
  auto h = rig.arm->home();
  REQUIRE_MESSAGE(h, (h ? "" : h.error().message));
  CHECK(rig.emu->joint_positions().cwiseAbs().maxCoeff() < 0.2 * kDeg);
}

TEST_CASE("Ros21: E-stop latch: ES1 while pressed, RE refused until released") {
  Rig rig = connected_rig(ros(4.0));
  rig.emu->press_estop();
  auto r = rig.arm->reset_estop();
  REQUIRE_FALSE(r);
  CHECK(r.error().code == DriverErrorCode::kEstop);
  CHECK(r.error().message.find("release") != std::string::npos);
  rig.emu->release_estop();
  CHECK(rig.emu->estop_latched());  // the latch survives the release
  CHECK(rig.arm->reset_estop());
  CHECK_FALSE(rig.emu->estop_latched());
}

// ---------------------------------------------------------------------------------------------
// Faults while streaming: stop (zero-velocity MV) in the same cycle, with a specific error.

namespace {

struct FaultRun {
  DriverError error;
  std::vector<std::string> log;
  std::uint64_t trigger;
};

FaultRun stream_with_fault(const std::string& fault_text, StreamOptions so = {}) {
  Fault f = parse_fault(fault_text);
  Rig rig = connected_rig(ros(4.0));
  // Lines so far: ST; the stream adds JP (start check), then MV+JP per cycle. Trigger on the
  // MV of cycle `n`.
  const std::uint64_t base = rig.emu->received_lines();
  f.after_command += base;
  rig.emu->inject(f);
  const JointLimits limits = ar4_joint_limits(Ar4Model::kMk3);
  auto traj = make_point_to_point(Eigen::VectorXd::Zero(6), deg(30, 0, 0, 0, 0, 30), limits, 0.8);
  if (so.reply_timeout.count() == 0) so.reply_timeout = 100ms;
  const auto t0 = std::chrono::steady_clock::now();
  auto r = rig.arm->stream(traj, limits, so);
  CHECK(std::chrono::steady_clock::now() - t0 < 3s);
  REQUIRE(!r);
  std::this_thread::sleep_for(20ms);
  return {r.error(), rig.emu->received_log(), f.after_command};
}

}  // namespace

TEST_CASE("Ros21 faults: E-stop press -> kEstop, stopped in the same cycle") {
  auto run = stream_with_fault("estop@20");  // base + 20 = the MV of cycle 10
  CHECK(run.error.code == DriverErrorCode::kEstop);
  CHECK(run.error.message.find("ES1") != std::string::npos);
  CHECK(run.error.message.find("arm stopped") != std::string::npos);
  REQUIRE(run.log.size() >= run.trigger + 2);
  CHECK(run.log[run.trigger - 1].rfind("MV", 0) == 0);
  CHECK(run.log[run.trigger] == "JP");
  CHECK(run.log[run.trigger + 1] == kZeroMv);
  CHECK(run.log.size() == run.trigger + 2);
}

TEST_CASE("Ros21 faults: a dropped, garbled or late reply -> its error, stopped in the same cycle") {
  struct Row {
    const char* fault;
    DriverErrorCode code;
    const char* message;  // a part of the error message
  };
  for (const Row& row : {Row{"drop@20", DriverErrorCode::kUnexpectedReply, "expected a ES reply"},
                         Row{"garble@20", DriverErrorCode::kGarbled, "\\x"},
                         Row{"delay:400@20", DriverErrorCode::kTimeout, "within 100 ms"}}) {
    CAPTURE(row.fault);
    auto run = stream_with_fault(row.fault);
    CHECK(run.error.code == row.code);
    CHECK(run.error.message.find(row.message) != std::string::npos);
    // The zero-velocity MV is the very next line, also after a timeout.
    REQUIRE(run.log.size() == run.trigger + 2);
    CHECK(run.log[run.trigger + 1] == kZeroMv);
  }
}

TEST_CASE("Ros21 faults: disconnect mid-motion -> kDisconnected, no hang") {
  auto run = stream_with_fault("disconnect@20");
  CHECK(run.error.code == DriverErrorCode::kDisconnected);
  CHECK(run.log.size() == run.trigger);
}

TEST_CASE("Ros21 faults: a stalled joint -> kTrackingError naming it, stopped at once") {
  std::vector<StreamCycle> cycles;
  StreamOptions so;
  so.tracking_tolerance_rad = 2.0 * kDeg;
  so.on_cycle = [&](const StreamCycle& c) { cycles.push_back(c); };
  auto run = stream_with_fault("stall:6@11", so);
  CHECK(run.error.code == DriverErrorCode::kTrackingError);
  CHECK(run.error.message.find("J6 is") != std::string::npos);
  REQUIRE(cycles.size() >= 2);
  // The cycle before the last one was still inside the tolerance: stopped within one cycle.
  const auto& prev = cycles[cycles.size() - 2];
  CHECK((prev.q_plan - prev.q_measured).cwiseAbs().maxCoeff() <= so.tracking_tolerance_rad);
  CHECK(run.log.back() == kZeroMv);
  CHECK(run.log[run.log.size() - 2] == "JP");
  CHECK(run.log[run.log.size() - 3].rfind("MV", 0) == 0);
}
