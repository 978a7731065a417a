// The emulator's stepper plant: the generated inverse dynamics of the AR4 against its stepper
// drives (docs/arm_driver.md "Plant: lost steps").
#include "driver/emulator_plant.hpp"

#include <cmath>
#include <mutex>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "chessarm/arm/generated/ar4_mk1.hpp"
#include "chessarm/arm/generated/ar4_mk2.hpp"
#include "chessarm/arm/generated/ar4_mk3.hpp"
#include "driver/emulator_impl.hpp"
#include "driver/emulator_test_access.hpp"

namespace chessarm::arm::driver {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
// A hybrid stepper's torque repeats every rotor tooth pitch, 4 full steps (7.2 deg of a
// 200-step motor, research/ar4.md §2.2-2.3: 400 half steps per revolution before ARCS 6.1), so
// a rotor that slips comes to rest a whole number of 4-full-step cycles off
// (electronics.stackexchange.com/questions/717161).
constexpr double kCycleMotorDeg = 4.0 * 1.8;
// A change of the step rate within one 0.5 ms substep by more than this [rpm of the motor] is
// an unramped start or stop (AccelStepper runSpeed at a new speed, an E-stop), not a ramp:
// the firmwares' ramps change it by < 0.1 rpm per substep (30 deg/s^2 at J1's 40:1).
constexpr double kJumpRpm = 10.0;
// Shorter substeps (the floating-point rest of a wake-up's time) are not evaluated [s].
constexpr double kMinSubstepS = 1e-6;

Ar4Variant variant_of(Ar4Model m) {
  switch (m) {
    case Ar4Model::kMk1: return Ar4Variant::kMk1;
    case Ar4Model::kMk2: return Ar4Variant::kMk2;
    case Ar4Model::kMk3: break;
  }
  return Ar4Variant::kMk3;
}

void check_payload(const Payload& p, const char* name) {
  if (!(p.mass_kg >= 0.0 && std::isfinite(p.mass_kg)) || !p.p_EC.allFinite() ||
      !p.I_C.allFinite()) {
    throw std::invalid_argument(std::string("emulator.plant.") + name + ": mass " +
                                std::to_string(p.mass_kg) +
                                " kg: must be finite and >= 0, with a finite centre and inertia");
  }
}

}  // namespace

StepperPlant::StepperPlant(const EmulatorOptions& o, const Ar4Params& p)
    : options_(o.plant), drives_(ar4_stepper_limits(variant_of(o.model))) {
  const bool ros = o.protocol == Protocol::kRos21;
  for (std::size_t k = 0; k < 6; ++k) {
    sign_[k] = ros ? p.ros_sign[k] : 1;
    offset_deg_[k] = ros ? p.ros_offset_deg[k] : 0.0;
  }
  if (!(options_.torque_scale > 0.0) || !std::isfinite(options_.torque_scale)) {
    throw std::invalid_argument("emulator.plant.torque_scale = " +
                                std::to_string(options_.torque_scale) +
                                ": must be a finite number > 0");
  }
  if (!(options_.pull_in_rpm > 0.0) || !std::isfinite(options_.pull_in_rpm)) {
    throw std::invalid_argument("emulator.plant.pull_in_rpm = " +
                                std::to_string(options_.pull_in_rpm) +
                                ": must be a finite number > 0 [rpm]");
  }
  if (!(options_.holding_servo_deg >= 0.0 && options_.holding_servo_deg <= 180.0)) {
    throw std::invalid_argument("emulator.plant.holding_servo_deg = " +
                                std::to_string(options_.holding_servo_deg) +
                                ": must be in [0, 180] deg (the servo's range)");
  }
  check_payload(options_.payload, "payload");
  check_payload(options_.closed_payload, "closed_payload");
  switch (o.model) {
    case Ar4Model::kMk1: id_ = &generated::ar4_mk1::inverse_dynamics_payload; break;
    case Ar4Model::kMk2: id_ = &generated::ar4_mk2::inverse_dynamics_payload; break;
    case Ar4Model::kMk3: id_ = &generated::ar4_mk3::inverse_dynamics_payload; break;
  }
  payload_ = options_.payload.params();
  payload_closed_ = (options_.payload + options_.closed_payload).params();
  for (std::size_t k = 0; k < 6; ++k) cycle_deg_[k] = kCycleMotorDeg / drives_.joints[k].ratio;
}

double StepperPlant::motor_rpm(int k, double joint_deg_s) const {
  return std::abs(joint_deg_s) / 6.0 * drives_.joints[static_cast<std::size_t>(k)].ratio;
}

void StepperPlant::fall_out(int k, SimJoint& j, double phys0, int dir) {
  j.out_of_step = true;
  j.phys = phys0;
  slip_dir_[static_cast<std::size_t>(k)] = dir;
  ++losses_[static_cast<std::size_t>(k)];
}

