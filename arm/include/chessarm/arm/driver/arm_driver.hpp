#pragma once
/// ArmDriver: one API for the AR4 on the ROS driver firmware 2.1.0 (+ Annin fork additions),
/// on Annin's official firmware 6.x, and on the FirmwareEmulator speaking either protocol.
///
/// Joint convention everywhere in this API: RobotModel's (Annin's) joint radians, J1 positive
/// CCW about base +z; velocities rad/s; time s. Firmware units (actuator degrees, joint
/// degrees, percent speeds) exist only on the wire (ar4_params.hpp).
///
/// Typical use:
///
///     auto arm = make_arm_driver(Protocol::kRos21);
///     ConnectOptions o; o.model = Ar4Model::kMk3;
///     if (auto s = arm->connect("/dev/ttyACM0", o); !s) ...   // opens + ST handshake
///     arm->calibrate();  arm->home();
///     auto report = arm->stream(trajectory, model.limits());  // checked before any byte

#include <Eigen/Core>
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "chessarm/arm/driver/ar4_params.hpp"
#include "chessarm/arm/driver/errors.hpp"
#include "chessarm/arm/driver/gripper.hpp"
#include "chessarm/arm/driver/serial_transport.hpp"
#include "chessarm/arm/driver/simulation_clock.hpp"
#include "chessarm/arm/trajectory.hpp"

namespace chessarm::arm::driver {

enum class Protocol {
  kRos21,   ///< ROS driver firmware 2.1.0 (ycheng517/ar4_ros_driver, Annin fork: PK, JM)
  kAnnin6,  ///< Annin official Teensy firmware 6.x (ar4-hmi)
};
/// "ros-2.1" | "annin-6".
const char* to_string(Protocol protocol);
/// Parses "ros-2.1"/"ros"/"annin-6"/"annin"; throws std::invalid_argument naming the value.
Protocol parse_protocol(const std::string& text);

/// How to reach and treat the board.
struct ConnectOptions {
  Ar4Model model = Ar4Model::kMk3;
  int baud = 0;  ///< 0: the protocol's default (115200 ROS, 9600 Annin)
  /// Timeout of one ordinary exchange (command -> reply) [ms of wall time; on the simulation
  /// clock: ms x time_scale of simulated time, see simulation_clock].
  std::chrono::milliseconds reply_timeout{200};
  /// Timeout of blocking commands (JC/JM calibration, PK, Annin RJ/LL) [ms, as reply_timeout].
  std::chrono::milliseconds blocking_timeout{90000};
  /// Simulated-time factor: 1 for real hardware; k > 1 plays trajectories k times faster in
  /// wall time and must equal the emulator's EmulatorOptions::time_scale.
  double time_scale = 1.0;
  /// Simulation only: the world's clock, FirmwareEmulator::simulation_clock() (an emulator
  /// with EmulatorOptions::simulation_clock). connect() refuses it (kBadArgument) for any
  /// device but that emulator's own pty and when time_scale differs from the emulator's, so
  /// real hardware always runs on the wall clock. With it (docs/arm_driver.md "Simulation
  /// clock"): the streamer's trajectory time is the world's time (a frozen world pauses the
  /// trajectory instead of letting it run ahead), and every reply timeout is measured on the
  /// world's clock (a wait of T ends after T x time_scale of simulated time), so a serving
  /// thread the host OS did not schedule cannot fake a timeout; `sim_reply_backstop` bounds
  /// each wait in wall time (T + backstop) so a dead emulator still times out.
  /// Empty (real hardware, or an emulator on the wall clock): wall clock x time_scale.
  std::optional<SimulationClock> simulation_clock;
  /// Wall-clock backstop added to every reply timeout on the simulation clock [ms, > 0].
  std::chrono::milliseconds sim_reply_backstop{5000};
  /// Joint limits used by home/park/move_joints (defaults to ar4_joint_limits(model)).
  std::optional<JointLimits> limits;
  /// ROS firmware: JC calibration sequence (type digit + joint order), Annin fork default.
  std::string calibration_sequence = "1012345";
  /// Annin firmware: speed of RJ moves issued by home/park/move_joints [% of max].
  double annin_speed_percent = 25.0;
};

/// Version and model the board reported in the handshake.
struct FirmwareInfo {
  Protocol protocol = Protocol::kRos21;
  std::string version;  ///< e.g. "2.1.0"; Annin: "6.x" (no handshake exists, RP answered)
  std::string model;    ///< e.g. "mk3"
};

/// Measured joint state, Annin convention.
struct JointState {
  Eigen::VectorXd q;   ///< [rad]
  Eigen::VectorXd qd;  ///< [rad/s] (ROS: JV; Annin: zeros, the firmware has no velocity query)
};

/// One streamer cycle, for logging/plots (StreamOptions::on_cycle).
struct StreamCycle {
  int index = 0;
  double t = 0.0;              ///< trajectory time of the set-point [s]
  Eigen::VectorXd q_plan;      ///< planned position at t [rad]
  Eigen::VectorXd q_measured;  ///< feedback read in the same exchange [rad]
  double round_trip_ms = 0.0;  ///< write -> last reply line of this cycle [ms, wall]
};

/// Streamer tuning.
struct StreamOptions {
  double rate_hz = 100.0;  ///< set-point rate [Hz, trajectory time]
  /// Stop when any |q_measured - q_plan| exceeds this [rad] (default 3 deg; the ROS
  /// JointTrajectoryController uses 0.2 rad).
  double tracking_tolerance_rad = 0.0524;
  /// Final |q - q_end| that counts as arrived [rad] (0.2 deg; >= 2 steps of MK1 J5).
  double goal_tolerance_rad = 0.0035;
  /// Time to reach the goal tolerance after the trajectory ends [s, trajectory time].
  double settle_timeout_s = 3.0;
  /// Proportional feedback on position error added to the velocity feed-forward [1/s].
  double kp = 4.0;
  /// Reply timeout of one streaming exchange [ms, wall]; 0: ConnectOptions::reply_timeout.
  std::chrono::milliseconds reply_timeout{0};
  /// The firmware's acceleration (JOINT_MAX_ACCEL) x this bounds each velocity set-point step
  /// (ROS firmware); 1 but for a firmware set to ramp harder (chessarm play's fault `fling`).
  double firmware_accel_scale = 1.0;
  std::function<void(const StreamCycle&)> on_cycle;
};

/// Outcome of a completed stream.
struct StreamReport {
  int cycles = 0;                  ///< exchanges (each: one write, replies read)
  double duration_s = 0.0;         ///< wall time from first to last exchange [s]
  double rate_hz = 0.0;            ///< achieved exchanges per wall second
  double mean_round_trip_ms = 0.0;
  double max_round_trip_ms = 0.0;
  double max_tracking_error_rad = 0.0;
  Eigen::VectorXd q_final;         ///< last measured position [rad]
  double final_error_rad = 0.0;    ///< max |q_final - q_end| [rad]
};

/// The arm link. Not thread-safe; one owner. Every call that talks to the board returns an
/// error (never hangs): each exchange has a timeout.
class ArmDriver {
 public:
  virtual ~ArmDriver() = default;

