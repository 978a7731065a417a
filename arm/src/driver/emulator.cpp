// FirmwareEmulator: ptys, the serving thread, motion integration, faults, the Nano, accessors.
// Protocol handlers are in emulator_ros.cpp and emulator_annin.cpp.
#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <numbers>
#include <stdexcept>
#include <thread>

#include "chessarm/arm/driver/firmware_emulator.hpp"
#include "driver/emulator_impl.hpp"
#include "driver/emulator_test_access.hpp"
#include "driver/wire.hpp"

namespace chessarm::arm::driver {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kRadToDeg = 180.0 / std::numbers::pi;
constexpr double kSubstep = 0.0005;  // integration step [s, simulated]
// Simulation clock, arm at rest: the serving thread wakes at least every 20 ms (poll_once), so
// one wake-up advances the world by at most 50 ms of wall time x time_scale; a longer stall of
// the thread freezes the idle world too (a host's reply timeout on the simulation clock must
// not expire because the emulator was not scheduled).
constexpr double kMaxIdleWakeStepS = 0.05;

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

// ---------------------------------------------------------------------------------------------
// Construction, ptys

FirmwareEmulator::Impl::Impl(EmulatorOptions o) : options(std::move(o)), params(ar4_params(options.model)) {
  if (!(options.time_scale > 0.0) || !std::isfinite(options.time_scale)) {
    throw std::invalid_argument("emulator.time_scale = " + std::to_string(options.time_scale) +
                                ": must be a finite number > 0");
  }
  if (!(options.max_wake_step_s > 0.0) || !std::isfinite(options.max_wake_step_s)) {
    throw std::invalid_argument("emulator.max_wake_step_s = " +
                                std::to_string(options.max_wake_step_s) +
                                ": must be a finite number > 0 [s]");
  }
  if (!(options.lockstep_s >= 0.0) || !std::isfinite(options.lockstep_s)) {
    throw std::invalid_argument("emulator.lockstep_s = " + std::to_string(options.lockstep_s) +
                                ": must be a finite number >= 0 [s] (0 = no lockstep)");
  }
  Eigen::VectorXd q0 = Eigen::VectorXd::Zero(kAr4Joints);
  if (options.initial_q) {
    if (options.initial_q->size() != kAr4Joints) {
      throw std::invalid_argument("emulator.initial_q has " +
                                  std::to_string(options.initial_q->size()) +
                                  " entries: must have 6");
    }
    q0 = *options.initial_q;
  }
  for (int i = 0; i < kAr4Joints; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const double deg = options.protocol == Protocol::kRos21
                           ? params.ros_sign[k] * q0[i] * kRadToDeg - params.ros_offset_deg[k]
                           : q0[i] * kRadToDeg;
    joints[k].cmd = joints[k].phys = deg;
    joints[k].bias = options.start_calibrated ? 0.0 : deg;
  }
  if (options.nano_firmware == NanoFirmware::kOfficial) gripper.servo_deg = 20.0;
  faults = options.faults;
  fault_fired.assign(faults.size(), false);
  if (::pipe2(wake_pipe, O_CLOEXEC | O_NONBLOCK) != 0) {
    throw std::runtime_error(std::string("emulator: pipe2: ") + std::strerror(errno));
  }
  teensy = open_pty();
  if (options.with_gripper) nano = open_pty();
  clock_state->time_scale = options.time_scale;
  publish_devices();
  wall_last = Clock::now();
  thread = std::thread([this] { run(); });
}

FirmwareEmulator::Impl::~Impl() {
  {
    std::lock_guard<std::mutex> lock(mutex);
    stop = true;
  }
  const char c = 'x';
  [[maybe_unused]] auto r = ::write(wake_pipe[1], &c, 1);
  if (thread.joinable()) thread.join();
  close_pty(teensy);
  close_pty(nano);
  publish_devices();  // a token that outlives the emulator serves no (reusable) pty path
  ::close(wake_pipe[0]);
  ::close(wake_pipe[1]);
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

// ---------------------------------------------------------------------------------------------
// Serving thread

void FirmwareEmulator::Impl::run() {
  for (;;) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (stop) return;
    }
    poll_once();
  }
}

