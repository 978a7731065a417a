#pragma once
/// POSIX termios serial transport: raw mode, baud, `\n` framing tolerant of `\r\n`, bounded
/// line length, a timeout on every read, exclusive open, reconnect.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "chessarm/arm/driver/errors.hpp"

namespace chessarm::arm::driver {

/// Serial line settings.
struct SerialOptions {
  int baud = 115200;             ///< one of the standard termios rates (9600 ... 921600)
  std::size_t max_line = 512;    ///< a reply line longer than this is an error [bytes]
  bool exclusive = true;         ///< TIOCEXCL + flock(LOCK_EX|LOCK_NB) so no second opener
};

/// A byte stream to a firmware board. Not thread-safe: one owner (the driver) at a time.
class SerialTransport {
 public:
  SerialTransport() = default;
  ~SerialTransport();
  SerialTransport(const SerialTransport&) = delete;
  SerialTransport& operator=(const SerialTransport&) = delete;

  /// Opens `device` (e.g. /dev/ttyACM0 or the emulator's pty), raw 8N1 at `options.baud`.
  /// Errors: kOpenFailed (path, errno text), kDeviceBusy (another process has it locked),
  /// kBadArgument (unsupported baud).
  Status<DriverError> open(const std::string& device, const SerialOptions& options = {});
  /// Closes and re-opens the last device with the same options (after an unplug).
  Status<DriverError> reconnect();
  void close();
  bool is_open() const { return fd_ >= 0; }
  const std::string& device() const { return device_; }

  /// Writes all of `bytes` in as few write() calls as the kernel allows.
  /// Errors: kNotConnected, kDisconnected, kIo.
  Status<DriverError> write(std::string_view bytes);

  /// Reads one line terminated by `\n`; a trailing `\r` is removed. Waits at most `timeout`.
  /// Errors: kTimeout (what was received so far is quoted), kDisconnected, kLineTooLong, kIo.
  Expected<std::string, DriverError> read_line(std::chrono::milliseconds timeout);

  /// Reads until the received bytes end with `token` (for replies without a terminator, e.g.
  /// the official firmware's `Done`); returns everything up to and including the token, with
  /// leading `\r`/`\n` of previous replies stripped.
  Expected<std::string, DriverError> read_until(std::string_view token,
                                                std::chrono::milliseconds timeout);

  /// Discards pending input (kernel buffer and this object's buffer).
  void flush_input();

  std::uint64_t bytes_written() const { return bytes_written_; }
  std::uint64_t bytes_read() const { return bytes_read_; }

 private:
  // Reads whatever is available into buffer_, waiting until `deadline`; false on timeout.
  Status<DriverError> fill(std::chrono::steady_clock::time_point deadline, bool& got_data);

  int fd_ = -1;
  std::string device_;
  SerialOptions options_;
  std::string buffer_;
  std::uint64_t bytes_written_ = 0;
  std::uint64_t bytes_read_ = 0;
};

}  // namespace chessarm::arm::driver
