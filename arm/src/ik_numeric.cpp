// Numeric IK for any chain (damped least squares / Levenberg–Marquardt and BFGS) and the
// nearest-solution front end.
#include <Eigen/Cholesky>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>

#include "chessarm/arm/ik.hpp"
#include "chessarm/arm/kinematics.hpp"
#include "ik_internal.hpp"
#include "se3.hpp"

namespace chessarm::arm {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kRadToDeg = 180.0 / kPi;

using VecN = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxDof, 1>;
using Mat6N = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMaxDof>;
using MatNN = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxDof, kMaxDof>;

std::string fmt(const char* f, double a, double b = 0, double c = 0, double d = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, a, b, c, d);
  return buf;
}

bool rigid_ok(const Eigen::Isometry3d& X) {
  if (!X.matrix().allFinite()) return false;
  return (X.linear().transpose() * X.linear() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-6;
}

// Pose X_RF of the target frame F (X_EF after the flange) and the space Jacobian columns at q.
void fk_jac_space(const RobotModel& m, const VecN& q, const Eigen::Isometry3d& X_EF,
                  Eigen::Isometry3d& X, Mat6N& Js) {
  const auto& T = m.link_parent_offsets();
  const auto& A = m.screw_axes_link();
  const int n = m.dof();
  Js.resize(6, n);
  X.setIdentity();
  for (int i = 0; i < n; ++i) {
    X = X * T[i] * detail::exp6(A.col(i).head<3>(), A.col(i).tail<3>(), q[i]);
    Eigen::Vector3d w, v;
    detail::adjoint_apply(X, A.col(i).head<3>(), A.col(i).tail<3>(), w, v);
    Js.col(i) << w, v;
  }
  X = X * m.flange_in_last_link() * X_EF;
}

// Keeps q inside the limits: a revolute joint outside its range first tries its 2 pi copies.
void enforce_limits(const RobotModel& m, VecN& q) {
  const JointLimits& L = m.limits();
  for (int i = 0; i < m.dof(); ++i) {
    if (q[i] >= L.lower[i] && q[i] <= L.upper[i]) continue;
    if (m.joint_types()[static_cast<size_t>(i)] == JointType::kRevolute) {
      const double c = detail::nearest_copy_within(q[i], L.lower[i], L.upper[i], q[i]);
      if (std::isfinite(c)) {
        q[i] = c;
        continue;
      }
    }
    q[i] = std::clamp(q[i], L.lower[i], L.upper[i]);
  }
}

// Weighted body error of frame F: (L * omega, v) of log(X^-1 X_target), and the matching
// weighted body Jacobian.
double body_error(const Eigen::Isometry3d& X, const Eigen::Isometry3d& X_target, double L,
                  Vector6d& e) {
  Eigen::Vector3d w, v;
  detail::log_se3(X.inverse() * X_target, w, v);
  e << L * w, v;
  return e.norm();
}

void body_jacobian(const Eigen::Isometry3d& X, const Mat6N& Js, double L, Mat6N& J) {
  const Eigen::Isometry3d Xinv = X.inverse();
  J.resize(6, Js.cols());
  for (int i = 0; i < Js.cols(); ++i) {
    Eigen::Vector3d w, v;
    detail::adjoint_apply(Xinv, Js.col(i).head<3>(), Js.col(i).tail<3>(), w, v);
    J.col(i) << L * w, v;
  }
}

VecN random_in_limits(const RobotModel& m, std::mt19937_64& rng) {
  VecN q(m.dof());
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < m.dof(); ++i) {
    double lo = m.limits().lower[i], hi = m.limits().upper[i];
    if (!std::isfinite(lo)) lo = -kPi;
    if (!std::isfinite(hi)) hi = kPi;
    q[i] = lo + (hi - lo) * u(rng);
  }
  return q;
}

Status<IkError> check_numeric_input(const RobotModel& m, const Eigen::Isometry3d& X_target,
                                    const Eigen::VectorXd& q_seed, const IkNumericOptions& o,
                                    const char* who) {
  if (q_seed.size() != m.dof())
    return fail(IkErrorCode::kBadInput, std::string(who) + ": seed has " + std::to_string(q_seed.size()) +
                                            " joints, model '" + m.name() + "' has " + std::to_string(m.dof()));
  if (!q_seed.allFinite()) return fail(IkErrorCode::kBadInput, std::string(who) + ": seed is not finite");
  if (!rigid_ok(X_target))
    return fail(IkErrorCode::kBadInput, std::string(who) + ": target pose is not finite or not a rigid transform");
  if (o.max_iterations < 1 || o.max_restarts < 0 || !(o.tolerance > 0) || !(o.length_scale_m > 0))
    return fail(IkErrorCode::kBadInput,
                std::string(who) + ": options need max_iterations >= 1, max_restarts >= 0, tolerance > 0, "
                                   "length_scale_m > 0");
  return {};
}

