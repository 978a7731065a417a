#pragma once
/// Computed-torque joint tracking on a simulated arm: the "controller interface" of the arm
/// model. The controller cancels the modelled dynamics and imposes the linear error dynamics
///   e'' + Kd e' + Kp e = 0,   e = q_ref - q
/// (Lynch & Park, "Modern Robotics" (2017), §11.4.1, eq. 11.35):
///   tau = M(q) (qdd_ref + Kp e + Kd e') + c(q, qd) + g(q).
/// The plant is integrated with RK4 (dynamics.hpp) and may differ from the controller's model
/// (payload, friction), so the reported tracking error is meaningful.
///
/// Units: rad, rad/s, rad/s^2, N m, s. Gains Kp [1/s^2], Kd [1/s] per joint.

#include <Eigen/Core>
#include <string>

#include "chessarm/arm/dynamics.hpp"
#include "chessarm/arm/trajectory.hpp"
#include "chessarm/common/expected.hpp"

namespace chessarm::arm {

/// Per-joint PD gains of the error dynamics. Critically damped for natural frequency w:
/// kp = w^2, kd = 2 w.
struct ComputedTorqueGains {
  Eigen::VectorXd kp;  ///< [1/s^2], > 0
  Eigen::VectorXd kd;  ///< [1/s], >= 0
  /// Critically damped gains with natural frequency `omega_rad_s` on every joint.
  static ComputedTorqueGains critically_damped(int dof, double omega_rad_s);
};

class ComputedTorqueController {
 public:
  /// @throws std::invalid_argument naming the gain vector and joint for a wrong size, a
  /// non-positive kp or a negative kd.
  ComputedTorqueController(Dynamics model, ComputedTorqueGains gains,
                           Eigen::Vector3d g_R = standard_gravity());

  /// The torque command for state `x` and reference `ref` (q, qd, qdd) [N m].
  Eigen::VectorXd torque(const JointState& x, const TrajectoryPoint& ref) const;

  const Dynamics& model() const { return model_; }
  const ComputedTorqueGains& gains() const { return gains_; }

 private:
  Dynamics model_;
  ComputedTorqueGains gains_;
  Eigen::Vector3d g_R_;
};

/// A simulated arm: rigid-body plant (its own Dynamics, so it may differ from the controller's
/// model) with viscous joint friction, integrated by RK4 with zero-order-hold torque.
struct SimulatedArm {
  Dynamics plant;
  JointState state;
  Eigen::VectorXd damping;  ///< viscous friction [N m s/rad] per joint; empty = none
  Eigen::Vector3d g_R = standard_gravity();

  /// Advances the state by dt [s] under torque tau [N m].
  void step(const Eigen::VectorXd& tau, double dt);
};

struct TrackingOptions {
  double control_rate_hz = 1000.0;  ///< controller update rate, > 0
  int substeps = 2;                 ///< RK4 steps of the plant per control period, >= 1
  /// |tau_i| is clamped to this [N m] (actuator saturation); empty = unlimited.
  Eigen::VectorXd torque_limit;
  /// The run is aborted as diverged when any |e_i| exceeds this [rad].
  double abort_error_rad = 1.0;
};

/// Tracking error statistics over a run.
struct TrackingReport {
  double duration_s = 0.0;
  int control_steps = 0;
  Eigen::VectorXd max_abs_error_rad;  ///< per joint, max over time of |q_ref - q|
  Eigen::VectorXd rms_error_rad;      ///< per joint
  double max_error_rad = 0.0;         ///< max over joints of max_abs_error_rad
  double final_error_rad = 0.0;       ///< max_i |q_ref,i - q_i| at the end
  Eigen::VectorXd max_abs_torque;     ///< per joint [N m], after clamping
  int saturated_steps = 0;            ///< control steps in which a torque was clamped
};

enum class TrackingErrorCode {
  kBadInput,  ///< trajectory shape, sizes or options wrong
  kDiverged,  ///< the error exceeded abort_error_rad or the state became non-finite
};
using TrackingError = Error<TrackingErrorCode>;

/// Runs `controller` on `arm` along `reference` from t = 0 to its duration, starting from the
/// arm's current state. The reference is sampled with JointTrajectory::at (cubic Hermite).
/// Errors name the joint, time and value.
Expected<TrackingReport, TrackingError> track(const ComputedTorqueController& controller,
                                              SimulatedArm& arm, const JointTrajectory& reference,
                                              const TrackingOptions& options = {});

}  // namespace chessarm::arm
