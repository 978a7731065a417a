// FirmwareEmulator: construction, the serving thread and the public API (the SimulationClock
// the drivers read is simulation_clock.cpp).
// The wire (ptys, faults, the Nano) is emulator_wire.cpp, the motion model emulator_motion.cpp,
// the protocol handlers emulator_ros.cpp and emulator_annin.cpp.
#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>


#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <numbers>
#include <stdexcept>
#include <thread>

#include "chessarm/arm/driver/firmware_emulator.hpp"
#include "driver/emulator_impl.hpp"
#include "driver/emulator_test_access.hpp"

namespace chessarm::arm::driver {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kRadToDeg = 180.0 / std::numbers::pi;

}  // namespace

// ---------------------------------------------------------------------------------------------
// Construction, ptys

FirmwareEmulator::Impl::Impl(EmulatorOptions o)
    : options(std::move(o)), params(ar4_params(options.model)), plant(options, params) {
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
    qd[i] = (j.stalled || j.out_of_step || impl_->estop_latched ? 0.0 : j.vel) * kDegToRad *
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
void FirmwareEmulator::Impl::record_sample() {
  // While moving after every wake-up, then once at rest (the pose the arm stopped in).
  if (!options.record_joint_samples || (sampled_at_rest && !moving())) return;
  if (!moving()) sampled_at_rest = true;
  if (joint_samples.size() >= (std::size_t{1} << 20)) joint_samples.pop_front();
  joint_samples.push_back({sim_t, true_q()});
}

std::vector<JointSample> FirmwareEmulator::take_joint_samples() {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  std::vector<JointSample> out(impl_->joint_samples.begin(), impl_->joint_samples.end());
  impl_->joint_samples.clear();
  return out;
}
void FirmwareEmulator::set_accel_scale(double scale) {
  if (!(scale > 0.0) || !std::isfinite(scale)) {
    throw std::invalid_argument("emulator accel scale = " + std::to_string(scale) +
                                ": must be > 0 and finite");
  }
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->advance_to_now();
  impl_->accel_scale = scale;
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
  m.plant.resync(m.joints);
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
PlantReport FirmwareEmulator::plant_report() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->plant.report(impl_->joints);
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

}  // namespace chessarm::arm::driver