// One LM attempt from q (in/out). Returns the final weighted error; adds to *iterations.
double lm_attempt(const RobotModel& m, const Eigen::Isometry3d& X_t, const Eigen::Isometry3d& X_EF,
                  const IkNumericOptions& o, VecN& q, int& iterations) {
  const int n = m.dof();
  const double L = o.length_scale_m;
  Eigen::Isometry3d X;
  Mat6N Js, J;
  Vector6d e;
  if (o.respect_limits) enforce_limits(m, q);
  fk_jac_space(m, q, X_EF, X, Js);
  double err = body_error(X, X_t, L, e);
  double lambda = 1e-3;
  MatNN H(n, n);
  VecN g(n), dq(n), q_new(n);
  for (int it = 0; it < o.max_iterations && err > o.tolerance; ++it) {
    ++iterations;
    body_jacobian(X, Js, L, J);
    H.noalias() = J.transpose() * J;
    g.noalias() = J.transpose() * e;
    bool improved = false;
    for (int tries = 0; tries < 12 && !improved; ++tries) {
      MatNN Hd = H;
      Hd.diagonal().array() += lambda * (1.0 + H.diagonal().array());
      dq = Hd.ldlt().solve(g);
      q_new = q + dq;
      if (o.respect_limits) enforce_limits(m, q_new);
      Eigen::Isometry3d X_new;
      Mat6N Js_new;
      fk_jac_space(m, q_new, X_EF, X_new, Js_new);
      Vector6d e_new;
      const double err_new = body_error(X_new, X_t, L, e_new);
      if (err_new < err) {
        q = q_new;
        X = X_new;
        Js = Js_new;
        e = e_new;
        err = err_new;
        lambda = std::max(lambda * 0.2, 1e-12);
        improved = true;
      } else {
        lambda *= 8.0;
      }
    }
    if (!improved) break;  // stuck (local minimum or limit)
  }
  return err;
}

// f(q) = 1/2 |p - p*|^2 + L^2/4 |R - R*|_F^2 (= L^2 (3 - tr(R*^T R)) / 2, computed without the
// cancellation of the trace form) and its exact gradient.
double bfgs_cost(const RobotModel& m, const Eigen::Isometry3d& X_t, const Eigen::Isometry3d& X_EF,
                 double L, const VecN& q, VecN* grad) {
  Eigen::Isometry3d X;
  Mat6N Js;
  fk_jac_space(m, q, X_EF, X, Js);
  const Eigen::Vector3d dp = X.translation() - X_t.translation();
  const double f = 0.5 * dp.squaredNorm() + 0.25 * L * L * (X.linear() - X_t.linear()).squaredNorm();
  if (grad) {
    const Eigen::Matrix3d B = X.linear() * X_t.linear().transpose();
    const Eigen::Vector3d b(B(1, 2) - B(2, 1), B(2, 0) - B(0, 2), B(0, 1) - B(1, 0));
    const Eigen::Vector3d p = X.translation();
    grad->resize(m.dof());
    for (int i = 0; i < m.dof(); ++i) {
      const Eigen::Vector3d w = Js.col(i).head<3>();
      const Eigen::Vector3d pdot = Js.col(i).tail<3>() + w.cross(p);
      // d/dq tr(R*^T R) = tr([w] R R*^T) = w . b
      (*grad)[i] = dp.dot(pdot) - 0.5 * L * L * w.dot(b);
    }
  }
  return f;
}

double weighted_error(const RobotModel& m, const Eigen::Isometry3d& X_t, const Eigen::Isometry3d& X_EF,
                      double L, const VecN& q) {
  Eigen::Isometry3d X;
  Mat6N Js;
  fk_jac_space(m, q, X_EF, X, Js);
  Vector6d e;
  return body_error(X, X_t, L, e);
}