bool FirmwareEmulator::Impl::moving() const {
  if (op.kind != BlockingOp::Kind::kNone) return true;
  for (const auto& j : joints) {
    if (j.mode != SimJoint::Mode::kIdle || j.vel != 0.0) return true;
  }
  return false;
}

bool FirmwareEmulator::Impl::host_driven_motion() const {
  if (op.kind != BlockingOp::Kind::kNone || !teensy_connected || estop_latched) return false;
  // A host waiting for a reply the firmware dropped or delays is not stalled: the arm runs on
  // its last command for the host's whole reply timeout, as on the board.
  if (reply_owed || !delayed.empty()) return false;
  for (const auto& j : joints) {
    if (j.mode == SimJoint::Mode::kTarget) return true;
    if (j.mode == SimJoint::Mode::kVelocity && (j.vcmd != 0.0 || j.vel != 0.0)) return true;
  }
  return false;
}

void FirmwareEmulator::Impl::poll_once() {
  pollfd fds[3];
  int n = 0;
  int timeout_ms = 20;
  {
    std::lock_guard<std::mutex> lock(mutex);
    fds[n++] = {wake_pipe[0], POLLIN, 0};
    if (teensy.master >= 0) fds[n++] = {teensy.master, POLLIN, 0};
    if (nano.master >= 0) fds[n++] = {nano.master, POLLIN, 0};
    if (moving() || !delayed.empty()) timeout_ms = 1;
  }
  ::poll(fds, static_cast<nfds_t>(n), timeout_ms);
  int stall = 0;
  {
    std::lock_guard<std::mutex> lock(mutex);
    std::swap(stall, stall_ms);
  }
  if (stall > 0) std::this_thread::sleep_for(std::chrono::milliseconds(stall));
  std::vector<GripperEvent> fire;
  std::function<void(const GripperEvent&)> callback;
  {
    std::lock_guard<std::mutex> lock(mutex);
    char drain[64];
    while (::read(wake_pipe[0], drain, sizeof drain) > 0) {
    }
    advance_to_now();
    read_teensy();
    read_nano();
    flush_delayed();
    // Published after the replies of this wake-up are written: a host that sees the world's
    // time pass its reply deadline knows every line it sent before was answered (or dropped).
    clock_state->t.store(sim_t, std::memory_order_release);
    fire.swap(pending_callbacks);
    callback = event_callback;
  }
  // Outside the lock: the callback may query the emulator (joint_positions() etc.).
  if (callback) {
    for (const auto& e : fire) callback(e);
  }
}

void FirmwareEmulator::Impl::advance_to_now() {
  const auto now = Clock::now();
  double h = std::chrono::duration<double>(now - wall_last).count() * options.time_scale;
  wall_last = now;
  if (options.simulation_clock && moving()) {
    // A wake-up advances the world by a bounded step: a serving thread that was not scheduled
    // freezes the simulated world (the host's clock is sim_time(), it freezes with it).
    h = std::min(h, options.max_wake_step_s * options.time_scale);
    if (options.lockstep_s > 0.0 && host_driven_motion()) {
      // Lockstep: the arm runs on its last command at most lockstep_s past that command's
      // arrival, then the world waits for the host.
      h = std::min(h, std::max(0.0, last_line_sim_t + options.lockstep_s - sim_t));
    }
  } else if (options.simulation_clock) {
    h = std::min(h, std::max(kMaxIdleWakeStepS, options.max_wake_step_s) * options.time_scale);
  }
  if (h <= 0.0) return;
  if (!moving()) {
    sim_t += h;
  } else {
    double left = h;
    while (left > 0.0) {
      const double dt = std::min(kSubstep, left);
      step(dt);
      left -= dt;
    }
  }
  if (annin_eb_pending) {
    annin_eb_pending = false;
    annin_send_position("EB");
  }
  if (error_state && sim_t >= next_er_time) {
    teensy_write("ER: Unrecoverable error state entered. Please reset.\r\n");
    next_er_time = sim_t + 1.0;
  }
}

