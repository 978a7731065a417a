#pragma once
/// Error codes of the AR4 serial drivers (transport, firmware protocols, streamer, gripper).

#include <string>

#include "chessarm/common/expected.hpp"

namespace chessarm::arm::driver {

/// What went wrong on the arm link. Every error also carries a human message that names the
/// device, command, joint or value involved.
enum class DriverErrorCode {
  kNotConnected,         ///< no device open (connect() not called or failed)
  kOpenFailed,           ///< the device path could not be opened or configured (termios)
  kDeviceBusy,           ///< another process holds the device (flock / TIOCEXCL)
  kIo,                   ///< read/write failed with an errno other than a hang-up
  kTimeout,              ///< no (complete) reply within the exchange's timeout
  kDisconnected,         ///< the device hung up (USB unplugged, emulator gone)
  kLineTooLong,          ///< a reply line exceeded the bounded line length
  kGarbled,              ///< a reply could not be parsed (corrupted bytes)
  kUnexpectedReply,      ///< a well-formed reply of the wrong kind (e.g. JP where ES was due)
  kHandshakeFailed,      ///< ST reply reports a version or model mismatch
  kFirmwareError,        ///< the firmware sent an `ER...` line (message quotes it)
  kEstop,                ///< the E-stop is latched (ES1, EB flag) or could not be reset
  kTrackingError,        ///< measured joints left the planned trajectory's tolerance
  kTrajectoryRejected,   ///< check_limits (or a shape check) refused the trajectory
  kCalibrationFailed,    ///< calibration reported failure
  kCollision,            ///< Annin firmware flagged encoder deviation (EC flags)
  kUnsupported,          ///< the command does not exist in this firmware protocol
  kBadArgument,          ///< a caller argument is invalid (message names it)
  kNoGripper,            ///< gripper command without an attached gripper link
};

using DriverError = Error<DriverErrorCode>;

/// Stable lower-case name of a code, e.g. "timeout" (for logs, --json output).
const char* to_string(DriverErrorCode code);

}  // namespace chessarm::arm::driver