double bfgs_attempt(const RobotModel& m, const Eigen::Isometry3d& X_t, const Eigen::Isometry3d& X_EF,
                    const IkNumericOptions& o, VecN& q, int& iterations) {
  const int n = m.dof();
  const double L = o.length_scale_m;
  if (o.respect_limits) enforce_limits(m, q);
  VecN g(n), g_new(n), d(n), s(n), y(n), q_new(n);
  double f = bfgs_cost(m, X_t, X_EF, L, q, &g);
  MatNN Hinv = MatNN::Identity(n, n);
  // Stop on the cost: f ~ err^2 / 2 near the solution.
  const double f_tol = 0.5 * o.tolerance * o.tolerance * 0.25;
  for (int it = 0; it < o.max_iterations && f > f_tol; ++it) {
    ++iterations;
    d.noalias() = -(Hinv * g);
    // Joints resting on a limit do not move outward (projected quasi-Newton step).
    auto project = [&](VecN& dir) {
      if (!o.respect_limits) return;
      for (int i = 0; i < n; ++i)
        if ((q[i] <= m.limits().lower[i] && dir[i] < 0) || (q[i] >= m.limits().upper[i] && dir[i] > 0)) dir[i] = 0;
    };
    project(d);
    double slope = g.dot(d);
    if (slope >= 0) {  // not a descent direction: reset to steepest descent
      Hinv.setIdentity();
      d = -g;
      project(d);
      slope = g.dot(d);
      if (slope >= 0) break;  // stationary on the limits
    }
    double step = 1.0, f_new = f;
    bool accepted = false;
    for (int ls = 0; ls < 40; ++ls) {
      q_new = q + step * d;
      if (o.respect_limits) enforce_limits(m, q_new);
      f_new = bfgs_cost(m, X_t, X_EF, L, q_new, &g_new);
      if (f_new <= f + 1e-4 * step * slope) {
        accepted = true;
        break;
      }
      step *= 0.5;
    }
    if (!accepted) {
      if (Hinv.isIdentity(0.0)) break;  // even steepest descent cannot improve: stuck
      Hinv.setIdentity();               // the curvature model went stale: restart from -g
      continue;
    }
    s = q_new - q;
    y = g_new - g;
    const double sy = s.dot(y);
    if (it == 0 && sy > 0) Hinv *= sy / y.squaredNorm();  // Nocedal & Wright eq. (6.20)
    if (sy > 1e-300) {
      const double rho = 1.0 / sy;
      const VecN Hy = Hinv * y;
      // Nocedal & Wright eq. (6.17), expanded.
      Hinv += (rho * rho * y.dot(Hy) + rho) * (s * s.transpose()) - rho * (Hy * s.transpose() + s * Hy.transpose());
    }
    q = q_new;
    g = g_new;
    f = f_new;
  }
  return weighted_error(m, X_t, X_EF, L, q);
}

using Attempt = double (*)(const RobotModel&, const Eigen::Isometry3d&, const Eigen::Isometry3d&,
                           const IkNumericOptions&, VecN&, int&);

Expected<IkNumericResult, IkError> solve_numeric(const RobotModel& m, const Eigen::Isometry3d& X_target,
                                                 const Eigen::VectorXd& q_seed, const IkNumericOptions& o,
                                                 const char* who, Attempt attempt) {
  if (auto st = check_numeric_input(m, X_target, q_seed, o, who); !st) return Unexpected<IkError>(st.error());
  const Eigen::Isometry3d X_EF = o.target == IkTarget::kTool ? m.X_EG() : Eigen::Isometry3d::Identity();
  std::mt19937_64 rng(o.seed);
  IkNumericResult best;
  best.error = INFINITY;
  int iterations = 0;
  for (int a = 0; a <= o.max_restarts; ++a) {
    VecN q = a == 0 ? VecN(q_seed) : random_in_limits(m, rng);
    const double err = attempt(m, X_target, X_EF, o, q, iterations);
    if (err < best.error) {
      best.error = err;
      best.q = q;
    }
    best.attempts = a + 1;
    if (err <= o.tolerance) break;
  }
  best.iterations = iterations;
  if (best.error > o.tolerance)
    return fail(IkErrorCode::kNoConvergence,
                std::string(who) + fmt(": no convergence after %.0f attempts / %.0f iterations: best pose error "
                                       "%.3g (tolerance %.3g; rad weighted by length_scale_m, m)",
                                       best.attempts, best.iterations, best.error, o.tolerance) +
                    (o.respect_limits ? "; the pose may be out of reach or outside the joint limits" : ""));
  return best;
}

}  // namespace

Expected<IkNumericResult, IkError> ik_lm(const RobotModel& model, const Eigen::Isometry3d& X_target,
                                         const Eigen::VectorXd& q_seed, const IkNumericOptions& options) {
  return solve_numeric(model, X_target, q_seed, options, "LM IK", lm_attempt);
}

Expected<IkNumericResult, IkError> ik_bfgs(const RobotModel& model, const Eigen::Isometry3d& X_target,
                                           const Eigen::VectorXd& q_seed, const IkNumericOptions& options) {
  return solve_numeric(model, X_target, q_seed, options, "BFGS IK", bfgs_attempt);
}

