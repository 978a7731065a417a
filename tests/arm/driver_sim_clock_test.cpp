// Simulation clock (docs/arm_driver.md "Simulation clock"): host stalls cost time, not
// accuracy. Real stalls: the streamer's own thread sleeps in its per-cycle callback; the
// emulator's serving thread sleeps through its test hook. Real driver, real pty, real emulator.
#include <doctest/doctest.h>

#include <algorithm>
#include <chrono>
#include <optional>
#include <thread>
#include <vector>

#include "chessarm/arm/driver/serial_transport.hpp"
#include "driver/emulator_test_access.hpp"
#include "driver_test_util.hpp"

using namespace chessarm;
using namespace chessarm::arm;
using namespace chessarm::arm::driver;
using namespace chessarm::arm::driver::test;
using namespace std::chrono_literals;

namespace {

using Clock = std::chrono::steady_clock;

// An emulator at the soak's speed (3) and a connected ROS driver; with `sim_clock` the pair
// runs on the simulated world's clock, as `chessarm play` does in simulation.
// `lockstep_s` = 0 leaves only the per-wake-up step bound (to test that bound alone).
Rig sim_rig(EmulatorOptions eo, bool sim_clock) {
  eo.simulation_clock = sim_clock;
  return connected_rig(eo);
}

Rig sim_rig(bool sim_clock, double lockstep_s = EmulatorOptions{}.lockstep_s) {
  EmulatorOptions eo = emulator_options(Protocol::kRos21, 3.0);
  eo.lockstep_s = lockstep_s;
  return sim_rig(eo, sim_clock);
}

// The 50 deg J1 move at 0.85 of the limits (as the play loop plans): triangular, accelerating
// for 1.4 s. A stall at t = 0.5 s leaves the firmware on a set-point of ~13 deg/s while the
// plan speeds up.
JointTrajectory test_move() {
  return make_point_to_point(Eigen::VectorXd::Zero(6), deg(50, 10, -10, 20, 15, -20),
                             ar4_joint_limits(Ar4Model::kMk3), 0.85);
}

enum class Stall { kStreamer, kEmulator };

struct Run {
  Expected<StreamReport, DriverError> result = StreamReport{};
  double stall_wall_s = 0.0;        // measured length of the stall [s, wall]
  double world_during_stall = 0.0;  // simulated time that passed meanwhile [s]
  double max_error_rad = 0.0;       // over every cycle, from the cycle log
  bool stalled = false;             // the stream reached t = 0.5 s and the stall was made
  bool measured = false;            // emulator stall: a cycle after it ran (world_during_stall)
};

// Streams test_move() and stalls one side once, at the first cycle with t >= 0.5 s.
Run stream_with_stall(Rig& rig, Stall kind, int stall_ms) {
  Run run;
  std::vector<StreamCycle> cycles;
  std::size_t at = 0;
  double sim0 = 0.0;
  StreamOptions so;  // default tracking tolerance (3 deg): stricter than the play loop's
  so.reply_timeout = 2000ms;
  so.on_cycle = [&](const StreamCycle& c) {
    cycles.push_back(c);
    if (at != 0 || c.t < 0.5) return;
    at = cycles.size();  // the cycle after the stall has index `at`
    if (kind == Stall::kStreamer) {
      sim0 = rig.emu->sim_time();
      const auto w0 = Clock::now();
      std::this_thread::sleep_for(std::chrono::milliseconds(stall_ms));  // this thread stalls
      run.stall_wall_s = std::chrono::duration<double>(Clock::now() - w0).count();
      run.world_during_stall = rig.emu->sim_time() - sim0;
    } else {
      // The simulator's thread stalls at its next wake-up: the next exchange waits for it.
      EmulatorTestAccess::stall_serving_thread(*rig.emu, stall_ms);
    }
  };
  run.result = rig.arm->stream(test_move(), ar4_joint_limits(Ar4Model::kMk3), so);
  for (const auto& c : cycles) {
    run.max_error_rad = std::max(run.max_error_rad, (c.q_plan - c.q_measured).cwiseAbs().maxCoeff());
  }
  run.stalled = at > 0;
  if (kind == Stall::kEmulator && at > 0 && at + 1 < cycles.size()) {
    // Cycle `at` read the clock before its exchange found the serving thread asleep; the
    // stall shows in the clock step from cycle `at` to `at + 1`.
    run.stall_wall_s = cycles[at].round_trip_ms / 1000.0;
    run.world_during_stall = cycles[at + 1].t - cycles[at].t;
    run.measured = true;
  }
  return run;
}

}  // namespace

