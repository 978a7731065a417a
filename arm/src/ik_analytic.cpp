// Analytic inverse kinematics for ortho-parallel arms with a spherical wrist (the AR4's class):
// Brandstötter, Angerer & Hofbaur, "An analytical solution of the inverse kinematics problem of
// industrial serial manipulators with an ortho-parallel basis and a spherical wrist", Proc.
// Austrian Robotics Workshop 2014. Written from the paper's equations (research/dynamics_perf.md
// §5 compares the opw_kinematics implementation of the same solution).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "chessarm/arm/ik.hpp"
#include "chessarm/arm/kinematics.hpp"
#include "ik_internal.hpp"

namespace chessarm::arm {
namespace {

constexpr double kPi = std::numbers::pi;
using Vec6 = Eigen::Matrix<double, 6, 1>;

inline double wrap(double a) {
  // (-pi, pi]; the OPW angles are within a few pi, so two conditional steps beat remainder().
  if (a > kPi) a -= 2 * kPi;
  if (a > kPi) a -= 2 * kPi;
  if (a <= -kPi) a += 2 * kPi;
  if (a <= -kPi) a += 2 * kPi;
  return std::isfinite(a) && (a > kPi || a <= -kPi) ? std::remainder(a, 2 * kPi) : a;
}

inline Eigen::Matrix3d rz(double t) {
  const double c = std::cos(t), s = std::sin(t);
  Eigen::Matrix3d R;
  R << c, -s, 0, s, c, 0, 0, 0, 1;
  return R;
}
inline Eigen::Matrix3d ry(double t) {
  const double c = std::cos(t), s = std::sin(t);
  Eigen::Matrix3d R;
  R << c, 0, s, 0, 1, 0, -s, 0, c;
  return R;
}

// acos that tolerates rounding just outside [-1, 1]; NaN beyond that (unreachable).
inline double acos_tol(double x) {
  if (x > 1.0 && x < 1.0 + 1e-12) x = 1.0;
  if (x < -1.0 && x > -1.0 - 1e-12) x = -1.0;
  return std::acos(x);
}

}  // namespace

std::string IkBranchLabel::text() const {
  std::string s = shoulder_back ? "back" : "front";
  s += elbow_down ? "/down" : "/up";
  s += wrist_flipped ? "/flip" : "/noflip";
  return s;
}

int IkBranches::reachable_count() const {
  int n = 0;
  for (const auto& b : branch) n += b.reachable ? 1 : 0;
  return n;
}

Eigen::Isometry3d opw_forward(const OpwParameters& o, const Vec6& q) {
  Vec6 t;
  for (int i = 0; i < 6; ++i) t[i] = o.sign[i] * q[i] - o.offset_rad[i];
  const double psi3 = std::atan2(o.a2, o.c3);
  const double k = std::hypot(o.a2, o.c3);
  const double cx1 = o.c2 * std::sin(t[1]) + k * std::sin(t[1] + t[2] + psi3) + o.a1;
  const double cy1 = o.b;
  const double cz1 = o.c2 * std::cos(t[1]) + k * std::cos(t[1] + t[2] + psi3);
  const double c1 = std::cos(t[0]), s1 = std::sin(t[0]);
  const Eigen::Vector3d C(cx1 * c1 - cy1 * s1, cx1 * s1 + cy1 * c1, cz1 + o.c1);
  const Eigen::Matrix3d R = rz(t[0]) * ry(t[1] + t[2]) * rz(t[3]) * ry(t[4]) * rz(t[5]);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R;
  X.translation() = C + o.c4 * R.col(2);
  return o.X_RO * X * o.X_FE;
}

namespace detail {

void opw_inverse(const OpwParameters& o, const Eigen::Isometry3d& X_RE, double singular_tol,
                 const Vec6* q_seed, IkBranches& out) {
  // Target flange in the OPW frames (the AR4's are the model's own: skip the products).
  const bool identity_frames = o.X_RO.matrix().isIdentity(0.0) && o.X_FE.matrix().isIdentity(0.0);
  const Eigen::Isometry3d X = identity_frames ? X_RE : Eigen::Isometry3d(o.X_RO.inverse() * X_RE * o.X_FE.inverse());
  const Eigen::Matrix3d& R = X.linear();
  const Eigen::Vector3d C = X.translation() - o.c4 * R.col(2);

  const double nx1 = std::sqrt(C.x() * C.x() + C.y() * C.y() - o.b * o.b) - o.a1;
  const double tmp1 = std::atan2(C.y(), C.x());
  const double tmp2 = std::atan2(o.b, nx1 + o.a1);
  const double th1[2] = {tmp1 - tmp2, tmp1 + tmp2 - kPi};
  // sin/cos of both theta1 algebraically from the wrist-centre direction (no trig calls):
  // tmp1 = atan2(cy, cx), tmp2 = atan2(b, nx1 + a1).
  const double rxy = std::hypot(C.x(), C.y());
  const double c_t1 = rxy > 0 ? C.x() / rxy : 1.0, s_t1 = rxy > 0 ? C.y() / rxy : 0.0;
  const double r2 = std::hypot(o.b, nx1 + o.a1);
  const double c_t2 = r2 > 0 ? (nx1 + o.a1) / r2 : 1.0, s_t2 = r2 > 0 ? o.b / r2 : 0.0;
  const double cos1[2] = {c_t1 * c_t2 + s_t1 * s_t2, -(c_t1 * c_t2 - s_t1 * s_t2)};
  const double sin1[2] = {s_t1 * c_t2 - c_t1 * s_t2, -(s_t1 * c_t2 + c_t1 * s_t2)};

  const double tmp3 = C.z() - o.c1;
  const double s1_2 = nx1 * nx1 + tmp3 * tmp3;
  const double tmp4 = nx1 + 2.0 * o.a1;
  const double s2_2 = tmp4 * tmp4 + tmp3 * tmp3;
  const double kappa_2 = o.a2 * o.a2 + o.c3 * o.c3;
  const double c2_2 = o.c2 * o.c2;
  const double s1 = std::sqrt(s1_2), s2 = std::sqrt(s2_2);

  const double tmp13 = acos_tol((s1_2 + c2_2 - kappa_2) / (2.0 * s1 * o.c2));
  const double tmp14 = std::atan2(nx1, tmp3);
  const double tmp15 = acos_tol((s2_2 + c2_2 - kappa_2) / (2.0 * s2 * o.c2));
  const double tmp16 = std::atan2(tmp4, tmp3);
  const double tmp9 = 2.0 * o.c2 * std::sqrt(kappa_2);
  const double tmp10 = acos_tol((s1_2 - c2_2 - kappa_2) / tmp9);
  const double tmp12 = acos_tol((s2_2 - c2_2 - kappa_2) / tmp9);
  const double tmp11 = std::atan2(o.a2, o.c3);

  // Arm solutions: {theta1, theta2, theta3, shoulder_back, elbow_down}. The front pair uses the
  // triangle with the wrist in front of J2 (i: upper arm steeper than the shoulder-wrist line,
  // i.e. elbow up), the back pair the mirrored one (iv is elbow up there).
  struct Arm { double t1, t2, t3; bool back, down; };
  const Arm arms[4] = {{th1[0], tmp14 - tmp13, tmp10 - tmp11, false, false},
                       {th1[0], tmp14 + tmp13, -tmp10 - tmp11, false, true},
                       {th1[1], -tmp16 + tmp15, -tmp12 - tmp11, true, false},
                       {th1[1], -tmp16 - tmp15, tmp12 - tmp11, true, true}};

  for (int a = 0; a < 4; ++a) {
    const Arm& arm = arms[a];
    IkBranch& b0 = out.branch[static_cast<size_t>(a * 2)];
    IkBranch& b1 = out.branch[static_cast<size_t>(a * 2 + 1)];
    b0.label = {arm.back, arm.down, false};
    b1.label = {arm.back, arm.down, true};
    const bool ok = std::isfinite(arm.t1) && std::isfinite(arm.t2) && std::isfinite(arm.t3);
    b0.reachable = b1.reachable = ok;
    b0.wrist_singular = b1.wrist_singular = false;
    b0.within_limits = b1.within_limits = false;
    if (!ok) continue;
    const double sn1 = arm.back ? sin1[1] : sin1[0], cs1 = arm.back ? cos1[1] : cos1[0];
    const double s23 = std::sin(arm.t2 + arm.t3), c23 = std::cos(arm.t2 + arm.t3);
    const double m = R(0, 2) * s23 * cs1 + R(1, 2) * s23 * sn1 + R(2, 2) * c23;
    const double sin5 = std::sqrt(std::max(0.0, 1.0 - m * m));
    double t4, t5 = std::atan2(sin5, m), t6;
    if (sin5 < singular_tol) {
      // J4 and J6 aligned: only t4 + t6 (or t6 - t4) is determined. Keep t4 at the seed's value.
      t4 = q_seed ? o.sign[3] * (*q_seed)[3] - o.offset_rad[3] : 0.0;
      const Eigen::Matrix3d R_ce = (rz(arm.t1) * ry(arm.t2 + arm.t3)).transpose() * R;
      const Eigen::Matrix3d M = (rz(t4) * ry(t5)).transpose() * R_ce;
      t6 = std::atan2(M(1, 0), M(0, 0));
      b0.wrist_singular = b1.wrist_singular = true;
    } else {
      t4 = std::atan2(R(1, 2) * cs1 - R(0, 2) * sn1, R(0, 2) * c23 * cs1 + R(1, 2) * c23 * sn1 - R(2, 2) * s23);
      t6 = std::atan2(R(0, 1) * s23 * cs1 + R(1, 1) * s23 * sn1 + R(2, 1) * c23,
                      -R(0, 0) * s23 * cs1 - R(1, 0) * s23 * sn1 - R(2, 0) * c23);
    }
    const double th[2][6] = {{arm.t1, arm.t2, arm.t3, t4, t5, t6},
                             {arm.t1, arm.t2, arm.t3, t4 + kPi, -t5, t6 + kPi}};
    for (int w = 0; w < 2; ++w) {
      IkBranch& b = w == 0 ? b0 : b1;
      for (int i = 0; i < 6; ++i) b.q[i] = wrap(o.sign[i] * (th[w][i] + o.offset_rad[i]));
    }
  }
}

}  // namespace detail

namespace {

bool rigid_ok(const Eigen::Isometry3d& X) {
  if (!X.matrix().allFinite()) return false;
  return (X.linear().transpose() * X.linear() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-6;
}

}  // namespace

Expected<IkBranches, IkError> ik_analytic(const RobotModel& model, const Eigen::Isometry3d& X_target,
                                         const IkAnalyticOptions& options) {
  if (!model.opw())
    return fail(IkErrorCode::kNotSupported,
                "analytic IK: model '" + model.name() +
                    "' has no OPW (ortho-parallel + spherical wrist) parameters; use ik_lm or ik_bfgs");
  if (!rigid_ok(X_target))
    return fail(IkErrorCode::kBadInput, "analytic IK: target pose is not finite or not a rigid transform");
  const Eigen::Isometry3d X_RE =
      options.target == IkTarget::kTool ? Eigen::Isometry3d(X_target * model.X_EG().inverse()) : X_target;
  IkBranches out;
  detail::opw_inverse(*model.opw(), X_RE, options.wrist_singular_tol, options.q_seed, out);
  const JointLimits& L = model.limits();
  for (auto& b : out.branch) {
    if (!b.reachable) continue;
    bool all = true;
    for (int i = 0; i < 6 && all; ++i) all = detail::has_copy_within(b.q[i], L.lower[i], L.upper[i]);
    b.within_limits = all;
  }
  return out;
}

std::vector<std::pair<Eigen::VectorXd, IkBranchLabel>> ik_all_within_limits(
    const RobotModel& model, const Eigen::Isometry3d& X_target, const IkAnalyticOptions& options) {
  std::vector<std::pair<Eigen::VectorXd, IkBranchLabel>> out;
  auto r = ik_analytic(model, X_target, options);
  if (!r) return out;
  const JointLimits& L = model.limits();
  for (const auto& b : r->branch) {
    if (!b.within_limits) continue;
    // Per joint: every 2*pi copy within the limits; then the Cartesian product.
    std::vector<double> copies[6];
    for (int i = 0; i < 6; ++i) copies[i] = detail::copies_within(b.q[i], L.lower[i], L.upper[i]);
    int idx[6] = {0, 0, 0, 0, 0, 0};
    while (true) {
      Eigen::VectorXd q(6);
      for (int i = 0; i < 6; ++i) q[i] = copies[i][static_cast<size_t>(idx[i])];
      out.emplace_back(q, b.label);
      int i = 5;
      while (i >= 0 && ++idx[i] == static_cast<int>(copies[i].size())) idx[i--] = 0;
      if (i < 0) break;
    }
  }
  return out;
}

}  // namespace chessarm::arm
