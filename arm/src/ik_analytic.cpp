// Analytic inverse kinematics for ortho-parallel arms with a spherical wrist (the AR4's class):
// Brandstötter, Angerer & Hofbaur, "An analytical solution of the inverse kinematics problem of
// industrial serial manipulators with an ortho-parallel basis and a spherical wrist", Proc.
// Austrian Robotics Workshop 2014. Written from the paper's equations (research/dynamics_perf.md
// §5 compares the opw_kinematics implementation of the same solution).
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <numbers>

#include "chessarm/arm/ik.hpp"
#include "chessarm/arm/kinematics.hpp"
#include "ik_internal.hpp"

// Baseline x86-64 and x86-64-v3 (AVX2 + FMA) variants of the hot functions, picked at load
// time by the CPU (GCC target_clones, an ifunc; the scheme of the generated dynamics,
// docs/arm_dynamics.md). Not under ThreadSanitizer: the ifunc resolver runs during relocation,
// before the TSan runtime is up, and crashes (docs/static_analysis.md).
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__ELF__) && \
    !defined(__SANITIZE_THREAD__)
#define CHESSARM_IK_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define CHESSARM_IK_CLONES
#endif

namespace chessarm::arm {
namespace {

constexpr double kPi = std::numbers::pi;
using Vec6 = Eigen::Matrix<double, 6, 1>;

inline double wrap(double a) {
  // (-pi, pi]; the OPW angles are within a few pi, so two branch-free steps beat remainder()
  // (which is left for offsets beyond that; NaN stays NaN).
  a -= (a > kPi) ? 2 * kPi : 0.0;
  a += (a <= -kPi) ? 2 * kPi : 0.0;
  if (a > kPi || a <= -kPi) [[unlikely]] a = std::remainder(a, 2 * kPi);
  return a;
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

// The angles come from one batched atan2 over (y, x) pairs computed in plain scalar code: every
// sum of OPW angles the paper writes (theta2 = atan2(..) -/+ acos(..), theta2 + theta3, ...) is
// formed on sin/cos pairs instead (acos(u): (sqrt(1 - u^2), u); atan2(y, x): (y, x) / r), so
// the whole solve needs 22 atan2, a few square roots and no sin/cos.
//
// atan2 itself (fast_atan2 below): octant reduction to a = min(|x|, |y|), b = max, then
// atan(a/b) = k pi/8 + atan((a - c b) / (b + c a)) with c = tan(k pi/8), k in {0, 1, 2} chosen
// so the reduced argument t has |t| <= tan(pi/16) = 0.199 (the addition formula of atan; one
// division), and the Taylor series of atan to t^21 (truncation (tan pi/16)^23/23 < 4e-18;
// coefficients (-1)^n/(2n+1)) evaluated by Estrin's scheme (Knuth, TAOCP vol. 2, 4.6.4).
// Error against std::atan2: <= 3 ulp measured, <= 4 tested (tests/arm/kinematics_ik_test.cpp).
// Two lanes per SIMD register with GCC/Clang vector extensions (SSE2 / NEON); std::atan2
// elsewhere.
namespace {

constexpr int kAtanSlots = 22;  // t1 x2, t2 x4, t3 x4, t4 x4, t5 x4, t6 x4

#if defined(__GNUC__)
using V2d = double __attribute__((vector_size(16)));
using V2i = std::int64_t __attribute__((vector_size(16)));

inline V2d splat(double v) { return V2d{v, v}; }
inline V2i bits(V2d v) { return std::bit_cast<V2i>(v); }
inline V2d select(V2i mask, V2d a, V2d b) {  // mask ? a : b, lane by lane
  return std::bit_cast<V2d>((bits(a) & mask) | (bits(b) & ~mask));
}

inline V2d fast_atan2(V2d y, V2d x) {
  constexpr std::int64_t kSign = std::numeric_limits<std::int64_t>::min();
  const V2i sign{kSign, kSign};
  const V2d ax = std::bit_cast<V2d>(std::bit_cast<V2i>(x) & ~sign);
  const V2d ay = std::bit_cast<V2d>(std::bit_cast<V2i>(y) & ~sign);
  const V2i swap = ay > ax;
  // min and max by one select: a = min ^ ((ax ^ ay) & swap) and its partner.
  const V2i d = (bits(ax) ^ bits(ay)) & swap;
  const V2d a = std::bit_cast<V2d>(bits(ay) ^ d);  // min(|x|, |y|)
  const V2d b = std::bit_cast<V2d>(bits(ax) ^ d);  // max
  const V2i m1 = a > 0.19891236737965800691 * b;  // tan(pi/16)
  const V2i m2 = a > 0.66817863791929891999 * b;  // tan(3 pi/16); implies m1
  // c = tan(k pi/8) and base = k pi/8 for k = 0, 1, 2 (m2 -> 2, m1 only -> 1, else 0).
  const V2i c1 = bits(splat(0.41421356237309504880)), c2 = bits(splat(1.0));
  const V2i b1 = bits(splat(kPi / 8)), b2 = bits(splat(kPi / 4));
  const V2d c = std::bit_cast<V2d>((m1 & c1) ^ (m2 & (c1 ^ c2)));
  const V2d base = std::bit_cast<V2d>((m1 & b1) ^ (m2 & (b1 ^ b2)));
  V2d den = b + c * a;
  den = std::bit_cast<V2d>(bits(den) | (bits(splat(1.0)) & (den == 0.0)));  // atan2(0, 0) = 0
  const V2d t = (a - c * b) / den;
  const V2d z = t * t;
  const V2d z2 = z * z;
  const V2d z4 = z2 * z2;
  const V2d z8 = z4 * z4;
  const V2d p = (((-1.0 / 3 + z * (1.0 / 5)) + z2 * (-1.0 / 7 + z * (1.0 / 9))) +
                 z4 * ((-1.0 / 11 + z * (1.0 / 13)) + z2 * (-1.0 / 15 + z * (1.0 / 17)))) +
                z8 * (-1.0 / 19 + z * (1.0 / 21));
  V2d r = base + (t + (t * z) * p);
  r = select(swap, kPi / 2 - r, r);
  r = select((std::bit_cast<V2i>(x) & sign) != 0, kPi - r, r);  // x < 0 or x = -0
  return std::bit_cast<V2d>(std::bit_cast<V2i>(r) | (std::bit_cast<V2i>(y) & sign));
}
#endif

/// out[i] = atan2(y[i], x[i]) for i < kAtanSlots.
inline void atan2_all(const double* y, const double* x, double* out) {
#if defined(__GNUC__)
  static_assert(kAtanSlots % 2 == 0);
  for (int i = 0; i < kAtanSlots; i += 2) {
    V2d yv, xv;
    std::memcpy(&yv, y + i, sizeof yv);
    std::memcpy(&xv, x + i, sizeof xv);
    const V2d r = fast_atan2(yv, xv);
    std::memcpy(out + i, &r, sizeof r);
  }
#else
  for (int i = 0; i < kAtanSlots; ++i) out[i] = std::atan2(y[i], x[i]);
#endif
}

// (sin, cos) of acos(u) for u in [-1, 1].
struct SinCos {
  double s, c;
};
inline SinCos acos_sc(double u) { return {std::sqrt(std::max(0.0, (1.0 - u) * (1.0 + u))), u}; }
inline SinCos add_sc(SinCos a, SinCos b) { return {a.s * b.c + a.c * b.s, a.c * b.c - a.s * b.s}; }
inline SinCos neg_sc(SinCos a) { return {-a.s, a.c}; }

// acos argument within rounding of [-1, 1] (else the triangle does not close: unreachable).
inline bool acos_ok(double u) { return u >= -1.0 - 1e-12 && u <= 1.0 + 1e-12; }
inline double clamp1(double u) { return std::clamp(u, -1.0, 1.0); }

}  // namespace

double atan2_fast_for_test(double y, double x) {
#if defined(__GNUC__)
  const V2d r = fast_atan2(V2d{y, 0.0}, V2d{x, 1.0});
  return r[0];
#else
  return std::atan2(y, x);
#endif
}

// Cloned (CHESSARM_IK_CLONES): fixed-size Eigen inside the function only, no Eigen object's
// layout differs between the clones (Eigen's alignment is fixed by the translation unit's
// flags, not by the target attribute), so this does not touch the -march problem of
// docs/team.md.
CHESSARM_IK_CLONES void opw_inverse(const OpwParameters& o, const Eigen::Isometry3d& X_RE, double singular_tol,
                 const Vec6* q_seed, IkBranches& out) {
  // Target flange in the OPW frames (the AR4's are the model's own: skip the products).
  // (Exact comparison with the identity, cheaper than Eigen's isIdentity tolerance test.)
  static const Eigen::Matrix4d kIdentity = Eigen::Matrix4d::Identity();
  const bool identity_frames = o.X_RO.matrix() == kIdentity && o.X_FE.matrix() == kIdentity;
  const Eigen::Isometry3d X = identity_frames ? X_RE : Eigen::Isometry3d(o.X_RO.inverse() * X_RE * o.X_FE.inverse());
  const Eigen::Matrix3d& R = X.linear();
  const double Cx = X.translation().x() - o.c4 * R(0, 2);
  const double Cy = X.translation().y() - o.c4 * R(1, 2);
  const double Cz = X.translation().z() - o.c4 * R(2, 2);

  // theta1 (front, back) as sin/cos: tmp1 = atan2(cy, cx), tmp2 = atan2(b, nx1 + a1),
  // theta1 = tmp1 - tmp2 and tmp1 + tmp2 - pi.
  const double rxy2 = Cx * Cx + Cy * Cy;
  const double nx1 = std::sqrt(rxy2 - o.b * o.b) - o.a1;  // NaN: inside the J1 offset cylinder
  const double rxy = std::sqrt(rxy2);
  const SinCos sc_tmp1 = rxy > 0 ? SinCos{Cy / rxy, Cx / rxy} : SinCos{0.0, 1.0};
  const double r2 = std::sqrt(o.b * o.b + (nx1 + o.a1) * (nx1 + o.a1));
  const SinCos sc_tmp2 = r2 > 0 ? SinCos{o.b / r2, (nx1 + o.a1) / r2} : SinCos{0.0, 1.0};
  const SinCos sum12 = add_sc(sc_tmp1, sc_tmp2);
  const SinCos sc1[2] = {add_sc(sc_tmp1, neg_sc(sc_tmp2)), {-sum12.s, -sum12.c}};  // x - pi

  const double tmp3 = Cz - o.c1;
  const double s1_2 = nx1 * nx1 + tmp3 * tmp3;
  const double tmp4 = nx1 + 2.0 * o.a1;
  const double s2_2 = tmp4 * tmp4 + tmp3 * tmp3;
  const double kappa_2 = o.a2 * o.a2 + o.c3 * o.c3;
  const double kappa = std::sqrt(kappa_2);
  const double c2_2 = o.c2 * o.c2;
  const double s1 = std::sqrt(s1_2), s2 = std::sqrt(s2_2);
  const double u13 = (s1_2 + c2_2 - kappa_2) / (2.0 * s1 * o.c2);
  const double u15 = (s2_2 + c2_2 - kappa_2) / (2.0 * s2 * o.c2);
  const double tmp9 = 2.0 * o.c2 * kappa;
  const double u10 = (s1_2 - c2_2 - kappa_2) / tmp9;
  const double u12 = (s2_2 - c2_2 - kappa_2) / tmp9;
  const bool front_ok = std::isfinite(nx1) && s1 > 0 && acos_ok(u13) && acos_ok(u10);
  const bool back_ok = std::isfinite(nx1) && s2 > 0 && acos_ok(u15) && acos_ok(u12);
  const SinCos sc13 = acos_sc(clamp1(u13)), sc15 = acos_sc(clamp1(u15));
  const SinCos sc10 = acos_sc(clamp1(u10)), sc12 = acos_sc(clamp1(u12));
  const SinCos sc14 = s1 > 0 ? SinCos{nx1 / s1, tmp3 / s1} : SinCos{0.0, 1.0};  // atan2(nx1, tmp3)
  const SinCos sc16 = s2 > 0 ? SinCos{tmp4 / s2, tmp3 / s2} : SinCos{0.0, 1.0};  // atan2(tmp4, tmp3)
  const SinCos sc11 = kappa > 0 ? SinCos{o.a2 / kappa, o.c3 / kappa} : SinCos{0.0, 1.0};

  // Arm solutions (theta2, theta3) as sin/cos: i and ii with the wrist in front of J2 (elbow up,
  // down), iii and iv the mirrored triangle for the shoulder turned back.
  const SinCos sc2[4] = {add_sc(sc14, neg_sc(sc13)), add_sc(sc14, sc13),
                         add_sc(neg_sc(sc16), sc15), add_sc(neg_sc(sc16), neg_sc(sc15))};
  const SinCos sc3[4] = {add_sc(sc10, neg_sc(sc11)), add_sc(neg_sc(sc10), neg_sc(sc11)),
                         add_sc(neg_sc(sc12), neg_sc(sc11)), add_sc(sc12, neg_sc(sc11))};
  const bool arm_ok[4] = {front_ok, front_ok, back_ok, back_ok};

  double ys[kAtanSlots], xs[kAtanSlots], th[kAtanSlots];
  double sin5[4];
  ys[0] = sc1[0].s, xs[0] = sc1[0].c;
  ys[1] = sc1[1].s, xs[1] = sc1[1].c;
  for (int a = 0; a < 4; ++a) {
    const SinCos t1 = sc1[a / 2];
    const SinCos t23 = add_sc(sc2[a], sc3[a]);
    const double s23 = t23.s, c23 = t23.c;
    const double m = (R(0, 2) * t1.c + R(1, 2) * t1.s) * s23 + R(2, 2) * c23;
    sin5[a] = std::sqrt(std::max(0.0, (1.0 - m) * (1.0 + m)));
    ys[2 + a] = sc2[a].s, xs[2 + a] = sc2[a].c;  // theta2
    ys[6 + a] = sc3[a].s, xs[6 + a] = sc3[a].c;  // theta3
    ys[10 + a] = R(1, 2) * t1.c - R(0, 2) * t1.s;  // theta4
    xs[10 + a] = (R(0, 2) * t1.c + R(1, 2) * t1.s) * c23 - R(2, 2) * s23;
    ys[14 + a] = sin5[a], xs[14 + a] = m;  // theta5
    ys[18 + a] = (R(0, 1) * t1.c + R(1, 1) * t1.s) * s23 + R(2, 1) * c23;  // theta6
    xs[18 + a] = -(R(0, 0) * t1.c + R(1, 0) * t1.s) * s23 - R(2, 0) * c23;
  }
  atan2_all(ys, xs, th);
  const bool small_offsets = (o.offset_rad.array().abs() <= kPi).all();

  for (int a = 0; a < 4; ++a) {
    IkBranch& b0 = out.branch[static_cast<size_t>(a) * 2];
    IkBranch& b1 = out.branch[static_cast<size_t>(a) * 2 + 1];
    const bool back = a >= 2, down = (a & 1) != 0;
    b0.label = {back, down, false};
    b1.label = {back, down, true};
    b0.reachable = b1.reachable = arm_ok[a];
    b0.wrist_singular = b1.wrist_singular = false;
    b0.within_limits = b1.within_limits = false;
    if (!arm_ok[a]) continue;
    const double t1 = th[a / 2], t2 = th[2 + a], t3 = th[6 + a], t5 = th[14 + a];
    double t4 = th[10 + a], t6 = th[18 + a];
    if (sin5[a] < singular_tol) {
      // J4 and J6 aligned: only t4 + t6 (or t6 - t4) is determined. Keep t4 at the seed's value.
      t4 = q_seed ? o.sign[3] * (*q_seed)[3] - o.offset_rad[3] : 0.0;
      const Eigen::Matrix3d R_ce = (rz(t1) * ry(t2 + t3)).transpose() * R;
      const Eigen::Matrix3d M = (rz(t4) * ry(t5)).transpose() * R_ce;
      t6 = std::atan2(M(1, 0), M(0, 0));
      b0.wrist_singular = b1.wrist_singular = true;
    }
    const double thb[2][6] = {{t1, t2, t3, t4, t5, t6}, {t1, t2, t3, t4 + kPi, -t5, t6 + kPi}};
    for (int w = 0; w < 2; ++w) {
      IkBranch& b = w == 0 ? b0 : b1;
      if (small_offsets) {
        // th in [-pi, 2 pi], |offset| <= pi: within (-2 pi, 3 pi], two steps wrap it.
        for (int i = 0; i < 6; ++i) {
          double v = o.sign[i] * (thb[w][i] + o.offset_rad[i]);
          v -= v > kPi ? 2 * kPi : 0.0;
          v += v <= -kPi ? 2 * kPi : 0.0;
          b.q[i] = v;
        }
      } else {
        for (int i = 0; i < 6; ++i) b.q[i] = wrap(o.sign[i] * (thb[w][i] + o.offset_rad[i]));
      }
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

CHESSARM_IK_CLONES Expected<IkBranches, IkError> ik_analytic(const RobotModel& model,
                                                            const Eigen::Isometry3d& X_target,
                                                            const IkAnalyticOptions& options) {
  if (!model.opw())
    return fail(IkErrorCode::kNotSupported,
                "analytic IK: model '" + model.name() +
                    "' has no OPW (ortho-parallel + spherical wrist) parameters; use ik_lm or ik_bfgs");
  if (!rigid_ok(X_target))
    return fail(IkErrorCode::kBadInput, "analytic IK: target pose is not finite or not a rigid transform");
  // Tool target: X_RE = X_RG X_EG^-1, i.e. R_RE = R_RG R_EG^T, p_RE = p_RG - R_RE p_EG
  // (fixed-size products, no general Isometry inverse).
  Eigen::Isometry3d X_RE = X_target;
  if (options.target == IkTarget::kTool) {
    const Eigen::Isometry3d& X_EG = model.X_EG();
    const Eigen::Matrix3d R_RE = X_target.linear() * X_EG.linear().transpose();
    X_RE.linear() = R_RE;
    X_RE.translation() = X_target.translation() - R_RE * X_EG.translation();
  }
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