  /// Opens `device` and performs the handshake (ROS: ST with version + model; Annin: RP).
  /// Errors: kOpenFailed, kDeviceBusy, kTimeout ("the board does not answer"),
  /// kHandshakeFailed, kFirmwareError (board in its error state).
  virtual Status<DriverError> connect(const std::string& device,
                                      const ConnectOptions& options) = 0;
  /// Re-opens the same device and repeats the handshake.
  virtual Status<DriverError> reconnect() = 0;
  virtual void disconnect() = 0;
  virtual bool connected() const = 0;
  virtual const FirmwareInfo& firmware() const = 0;
  virtual Protocol protocol() const = 0;

  /// Drives every joint to its limit switch and sets the encoders (ROS JC, Annin LL).
  /// Blocking on the firmware; waits up to ConnectOptions::blocking_timeout.
  virtual Status<DriverError> calibrate() = 0;
  /// Calibrates only the joints with mask[i] (ROS fork JM; Annin LL with flags).
  virtual Status<DriverError> calibrate_joints(const std::array<bool, kAr4Joints>& mask) = 0;
  /// Moves to the home pose q = 0 (SRDF `home`), within the configured limits.
  virtual Status<DriverError> home() = 0;
  /// Moves to the park pose (0, 0, -90 deg, 0, 0, 0) (ROS fork PK; Annin RJ).
  virtual Status<DriverError> park() = 0;
  /// Current joint state.
  virtual Expected<JointState, DriverError> read_state() = 0;
  /// Point-to-point joint move to `q_goal` [rad] at `speed_fraction` (0, 1] of the limits.
  virtual Expected<StreamReport, DriverError> move_joints(const Eigen::VectorXd& q_goal,
                                                          double speed_fraction) = 0;
  /// Streams a time-parameterized trajectory. Before any byte is sent the trajectory is
  /// checked with check_limits(trajectory, limits) (kTrajectoryRejected quoting its message)
  /// and its start must match the measured state (kTrackingError). On tracking error,
  /// timeout, E-stop, firmware error or garbled replies the arm is stopped in the same cycle
  /// (zero-velocity command) and the error names the cycle, time and joint.
  virtual Expected<StreamReport, DriverError> stream(const JointTrajectory& trajectory,
                                                     const JointLimits& limits,
                                                     const StreamOptions& options = {}) = 0;
  /// Commands zero velocity on all joints (flushes stale input first).
  virtual Status<DriverError> stop() = 0;
  /// Releases the E-stop latch (ROS: RE). kEstop if the button is still pressed.
  virtual Status<DriverError> reset_estop() = 0;

  /// Bytes this driver has written to the board since connect (for tests and diagnostics).
  virtual std::uint64_t bytes_written() const = 0;

  /// Attaches the Nano gripper link (already connected).
  void attach_gripper(std::unique_ptr<GripperDriver> gripper) { gripper_ = std::move(gripper); }
  /// Forwards to the attached gripper; kNoGripper without one.
  Status<DriverError> gripper(const GripperCommand& command);
  GripperDriver* gripper_link() { return gripper_.get(); }

 protected:
  std::unique_ptr<GripperDriver> gripper_;
};

/// A driver for `protocol` (not connected yet).
std::unique_ptr<ArmDriver> make_arm_driver(Protocol protocol);

/// A synchronized trapezoidal-velocity joint trajectory from `q0` to `q1` [rad] that uses
/// `speed_fraction` (0, 1] of `limits.velocity`/`limits.acceleration` on the slowest joint,
/// sampled every `dt_s`. Used by move_joints/home; also handy in tests.
/// @throws std::invalid_argument for size mismatch or speed_fraction outside (0, 1].
JointTrajectory make_point_to_point(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1,
                                    const JointLimits& limits, double speed_fraction,
                                    double dt_s = 0.01);

}  // namespace chessarm::arm::driver
