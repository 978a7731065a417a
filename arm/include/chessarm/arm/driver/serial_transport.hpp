#pragma once
/// POSIX termios serial transport: raw mode, baud, `\n` framing tolerant of `\r\n`, bounded
/// line length, a timeout on every read, exclusive open, reconnect. Timeouts run on the wall
/// clock (hardware) or on an emulator's SimulationClock with a wall-clock backstop.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "chessarm/arm/driver/errors.hpp"
#include "chessarm/arm/driver/simulation_clock.hpp"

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

  /// Time base of every read timeout (kept across open/close). Empty (the default, real
  /// hardware): a wait of `timeout` is `timeout` of wall time. With an emulator's clock: the
  /// wait ends when the simulated world has advanced `timeout` x clock.time_scale() (the same
  /// wall time while the host keeps up; a serving thread the host OS did not schedule freezes
  /// the world and so cannot fake a timeout), or at the latest after `timeout` + `backstop` of
  /// wall time (a dead emulator still times out). `backstop` must be > 0.
  void set_simulation_clock(std::optional<SimulationClock> clock,
                            std::chrono::milliseconds backstop);
  bool simulated_time() const { return clock_.has_value(); }

  /// When a wait for a reply ends, on this transport's time base (set_simulation_clock).
  struct Deadline {
    std::chrono::milliseconds timeout{0};  ///< as requested [ms]
    std::chrono::steady_clock::time_point wall_start;
    std::chrono::steady_clock::time_point wall_end;  ///< hardware: the end; sim: the backstop
    bool simulated = false;
    double sim_start_s = 0.0;  ///< world time when the wait began [s, simulated]
    double sim_end_s = 0.0;    ///< world time when it ends [s, simulated]
  };
  /// A deadline `timeout` from now (see set_simulation_clock).
  Deadline deadline_after(std::chrono::milliseconds timeout) const;
  /// True once `deadline` has passed.
  bool expired(const Deadline& deadline) const;
  /// "within 200 ms" plus, on the simulation clock, the simulated and wall time that passed
  /// and whether the backstop ended the wait (for timeout messages).
  std::string describe_wait(const Deadline& deadline) const;

  /// Writes all of `bytes` in as few write() calls as the kernel allows.
  /// Errors: kNotConnected, kDisconnected, kIo.
  Status<DriverError> write(std::string_view bytes);

  /// Reads one line terminated by `\n`; a trailing `\r` is removed. Waits at most `timeout`.
  /// Errors: kTimeout (what was received so far is quoted), kDisconnected, kLineTooLong, kIo.
  Expected<std::string, DriverError> read_line(std::chrono::milliseconds timeout) {
    return read_line(deadline_after(timeout));
  }
  /// As above, until `deadline` (several reads can share one deadline).
  Expected<std::string, DriverError> read_line(const Deadline& deadline);

  /// Reads until the received bytes end with `token` (for replies without a terminator, e.g.
  /// the official firmware's `Done`); returns everything up to and including the token, with
  /// leading `\r`/`\n` of previous replies stripped.
  Expected<std::string, DriverError> read_until(std::string_view token,
                                                std::chrono::milliseconds timeout) {
    return read_until(token, deadline_after(timeout));
  }
  Expected<std::string, DriverError> read_until(std::string_view token, const Deadline& deadline);

  /// Discards pending input (kernel buffer and this object's buffer).
  void flush_input();

  std::uint64_t bytes_written() const { return bytes_written_; }
  std::uint64_t bytes_read() const { return bytes_read_; }

 private:
  // Reads whatever is available into buffer_, waiting until `deadline`; false on timeout.
  Status<DriverError> fill(const Deadline& deadline, bool& got_data);

  int fd_ = -1;
  std::string device_;
  SerialOptions options_;
  std::string buffer_;
  std::uint64_t bytes_written_ = 0;
  std::uint64_t bytes_read_ = 0;
  std::optional<SimulationClock> clock_;
  std::chrono::milliseconds backstop_{5000};
};

}  // namespace chessarm::arm::driver