void FirmwareEmulator::Impl::step(double h) {
  sim_t += h;
  if (!estop_latched) {
    for (auto& j : joints) motion_step(j, h);
  }
  if (op.kind == BlockingOp::Kind::kNone) return;
  if (options.protocol == Protocol::kRos21) {
    ros_step_op(h);
  } else {
    annin_step_op(h);
  }
}

// AccelStepper-like motion with the firmware's acceleration (AccelStepper::run: ramp up to
// maxSpeed, brake on the v^2 = 2 a d curve to land on the target; runSpeed: constant speed).
void FirmwareEmulator::Impl::motion_step(SimJoint& j, double h) const {
  const double a = params.max_accel_deg_s2;
  switch (j.mode) {
    case SimJoint::Mode::kIdle:
      j.vel = 0.0;
      return;
    case SimJoint::Mode::kConstant:
      j.vel = j.vcmd;
      break;
    case SimJoint::Mode::kVelocity: {
      const double dv = std::clamp(j.vcmd - j.vel, -a * h, a * h);
      j.vel += dv;
      break;
    }
    case SimJoint::Mode::kTarget: {
      const double d = j.target - j.cmd;
      const double dir = d > 0 ? 1.0 : -1.0;
      if (std::abs(d) < 1e-9 && std::abs(j.vel) <= a * h) {
        j.cmd = j.target;
        j.vel = 0.0;
        j.mode = SimJoint::Mode::kIdle;
        return;
      }
      if (j.vel * dir < 0.0) {
        j.vel += dir * std::min(a * h, std::abs(j.vel));  // moving away: brake first
      } else {
        const double brake = std::sqrt(2.0 * a * std::abs(d));
        double speed = std::min(std::abs(j.vel) + a * h, j.vmax);
        if (std::abs(j.vel) > j.vmax) speed = std::max(j.vmax, std::abs(j.vel) - a * h);
        speed = std::min(speed, brake);
        j.vel = dir * speed;
      }
      const double next = j.cmd + j.vel * h;
      if ((j.target - next) * dir <= 0.0 && j.vel * dir >= 0.0) {
        const double moved = j.target - j.cmd;
        j.cmd = j.target;
        if (!j.stalled) j.phys += moved;
        j.vel = 0.0;
        j.mode = SimJoint::Mode::kIdle;
        return;
      }
      break;
    }
  }
  j.cmd += j.vel * h;
  if (!j.stalled) j.phys += j.vel * h;
}

