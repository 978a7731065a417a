#pragma once
/// Joint limits and time-parameterized joint trajectories: the vocabulary shared by the robot
/// model, the planner (which produces trajectories) and the drivers (which stream them).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "chessarm/common/expected.hpp"

namespace chessarm::arm {

/// Per-joint limits of a serial arm. Units: rad, rad/s, rad/s^2 (SI, DESIGN.md).
struct JointLimits {
  Eigen::VectorXd lower;         ///< position lower bound [rad]
  Eigen::VectorXd upper;         ///< position upper bound [rad]
  Eigen::VectorXd velocity;      ///< |qd| bound [rad/s], > 0
  Eigen::VectorXd acceleration;  ///< |qdd| bound [rad/s^2], > 0

  int dof() const { return static_cast<int>(lower.size()); }
};

/// One sample of a joint trajectory at time t [s] from the trajectory start.
struct TrajectoryPoint {
  double t = 0.0;
  Eigen::VectorXd q;    ///< [rad]
  Eigen::VectorXd qd;   ///< [rad/s]
  Eigen::VectorXd qdd;  ///< [rad/s^2]
};

/// A time-parameterized joint trajectory: samples at strictly increasing times, starting at 0.
/// Between samples the motion is the cubic Hermite spline through (q, qd); `qdd` is the
/// acceleration the parameterization intended at each sample.
struct JointTrajectory {
  std::vector<TrajectoryPoint> points;

  double duration() const { return points.empty() ? 0.0 : points.back().t; }
  bool empty() const { return points.empty(); }
  /// Position and velocity at time t (clamped to [0, duration]) by cubic Hermite interpolation.
  /// @pre !empty()
  TrajectoryPoint at(double t) const;
};

enum class TrajectoryErrorCode {
  kEmpty,            ///< no samples
  kBadShape,         ///< wrong vector sizes, non-finite values, non-increasing time
  kPositionLimit,    ///< q outside [lower, upper]
  kVelocityLimit,    ///< |qd| above the bound
  kAccelerationLimit ///< |qdd| above the bound
};
using TrajectoryError = Error<TrajectoryErrorCode>;

/// Checks every sample and the Hermite interpolant between samples (at `substeps` points per
/// interval) against the limits, allowing a relative tolerance `rel_tol` on velocity and
/// acceleration and an absolute `pos_tol_rad` on positions. The message names the joint
/// (1-based, "J3"), the time, the value and the bound, in degrees for people.
Status<TrajectoryError> check_limits(const JointTrajectory& trajectory, const JointLimits& limits,
                                     double rel_tol = 1e-6, double pos_tol_rad = 1e-9,
                                     int substeps = 8);

}  // namespace chessarm::arm
