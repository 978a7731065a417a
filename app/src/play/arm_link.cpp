#include "play/arm_link.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <numbers>
#include <string>
#include <thread>

#include "chessarm/planner/planner.hpp"

namespace chessarm::app {

using arm::driver::DriverError;
using arm::driver::DriverErrorCode;

ArmLink::~ArmLink() {
  if (driver_) driver_->disconnect();
  if (log_ && streams_ > 0) {
    char line[160];
    std::snprintf(line, sizeof line,
                  "arm: tracking: %d streams, max tracking error %.3f deg (tolerance %.2f deg)\n",
                  streams_, max_tracking_error_rad_ * 180.0 / std::numbers::pi,
                  arm::driver::StreamOptions{}.tracking_tolerance_rad * 180.0 / std::numbers::pi);
    *log_ << line;
  }
  if (log_ && emulator_) {
    // The simulated arm's plant (docs/arm_driver.md "Plant: lost steps"): how close the
    // motions came to the steppers' capacity, and any step lost.
    const arm::driver::PlantReport p = emulator_->plant_report();
    std::string line = "arm: plant: peak torque load";
    char part[48];
    for (int j = 0; j < 6; ++j) {
      std::snprintf(part, sizeof part, " J%d %.0f%%", j + 1,
                    100.0 * p.peak_load[static_cast<std::size_t>(j)]);
      line += part;
    }
    int lost = 0;
    for (int j = 0; j < 6; ++j) lost += p.losses[static_cast<std::size_t>(j)];
    *log_ << line
          << (lost == 0 ? "; no step lost\n" : "; steps lost " + std::to_string(lost) + " times\n");
  }
}

Expected<std::unique_ptr<ArmLink>, DriverError> ArmLink::open(const AppConfig& config,
                                                              const arm::RobotModel& model,
                                                              sim::World* world,
                                                              std::ostream& log) {
  namespace drv = arm::driver;
  std::unique_ptr<ArmLink> link(new ArmLink());
  link->world_ = world;
  link->log_ = &log;
  link->limits_ = model.limits();
  link->torque_ = std::make_unique<planner::JointTorque>(model);
  link->torque_config_ = config.planner.torque;
  link->tool_length_m_ = config.planner.gripper.tool_length_m();
  link->grasp_squeeze_m_ = config.sim.grasp_squeeze_m;
  const drv::Protocol protocol = drv::parse_protocol(config.arm.protocol);
  const drv::Ar4Model ar4 = drv::parse_ar4_model(config.arm.model);
  std::string device = config.arm.serial;
  std::string gripper_device = config.arm.gripper_serial;
  drv::ConnectOptions co;
  co.model = ar4;
  co.baud = config.arm.baud;
  co.limits = model.limits();
  if (device.empty()) {
    link->speed_ = config.arm.speed;
    drv::EmulatorOptions eo;
    eo.protocol = protocol;
    eo.model = ar4;
    eo.time_scale = config.arm.speed;
    eo.with_gripper = true;
    // The streamer and the reply timeouts run on the simulated world's clock and the world
    // waits for a stalled host (docs/arm_driver.md "Simulation clock"): a stall of this loaded
    // host costs time, not accuracy. Real hardware keeps the wall clock: only an emulator can
    // hand out its clock, and the driver accepts it only for that emulator's pty.
    eo.simulation_clock = true;
    eo.plant = config.sim.plant;
    // The plant carries the held piece from a grasp to its release: from a servo command at
    // or below the one the planner's widest grasp sends (it closes the jaws to the piece's
    // grasp_diameter_m, planner/src/transfer.cpp; gripper() below sends one jaw's travel), so
    // every grasp counts and every release (grasp + 2 finger clearances) does not.
    double widest_grasp_m = 0.0;
    for (const auto& d : config.planner.board.pieces) {
      widest_grasp_m = std::max(widest_grasp_m, d.grasp_diameter_m);
    }
    eo.plant.holding_servo_deg =
        drv::servo_command_deg(drv::GripperOptions{}, 0.5 * widest_grasp_m);
    // A physical world's fingers follow the arm's true joints (sim::World::move_arm).
    eo.record_joint_samples = world != nullptr && world->physical();
    link->emulator_ = std::make_unique<drv::FirmwareEmulator>(eo);
    device = link->emulator_->device_path();
    gripper_device = link->emulator_->gripper_device_path();
    co.time_scale = config.arm.speed;
    co.simulation_clock = link->emulator_->simulation_clock();
    const drv::PlantOptions& pl = eo.plant;
    const drv::PlantOptions nominal;
    if (!pl.enabled) {
      log << "arm: the simulated drives follow every step (sim.plant.enabled: false)\n";
    } else if (pl.torque_scale != nominal.torque_scale || pl.pull_in_rpm != nominal.pull_in_rpm ||
               pl.payload.mass_kg != nominal.payload.mass_kg ||
               pl.closed_payload.mass_kg != nominal.closed_payload.mass_kg) {
      char line[240];
      std::snprintf(line, sizeof line,
                    "arm: simulated drives at %g x the motors' pull-out torque, pull-in %g rpm, "
                    "gripper %g kg, held piece %g kg (sim.plant)\n",
                    pl.torque_scale, pl.pull_in_rpm, pl.payload.mass_kg,
                    pl.closed_payload.mass_kg);
      log << line;
    }
    link->description_ = std::string("simulated AR4 ") + drv::to_string(ar4) + " (" +
                         drv::to_string(protocol) + " firmware emulator on " + device + ")";
  } else {
    link->description_ = std::string("AR4 ") + drv::to_string(ar4) + " on " + device + " (" +
                         drv::to_string(protocol) + " firmware)";
  }
  link->driver_ = drv::make_arm_driver(protocol);
  if (auto s = link->driver_->connect(device, co); !s) {
    return fail(s.error().code, "arm on " + device + ": " + s.error().message);
  }
  log << "arm: " << link->description_ << ", firmware " << link->driver_->firmware().version
      << " " << link->driver_->firmware().model << "\n";
  if (!gripper_device.empty()) {
    auto g = std::make_unique<drv::GripperDriver>();
    drv::GripperOptions go;  // the geometry holding_servo_deg above was computed with
    if (link->emulator_) go.simulation_clock = link->emulator_->simulation_clock();
    if (auto s = g->connect(gripper_device, go); !s) {
      return fail(s.error().code, "gripper on " + gripper_device + ": " + s.error().message);
    }
    link->driver_->attach_gripper(std::move(g));
    link->gripper_device_ = gripper_device;
  } else {
    log << "arm: no gripper device given (arm.gripper_serial): gripper commands will fail\n";
  }
  if (link->emulator_) {
    link->events_seen_ = link->emulator_->gripper_events().size();
    if (world) world->move_arm(link->emulator_->sim_time(), link->emulator_->joint_positions());
  }
  return link;
}

Status<DriverError> ArmLink::reference_encoders(bool calibrate, std::ostream& log) {
  if (calibrate) {
    log << "arm: calibrating (limit switches)...\n";
    return driver_->calibrate();
  }
  if (!simulated()) {
    log << "arm: assuming the encoders are referenced (use --calibrate after a power cycle)\n";
  }
  return {};
}

Expected<Eigen::VectorXd, DriverError> ArmLink::q() {
  auto s = driver_->read_state();
  if (!s) return Unexpected(s.error());
  return s->q;
}

Expected<Eigen::VectorXd, DriverError> ArmLink::settle(double timeout_s) {
  if (auto st = driver_->stop(); !st) return Unexpected(st.error());
  auto prev = q();
  if (!prev) return prev;
  const auto t0 = std::chrono::steady_clock::now();
  for (;;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    auto cur = driver_->read_state();
    if (!cur) return Unexpected(cur.error());
    if ((cur->q - *prev).cwiseAbs().maxCoeff() < 1e-4 && cur->qd.cwiseAbs().maxCoeff() < 1e-3) {
      feed_world();
      return cur->q;
    }
    if (std::chrono::steady_clock::now() - t0 > std::chrono::duration<double>(timeout_s)) {
      return fail(arm::driver::DriverErrorCode::kTimeout,
                  "the arm still moves " + std::to_string(timeout_s) + " s after the stop command");
    }
    *prev = cur->q;
  }
}

Expected<arm::driver::StreamReport, DriverError> ArmLink::stream(
    const arm::JointTrajectory& trajectory) {
  arm::driver::StreamOptions so;
  // Set-points at 100 Hz of trajectory time (the firmware's 30 deg/s^2 ramps lag a coarser
  // stream by more than the tracking tolerance); a fast simulation multiplies the wall rate.
  so.rate_hz = 100.0;
  // The default 3 deg tolerance also at --speed > 1: on the simulation clock a host stall no
  // longer grows with the time scale (docs/soak.md, "Tracking tolerance").
  so.on_cycle = cycle_observer_;
  // No motion leaves the program unless its stepper torque was checked (with what is held).
  if (auto t = planner::check_torque(
          *torque_, torque_config_.steppers,
          planner::motion_payload(torque_config_, tool_length_m_, holding_), trajectory,
          planner::kTorqueRelTol, 8);
      !t) {
    return fail(DriverErrorCode::kTrajectoryRejected, "stepper torque: " + t.error().message);
  }
  so.firmware_accel_scale = accel_scale_;
  auto r = driver_->stream(trajectory, scaled_limits(limits_, accel_scale_), so);
  feed_world();
  if (r) {
    ++streams_;
    max_tracking_error_rad_ = std::max(max_tracking_error_rad_, r->max_tracking_error_rad);
  }
  return r;
}

arm::JointLimits scaled_limits(arm::JointLimits limits, double accel_scale) {
  limits.acceleration *= accel_scale;
  return limits;
}

bool ArmLink::set_accel_scale(double scale) {
  if (!emulator_) return false;
  emulator_->set_accel_scale(scale);
  accel_scale_ = scale;
  return true;
}

void ArmLink::feed_world() {
  if (!emulator_ || !world_ || !world_->physical()) return;
  for (const auto& s : emulator_->take_joint_samples()) world_->move_arm(s.sim_time_s, s.q);
}

void ArmLink::sync_world(sim::GripperOutcome* outcome) {
  if (!emulator_ || !world_) return;
  feed_world();
  const auto events = emulator_->gripper_events();
  for (; events_seen_ < events.size(); ++events_seen_) {
    const auto& e = events[events_seen_];
    // Servo angle -> inner jaw opening (both jaws travel, mimic joints).
    const auto* g = driver_->gripper_link();
    const auto& go = g->options();
    const double jaw = (e.servo_deg - go.closed_angle_deg) /
                       (go.open_angle_deg - go.closed_angle_deg) * go.max_width_m;
    sim::GripperOutcome o = world_->gripper(2.0 * jaw, e.q);
    if (outcome) *outcome = o;
  }
}

Status<DriverError> ArmLink::gripper(double width_m, bool grasp, sim::GripperOutcome* outcome) {
  auto* g = driver_->gripper_link();
  if (!g) return fail(DriverErrorCode::kNoGripper, "no gripper attached");
  // A hobby servo presses only as hard as its position error: on the physical world a grasp
  // commands the jaws grasp_squeeze_m narrower than the piece, so the servo holds it at its
  // force limit (docs/sim_physics.md); the piece stops the jaws.
  if (grasp && world_ && world_->physical()) width_m -= grasp_squeeze_m_;
  // The planner speaks the inner jaw opening; the Nano's width is one jaw's travel (the
  // second jaw mimics it), ar4.md §4.
  const double w = std::clamp(width_m / 2.0, 0.0, g->options().max_width_m);
  if (auto s = driver_->gripper(arm::driver::GripperCommand::width(w)); !s) return s;
  holding_ = grasp;
  // The servo needs time to travel (about 0.2 s for the jaw stroke, scaled in simulation).
  std::this_thread::sleep_for(std::chrono::milliseconds(
      static_cast<int>(200.0 / std::max(1.0, emulator_ ? speed_ : 1.0))));
  sync_world(outcome);
  return {};
}

Status<DriverError> ArmLink::recover(const DriverError& error, std::ostream& log) {
  if (emulator_) {
    if (error.code == DriverErrorCode::kDisconnected) {
      log << "  (simulated person plugs the USB cable back in)\n";
      emulator_->replug();
    }
    if (error.code == DriverErrorCode::kEstop || emulator_->estop_latched()) {
      log << "  (simulated person releases the E-stop button)\n";
      emulator_->release_estop();
    }
  }
  Status<DriverError> last = fail(error.code, error.message);
  for (int attempt = 1; attempt <= 3; ++attempt) {
    if (!driver_->connected() || error.code == DriverErrorCode::kDisconnected ||
        error.code == DriverErrorCode::kTimeout || error.code == DriverErrorCode::kGarbled) {
      if (emulator_) {
        driver_->disconnect();
        arm::driver::ConnectOptions co;
        co.model = emulator_->options().model;
        co.time_scale = speed_;
        co.simulation_clock = emulator_->simulation_clock();
        co.limits = limits_;
        last = driver_->connect(emulator_->device_path(), co);
      } else {
        last = driver_->reconnect();
      }
      if (!last) {
        log << "  reconnect attempt " << attempt << " failed: " << last.error().message << "\n";
        std::this_thread::sleep_for(std::chrono::milliseconds(200 * attempt));
        continue;
      }
      log << "  arm link re-established (" << driver_->firmware().version << ")\n";
    }
    if (error.code == DriverErrorCode::kEstop ||
        (emulator_ && emulator_->estop_latched())) {
      last = driver_->reset_estop();
      if (!last) {
        log << "  E-stop reset refused: " << last.error().message << "\n";
        std::this_thread::sleep_for(std::chrono::milliseconds(200 * attempt));
        continue;
      }
      log << "  E-stop reset\n";
    }
    auto state = driver_->read_state();
    if (!state) {
      last = fail(state.error().code, state.error().message);
      continue;
    }
    return {};
  }
  return last;
}

}  // namespace chessarm::app
