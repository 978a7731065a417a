#pragma once
// Test hooks of FirmwareEmulator (not installed, not part of the public API): for tests that
// need to misbehave the emulator itself. tests/arm adds arm/src to its include path.
#include "chessarm/arm/driver/firmware_emulator.hpp"

namespace chessarm::arm::driver {

struct EmulatorTestAccess {
  /// The serving thread sleeps `wall_ms` at its next wake-up, outside its lock, like a thread
  /// the host OS did not schedule (a stall of the simulator itself). wall_ms < 0 counts as 0.
  static void stall_serving_thread(FirmwareEmulator& emulator, int wall_ms);
};

}  // namespace chessarm::arm::driver