Expected<Eigen::VectorXd, IkError> ik_nearest(const RobotModel& model, const Eigen::Isometry3d& X_target,
                                              const Eigen::VectorXd& q_seed, const IkNearestOptions& options) {
  const int n = model.dof();
  if (q_seed.size() != n)
    return fail(IkErrorCode::kBadInput, "ik_nearest: seed has " + std::to_string(q_seed.size()) +
                                            " joints, model has " + std::to_string(n));
  if (!q_seed.allFinite()) return fail(IkErrorCode::kBadInput, "ik_nearest: seed is not finite");
  if (options.weights.size() != 0 && options.weights.size() != n)
    return fail(IkErrorCode::kBadInput, "ik_nearest: weights has " + std::to_string(options.weights.size()) +
                                            " entries, model has " + std::to_string(n) + " joints");
  const Eigen::VectorXd w = options.weights.size() == n ? options.weights : Eigen::VectorXd::Ones(n);

  if (!model.opw()) {
    IkNumericOptions o;
    o.target = options.target;
    auto r = ik_lm(model, X_target, q_seed, o);
    if (!r) return Unexpected<IkError>(r.error());
    return r->q;
  }

  const Eigen::Matrix<double, 6, 1> seed6 = q_seed;
  IkAnalyticOptions ao;
  ao.target = options.target;
  ao.wrist_singular_tol = options.wrist_singular_tol;
  ao.q_seed = &seed6;
  auto r = ik_analytic(model, X_target, ao);
  if (!r) return Unexpected<IkError>(r.error());
  const JointLimits& L = model.limits();

  if (r->reachable_count() == 0) {
    const OpwParameters& o = *model.opw();
    const Eigen::Isometry3d X_RE = options.target == IkTarget::kTool
                                       ? Eigen::Isometry3d(X_target * model.X_EG().inverse())
                                       : X_target;
    const Eigen::Isometry3d X = o.X_RO.inverse() * X_RE * o.X_FE.inverse();
    const Eigen::Vector3d C = X.translation() - o.c4 * X.linear().col(2);
    const double nx1 = std::sqrt(std::max(0.0, C.x() * C.x() + C.y() * C.y() - o.b * o.b)) - o.a1;
    const double dist = std::hypot(nx1, C.z() - o.c1);
    const double k = std::hypot(o.a2, o.c3);
    return fail(IkErrorCode::kOutOfReach,
                fmt("out of reach: wrist centre (%.4f, %.4f, %.4f) m is %.4f m from the shoulder (J2)", C.x(),
                    C.y(), C.z(), dist) +
                    fmt(", the arm reaches %.4f .. %.4f m", std::abs(o.c2 - k), o.c2 + k));
  }

  double best_d = INFINITY;
  Eigen::VectorXd best;
  bool best_singular = false;
  bool any_nonsingular_in_limits = false;
  std::string why;
  for (const auto& b : r->branch) {
    if (!b.reachable) continue;
    Eigen::VectorXd q(6);
    bool ok = true;
    for (int i = 0; i < 6 && ok; ++i) {
      q[i] = detail::nearest_copy_within(b.q[i], L.lower[i], L.upper[i], q_seed[i]);
      if (!std::isfinite(q[i])) {
        ok = false;
        if (why.size() < 400)
          why += (why.empty() ? "" : "; ") + b.label.text() + ": " + model.joint_names()[static_cast<size_t>(i)] +
                 fmt(" = %.1f deg outside [%.1f, %.1f] deg", b.q[i] * kRadToDeg, L.lower[i] * kRadToDeg,
                     L.upper[i] * kRadToDeg);
      }
    }
    if (!ok) continue;
    if (!b.wrist_singular) any_nonsingular_in_limits = true;
    if (b.wrist_singular && !options.allow_wrist_singular) {
      best_singular = true;
      continue;
    }
    const double d = (w.array() * (q - q_seed).array().square()).sum();
    if (d < best_d) {
      best_d = d;
      best = q;
    }
  }
  if (best.size() == 0) {
    if (best_singular && !any_nonsingular_in_limits)
      return fail(IkErrorCode::kWristSingular,
                  "wrist singular: J5 is at 0 (J4 and J6 aligned) for every in-limit solution; pass "
                  "allow_wrist_singular to accept one");
    return fail(IkErrorCode::kJointLimits, std::to_string(r->reachable_count()) +
                                               " branches reachable, none within the joint limits: " + why);
  }
  return best;
}

}  // namespace chessarm::arm