TEST_CASE("SimClock: a 500 ms stall of the streamer thread keeps the arm on the checked path") {
  Rig rig = sim_rig(true);
  const Run run = stream_with_stall(rig, Stall::kStreamer, 500);
  REQUIRE_MESSAGE(run.result, (run.result ? "" : run.result.error().message));
  REQUIRE(run.stalled);
  CHECK(run.stall_wall_s >= 0.5);
  // The arm ran on its last set-point for at most the lockstep horizon (0.03 s simulated),
  // then the world waited: 1.5 s of simulated time would have passed on the wall clock.
  CHECK(run.world_during_stall <= 0.03 + 0.01);
  CHECK(run.max_error_rad < 1.5 * kDeg);
  CHECK(run.result->final_error_rad < 0.2 * kDeg);
  CHECK((rig.emu->joint_positions() - test_move().points.back().q).cwiseAbs().maxCoeff() <
        0.2 * kDeg);
}

TEST_CASE("SimClock: without it the same streamer stall drifts the arm off the path") {
  // Without the simulation clock (as the firmware-sim setup runs) the world runs on the wall
  // clock x 3, so the arm keeps its last set-point for 1.5 s of simulated time; the tracking
  // check stops it.
  Rig rig = sim_rig(false);
  const Run run = stream_with_stall(rig, Stall::kStreamer, 500);
  // (On a loaded host the wall-clock stream may already fail before the stall: the same
  // fragility, without the stall's figures.)
  REQUIRE_FALSE(run.result);
  CHECK(run.result.error().code == DriverErrorCode::kTrackingError);
  CHECK(run.result.error().message.find("arm stopped") != std::string::npos);
  if (run.stalled) CHECK(run.world_during_stall > 1.2);
}

TEST_CASE("SimClock: a 400 ms stall of the emulator thread freezes the world and the plan") {
  // Lockstep off: the per-wake-up step bound alone must keep the world from jumping.
  Rig rig = sim_rig(true, 0.0);
  const Run run = stream_with_stall(rig, Stall::kEmulator, 400);
  REQUIRE(run.stalled);
  REQUIRE_MESSAGE(run.measured, (run.result ? "" : run.result.error().message));
  CHECK(run.stall_wall_s >= 0.2);           // the exchange waited for the stalled thread
  CHECK(run.world_during_stall < 0.05);     // 1.2 s would have passed on the wall clock
  if (!run.result) {
    // Without lockstep a stall of the *streamer* thread lets the world run on; on a loaded
    // host one of > 33 ms wall trips the streamer's 0.1 s clock-jump check somewhere after
    // the emulator stall (seen at load average 12). That is lockstep's job (the first case),
    // not this one's; the stall itself was measured above.
    const std::string& m = run.result.error().message;
    REQUIRE_MESSAGE(m.find("the simulation clock went from") != std::string::npos, m);
    MESSAGE("host-load clock jump after the emulator stall (lockstep off): " << m);
    return;
  }
  CHECK(run.max_error_rad < 1.5 * kDeg);
  CHECK(run.result->final_error_rad < 0.2 * kDeg);
}

TEST_CASE("SimClock: without it an emulator stall teleports the arm along its last command") {
  Rig rig = sim_rig(false);
  const Run run = stream_with_stall(rig, Stall::kEmulator, 400);
  REQUIRE_FALSE(run.result);
  CHECK(run.result.error().code == DriverErrorCode::kTrackingError);
}

