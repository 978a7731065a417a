#pragma once
/// FirmwareEmulator: the AR4 Teensy (ROS driver firmware 2.1.0 with the Annin fork's PK/JM,
/// or Annin's official firmware 6.x) and optionally the gripper Nano, each served on its own
/// pseudo-terminal by a background thread. The real drivers connect to device_path() exactly
/// as to /dev/ttyACM0. Behaviour follows shared/research/ar4.md §3 (reply formats and
/// terminators, error state, E-stop latch, calibration sequence and timeouts) and §1.4
/// (60 deg/s, 30 deg/s^2 stepper limits, AccelStepper-like ramps).
///
/// Time: the simulated clock runs `time_scale` times faster than wall time; every firmware
/// duration (ramps, calibration moves, the 1000 ms ER repeat, RJ moves) is in simulated time.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "chessarm/arm/driver/ar4_params.hpp"
#include "chessarm/arm/driver/arm_driver.hpp"
#include "chessarm/arm/driver/emulator_plant.hpp"
#include "chessarm/arm/driver/gripper.hpp"
#include "chessarm/arm/driver/simulation_clock.hpp"

namespace chessarm::arm::driver {

/// A fault to inject. Triggers count command lines the Teensy has received since start
/// (1-based); `after_command = 0` triggers on the next line.
struct Fault {
  enum class Kind {
    kDropReply,   ///< the reply to the triggering line is not sent
    kGarble,      ///< the reply to the triggering line has its bytes corrupted
    kDelay,       ///< replies from the triggering line on are delayed by `delay_ms`
    kDisconnect,  ///< the pty is closed when the triggering line arrives (USB unplug)
    kEstop,       ///< the E-stop button is pressed when the triggering line arrives
    kStall,       ///< joint `joint` (1-based) stops moving; its encoder shows the deviation
  };
  Kind kind = Kind::kDropReply;
  std::uint64_t after_command = 0;
  int delay_ms = 0;
  int joint = 1;
};
/// Parses `drop@N`, `garble@N`, `delay:MS@N`, `disconnect@N`, `estop@N`, `stall:J@N`
/// (`@N` optional = next line). Throws std::invalid_argument naming the text and the rule.
Fault parse_fault(const std::string& text);
std::string to_string(const Fault& fault);

struct EmulatorOptions {
  Protocol protocol = Protocol::kRos21;
  Ar4Model model = Ar4Model::kMk3;
  double time_scale = 1.0;  ///< simulated seconds per wall second, > 0
  /// Start with encoders referenced (as after a calibration). false = power-on state: the
  /// encoders read 0 wherever the arm stands, so the reported position is wrong until JC/LL.
  bool start_calibrated = true;
  /// True joint position at power-on [rad, Annin convention]; default: zeros (ROS rest).
  std::optional<Eigen::VectorXd> initial_q;
  /// Also serve a gripper Nano on a second pty (gripper_device_path()).
  bool with_gripper = true;
  NanoFirmware nano_firmware = NanoFirmware::kRos;
  /// Annin official firmware: per-joint calibration base offsets added at the switch [deg]
  /// (FW6.3 compiles in -1, 1.5, 4.1, -2, 3.1, -0.5; zeros make the emulator exact).
  std::array<double, kAr4Joints> annin_cal_base_offset_deg{};
  std::vector<Fault> faults;
  /// Simulation clock (docs/arm_driver.md "Simulation clock"), for a host in the same process
  /// that runs on the world's clock (simulation_clock() -> ConnectOptions::simulation_clock:
  /// trajectory time and reply timeouts). Off (the default): the
  /// simulated clock is the wall clock x time_scale, as for firmware-sim and a host elsewhere.
  /// On: (1) while the arm moves, one wake-up of the serving thread advances the simulated
  /// time by at most max_wake_step_s x time_scale (at rest: 50 ms x time_scale; the thread
  /// wakes every 20 ms), so a serving thread the host OS did not
  /// schedule freezes the simulated world instead of integrating the whole stall on the last
  /// command in one jump (the real firmware never stalls); (2) lockstep: while the arm moves
  /// under the host's commands (no blocking routine, link connected) the simulated time runs
  /// at most lockstep_s past the arrival of the last command line, so a stalled host lets the
  /// arm run on its last command for at most that long (3 periods of the 100 Hz stream: a
  /// real-time host's jitter), then the world waits for the host (the lockstep of PX4's SITL
  /// simulation, docs.px4.io "Lockstep Simulation"). Not locked: a host that waits for a
  /// reply the firmware dropped or delays (faults), a USB unplug (kDisconnect), an E-stop -
  /// there the arm runs on as on the real board.
  bool simulation_clock = false;
  double max_wake_step_s = 0.002;  ///< [s, wall] per wake-up; > 0
  double lockstep_s = 0.03;        ///< [s, simulated]; 0 = no lockstep
  /// The stepper drives against the arm's dynamics: a motion too heavy for a joint's motor
  /// loses steps, and the encoders report where the arm really is (emulator_plant.hpp).
  PlantOptions plant;
  /// Record the true joints (the plant's rotors, steps lost included: joint_positions()) after
  /// every wake-up that moved the arm and once at rest (take_joint_samples()), for a simulated
  /// world whose bodies follow the arm (sim::World). Off: nothing recorded.
  bool record_joint_samples = false;
};

/// The arm's true joints at one simulated instant (EmulatorOptions::record_joint_samples).
struct JointSample {
  double sim_time_s = 0.0;
  Eigen::VectorXd q;  ///< [rad], as GripperEvent::q
};

/// A gripper action the simulated world can react to (attach a piece when closing).
struct GripperEvent {
  double sim_time_s = 0.0;
  bool closed = false;        ///< the jaws hold a piece now (GripperState::holding)
  double servo_deg = 0.0;
  bool pneumatic = false;     ///< from ONX8/OFX8 rather than SV0P
  Eigen::VectorXd q;          ///< true arm joints when it happened [rad]
};

struct GripperState {
  double servo_deg = 30.0;    ///< ROS Nano boots at 30 deg, official at 20 deg
  bool output8 = false;       ///< pneumatic valve (ONX8 = on = closed)
  /// The jaws hold a piece: the last command closed them to PlantOptions::holding_servo_deg or
  /// less (or switched output 8 on); false at power-on.
  bool holding = false;
};

/// The emulated boards. Thread-safe accessors; the serving thread starts in the constructor.
class FirmwareEmulator {
 public:
  /// Creates the pty pair(s) and starts serving. Throws std::runtime_error if no pty can be
  /// opened and std::invalid_argument for bad options (naming the field).
  explicit FirmwareEmulator(EmulatorOptions options = {});
  ~FirmwareEmulator();
  FirmwareEmulator(const FirmwareEmulator&) = delete;
  FirmwareEmulator& operator=(const FirmwareEmulator&) = delete;