void FirmwareEmulator::Impl::stop_all_motion() {
  for (auto& j : joints) {
    j.mode = SimJoint::Mode::kIdle;
    j.vel = 0.0;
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
  e.closed = pneumatic ? gripper.output8 : gripper.servo_deg < 15.0;
  e.q = true_q();
  if (events.size() < 100000) events.push_back(e);
  if (event_callback) pending_callbacks.push_back(e);  // run after the lock is released
}

Eigen::VectorXd FirmwareEmulator::Impl::true_q() const {
  Eigen::VectorXd q(kAr4Joints);
  for (int i = 0; i < kAr4Joints; ++i) {
    const auto k = static_cast<std::size_t>(i);
    q[i] = options.protocol == Protocol::kRos21
               ? params.ros_sign[k] * (joints[k].phys + params.ros_offset_deg[k]) * kDegToRad
               : joints[k].phys * kDegToRad;
  }
  return q;
}

// ---------------------------------------------------------------------------------------------
// Public API

FirmwareEmulator::FirmwareEmulator(EmulatorOptions options)
    : impl_(std::make_unique<Impl>(std::move(options))) {}
FirmwareEmulator::~FirmwareEmulator() = default;

std::string FirmwareEmulator::device_path() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->teensy.path;
}
std::string FirmwareEmulator::gripper_device_path() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->nano.path;
}
Eigen::VectorXd FirmwareEmulator::joint_positions() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->true_q();
}
Eigen::VectorXd FirmwareEmulator::joint_velocities() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  Eigen::VectorXd qd(kAr4Joints);
  const bool ros = impl_->options.protocol == Protocol::kRos21;
  for (int i = 0; i < kAr4Joints; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const SimJoint& j = impl_->joints[k];
    qd[i] = (j.stalled || impl_->estop_latched ? 0.0 : j.vel) * kDegToRad *
            (ros ? impl_->params.ros_sign[k] : 1);
  }
  return qd;
}
GripperState FirmwareEmulator::gripper_state() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->gripper;
}
std::vector<GripperEvent> FirmwareEmulator::gripper_events() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->events;
}
void FirmwareEmulator::on_gripper_event(std::function<void(const GripperEvent&)> callback) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->event_callback = std::move(callback);
}
void FirmwareEmulator::press_estop() {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->advance_to_now();
  impl_->estop_button = true;
  impl_->press_estop_locked();
}
void FirmwareEmulator::release_estop() {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->estop_button = false;
  if (impl_->options.protocol == Protocol::kAnnin6) impl_->estop_latched = false;
}
bool FirmwareEmulator::estop_latched() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->estop_latched;
}
void FirmwareEmulator::inject(const Fault& fault) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->faults.push_back(fault);
  impl_->fault_fired.push_back(false);
}
void FirmwareEmulator::reset(bool keep_calibration) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  Impl& m = *impl_;
  m.advance_to_now();
  m.model.clear();
  m.error_state = false;
  m.op = BlockingOp{};
  m.estop_latched = false;
  m.stop_all_motion();
  for (auto& j : m.joints) {
    j.cmd = j.phys;
    if (!keep_calibration) j.bias = j.phys;
  }
  m.teensy.rx.clear();
}
void FirmwareEmulator::replug() {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  Impl& m = *impl_;
  if (m.teensy_connected) return;
  m.teensy = Impl::open_pty();
  m.teensy_connected = true;
  m.delayed.clear();
  m.publish_devices();
  const char c = 'x';
  [[maybe_unused]] auto r = ::write(m.wake_pipe[1], &c, 1);
}
std::uint64_t FirmwareEmulator::received_bytes() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->rx_bytes;
}
std::uint64_t FirmwareEmulator::received_lines() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->rx_lines;
}
std::vector<std::string> FirmwareEmulator::received_log() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->log;
}
bool FirmwareEmulator::in_error_state() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->error_state;
}
double FirmwareEmulator::sim_time() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->sim_t;
}
SimulationClock FirmwareEmulator::simulation_clock() const {
  if (!impl_->options.simulation_clock) {
    throw std::logic_error("FirmwareEmulator::simulation_clock(): this emulator was created "
                           "without EmulatorOptions::simulation_clock (its world runs on the "
                           "wall clock)");
  }
  return SimulationClock(impl_->clock_state);
}
const EmulatorOptions& FirmwareEmulator::options() const { return impl_->options; }

void EmulatorTestAccess::stall_serving_thread(FirmwareEmulator& emulator, int wall_ms) {
  std::lock_guard<std::mutex> lock(emulator.impl_->mutex);
  emulator.impl_->stall_ms = std::max(0, wall_ms);
}

// ---------------------------------------------------------------------------------------------
// SimulationClock (simulation_clock.hpp)

double SimulationClock::now_s() const { return state_->t.load(std::memory_order_acquire); }
double SimulationClock::time_scale() const { return state_->time_scale; }
bool SimulationClock::serves(const std::string& device) const {
  std::lock_guard<std::mutex> lock(state_->mutex);
  return std::find(state_->devices.begin(), state_->devices.end(), device) !=
         state_->devices.end();
}
std::string SimulationClock::device() const {
  std::lock_guard<std::mutex> lock(state_->mutex);
  return state_->devices.empty() ? std::string("(no pty)") : state_->devices.front();
}

}  // namespace chessarm::arm::driver
