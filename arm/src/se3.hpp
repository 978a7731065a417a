#pragma once
// Internal SE(3) helpers on fixed-size Eigen types (Lynch & Park, "Modern Robotics", §3.2–3.3).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace chessarm::arm::detail {

inline Eigen::Matrix3d skew(const Eigen::Vector3d& w) {
  Eigen::Matrix3d m;
  m << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return m;
}

// exp([S] theta) for a screw S = (w, v) with |w| = 1 (revolute, any pitch) or w = 0, |v| = 1
// (prismatic). Modern Robotics eq. (3.51) and Prop. 3.25.
inline Eigen::Isometry3d exp6(const Eigen::Vector3d& w, const Eigen::Vector3d& v, double theta) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  if (w.squaredNorm() < 1e-24) {
    X.translation() = v * theta;
    return X;
  }
  const double s = std::sin(theta), c = std::cos(theta);
  const Eigen::Matrix3d W = skew(w);
  const Eigen::Matrix3d W2 = W * W;
  X.linear() = Eigen::Matrix3d::Identity() + s * W + (1.0 - c) * W2;
  X.translation() = (theta * Eigen::Matrix3d::Identity() + (1.0 - c) * W + (theta - s) * W2) * v;
  return X;
}

// Ad(X) applied to a twist (w, v): (R w, p x R w + R v).
inline void adjoint_apply(const Eigen::Isometry3d& X, const Eigen::Vector3d& w,
                          const Eigen::Vector3d& v, Eigen::Vector3d& w_out,
                          Eigen::Vector3d& v_out) {
  w_out = X.linear() * w;
  v_out = X.translation().cross(w_out) + X.linear() * v;
}

// log of a rotation matrix as the vector w*theta, robust near 0 and pi (Modern Robotics
// Algorithm §3.2.3.3, with the near-pi branch taken from the symmetric part).
inline Eigen::Vector3d log_so3(const Eigen::Matrix3d& R) {
  const double tr = R.trace();
  const double cos_t = std::clamp((tr - 1.0) * 0.5, -1.0, 1.0);
  const Eigen::Vector3d axial(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  if (cos_t > 0.99) {
    // sin(t)/t series: axial = 2 sin(t) w; use asin of |axial|/2 for accuracy near 0.
    const double s = 0.5 * axial.norm();
    if (s < 1e-300) return Eigen::Vector3d::Zero();
    const double t = std::asin(std::min(s, 1.0));
    return axial * (0.5 * t / s);
  }
  const double t = std::acos(cos_t);
  if (cos_t > -0.99) return axial * (0.5 * t / std::sin(t));
  // Near pi: R = I + 2 w w^T sin^2(t/2) - ...; take the largest diagonal of (R + I)/2 = w w^T
  // (at t = pi), and the sign from the axial part.
  const Eigen::Matrix3d B = 0.5 * (R + R.transpose()) - cos_t * Eigen::Matrix3d::Identity();
  int k = 0;
  B.diagonal().maxCoeff(&k);
  Eigen::Vector3d w = B.col(k) / std::sqrt(std::max(B(k, k), 1e-300));
  w.normalize();
  if (w.dot(axial) < 0) w = -w;
  return w * t;
}

// log of a rigid transform as the twist (w, v) * theta (Modern Robotics Algorithm §3.3.3.2).
inline void log_se3(const Eigen::Isometry3d& X, Eigen::Vector3d& w_theta, Eigen::Vector3d& v_theta) {
  w_theta = log_so3(X.linear());
  const double t = w_theta.norm();
  const Eigen::Vector3d p = X.translation();
  if (t < 1e-12) {
    v_theta = p - 0.5 * w_theta.cross(p);
    return;
  }
  // G^-1(theta) / theta applied to p, with W = [w_theta]:
  //   v = p - W p / 2 + (1/t^2)(1 - (t/2) cot(t/2)) W^2 p
  const Eigen::Matrix3d W = skew(w_theta);
  const double half = 0.5 * t;
  const double k = (1.0 - half * std::cos(half) / std::sin(half)) / (t * t);
  v_theta = p - 0.5 * (W * p) + k * (W * (W * p));
}

}  // namespace chessarm::arm::detail
