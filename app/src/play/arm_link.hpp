#pragma once
/// The play loop's arm: the real driver connected to the AR4 (arm.serial) or to the firmware
/// emulator on a pty (simulation), the gripper Nano, and -- in simulation -- the coupling of
/// the emulator's gripper events to the simulated world (a close grasps what is really at the
/// tool). Every motion handed to stream() must already be limit- and collision-checked by the
/// planner; stream() checks the stepper torque (with the gripper, and the piece after a grasp)
/// and the driver checks the limits once more before its first byte.

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <ostream>
#include <string>

#include "chessarm/arm/driver/arm_driver.hpp"
#include "chessarm/arm/driver/firmware_emulator.hpp"
#include "chessarm/arm/robot_model.hpp"
#include "chessarm/planner/torque.hpp"
#include "config/app_config.hpp"
#include "chessarm/sim/world.hpp"

namespace chessarm::app {

/// Fault `fling`: the acceleration limits of one move x this.
inline constexpr double kFlingAccelScale = 4.0;

/// `limits` with the acceleration limits x `accel_scale` (fault `fling`); the rest unchanged.
arm::JointLimits scaled_limits(arm::JointLimits limits, double accel_scale);

class ArmLink {
 public:
  /// Connects (and in simulation starts the emulator with `initial_q`). `world` may be null
  /// on hardware. Errors name the device and what did not answer.
  static Expected<std::unique_ptr<ArmLink>, arm::driver::DriverError> open(
      const AppConfig& config, const arm::RobotModel& model, sim::World* world,
      std::ostream& log);
  ~ArmLink();

  bool simulated() const { return emulator_ != nullptr; }
  arm::driver::ArmDriver& driver() { return *driver_; }
  arm::driver::FirmwareEmulator* emulator() { return emulator_.get(); }
  std::string describe() const { return description_; }

  Expected<Eigen::VectorXd, arm::driver::DriverError> q();
  /// The encoders' reference at start-up, as every command that moves the arm does it: with
  /// `calibrate` (config arm.calibrate, `--calibrate`) the limit-switch calibration (ROS JC /
  /// Annin LL; logged), else on hardware a warning to `log` that the encoders are assumed
  /// referenced (a power cycle loses the reference; the emulator's always is). Errors: the
  /// calibration's.
  Status<arm::driver::DriverError> reference_encoders(bool calibrate, std::ostream& log);
  /// Streams a checked trajectory with the driver's default tracking tolerance (3 deg, also
  /// in a faster-than-real-time simulation: it runs on the simulation clock); returns the
  /// report or the driver's error (arm stopped).
  Expected<arm::driver::StreamReport, arm::driver::DriverError> stream(
      const arm::JointTrajectory& trajectory);
  /// Called with every streamer cycle of stream() (on the caller's thread, inside the
  /// streaming loop: it must return at once). Empty: none.
  void set_cycle_observer(std::function<void(const arm::driver::StreamCycle&)> observer) {
    cycle_observer_ = std::move(observer);
  }
  /// Largest tracking error of the completed streams so far [rad] and their number; the
  /// destructor logs them ("arm: tracking: ..." line, read by `chessarm soak`).
  double max_tracking_error_rad() const { return max_tracking_error_rad_; }
  int streams() const { return streams_; }
  /// Moves the jaws to `width_m` (on the physical world a `grasp` goes sim.physics.
  /// grasp_squeeze_m narrower, so that the servo presses); in simulation the world reacts.
  Status<arm::driver::DriverError> gripper(double width_m, bool grasp,
                                           sim::GripperOutcome* outcome = nullptr);
  /// After a failed exchange: replug (simulation) / reconnect, release the E-stop when the
  /// button is up, re-handshake. `log` gets one line per action.
  Status<arm::driver::DriverError> recover(const arm::driver::DriverError& error,
                                           std::ostream& log);
  /// After a fault: sends the stop again (one sent while the link was down never arrived) and
  /// waits until the joints are at rest -- the firmware ramps a stop down at its acceleration,
  /// so a pose read at once is several degrees short of where the arm stops (found by
  /// `chessarm soak`). At rest = two readings 20 ms apart agree within 1e-4 rad and the
  /// reported joint speeds (ROS JV) are below 1e-3 rad/s -- in simulation the position alone
  /// could agree while the world is frozen for a stalled emulator thread. Returns the rest pose
  /// [rad]; an error when the stop cannot be sent or the arm still moves after `timeout_s`
  /// of wall time (nothing may be planned from a moving pose).
  Expected<Eigen::VectorXd, arm::driver::DriverError> settle(double timeout_s = 5.0);
  /// Fault `fling` (simulation only): the emulated firmware ramps at `scale` x its
  /// JOINT_MAX_ACCEL and the streamed trajectories are checked against and streamed at
  /// `scale` x the joints' acceleration limits (scaled_limits), until set back to 1. False
  /// without an emulator.
  bool set_accel_scale(double scale);
  /// The scale set_accel_scale set (1 unless a `fling` move is under way).
  double accel_scale() const { return accel_scale_; }

 private:
  ArmLink() = default;
  void sync_world(sim::GripperOutcome* outcome);
  void feed_world();  ///< the emulator's joint samples since the last call -> a physical world_

  std::unique_ptr<arm::driver::FirmwareEmulator> emulator_;
  std::unique_ptr<arm::driver::ArmDriver> driver_;
  arm::JointLimits limits_;
  double accel_scale_ = 1.0;  ///< set_accel_scale
  // The stepper torque check before streaming (planner/torque.hpp): the model's dynamics, the
  // planner's drives and payloads, and whether the jaws last closed on a piece.
  std::unique_ptr<planner::JointTorque> torque_;
  planner::TorqueConfig torque_config_;
  double tool_length_m_ = 0.0;
  double grasp_squeeze_m_ = 0.0;  ///< sim.physics.grasp_squeeze_m (physical world only)
  bool holding_ = false;
  sim::World* world_ = nullptr;
  std::size_t events_seen_ = 0;
  double speed_ = 1.0;
  std::string description_;
  std::string gripper_device_;
  std::ostream* log_ = nullptr;
  double max_tracking_error_rad_ = 0.0;
  std::function<void(const arm::driver::StreamCycle&)> cycle_observer_;
  int streams_ = 0;
};

}  // namespace chessarm::app