TEST_CASE("SimClock: lockstep waits for a silent host, not for one waiting on a reply or unplugged") {
  EmulatorOptions eo = emulator_options(Protocol::kRos21, 1.0);
  eo.simulation_clock = true;
  FirmwareEmulator emu(eo);
  SerialTransport t;
  REQUIRE(t.open(emu.device_path(), {}));
  REQUIRE(t.write("STA2.1.0Bmk3\n"));
  REQUIRE(t.read_line(500ms));
  // J2 at 20 deg/s (J2's actuator sign is +1), then the host says nothing for 400 ms.
  const double q0 = emu.joint_positions()[1];
  REQUIRE(t.write("MVA0B20C0D0E0F0\n"));
  REQUIRE(t.read_line(500ms));
  const double s0 = emu.sim_time();
  std::this_thread::sleep_for(400ms);
  const double silent = emu.sim_time() - s0;
  CHECK(silent <= 0.03 + 1e-9);
  CHECK(silent > 0.02);
  // The world stands still while the host is silent: no further motion.
  const double q_frozen = emu.joint_positions()[1];
  std::this_thread::sleep_for(100ms);
  CHECK(emu.joint_positions()[1] == q_frozen);
  CHECK(q_frozen - q0 > 0.0);
  CHECK(q_frozen - q0 < 0.05 * kDeg);  // 0.03 s of the 30 deg/s^2 ramp: 0.014 deg
  // A host waiting for a delayed reply is not stalled: the arm runs on meanwhile (real board).
  emu.inject(parse_fault("delay:800"));
  const double s1 = emu.sim_time();
  REQUIRE(t.write("JP\n"));
  std::this_thread::sleep_for(600ms);
  // Well past the horizon a locked world could reach (0.03 s plus one step): not locked. Not
  // the whole 0.6 s either: each wake-up advances the world by at most 2 ms of wall time, so
  // a slow serving thread (load, ThreadSanitizer: 0.056 s per 250 ms) slows the world.
  CHECK(emu.sim_time() - s1 > 0.08);
  const double q_waiting = emu.joint_positions()[1];
  CHECK(q_waiting - q_frozen > 0.05 * kDeg);
  auto jp = t.read_line(500ms);
  REQUIRE(jp);
  CHECK(jp->rfind("JP", 0) == 0);
  // A USB unplug is not a stalled host either: the firmware runs on its last command.
  emu.inject(parse_fault("disconnect"));
  const double s2 = emu.sim_time();
  REQUIRE(t.write("JP\n"));
  std::this_thread::sleep_for(400ms);
  CHECK(emu.sim_time() - s2 > 0.1);
  CHECK(emu.joint_positions()[1] - q_waiting > 0.2 * kDeg);
}

