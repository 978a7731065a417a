#include "chessarm/arm/driver/serial_transport.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/file.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <limits>

#include "driver/wire.hpp"

namespace chessarm::arm::driver {
namespace {

using Clock = std::chrono::steady_clock;
using Code = DriverErrorCode;
using wire::quote;

bool baud_constant(int baud, speed_t& out) {
  switch (baud) {
    case 9600: out = B9600; return true;
    case 19200: out = B19200; return true;
    case 38400: out = B38400; return true;
    case 57600: out = B57600; return true;
    case 115200: out = B115200; return true;
    case 230400: out = B230400; return true;
    case 460800: out = B460800; return true;
    case 921600: out = B921600; return true;
    default: return false;
  }
}

}  // namespace

SerialTransport::~SerialTransport() { close(); }

Status<DriverError> SerialTransport::open(const std::string& device, const SerialOptions& options) {
  close();
  speed_t speed{};
  if (!baud_constant(options.baud, speed)) {
    return fail(Code::kBadArgument, "serial baud = " + std::to_string(options.baud) +
                                        ": must be one of 9600, 19200, 38400, 57600, 115200, "
                                        "230400, 460800, 921600");
  }
  const int fd = ::open(device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    return fail(Code::kOpenFailed, "cannot open " + device + ": " + std::strerror(errno));
  }
  if (options.exclusive) {
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int e = errno;
      ::close(fd);
      if (e == EWOULDBLOCK) {
        return fail(Code::kDeviceBusy, device + " is in use by another process (flock)");
      }
      return fail(Code::kOpenFailed, "cannot lock " + device + ": " + std::strerror(e));
    }
    if (::ioctl(fd, TIOCEXCL) != 0 && errno != ENOTTY) {
      const int e = errno;
      ::close(fd);
      return fail(Code::kOpenFailed, "TIOCEXCL on " + device + ": " + std::strerror(e));
    }
  }
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0) {
    const int e = errno;
    ::close(fd);
    return fail(Code::kOpenFailed, device + " is not a serial device (tcgetattr: " +
                                       std::strerror(e) + ")");
  }
  ::cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CRTSCTS);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  ::cfsetispeed(&tio, speed);
  ::cfsetospeed(&tio, speed);
  if (::tcsetattr(fd, TCSANOW, &tio) != 0) {
    const int e = errno;
    ::close(fd);
    return fail(Code::kOpenFailed, "cannot configure " + device + " (tcsetattr: " +
                                       std::strerror(e) + ")");
  }
  fd_ = fd;
  device_ = device;
  options_ = options;
  buffer_.clear();
  return {};
}

Status<DriverError> SerialTransport::reconnect() {
  if (device_.empty()) return fail(Code::kNotConnected, "reconnect: no device was ever opened");
  const std::string device = device_;
  const SerialOptions options = options_;
  return open(device, options);
}

void SerialTransport::close() {
  if (fd_ >= 0) {
    ::flock(fd_, LOCK_UN);
    ::close(fd_);
  }
  fd_ = -1;
  buffer_.clear();
}

Status<DriverError> SerialTransport::write(std::string_view bytes) {
  if (fd_ < 0) return fail(Code::kNotConnected, "write: serial device not open");
  std::size_t done = 0;
  const auto deadline = Clock::now() + std::chrono::milliseconds(1000);
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      bytes_written_ += static_cast<std::uint64_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      if (Clock::now() > deadline) {
        return fail(Code::kTimeout, "write to " + device_ + ": output blocked for 1000 ms");
      }
      pollfd p{fd_, POLLOUT, 0};
      ::poll(&p, 1, 10);
      continue;
    }
    if (n < 0 && (errno == EIO || errno == ENXIO || errno == EPIPE || errno == ENODEV)) {
      return fail(Code::kDisconnected, device_ + " hung up while writing (" +
                                           std::strerror(errno) + ")");
    }
    return fail(Code::kIo, "write to " + device_ + ": " + std::strerror(errno));
  }
  return {};
}

void SerialTransport::set_simulation_clock(std::optional<SimulationClock> clock,
                                           std::chrono::milliseconds backstop) {
  clock_ = std::move(clock);
  backstop_ = backstop.count() > 0 ? backstop : std::chrono::milliseconds(5000);
}

SerialTransport::Deadline SerialTransport::deadline_after(std::chrono::milliseconds timeout) const {
  Deadline d;
  d.timeout = timeout;
  d.wall_start = Clock::now();
  if (!clock_) {
    d.wall_end = d.wall_start + timeout;
    return d;
  }
  d.simulated = true;
  d.sim_start_s = clock_->now_s();
  d.sim_end_s = d.sim_start_s +
                std::chrono::duration<double>(timeout).count() * clock_->time_scale();
  d.wall_end = d.wall_start + timeout + backstop_;
  return d;
}

bool SerialTransport::expired(const Deadline& d) const {
  if (Clock::now() >= d.wall_end) return true;
  return d.simulated && clock_ && clock_->now_s() >= d.sim_end_s;
}

