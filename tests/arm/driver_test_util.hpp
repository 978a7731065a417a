#pragma once
// Shared helpers for the driver <-> emulator tests (real ptys, real threads).
#include <doctest/doctest.h>

#include <Eigen/Core>
#include <memory>
#include <numbers>
#include <string>
#include <utility>

#include "chessarm/arm/driver/arm_driver.hpp"
#include "chessarm/arm/driver/firmware_emulator.hpp"

namespace chessarm::arm::driver::test {

inline constexpr double kDeg = std::numbers::pi / 180.0;

inline Eigen::VectorXd deg(double a, double b, double c, double d, double e, double f) {
  Eigen::VectorXd q(6);
  q << a, b, c, d, e, f;
  return q * kDeg;
}

/// The usual emulator of a driver test: one protocol, no gripper Nano, `time_scale` x real time.
inline EmulatorOptions emulator_options(Protocol protocol, double time_scale,
                                        Ar4Model model = Ar4Model::kMk3) {
  EmulatorOptions o;
  o.protocol = protocol;
  o.model = model;
  o.time_scale = time_scale;
  o.with_gripper = false;
  return o;
}

struct Rig {
  std::unique_ptr<FirmwareEmulator> emu;
  std::unique_ptr<ArmDriver> arm;
};

/// An emulator and a driver of the same protocol, connected (check `status`); with
/// `eo.simulation_clock` the driver runs on the emulator's simulation clock (as `chessarm play`
/// in simulation).
inline Rig make_rig(const EmulatorOptions& eo, Status<DriverError>* status = nullptr,
                    ConnectOptions co = {}) {
  Rig r;
  r.emu = std::make_unique<FirmwareEmulator>(eo);
  r.arm = make_arm_driver(eo.protocol);
  co.model = eo.model;
  co.time_scale = eo.time_scale;
  if (eo.simulation_clock) co.simulation_clock = r.emu->simulation_clock();
  auto s = r.arm->connect(r.emu->device_path(), co);
  if (status) *status = s;
  return r;
}

/// make_rig, the test case failing when the driver does not connect.
inline Rig connected_rig(const EmulatorOptions& eo, ConnectOptions co = {}) {
  Status<DriverError> s;
  Rig r = make_rig(eo, &s, std::move(co));
  REQUIRE_MESSAGE(s, (s ? "" : s.error().message));
  return r;
}

inline const char* kZeroMv =
    "MVA0.000000B0.000000C0.000000D0.000000E0.000000F0.000000";

}  // namespace chessarm::arm::driver::test
