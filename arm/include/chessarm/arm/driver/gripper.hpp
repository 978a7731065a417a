#pragma once
/// Gripper link to the AR4's Arduino Nano (ar4.md §3.3, §4): servo gripper (`SV0P<deg>`,
/// `SP0`) or pneumatic gripper on digital output 8 (`ONX8` close, `OFX8` open).

#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include "chessarm/arm/driver/errors.hpp"
#include "chessarm/arm/driver/serial_transport.hpp"
#include "chessarm/arm/driver/simulation_clock.hpp"

namespace chessarm::arm::driver {

/// Which Nano sketch answers.
enum class NanoFirmware {
  kRos,       ///< ROS AR4_nano 0.1.0: 115200 baud, `ST` -> `0.1.0`, replies end with `\r\n`
  kOfficial,  ///< Annin AR4_nano_sketch v1.3: 9600 baud, replies `Servo Done`/`Done`, no newline
};

enum class GripperKind { kServo, kPneumatic };

/// Servo gripper geometry: jaw opening [m] is linear in the servo angle [deg] (YC
/// gripper_driver.yaml: 0 m <-> 0 deg closed, 0.014 m <-> 35 deg open).
struct GripperOptions {
  NanoFirmware firmware = NanoFirmware::kRos;
  GripperKind kind = GripperKind::kServo;
  int baud = 0;                         ///< 0: the firmware's default (115200 / 9600)
  double closed_angle_deg = 0.0;        ///< servo angle at width 0
  double open_angle_deg = 35.0;         ///< servo angle at width `max_width_m`
  double max_width_m = 0.014;           ///< jaw opening at `open_angle_deg` [m]
  std::chrono::milliseconds timeout{500};  ///< reply timeout [ms; see simulation_clock]
  std::chrono::milliseconds boot_wait{0};  ///< the ROS driver waits 2 s after opening a Nano
  /// Simulation only: the emulator's clock (FirmwareEmulator::simulation_clock()); reply
  /// timeouts then run on the world's clock with a wall-clock backstop of `timeout` +
  /// `sim_reply_backstop`, as ConnectOptions::simulation_clock. connect() refuses it
  /// (kBadArgument) for a device that is not that emulator's pty.
  std::optional<SimulationClock> simulation_clock;
  std::chrono::milliseconds sim_reply_backstop{5000};  ///< [ms, > 0]
};

/// Servo angle for a jaw width [deg] (width clamped to [0, max_width_m]), and the whole
/// degrees `SV0P` sends for it (rounded to nearest).
double servo_angle_deg(const GripperOptions& options, double width_m);
int servo_command_deg(const GripperOptions& options, double width_m);

/// What to do with the gripper.
struct GripperCommand {
  enum class Action { kOpen, kClose, kWidth };
  Action action = Action::kOpen;
  double width_m = 0.0;  ///< for kWidth: jaw opening [m], 0 .. max_width_m

  static GripperCommand open() { return {Action::kOpen, 0.0}; }
  static GripperCommand close() { return {Action::kClose, 0.0}; }
  static GripperCommand width(double w) { return {Action::kWidth, w}; }
};

/// The Nano link. One owner at a time.
class GripperDriver {
 public:
  /// Opens the Nano's serial device; with NanoFirmware::kRos also checks `ST` -> version.
  Status<DriverError> connect(const std::string& device, const GripperOptions& options = {});
  void disconnect() { transport_.close(); }
  bool connected() const { return transport_.is_open(); }

  /// Sends the command and waits for the Nano's acknowledgement.
  /// Errors: kBadArgument (width outside [0, max_width_m]), kTimeout, kGarbled, kDisconnected,
  /// kUnsupported (kWidth on a pneumatic gripper).
  Status<DriverError> command(const GripperCommand& cmd);
  /// Servo angle read back with `SP0` [deg] (ROS Nano only; kUnsupported otherwise).
  Expected<int, DriverError> read_servo_deg();
  /// Servo angle for a jaw width [deg] (clamped to the servo range).
  double width_to_angle_deg(double width_m) const;

  const GripperOptions& options() const { return options_; }

 private:
  Status<DriverError> expect_done(const std::string& sent);

  SerialTransport transport_;
  GripperOptions options_;
};

}  // namespace chessarm::arm::driver
