#pragma once
// Shared helpers of the kinematics tests: seeded random configurations and pose distances.

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>

#include "chessarm/arm/robot_model.hpp"

namespace chessarm::arm::test {

/// Uniform in [lower, upper] per joint (infinite bounds replaced by +-pi).
inline Eigen::VectorXd random_in_limits(const RobotModel& m, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::VectorXd q(m.dof());
  for (int i = 0; i < m.dof(); ++i) {
    const double lo = std::isfinite(m.limits().lower[i]) ? m.limits().lower[i] : -M_PI;
    const double hi = std::isfinite(m.limits().upper[i]) ? m.limits().upper[i] : M_PI;
    q[i] = lo + (hi - lo) * u(rng);
  }
  return q;
}

/// Uniform in [-pi, pi]^n (ignores limits).
inline Eigen::VectorXd random_full(int n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  Eigen::VectorXd q(n);
  for (int i = 0; i < n; ++i) q[i] = u(rng);
  return q;
}

/// Max of the translation distance [m] and the rotation angle [rad] between two poses.
inline double pose_distance(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  const double dp = (a.translation() - b.translation()).norm();
  // |R_a - R_b|_F / sqrt(2) = 2 sin(angle / 2) ~ angle, without acos's loss of precision near 0.
  const double dr = (a.linear() - b.linear()).norm() / std::sqrt(2.0);
  return std::max(dp, dr);
}

/// Angular difference wrapped to (-pi, pi].
inline double angle_diff(double a, double b) { return std::remainder(a - b, 2 * M_PI); }

}  // namespace chessarm::arm::test