TEST_CASE("SimClock: bad clock options are refused naming the field") {
  EmulatorOptions eo;
  eo.with_gripper = false;
  eo.max_wake_step_s = 0.0;
  CHECK_THROWS_WITH_AS(FirmwareEmulator{eo}, doctest::Contains("emulator.max_wake_step_s"),
                       std::invalid_argument);
  eo.max_wake_step_s = 0.002;
  eo.lockstep_s = -1.0;
  CHECK_THROWS_WITH_AS(FirmwareEmulator{eo}, doctest::Contains("emulator.lockstep_s"),
                       std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Reply timeouts on the simulation clock (docs/arm_driver.md "Simulation clock"): a serving
// thread the host OS did not schedule freezes the world, so it cannot fake a timeout; a peer
// that really does not answer still times out, on the world's clock or by the backstop.

namespace {

double wall_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// One read_state() while the emulator's serving thread is stalled for stall_ms, and the wall
/// time it took.
struct TimedRead {
  decltype(std::declval<Rig&>().arm->read_state()) st;
  double waited = 0.0;
};
TimedRead read_during_stall(Rig& rig, int stall_ms) {
  EmulatorTestAccess::stall_serving_thread(*rig.emu, stall_ms);
  std::this_thread::sleep_for(30ms);  // the thread wakes (<= 20 ms) and stalls
  const auto t0 = Clock::now();
  auto st = rig.arm->read_state();
  return {std::move(st), wall_since(t0)};
}

}  // namespace

TEST_CASE("SimClock: a 600 ms stall of the emulator thread is no reply timeout (arm at rest)") {
  Rig rig = sim_rig(true);  // default reply timeout: 200 ms
  REQUIRE(rig.arm->read_state());
  const TimedRead read = read_during_stall(rig, 600);
  const auto& st = read.st;  // not a structured binding: clang 14 cannot capture one in a lambda
  REQUIRE_MESSAGE(st, (st ? "" : st.error().message));
  CHECK(read.waited > 0.3);  // the reply really came late, far beyond the 200 ms
  CHECK(st->q.size() == 6);
}

TEST_CASE("SimClock: a 500 ms emulator stall during a stream with the 200 ms timeout") {
  Rig rig = sim_rig(true);
  std::vector<StreamCycle> cycles;
  bool stalled = false;
  StreamOptions so;  // default reply timeout (200 ms) and tracking tolerance (3 deg)
  so.on_cycle = [&](const StreamCycle& c) {
    cycles.push_back(c);
    if (stalled || c.t < 0.5) return;
    stalled = true;
    EmulatorTestAccess::stall_serving_thread(*rig.emu, 500);
  };
  auto r = rig.arm->stream(test_move(), ar4_joint_limits(Ar4Model::kMk3), so);
  REQUIRE_MESSAGE(r, (r ? "" : r.error().message));
  REQUIRE(stalled);
  double max_rtt = 0.0;
  for (const auto& c : cycles) max_rtt = std::max(max_rtt, c.round_trip_ms);
  CHECK(max_rtt > 300.0);  // one exchange waited for the stalled thread
  CHECK(r->max_tracking_error_rad < 1.5 * kDeg);
}

TEST_CASE("SimClock: on the wall clock (hardware path) the same emulator stall is a timeout") {
  Rig rig = sim_rig(false);
  REQUIRE(rig.arm->read_state());
  auto [st, waited] = read_during_stall(rig, 800);
  REQUIRE_FALSE(st);
  CHECK(st.error().code == DriverErrorCode::kTimeout);
  CHECK(st.error().message.find("within 200 ms") != std::string::npos);
  CHECK(st.error().message.find("simulation") == std::string::npos);
  CHECK(waited >= 0.2);
  CHECK(waited < 0.6);  // the wall-clock timeout, not the stall's end
}

TEST_CASE("SimClock: a dropped reply still times out on the world's clock") {
  Rig rig = sim_rig(true);
  rig.emu->inject(parse_fault("drop"));
  const double s0 = rig.emu->sim_time();
  const auto t0 = Clock::now();
  auto st = rig.arm->stop();  // the ES reply to the zero-velocity MV is dropped
  const double waited = wall_since(t0);
  REQUIRE_FALSE(st);
  CHECK(st.error().code == DriverErrorCode::kTimeout);
  CHECK(st.error().message.find("of simulation time") != std::string::npos);
  // 200 ms x time scale 3 of simulated time; the world runs (a reply is owed, not locked).
  CHECK(rig.emu->sim_time() - s0 >= 0.6);
  CHECK(waited >= 0.15);
  CHECK(waited < 5.0);  // well before the backstop (200 ms + 5 s)
}

TEST_CASE("SimClock: an emulator that stops serving times out by the wall-clock backstop") {
  EmulatorOptions eo = emulator_options(Protocol::kRos21, 3.0);
  eo.simulation_clock = true;
  ConnectOptions co;
  co.sim_reply_backstop = 300ms;
  Rig rig;
  rig.emu = std::make_unique<FirmwareEmulator>(eo);
  rig.arm = make_arm_driver(eo.protocol);
  co.time_scale = eo.time_scale;
  co.simulation_clock = rig.emu->simulation_clock();
  REQUIRE(rig.arm->connect(rig.emu->device_path(), co));
  auto [st, waited] = read_during_stall(rig, 1500);  // the world stands still
  REQUIRE_FALSE(st);
  CHECK(st.error().code == DriverErrorCode::kTimeout);
  CHECK(st.error().message.find("backstop") != std::string::npos);
  CHECK(waited >= 0.5 - 0.01);  // 200 ms + 300 ms of wall time
  CHECK(waited < 1.4);          // not the stall's end (1.5 s)
}

TEST_CASE("SimClock: the clock token exists only for its own emulator's ptys") {
  EmulatorOptions eo;
  eo.with_gripper = true;
  eo.simulation_clock = true;
  FirmwareEmulator sim(eo);
  const SimulationClock clock = sim.simulation_clock();
  CHECK(clock.serves(sim.device_path()));
  CHECK(clock.serves(sim.gripper_device_path()));
  CHECK_FALSE(clock.serves("/dev/ttyACM0"));
  // Another board (here a second emulator standing in for the real AR4) refuses the clock.
  EmulatorOptions other = eo;
  other.simulation_clock = false;
  FirmwareEmulator board(other);
  CHECK_THROWS_WITH_AS(board.simulation_clock(), doctest::Contains("without EmulatorOptions"),
                       std::logic_error);
  ConnectOptions co;
  co.simulation_clock = clock;
  auto arm = make_arm_driver(Protocol::kRos21);
  auto s = arm->connect(board.device_path(), co);
  REQUIRE_FALSE(s);
  CHECK(s.error().code == DriverErrorCode::kBadArgument);
  CHECK(s.error().message.find("belongs to the firmware emulator on " + sim.device_path()) !=
        std::string::npos);
  CHECK(board.received_bytes() == 0);  // refused before anything was opened or sent
  GripperDriver g;
  GripperOptions go;
  go.simulation_clock = clock;
  auto gs = g.connect(board.gripper_device_path(), go);
  REQUIRE_FALSE(gs);
  CHECK(gs.error().code == DriverErrorCode::kBadArgument);
  // Its own pty, but a time scale that is not the emulator's.
  co.time_scale = 2.0;
  auto s2 = arm->connect(sim.device_path(), co);
  REQUIRE_FALSE(s2);
  CHECK(s2.error().message.find("differs from the emulator's") != std::string::npos);
  // The token outlives its emulator: the clock then stands still.
  std::optional<SimulationClock> kept;
  double last = 0.0;
  std::string brief_path;
  {
    FirmwareEmulator brief(eo);
    kept = brief.simulation_clock();
    brief_path = brief.device_path();
    CHECK(kept->serves(brief_path));
    std::this_thread::sleep_for(50ms);
    last = kept->now_s();
  }
  const double after = kept->now_s();
  std::this_thread::sleep_for(30ms);
  CHECK(kept->now_s() == after);
  CHECK(after >= last);
  // The kernel may hand that pty number to a bridge to real hardware next.
  CHECK_FALSE(kept->serves(brief_path));
}

TEST_CASE("SimClock: the gripper's reply timeout runs on the world's clock too") {
  EmulatorOptions eo;
  eo.time_scale = 3.0;
  eo.simulation_clock = true;
  FirmwareEmulator emu(eo);
  GripperDriver g;
  GripperOptions go;
  go.simulation_clock = emu.simulation_clock();
  REQUIRE(g.connect(emu.gripper_device_path(), go));
  EmulatorTestAccess::stall_serving_thread(emu, 700);  // > the 500 ms gripper timeout
  std::this_thread::sleep_for(30ms);
  const auto t0 = Clock::now();
  auto s = g.command(GripperCommand::close());
  REQUIRE_MESSAGE(s, (s ? "" : s.error().message));
  CHECK(wall_since(t0) > 0.5);
}

TEST_CASE("SimClock: joint samples trace the streamed move on the world's clock and end at rest") {
  EmulatorOptions eo = emulator_options(Protocol::kRos21, 3.0);
  eo.record_joint_samples = true;
  Rig rig = sim_rig(eo, true);
  (void)rig.emu->take_joint_samples();  // the connect's
  const JointTrajectory move = test_move();
  const auto r = rig.arm->stream(move, ar4_joint_limits(Ar4Model::kMk3));
  REQUIRE_MESSAGE(r, (r ? std::string() : r.error().message));
  std::this_thread::sleep_for(100ms);  // a wake-up at rest records the pose it stopped in
  const std::vector<JointSample> s = rig.emu->take_joint_samples();
  REQUIRE(s.size() > 50);
  double max_gap_s = 0.0, max_step_rad = 0.0;
  for (std::size_t i = 1; i < s.size(); ++i) {
    CHECK(s[i].sim_time_s > s[i - 1].sim_time_s);
    max_gap_s = std::max(max_gap_s, s[i].sim_time_s - s[i - 1].sim_time_s);
    max_step_rad = std::max(max_step_rad, (s[i].q - s[i - 1].q).cwiseAbs().maxCoeff());
  }
  // One wake-up moves the world by at most max_wake_step_s x time_scale while the arm moves:
  // a physical world stepping between samples sees the path, not jumps along it.
  CHECK(max_gap_s <= eo.max_wake_step_s * eo.time_scale + 1e-9);
  CHECK(max_step_rad < 0.5 * kDeg);
  CHECK((s.back().q - rig.emu->joint_positions()).cwiseAbs().maxCoeff() < 1e-9);
  CHECK((s.back().q - move.points.back().q).cwiseAbs().maxCoeff() < 0.2 * kDeg);
  // At rest nothing more is recorded.
  std::this_thread::sleep_for(100ms);
  CHECK(rig.emu->take_joint_samples().empty());
  // Off (the default): nothing is recorded.
  Rig off = sim_rig(true);
  REQUIRE(off.arm->stream(test_move(), ar4_joint_limits(Ar4Model::kMk3)));
  CHECK(off.emu->take_joint_samples().empty());
}
