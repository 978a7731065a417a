#pragma once
/// SimulationClock: the simulated world's clock of one FirmwareEmulator, as a token only the
/// emulator can create (FirmwareEmulator::simulation_clock()). The drivers take it in
/// ConnectOptions / GripperOptions: with it the streamer's trajectory time and every reply
/// timeout run on the world's clock (docs/arm_driver.md "Simulation clock"); without it (real
/// hardware) they run on the wall clock. Because no other code can make one, and a driver
/// refuses to connect with it to any device but that emulator's own ptys, real hardware can
/// never be driven on the simulation clock.

#include <memory>
#include <string>

namespace chessarm::arm::driver {

class FirmwareEmulator;

namespace detail {
struct SimClockState;  // defined by the emulator (arm/src/driver/emulator_impl.hpp)
}

/// A copyable handle on an emulator's simulated clock. It stays valid after the emulator is
/// destroyed (the clock then stands still, so waits on it end by their wall-clock backstop).
/// Thread-safe.
class SimulationClock {
 public:
  /// Simulated time since the emulator started [s]. Published by the emulator's serving
  /// thread after it has answered the lines received up to then.
  double now_s() const;
  /// Simulated seconds per wall second (EmulatorOptions::time_scale), > 0.
  double time_scale() const;
  /// True when `device` is one of the emulator's current pty slaves (Teensy or Nano).
  bool serves(const std::string& device) const;
  /// The emulator's current Teensy pty (for error messages).
  std::string device() const;

 private:
  friend class FirmwareEmulator;
  explicit SimulationClock(std::shared_ptr<const detail::SimClockState> state)
      : state_(std::move(state)) {}
  std::shared_ptr<const detail::SimClockState> state_;
};

}  // namespace chessarm::arm::driver