std::string SerialTransport::describe_wait(const Deadline& d) const {
  std::string s = "within " + std::to_string(d.timeout.count()) + " ms";
  if (!d.simulated) return s;
  const double wall = std::chrono::duration<double>(Clock::now() - d.wall_start).count();
  const double sim = clock_ ? clock_->now_s() - d.sim_start_s : 0.0;
  const double scale = clock_ ? clock_->time_scale() : 1.0;
  if (sim < d.sim_end_s - d.sim_start_s) {
    return s + wire::format(" + the %.1f s wall-clock backstop: the simulation clock advanced "
                            "only %.3f of %.3f s in %.3f s of wall time (is the emulator "
                            "serving?)",
                            std::chrono::duration<double>(backstop_).count(), sim,
                            d.sim_end_s - d.sim_start_s, wall);
  }
  return s + wire::format(" of simulation time (%.3f s simulated at time scale %g, %.3f s wall)",
                          sim, scale, wall);
}

Status<DriverError> SerialTransport::fill(const Deadline& deadline, bool& got_data) {
  got_data = false;
  if (fd_ < 0) return fail(Code::kNotConnected, "read: serial device not open");
  // Raw mode with VMIN = VTIME = 0: read() returns 0 both for "nothing yet" and on a hung-up
  // tty, so a hang-up is recognised by poll()'s POLLHUP/POLLERR followed by an empty read.
  bool hangup = false;
  for (;;) {
    char buf[512];
    const ssize_t n = ::read(fd_, buf, sizeof buf);
    if (n > 0) {
      buffer_.append(buf, static_cast<std::size_t>(n));
      bytes_read_ += static_cast<std::uint64_t>(n);
      got_data = true;
      return {};
    }
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno == EIO || errno == ENXIO || errno == ENODEV) {
        return fail(Code::kDisconnected, device_ + " hung up (" + std::strerror(errno) + ")");
      }
      if (errno != EAGAIN && errno != EWOULDBLOCK) {
        return fail(Code::kIo, "read from " + device_ + ": " + std::strerror(errno));
      }
    }
    if (hangup) return fail(Code::kDisconnected, device_ + " hung up");
    if (expired(deadline)) return {};
    const auto left = std::chrono::duration_cast<std::chrono::microseconds>(deadline.wall_end -
                                                                            Clock::now())
                          .count();
    // On the simulation clock the world's time is checked every 5 ms of wall time.
    const long long slice = deadline.simulated ? std::min<long long>(left, 5000) : left;
    pollfd p{fd_, POLLIN, 0};
    // poll takes int milliseconds: a timeout beyond INT_MAX ms (24.8 days) waits in slices.
    const long long ms = std::min<long long>((std::max<long long>(slice, 0) + 999) / 1000,
                                             std::numeric_limits<int>::max());
    const int r = ::poll(&p, 1, static_cast<int>(ms));
    if (r < 0 && errno != EINTR) {
      return fail(Code::kIo, "poll on " + device_ + ": " + std::strerror(errno));
    }
    if (r > 0 && (p.revents & (POLLHUP | POLLERR | POLLNVAL))) hangup = true;
  }
}

Expected<std::string, DriverError> SerialTransport::read_line(const Deadline& deadline) {
  for (;;) {
    const auto nl = buffer_.find('\n');
    if (nl != std::string::npos) {
      std::string line = buffer_.substr(0, nl);
      buffer_.erase(0, nl + 1);
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (line.size() > options_.max_line) {
        return fail(Code::kLineTooLong, "reply line of " + std::to_string(line.size()) +
                                            " bytes exceeds the limit of " +
                                            std::to_string(options_.max_line));
      }
      return line;
    }
    if (buffer_.size() > options_.max_line) {
      const std::string head = buffer_.substr(0, 40);
      buffer_.clear();
      return fail(Code::kLineTooLong, "more than " + std::to_string(options_.max_line) +
                                          " bytes without a newline from " + device_ +
                                          ", starting " + quote(head));
    }
    bool got = false;
    if (auto s = fill(deadline, got); !s) return Unexpected<DriverError>(s.error());
    if (!got && expired(deadline)) {
      return fail(Code::kTimeout, "no reply line from " + device_ + " " + describe_wait(deadline) +
                                      (buffer_.empty() ? std::string(" (nothing received)")
                                                       : ", partial " + quote(buffer_)));
    }
  }
}

Expected<std::string, DriverError> SerialTransport::read_until(std::string_view token,
                                                               const Deadline& deadline) {
  for (;;) {
    std::size_t start = 0;
    while (start < buffer_.size() && (buffer_[start] == '\r' || buffer_[start] == '\n')) ++start;
    if (start > 0) buffer_.erase(0, start);
    const auto pos = buffer_.find(token);
    if (pos != std::string::npos) {
      std::string out = buffer_.substr(0, pos + token.size());
      buffer_.erase(0, pos + token.size());
      return out;
    }
    if (buffer_.size() > options_.max_line) {
      const std::string head = buffer_.substr(0, 40);
      buffer_.clear();
      return fail(Code::kLineTooLong, "more than " + std::to_string(options_.max_line) +
                                          " bytes without '" + std::string(token) + "' from " +
                                          device_ + ", starting " + quote(head));
    }
    bool got = false;
    if (auto s = fill(deadline, got); !s) return Unexpected<DriverError>(s.error());
    if (!got && expired(deadline)) {
      return fail(Code::kTimeout, "no '" + std::string(token) + "' from " + device_ + " " +
                                      describe_wait(deadline) +
                                      (buffer_.empty() ? std::string(" (nothing received)")
                                                       : ", got " + quote(buffer_)));
    }
  }
}

void SerialTransport::flush_input() {
  buffer_.clear();
  if (fd_ < 0) return;
  ::tcflush(fd_, TCIFLUSH);
  char buf[512];
  while (::read(fd_, buf, sizeof buf) > 0) {
  }
}

}  // namespace chessarm::arm::driver
