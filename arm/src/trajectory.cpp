#include "chessarm/arm/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace chessarm::arm {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

std::string fmt(const char* format, int joint, double t, double value, double bound) {
  char buf[200];
  std::snprintf(buf, sizeof buf, format, joint, t, value, bound);
  return buf;
}

// Cubic Hermite between (q0, v0) at 0 and (q1, v1) at h, evaluated at s in [0, h]:
// position, velocity and acceleration.
void hermite(const Eigen::VectorXd& q0, const Eigen::VectorXd& v0, const Eigen::VectorXd& q1,
             const Eigen::VectorXd& v1, double h, double s, Eigen::VectorXd& q,
             Eigen::VectorXd& v, Eigen::VectorXd& a) {
  const double u = s / h;
  const double u2 = u * u;
  const double u3 = u2 * u;
  const double h00 = 2 * u3 - 3 * u2 + 1, h10 = u3 - 2 * u2 + u, h01 = -2 * u3 + 3 * u2,
               h11 = u3 - u2;
  const double d00 = (6 * u2 - 6 * u) / h, d10 = 3 * u2 - 4 * u + 1, d01 = (-6 * u2 + 6 * u) / h,
               d11 = 3 * u2 - 2 * u;
  const double a00 = (12 * u - 6) / (h * h), a10 = (6 * u - 4) / h, a01 = (-12 * u + 6) / (h * h),
               a11 = (6 * u - 2) / h;
  q = h00 * q0 + h10 * h * v0 + h01 * q1 + h11 * h * v1;
  v = d00 * q0 + d10 * v0 + d01 * q1 + d11 * v1;
  a = a00 * q0 + a10 * v0 + a01 * q1 + a11 * v1;
}

}  // namespace

TrajectoryPoint JointTrajectory::at(double t) const {
  CHESSARM_ASSERT(!points.empty());
  if (t <= points.front().t) return points.front();
  if (t >= points.back().t) return points.back();
  auto it = std::upper_bound(points.begin(), points.end(), t,
                             [](double x, const TrajectoryPoint& p) { return x < p.t; });
  const TrajectoryPoint& p1 = *it;
  const TrajectoryPoint& p0 = *(it - 1);
  TrajectoryPoint out;
  out.t = t;
  hermite(p0.q, p0.qd, p1.q, p1.qd, p1.t - p0.t, t - p0.t, out.q, out.qd, out.qdd);
  return out;
}

Status<TrajectoryError> check_limits(const JointTrajectory& trajectory, const JointLimits& limits,
                                     double rel_tol, double pos_tol_rad, int substeps) {
  using Code = TrajectoryErrorCode;
  const auto& pts = trajectory.points;
  if (pts.empty()) return fail(Code::kEmpty, "trajectory has no samples");
  const Eigen::Index n = limits.lower.size();
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const TrajectoryPoint& p = pts[i];
    if (p.q.size() != n || p.qd.size() != n || p.qdd.size() != n) {
      return fail(Code::kBadShape, "trajectory sample " + std::to_string(i) + " has " +
                                       std::to_string(p.q.size()) + " joints, the arm has " +
                                       std::to_string(n));
    }
    if (!p.q.allFinite() || !p.qd.allFinite() || !p.qdd.allFinite() || !std::isfinite(p.t)) {
      return fail(Code::kBadShape, "trajectory sample " + std::to_string(i) + " is not finite");
    }
    if (i == 0 ? p.t != 0.0 : p.t <= pts[i - 1].t) {
      return fail(Code::kBadShape, "trajectory sample " + std::to_string(i) +
                                       " time is not strictly increasing from 0");
    }
  }
  auto check = [&](const Eigen::VectorXd& q, const Eigen::VectorXd& v, const Eigen::VectorXd& a,
                   double t, bool check_acc) -> Status<TrajectoryError> {
    for (Eigen::Index j = 0; j < n; ++j) {
      const int joint = static_cast<int>(j) + 1;
      if (q[j] < limits.lower[j] - pos_tol_rad || q[j] > limits.upper[j] + pos_tol_rad) {
        const double bound = q[j] < limits.lower[j] ? limits.lower[j] : limits.upper[j];
        return fail(Code::kPositionLimit,
                    fmt("J%d at t = %.3f s: position %.3f deg outside its limit %.3f deg", joint,
                        t, q[j] * kRadToDeg, bound * kRadToDeg));
      }
      if (std::abs(v[j]) > limits.velocity[j] * (1 + rel_tol)) {
        return fail(Code::kVelocityLimit,
                    fmt("J%d at t = %.3f s: velocity %.3f deg/s above its limit %.3f deg/s",
                        joint, t, std::abs(v[j]) * kRadToDeg, limits.velocity[j] * kRadToDeg));
      }
      if (check_acc && std::abs(a[j]) > limits.acceleration[j] * (1 + rel_tol)) {
        return fail(Code::kAccelerationLimit,
                    fmt("J%d at t = %.3f s: acceleration %.3f deg/s^2 above its limit %.3f "
                        "deg/s^2",
                        joint, t, std::abs(a[j]) * kRadToDeg,
                        limits.acceleration[j] * kRadToDeg));
      }
    }
    return {};
  };
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (auto s = check(pts[i].q, pts[i].qd, pts[i].qdd, pts[i].t, true); !s) return s;
    if (i + 1 == pts.size()) break;
    // Between samples, positions and velocities of the interpolant must also stay in bounds.
    Eigen::VectorXd q, v, a;
    const double h = pts[i + 1].t - pts[i].t;
    for (int k = 1; k < substeps; ++k) {
      const double s = h * k / substeps;
      hermite(pts[i].q, pts[i].qd, pts[i + 1].q, pts[i + 1].qd, h, s, q, v, a);
      if (auto st = check(q, v, a, pts[i].t + s, false); !st) return st;
    }
  }
  return {};
}

}  // namespace chessarm::arm