  /// The Teensy's pty slave, e.g. /dev/pts/7. Changes after replug().
  std::string device_path() const;
  /// The Nano's pty slave ("" without a gripper).
  std::string gripper_device_path() const;

  /// True joint positions / velocities [rad, rad/s, Annin convention].
  Eigen::VectorXd joint_positions() const;
  Eigen::VectorXd joint_velocities() const;
  GripperState gripper_state() const;
  std::vector<GripperEvent> gripper_events() const;
  /// Called from the serving thread after every gripper action (outside the emulator's lock,
  /// so it may call the accessors; keep it short: the boards are not served meanwhile).
  void on_gripper_event(std::function<void(const GripperEvent&)> callback);
  /// The joint samples recorded since the last call, oldest first (EmulatorOptions::
  /// record_joint_samples; at most the last 2^20 are kept between calls).
  std::vector<JointSample> take_joint_samples();

  /// E-stop button: press latches (motion stops); release allows RE to clear the latch.
  void press_estop();
  void release_estop();
  bool estop_latched() const;
  /// Adds a fault at run time (its trigger counts lines from start, like options.faults).
  void inject(const Fault& fault);
  /// A firmware that ramps every joint at `scale` x JOINT_MAX_ACCEL (chessarm play's fault
  /// `fling` sets 4 for one move, then 1); > 0 and finite, else std::invalid_argument.
  void set_accel_scale(double scale);
  /// Simulates a Teensy reset (power cycle): state machine back to "no model", motion stopped;
  /// `keep_calibration` keeps the encoder reference.
  void reset(bool keep_calibration = true);
  /// After a kDisconnect fault: opens a new pty (new device_path()), board keeps its state.
  void replug();

  /// Bytes / command lines received by the Teensy since start.
  std::uint64_t received_bytes() const;
  std::uint64_t received_lines() const;
  /// Every command line received (without terminator), in order.
  std::vector<std::string> received_log() const;
  /// Lost steps, the joints out of step and the peak torque load per joint (the plant).
  PlantReport plant_report() const;
  /// The ROS firmware is in its unrecoverable error state.
  bool in_error_state() const;
  /// Simulated time since start [s]: with EmulatorOptions::simulation_clock, the world's
  /// clock; without it, wall time x time_scale.
  double sim_time() const;
  /// The world's clock as the token the drivers accept (ConnectOptions::simulation_clock,
  /// GripperOptions::simulation_clock); only an emulator can make one, and it is bound to
  /// this emulator's ptys. Throws std::logic_error unless EmulatorOptions::simulation_clock.
  SimulationClock simulation_clock() const;
  const EmulatorOptions& options() const;

 private:
  friend struct EmulatorTestAccess;  // test hooks (arm/src/driver/emulator_test_access.hpp)
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace chessarm::arm::driver
