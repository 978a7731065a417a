#pragma once
// The concrete drivers' shared connection code and their factories (not installed).
#include <cstdint>
#include <memory>
#include <string>

#include "chessarm/arm/driver/arm_driver.hpp"

namespace chessarm::arm::driver {

/// `e` with its message prefixed by `context` ("stream cycle 12: ..."), same code.
inline DriverError with_context(const DriverError& e, const std::string& context) {
  return DriverError{e.code, context + ": " + e.message};
}

/// The connection part both firmware drivers share: connect checks the joint limits (6
/// joints), opens the serial device at the protocol's default baud unless one is given, and
/// runs the protocol's handshake(); reconnect re-opens the same device and repeats it;
/// connected() is "device open and the last handshake succeeded".
class SerialArmDriver : public ArmDriver {
 public:
  Status<DriverError> connect(const std::string& device, const ConnectOptions& options) final;
  Status<DriverError> reconnect() final;
  void disconnect() final;
  bool connected() const final { return transport_.is_open() && handshaken_; }
  const FirmwareInfo& firmware() const final { return info_; }
  std::uint64_t bytes_written() const final { return transport_.bytes_written(); }

 protected:
  /// `default_baud` [bit/s]: used when ConnectOptions::baud is 0.
  explicit SerialArmDriver(int default_baud) : default_baud_(default_baud) {}
  /// The protocol's first exchange on a freshly opened device; sets handshaken_ and info_ on
  /// success. handshaken_ is false when it is called.
  virtual Status<DriverError> handshake() = 0;
  /// move_joints' checks before anything is sent: 6 joints, speed_fraction in (0, 1], goal
  /// inside limits_ (kBadArgument, kTrajectoryRejected).
  Status<DriverError> check_move_goal(const Eigen::VectorXd& q_goal, double speed_fraction) const;

  SerialTransport transport_;
  ConnectOptions options_;
  JointLimits limits_;
  FirmwareInfo info_;
  bool handshaken_ = false;

 private:
  int default_baud_;
};

std::unique_ptr<ArmDriver> make_ros21_driver();
std::unique_ptr<ArmDriver> make_annin6_driver();
}  // namespace chessarm::arm::driver
