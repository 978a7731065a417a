// FirmwareEmulator's wire: the two ptys (Teensy, Nano), what is written to and read from them,
// the injected link faults, and the Nano sketches. Protocol handlers are emulator_ros.cpp and
// emulator_annin.cpp; the motion model is emulator_motion.cpp.
#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <thread>

#include "chessarm/arm/driver/firmware_emulator.hpp"
#include "driver/emulator_impl.hpp"
#include "driver/wire.hpp"

namespace chessarm::arm::driver {
namespace {
using Clock = std::chrono::steady_clock;
}  // namespace

// ---------------------------------------------------------------------------------------------
// Faults

Fault parse_fault(const std::string& text) {
  const std::string rule =
      "must be drop[@N], garble[@N], delay:MS[@N], disconnect[@N], estop[@N] or stall:J[@N]";
  Fault f;
  std::string head = text;
  const auto at = text.find('@');
  if (at != std::string::npos) {
    head = text.substr(0, at);
    const std::string n = text.substr(at + 1);
    char* end = nullptr;
    const long long v = std::strtoll(n.c_str(), &end, 10);
    if (n.empty() || *end != '\0' || v < 0) {
      throw std::invalid_argument("fault '" + text + "': the line count after '@' must be a "
                                  "non-negative integer");
    }
    f.after_command = static_cast<std::uint64_t>(v);
  }
  std::string kind = head, arg;
  const auto colon = head.find(':');
  if (colon != std::string::npos) {
    kind = head.substr(0, colon);
    arg = head.substr(colon + 1);
  }
  auto int_arg = [&](int lo, int hi) {
    char* end = nullptr;
    const long v = std::strtol(arg.c_str(), &end, 10);
    if (arg.empty() || *end != '\0' || v < lo || v > hi) {
      throw std::invalid_argument("fault '" + text + "': argument '" + arg + "' must be an "
                                  "integer in [" + std::to_string(lo) + ", " +
                                  std::to_string(hi) + "]");
    }
    return static_cast<int>(v);
  };
  if (kind == "drop" && arg.empty()) {
    f.kind = Fault::Kind::kDropReply;
  } else if (kind == "garble" && arg.empty()) {
    f.kind = Fault::Kind::kGarble;
  } else if (kind == "delay") {
    f.kind = Fault::Kind::kDelay;
    f.delay_ms = int_arg(1, 600000);
  } else if (kind == "disconnect" && arg.empty()) {
    f.kind = Fault::Kind::kDisconnect;
  } else if (kind == "estop" && arg.empty()) {
    f.kind = Fault::Kind::kEstop;
  } else if (kind == "stall") {
    f.kind = Fault::Kind::kStall;
    f.joint = int_arg(1, 6);
  } else {
    throw std::invalid_argument("fault '" + text + "': " + rule);
  }
  return f;
}

std::string to_string(const Fault& f) {
  std::string s;
  switch (f.kind) {
    case Fault::Kind::kDropReply: s = "drop"; break;
    case Fault::Kind::kGarble: s = "garble"; break;
    case Fault::Kind::kDelay: s = "delay:" + std::to_string(f.delay_ms); break;
    case Fault::Kind::kDisconnect: s = "disconnect"; break;
    case Fault::Kind::kEstop: s = "estop"; break;
    case Fault::Kind::kStall: s = "stall:" + std::to_string(f.joint); break;
  }
  return s + "@" + std::to_string(f.after_command);
}

void FirmwareEmulator::Impl::publish_devices() {
  std::lock_guard<std::mutex> lock(clock_state->mutex);
  clock_state->devices.clear();
  if (teensy.master >= 0) clock_state->devices.push_back(teensy.path);
  if (nano.master >= 0) clock_state->devices.push_back(nano.path);
}

Pty FirmwareEmulator::Impl::open_pty() {
  Pty p;
  p.master = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (p.master < 0) throw std::runtime_error(std::string("posix_openpt: ") + std::strerror(errno));
  if (::grantpt(p.master) != 0 || ::unlockpt(p.master) != 0) {
    const int e = errno;
    ::close(p.master);
    throw std::runtime_error(std::string("grantpt/unlockpt: ") + std::strerror(e));
  }
  char name[128];
  if (::ptsname_r(p.master, name, sizeof name) != 0) {
    const int e = errno;
    ::close(p.master);
    throw std::runtime_error(std::string("ptsname_r: ") + std::strerror(e));
  }
  p.path = name;
  // Hold the slave open in raw mode: no echo of our own replies back into the master, and no
  // EIO on the master while the driver has the device closed.
  p.slave_hold = ::open(name, O_RDWR | O_NOCTTY | O_CLOEXEC | O_NONBLOCK);
  if (p.slave_hold >= 0) {
    termios tio{};
    if (::tcgetattr(p.slave_hold, &tio) == 0) {
      ::cfmakeraw(&tio);
      ::tcsetattr(p.slave_hold, TCSANOW, &tio);
    }
  }
  ::fcntl(p.master, F_SETFL, ::fcntl(p.master, F_GETFL) | O_NONBLOCK);
  return p;
}

void FirmwareEmulator::Impl::close_pty(Pty& p) {
  if (p.master >= 0) ::close(p.master);
  if (p.slave_hold >= 0) ::close(p.slave_hold);
  p.master = p.slave_hold = -1;
  p.rx.clear();
}

void FirmwareEmulator::Impl::raw_write(const Pty& p, const std::string& bytes) {
  if (p.master < 0) return;
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(p.master, bytes.data() + done, bytes.size() - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else {
      return;  // nobody reading and the buffer is full: bytes are lost, as on a real USB link
    }
  }
}

void FirmwareEmulator::Impl::teensy_write(std::string bytes) {
  ++teensy_writes;
  if (!teensy_connected) return;
  if (drop_next > 0) {
    --drop_next;
    reply_owed = true;
    return;
  }
  if (garble_next > 0) {
    --garble_next;
    // Corrupt the payload but keep the terminator, like noise on the line.
    for (char& c : bytes) {
      if (c != '\r' && c != '\n') c = static_cast<char>(static_cast<unsigned char>(c) ^ 0x5A);
    }
  }
  if (delay_ms > 0) {
    delayed.emplace_back(Clock::now() + std::chrono::milliseconds(delay_ms), std::move(bytes));
    return;
  }
  raw_write(teensy, bytes);
}

void FirmwareEmulator::Impl::flush_delayed() {
  const auto now = Clock::now();
  while (!delayed.empty() && delayed.front().first <= now) {
    raw_write(teensy, delayed.front().second);
    delayed.pop_front();
  }
}

void FirmwareEmulator::Impl::apply_faults_for_line() {
  for (std::size_t i = 0; i < faults.size(); ++i) {
    if (fault_fired[i]) continue;
    const Fault& f = faults[i];
    if (f.after_command != 0 && rx_lines < f.after_command) continue;
    fault_fired[i] = true;
    switch (f.kind) {
      case Fault::Kind::kDropReply: ++drop_next; break;
      case Fault::Kind::kGarble: ++garble_next; break;
      case Fault::Kind::kDelay: delay_ms = f.delay_ms; break;
      case Fault::Kind::kDisconnect:
        close_pty(teensy);
        teensy_connected = false;
        publish_devices();  // a closed pty's number may be reused: the token no longer serves it
        break;
      case Fault::Kind::kEstop:
        estop_button = true;
        press_estop_locked();
        break;
      case Fault::Kind::kStall: joints[static_cast<std::size_t>(f.joint - 1)].stalled = true; break;
    }
  }
}

void FirmwareEmulator::Impl::press_estop_locked() {
  estop_latched = true;
  for (auto& j : joints) j.vel = 0.0;
  if (options.protocol == Protocol::kAnnin6 && op.kind == BlockingOp::Kind::kNone &&
      !error_state) {
    annin_eb_pending = true;
  }
}

void FirmwareEmulator::Impl::read_teensy() {
  if (teensy.master < 0) return;
  char buf[1024];
  for (;;) {
    const ssize_t n = ::read(teensy.master, buf, sizeof buf);
    if (n <= 0) break;
    rx_bytes += static_cast<std::uint64_t>(n);
    teensy.rx.append(buf, static_cast<std::size_t>(n));
  }
  // The firmware reads input only outside its blocking routines and never in STATE_ERR.
  while (op.kind == BlockingOp::Kind::kNone && teensy.master >= 0) {
    const auto nl = teensy.rx.find('\n');
    if (nl == std::string::npos) break;
    std::string line = teensy.rx.substr(0, nl + 1);
    teensy.rx.erase(0, nl + 1);
    on_teensy_line(line);
  }
  if (teensy.rx.size() > 4096) teensy.rx.erase(0, teensy.rx.size() - 4096);
}

void FirmwareEmulator::Impl::on_teensy_line(const std::string& line) {
  ++rx_lines;
  last_line_sim_t = sim_t;
  reply_owed = false;
  std::string logged = line;
  while (!logged.empty() && (logged.back() == '\n' || logged.back() == '\r')) logged.pop_back();
  if (log.size() < 200000) log.push_back(logged);
  apply_faults_for_line();
  if (!teensy_connected) return;
  const std::uint64_t writes = teensy_writes;
  if (options.protocol == Protocol::kRos21) {
    if (error_state) return;  // stateERR() never reads the serial port
    ros_line(line);
  } else {
    annin_line(line);
  }
  // A line left unanswered (unknown header, a blocking routine's reply still to come): the
  // host waits for it, it is not stalled, so lockstep must not freeze the world meanwhile.
  if (teensy_writes == writes) reply_owed = true;
}

void FirmwareEmulator::Impl::read_nano() {
  if (nano.master < 0) return;
  char buf[512];
  for (;;) {
    const ssize_t n = ::read(nano.master, buf, sizeof buf);
    if (n <= 0) break;
    nano.rx.append(buf, static_cast<std::size_t>(n));
  }
  for (;;) {
    const auto nl = nano.rx.find('\n');
    if (nl == std::string::npos) break;
    std::string line = nano.rx.substr(0, nl);
    nano.rx.erase(0, nl + 1);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    nano_line(line);
  }
  if (nano.rx.size() > 4096) nano.rx.clear();
}

// Nano sketches (ar4.md §3.3): ROS AR4_nano 0.1.0 answers with println; the official v1.3
// sketch prints "Servo Done" / "Done" without a newline.
void FirmwareEmulator::Impl::nano_line(const std::string& line) {
  const bool ros = options.nano_firmware == NanoFirmware::kRos;
  const std::string eol = ros ? "\r\n" : "";
  const std::string f = line.substr(0, 2);
  if (f == "ST" && ros) {
    raw_write(nano, "0.1.0\r\n");
  } else if (f == "SV") {
    const auto p = line.find('P');
    double deg = 0;
    if (p == std::string::npos || !wire::parse_number(line.substr(p + 1), deg)) return;
    gripper.servo_deg = std::clamp(std::trunc(deg), 0.0, 180.0);  // servo.write(int)
    gripper.holding = gripper.servo_deg <= options.plant.holding_servo_deg;
    gripper_event(false);
    raw_write(nano, ros ? "Done\r\n" : "Servo Done");
  } else if (f == "SP" && ros) {
    raw_write(nano, wire::format("%d\r\n", static_cast<int>(gripper.servo_deg)));
  } else if (f == "ON" || f == "OF") {
    std::string rest = line.substr(2);
    if (!rest.empty() && rest[0] == ' ') rest.erase(0, 1);
    double pin = 0;
    if (rest.size() < 2 || rest[0] != 'X' || !wire::parse_number(rest.substr(1), pin)) return;
    if (static_cast<int>(pin) == 8) {
      gripper.output8 = (f == "ON");
      gripper.holding = gripper.output8;
      gripper_event(true);
    }
    raw_write(nano, "Done" + eol);
  }
}

void FirmwareEmulator::Impl::gripper_event(bool pneumatic) {
  GripperEvent e;
  e.sim_time_s = sim_t;
  e.servo_deg = gripper.servo_deg;
  e.pneumatic = pneumatic;
  e.closed = gripper.holding;
  e.q = true_q();
  if (events.size() < 100000) events.push_back(e);
  if (event_callback) pending_callbacks.push_back(e);  // run after the lock is released
}

}  // namespace chessarm::arm::driver
