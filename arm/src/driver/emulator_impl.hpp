#pragma once
// Internal state of FirmwareEmulator (not installed). One serving thread owns the ptys; the
// mutex guards everything the accessors read.

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "chessarm/arm/driver/firmware_emulator.hpp"
#include "driver/emulator_plant.hpp"

namespace chessarm::arm::driver {

namespace detail {
/// What a SimulationClock reads: the world time the serving thread publishes at the end of
/// each wake-up (after answering the lines it read), the time scale, and the emulator's
/// current pty slaves (for SimulationClock::serves). Outlives the emulator when a clock does.
struct SimClockState {
  std::atomic<double> t{0.0};  // [s, simulated]
  double time_scale = 1.0;
  mutable std::mutex mutex;    // guards devices
  std::vector<std::string> devices;  // [0] Teensy, [1] Nano (if any)
};
}  // namespace detail

/// One joint of the simulated arm, in firmware coordinates (ROS: actuator degrees;
/// Annin: joint degrees). `cmd` is the stepper's step counter, `phys` the real joint (they
/// differ while a joint is stalled or out of step); `bias` is the encoder/step-counter
/// reference error.
struct SimJoint {
  enum class Mode { kIdle, kTarget, kVelocity, kConstant };
  Mode mode = Mode::kIdle;
  double cmd = 0.0;      // [deg]
  double phys = 0.0;     // [deg]
  double vel = 0.0;      // [deg/s]
  double target = 0.0;   // kTarget [deg]
  double vmax = 60.0;    // kTarget / kVelocity speed bound [deg/s]
  double vcmd = 0.0;     // kVelocity / kConstant commanded speed [deg/s]
  double bias = 0.0;     // reported = cmd or phys - bias [deg]
  bool stalled = false;
  bool out_of_step = false;  // the plant's rotor stands while the step train runs on
};

/// A blocking firmware routine in progress (the firmware reads no input meanwhile).
struct BlockingOp {
  enum class Kind { kNone, kRosCalibration, kRosPark, kAnninMove, kAnninCalibration };
  enum class Phase { kAwayStart, kToSwitch, kDelay1, kAwayAfter, kDelay2, kReturn };
  Kind kind = Kind::kNone;
  Phase phase = Phase::kAwayStart;
  double phase_start = 0.0;           // sim time [s]
  std::vector<std::array<bool, 6>> groups;
  std::size_t group = 0;
  std::array<bool, 6> away{};         // joints moving off their switch (kAwayStart)
  std::array<bool, 6> done{};         // joints that reached their switch (kToSwitch)
  std::array<long, 6> cal_steps{};    // raw encoder counts at the switches (JC reply)
  // Annin timed move: cmd goes from start to goal over [t0, t0 + duration].
  std::array<double, 6> start{};
  std::array<double, 6> goal{};
  double t0 = 0.0;
  double duration = 0.0;
  int annin_stage = 0;                // kAnninCalibration: 0 to switches, 1 to home
  std::array<bool, 6> cal_mask{};
  std::array<double, 6> cal_offset{};
};

struct Pty {
  int master = -1;
  int slave_hold = -1;  // keeps the slave side open so the master never sees EIO
  std::string path;
  std::string rx;       // received bytes not yet framed into lines
};

struct FirmwareEmulator::Impl {
  explicit Impl(EmulatorOptions o);
  ~Impl();

  // --- thread ---
  void run();
  void advance_to_now();
  void record_sample();
  void step(double h);
  void poll_once();
  void read_teensy();
  void read_nano();
  void flush_delayed();

  // --- ptys ---
  static Pty open_pty();
  static void close_pty(Pty& p);
  void teensy_write(std::string bytes);  // applies faults
  static void raw_write(const Pty& p, const std::string& bytes);

  // --- shared ---
  void on_teensy_line(const std::string& line);  // line without '\n'
  void apply_faults_for_line();
  std::array<double, 6> reported_deg() const;  // what the firmware believes [deg]
  Eigen::VectorXd true_q() const;
  bool moving() const;
  bool host_driven_motion() const;  // the arm moves under streamed MV/MT commands
  bool teensy_input_pending() const;  // bytes wait on the Teensy's pty
  void stop_all_motion();
  void motion_step(SimJoint& j, double h) const;
  void press_estop_locked();

  // --- ROS firmware 2.1.0 (emulator_ros.cpp) ---
  void ros_line(const std::string& line);
  void ros_step_op(double h);
  void ros_move_to(const std::array<double, 6>& act_deg);
  std::array<long, 6> ros_motor_steps() const;  // readMotorSteps()
  long ros_encoder(int i) const;
  bool ros_switch_pressed(int i) const;
  double ros_switch_act(int i) const;
  void ros_start_calibration(std::vector<std::array<bool, 6>> groups);
  void ros_fail_op(const std::string& message);

  // --- Annin official firmware 6.x (emulator_annin.cpp) ---
  void annin_line(const std::string& line);
  void annin_step_op(double h);
  void annin_send_position(const std::string& flag);
  double annin_switch_deg(int i) const;
  void annin_start_move(const std::array<double, 6>& goal, double duration);

  // --- Nano ---
  void nano_line(const std::string& line);
  void gripper_event(bool pneumatic);

  EmulatorOptions options;
  const Ar4Params& params;
  /// The firmware's acceleration (JOINT_MAX_ACCEL) x this: 1, or a fault (set_accel_scale).
  double accel_scale = 1.0;
  mutable std::mutex mutex;
  std::thread thread;
  int wake_pipe[2] = {-1, -1};
  bool stop = false;

  Pty teensy;
  Pty nano;
  bool teensy_connected = true;

  std::chrono::steady_clock::time_point wall_last;
  double sim_t = 0.0;
  double last_line_sim_t = 0.0;  // arrival of the last Teensy command line [s, simulated]
  int stall_ms = 0;              // EmulatorTestAccess::stall_serving_thread()
  std::shared_ptr<detail::SimClockState> clock_state = std::make_shared<detail::SimClockState>();
  void publish_devices();        // teensy/nano paths -> clock_state
  bool reply_owed = false;       // the last received line was not answered (dropped/none)
  std::uint64_t teensy_writes = 0;  // teensy_write() calls (replies, incl. dropped ones)
  std::array<SimJoint, 6> joints;
  StepperPlant plant;  // the stepper drives against the dynamics (emulator_plant.cpp)
  bool estop_latched = false;
  bool estop_button = false;
  BlockingOp op;

  // ROS state machine
  std::string model;  // "" until a valid ST
  bool error_state = false;
  double next_er_time = 0.0;
  // Annin
  bool annin_eb_pending = false;

  // faults
  std::vector<Fault> faults;
  std::vector<bool> fault_fired;
  int drop_next = 0;
  int garble_next = 0;
  int delay_ms = 0;
  std::deque<std::pair<std::chrono::steady_clock::time_point, std::string>> delayed;

  // bookkeeping
  std::uint64_t rx_bytes = 0;
  std::uint64_t rx_lines = 0;
  std::vector<std::string> log;

  // gripper
  GripperState gripper;
  std::vector<GripperEvent> events;
  std::deque<JointSample> joint_samples;  // EmulatorOptions::record_joint_samples
  bool sampled_at_rest = false;           // the sample after the arm stopped is recorded
  std::function<void(const GripperEvent&)> event_callback;
  std::vector<GripperEvent> pending_callbacks;
};

}  // namespace chessarm::arm::driver
