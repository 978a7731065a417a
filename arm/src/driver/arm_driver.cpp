// Protocol-independent parts of the driver API: names, the gripper forwarder, the serial
// drivers' shared connect/reconnect, point-to-point trajectories, the factory.
#include "chessarm/arm/driver/arm_driver.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "driver/drivers.hpp"

namespace chessarm::arm::driver {

const char* to_string(Protocol protocol) {
  return protocol == Protocol::kRos21 ? "ros-2.1" : "annin-6";
}

Protocol parse_protocol(const std::string& text) {
  if (text == "ros-2.1" || text == "ros") return Protocol::kRos21;
  if (text == "annin-6" || text == "annin") return Protocol::kAnnin6;
  throw std::invalid_argument("arm.protocol = '" + text + "': must be ros-2.1 or annin-6");
}

Status<DriverError> ArmDriver::gripper(const GripperCommand& command) {
  if (!gripper_ || !gripper_->connected()) {
    return fail(DriverErrorCode::kNoGripper, "no gripper link attached (connect the Nano first)");
  }
  return gripper_->command(command);
}

Status<DriverError> SerialArmDriver::connect(const std::string& device,
                                             const ConnectOptions& options) {
  options_ = options;
  limits_ = options.limits ? *options.limits : ar4_joint_limits(options.model);
  if (limits_.dof() != kAr4Joints) {
    return fail(DriverErrorCode::kBadArgument, "connect: limits have " +
                                                   std::to_string(limits_.dof()) +
                                                   " joints, the AR4 has 6");
  }
  if (options.simulation_clock) {
    // The simulation clock belongs to one emulator: never to a real board's device.
    const SimulationClock& clock = *options.simulation_clock;
    if (!clock.serves(device)) {
      return fail(DriverErrorCode::kBadArgument,
                  "connect: the simulation clock belongs to the firmware emulator on " +
                      clock.device() + ", not to " + device +
                      " (real hardware runs on the wall clock)");
    }
    if (std::abs(options.time_scale - clock.time_scale()) > 1e-9 * clock.time_scale()) {
      return fail(DriverErrorCode::kBadArgument,
                  "connect: time_scale = " + std::to_string(options.time_scale) +
                      " differs from the emulator's " + std::to_string(clock.time_scale()));
    }
    if (options.sim_reply_backstop.count() <= 0) {
      return fail(DriverErrorCode::kBadArgument,
                  "connect: sim_reply_backstop = " +
                      std::to_string(options.sim_reply_backstop.count()) + " ms: must be > 0");
    }
  }
  SerialOptions so;
  so.baud = options.baud > 0 ? options.baud : default_baud_;
  transport_.set_simulation_clock(options.simulation_clock, options.sim_reply_backstop);
  if (auto s = transport_.open(device, so); !s) return s;
  handshaken_ = false;
  return handshake();
}

Status<DriverError> SerialArmDriver::reconnect() {
  handshaken_ = false;
  if (auto s = transport_.reconnect(); !s) return s;
  return handshake();
}

void SerialArmDriver::disconnect() {
  transport_.close();
  handshaken_ = false;
}

Status<DriverError> SerialArmDriver::check_move_goal(const Eigen::VectorXd& q_goal,
                                                     double speed_fraction) const {
  if (q_goal.size() != kAr4Joints) {
    return fail(DriverErrorCode::kBadArgument, "move_joints: goal has " +
                                                   std::to_string(q_goal.size()) +
                                                   " joints, the AR4 has 6");
  }
  if (!(speed_fraction > 0.0 && speed_fraction <= 1.0)) {
    return fail(DriverErrorCode::kBadArgument, "move_joints: speed_fraction = " +
                                                   std::to_string(speed_fraction) +
                                                   ": must be in (0, 1]");
  }
  // Refuse a goal outside the limits before anything is sent.
  JointTrajectory goal_only;
  goal_only.points.push_back({0.0, q_goal, Eigen::VectorXd::Zero(kAr4Joints),
                              Eigen::VectorXd::Zero(kAr4Joints)});
  if (auto s = check_limits(goal_only, limits_); !s) {
    return fail(DriverErrorCode::kTrajectoryRejected, "move_joints: goal " + s.error().message);
  }
  return {};
}

std::unique_ptr<ArmDriver> make_arm_driver(Protocol protocol) {
  if (protocol == Protocol::kRos21) return make_ros21_driver();
  return make_annin6_driver();
}

JointTrajectory make_point_to_point(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1,
                                    const JointLimits& limits, double speed_fraction,
                                    double dt_s) {
  const Eigen::Index n = q0.size();
  if (q1.size() != n || limits.dof() != n || limits.velocity.size() != n ||
      limits.acceleration.size() != n) {
    throw std::invalid_argument("make_point_to_point: q0 has " + std::to_string(n) +
                                " joints, q1 " + std::to_string(q1.size()) + ", limits " +
                                std::to_string(limits.dof()) + ": must all match");
  }
  if (!(speed_fraction > 0.0 && speed_fraction <= 1.0)) {
    throw std::invalid_argument("speed_fraction = " + std::to_string(speed_fraction) +
                                ": must be in (0, 1]");
  }
  if (!(dt_s > 0.0)) {
    throw std::invalid_argument("dt_s = " + std::to_string(dt_s) + ": must be > 0");
  }
  // One normalized trapezoid s(t) in [0, 1] shared by all joints (synchronized arrival):
  // s' <= min_j v_j / |dq_j|, s'' <= min_j a_j / |dq_j|.
  const Eigen::VectorXd dq = q1 - q0;
  double sv = INFINITY, sa = INFINITY;
  for (Eigen::Index j = 0; j < n; ++j) {
    if (std::abs(dq[j]) < 1e-12) continue;
    sv = std::min(sv, speed_fraction * limits.velocity[j] / std::abs(dq[j]));
    sa = std::min(sa, speed_fraction * limits.acceleration[j] / std::abs(dq[j]));
  }
  JointTrajectory traj;
  auto push = [&](double t, double s, double sd, double sdd) {
    TrajectoryPoint p;
    p.t = t;
    p.q = q0 + s * dq;
    p.qd = sd * dq;
    p.qdd = sdd * dq;
    traj.points.push_back(std::move(p));
  };
  if (!std::isfinite(sv)) {
    push(0.0, 0.0, 0.0, 0.0);
    return traj;
  }
  double ta = sv / sa;  // time to reach the cruise speed
  double vpk = sv;
  if (sa * ta * ta > 1.0) {  // triangle profile: the ramps alone cover the distance
    ta = std::sqrt(1.0 / sa);
    vpk = sa * ta;
  }
  const double tc = (1.0 - sa * ta * ta) / vpk;  // cruise time
  const double T = 2 * ta + tc;
  auto eval = [&](double t, double& s, double& sd, double& sdd) {
    if (t <= ta) {
      s = 0.5 * sa * t * t, sd = sa * t, sdd = sa;
    } else if (t <= ta + tc) {
      s = 0.5 * sa * ta * ta + vpk * (t - ta), sd = vpk, sdd = 0.0;
    } else {
      const double r = std::max(0.0, T - t);
      s = 1.0 - 0.5 * sa * r * r, sd = sa * r, sdd = -sa;
    }
  };
  // Uniform samples plus the two phase switches, so every Hermite interval lies in one phase.
  std::vector<double> times;
  for (double t = 0.0; t < T; t += dt_s) times.push_back(t);
  times.push_back(ta);
  times.push_back(ta + tc);
  times.push_back(T);
  std::sort(times.begin(), times.end());
  double last = -1.0;
  for (double t : times) {
    if (t - last < 1e-6 || t > T) continue;
    double s, sd, sdd;
    eval(t, s, sd, sdd);
    if (t == T) s = 1.0, sd = 0.0;
    push(t, s, sd, sdd);
    last = t;
  }
  if (traj.points.back().t < T - 1e-9) push(T, 1.0, 0.0, -sa);
  traj.points.back().q = q1;
  traj.points.back().qd.setZero();
  return traj;
}

}  // namespace chessarm::arm::driver