void StepperPlant::step(double t, double h, std::array<SimJoint, 6>& joints, const std::array<double, 6>& cmd0,
                        const std::array<double, 6>& phys0, bool gripper_closed) {
  if (!options_.enabled) return;
  // The substep before this one was simulated: its step rate is the previous one. Else the
  // arm was at rest in between (the emulator does not step an arm at rest).
  const bool contiguous = std::abs(t - h - t_last_) < 1e-9;
  const double h_last = contiguous ? h_last_ : h;
  t_last_ = t;
  h_last_ = h;
  if (h < kMinSubstepS) {
    // The rounding rest of a wake-up's time: too short to tell a speed from its steps.
    for (std::size_t k = 0; k < 6; ++k) {
      if (joints[k].out_of_step) joints[k].phys = phys0[k];
    }
    h_last_ = h_last + h;  // counted with the substep before
    return;
  }
  bool still = true;  // no step train moved in this substep or the last, every rotor in step
  for (std::size_t k = 0; k < 6; ++k) {
    still = still && joints[k].cmd == cmd0[k] && (!contiguous || v_prev_[k] == 0.0) &&
            !joints[k].out_of_step;
  }
  if (still) {
    v_prev_ = {};
    return;
  }
  std::array<double, 6> q{}, qd{}, qdd{}, tau{};
  for (int i = 0; i < 6; ++i) {
    const auto k = static_cast<std::size_t>(i);
    SimJoint& j = joints[k];
    const double vf = (j.cmd - cmd0[k]) / h;  // step-train speed [deg/s]
    const double vp = contiguous ? v_prev_[k] : 0.0;
    v_prev_[k] = vf;
    double v = vf;
    // vf and vp are mean speeds over this substep and the last one: their centres are
    // (h_last + h) / 2 apart (a short rest of a wake-up after a full substep must not divide
    // a whole substep's change by its own length).
    double a = (vf - vp) / (0.5 * (h_last + h));
    if (j.stalled) {
      v = a = 0.0;
    } else if (j.out_of_step) {
      j.phys = phys0[k];  // the rotor stands while the field runs past it
      v = a = 0.0;
      if (motor_rpm(i, vf) <= options_.pull_in_rpm) {
        pull_in(k, j);
        v = vf;
      }
    } else if (motor_rpm(i, vf - vp) > kJumpRpm) {
      // An unramped change of the step rate: followed within the start-stop range.
      a = 0.0;
      if (std::max(motor_rpm(i, vf), motor_rpm(i, vp)) > options_.pull_in_rpm) {
        fall_out(i, j, phys0[k], vf > vp ? -1 : 1);  // the rotor stays behind the change
        v = 0.0;
      }
    }
    const double s = sign_[k];
    q[k] = s * (j.phys + offset_deg_[k]) * kDegToRad;
    qd[k] = s * v * kDegToRad;
    qdd[k] = s * a * kDegToRad;
  }
  id_(q.data(), qd.data(), qdd.data(), gripper_closed ? payload_closed_.data() : payload_.data(),
      tau.data());
  for (int i = 0; i < 6; ++i) {
    const auto k = static_cast<std::size_t>(i);
    SimJoint& j = joints[k];
    if (j.stalled || j.out_of_step) continue;
    const StepperDrive& d = drives_.joints[k];
    const double torque = tau[k] + d.reflected_inertia_kgm2() * qdd[k];  // [N m, Annin]
    // The motor's pull-out torque only: the gearbox rating is a wear limit, not a step loss.
    const double rpm = d.ratio * std::abs(qd[k]) * 60.0 / (2.0 * std::numbers::pi);
    const double can = options_.torque_scale * d.efficiency * d.ratio * d.pullout_nm(rpm);
    const double load =
        can > 0.0 ? std::abs(torque) / can : std::numeric_limits<double>::infinity();
    if (load > peak_load_[k]) peak_load_[k] = load;
    // Short of torque, the rotor gives way against the torque it needed.
    if (load > 1.0) fall_out(i, j, phys0[k], torque * sign_[k] > 0.0 ? -1 : 1);
  }
  // A step train that stopped holds its rotor at the next stable position: the emulator does
  // not step an arm at rest, so no rotor is left out of step (a load the motor cannot hold
  // at rest slips one cycle per substep only while some joint still moves).
  for (std::size_t k = 0; k < 6; ++k) {
    SimJoint& j = joints[k];
    const bool stopped = j.vel == 0.0 && j.mode != SimJoint::Mode::kTarget &&
                         (j.mode == SimJoint::Mode::kIdle || j.vcmd == 0.0);
    if (j.out_of_step && stopped) pull_in(k, j);
  }
}

void StepperPlant::pull_in(std::size_t k, SimJoint& j) const {
  // At the nearest stable position, a whole number of cycles off the counter; a rotor that
  // fell out of step lost at least the cycle it was in, on the side the load pushed it.
  double n = std::round((j.phys - j.cmd) / cycle_deg_[k]);
  if (n == 0.0) n = slip_dir_[k];
  j.phys = j.cmd + n * cycle_deg_[k];
  j.out_of_step = false;
}

void StepperPlant::resync(std::array<SimJoint, 6>& joints) {
  for (SimJoint& j : joints) j.out_of_step = false;
  v_prev_ = {};
  t_last_ = -1.0;
}

PlantReport StepperPlant::report(const std::array<SimJoint, 6>& joints) const {
  PlantReport r;
  for (int i = 0; i < 6; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const double slip_deg = joints[k].phys - joints[k].cmd;
    r.slip_rad[k] = sign_[k] * slip_deg * kDegToRad;
    r.slip_cycles[k] = std::lround(sign_[k] * slip_deg / cycle_deg_[k]);
    r.losses[k] = losses_[k];
    r.peak_load[k] = peak_load_[k];
    r.out_of_step[k] = joints[k].out_of_step;
  }
  return r;
}

void EmulatorTestAccess::run_substeps(FirmwareEmulator& emulator, int n) {
  std::lock_guard<std::mutex> lock(emulator.impl_->mutex);
  FirmwareEmulator::Impl& m = *emulator.impl_;
  constexpr double kH = 0.0005;
  for (int s = 0; s < n; ++s) {
    const bool forward = std::fmod(m.sim_t, 4.0) < 2.0;
    for (SimJoint& j : m.joints) {
      j.mode = SimJoint::Mode::kVelocity;
      j.vcmd = forward ? 30.0 : -30.0;
    }
    m.step(kH);
  }
}

}  // namespace chessarm::arm::driver
