// FirmwareEmulator's motion model: the joints' AccelStepper-like ramps integrated on the
// simulated clock, and the true joint angles the steps reached. The wire is emulator_wire.cpp.
#include <sys/ioctl.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <numbers>

#include "chessarm/arm/driver/firmware_emulator.hpp"
#include "driver/emulator_impl.hpp"

namespace chessarm::arm::driver {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kSubstep = 0.0005;  // integration step [s, simulated]
// Simulation clock, arm at rest: the serving thread wakes at least every 20 ms (poll_once), so
// one wake-up advances the world by at most 50 ms of wall time x time_scale; a longer stall of
// the thread freezes the idle world too (a host's reply timeout on the simulation clock must
// not expire because the emulator was not scheduled).
constexpr double kMaxIdleWakeStepS = 0.05;

}  // namespace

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
    // At rest the world runs on by up to 50 ms of wall time per wake-up, but not past a line
    // that already waits: a wake-up the OS delayed must not age the host's command (the host
    // reads the world's clock, and a jump of it at a stream's start stops the stream).
    const double idle = teensy_input_pending() ? options.max_wake_step_s : kMaxIdleWakeStepS;
    h = std::min(h, std::max(idle, options.max_wake_step_s) * options.time_scale);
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
      if (!moving()) {  // stopped within this wake-up: the rest passes at rest
        sim_t += left;
        break;
      }
    }
    sampled_at_rest = false;
  }
  record_sample();
  if (annin_eb_pending) {
    annin_eb_pending = false;
    annin_send_position("EB");
  }
  if (error_state && sim_t >= next_er_time) {
    teensy_write("ER: Unrecoverable error state entered. Please reset.\r\n");
    next_er_time = sim_t + 1.0;
  }
}

bool FirmwareEmulator::Impl::teensy_input_pending() const {
  int n = 0;
  return teensy.master >= 0 && ::ioctl(teensy.master, FIONREAD, &n) == 0 && n > 0;
}

void FirmwareEmulator::Impl::step(double h) {
  sim_t += h;
  std::array<double, 6> cmd0{}, phys0{};
  for (std::size_t k = 0; k < 6; ++k) {
    cmd0[k] = joints[k].cmd;
    phys0[k] = joints[k].phys;
  }
  if (!estop_latched) {
    for (auto& j : joints) motion_step(j, h);
  }
  if (op.kind != BlockingOp::Kind::kNone) {
    if (options.protocol == Protocol::kRos21) {
      ros_step_op(h);
    } else {
      annin_step_op(h);
    }
  }
  // The steps moved the counters; the plant decides which rotors followed them.
  plant.step(sim_t, h, joints, cmd0, phys0, gripper.holding);
}

// AccelStepper-like motion with the firmware's acceleration (AccelStepper::run: ramp up to
// maxSpeed, brake on the v^2 = 2 a d curve to land on the target; runSpeed: constant speed).
void FirmwareEmulator::Impl::motion_step(SimJoint& j, double h) const {
  const double a = params.max_accel_deg_s2 * accel_scale;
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

}  // namespace chessarm::arm::driver
