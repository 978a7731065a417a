// The generated derivatives, Jacobian, forward dynamics and batch inverse dynamics of the AR4
// MK3, the 7-joint test arm and the UR5e-like and Panda-like URDFs, against the recursive
// implementation (chessarm::arm::Dynamics) and central differences of it and of the generated fk;
// the generated sin/cos against std::sin and std::cos.

#include <doctest/doctest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "chessarm/arm/dynamics.hpp"
#include "chessarm/arm/generated/ar4_mk3.hpp"
#include "chessarm/arm/generated/dyn_arm7.hpp"
#include "chessarm/arm/generated/dyn_panda.hpp"
#include "chessarm/arm/generated/dyn_ur5e.hpp"
#include "chessarm/arm/robot_model.hpp"

namespace {

using namespace chessarm::arm;

struct Generated {
  void (*derivatives)(const double*, const double*, const double*, double*, double*) noexcept;
  void (*jacobian)(const double*, double*) noexcept;
  void (*fk)(const double*, double*) noexcept;
  void (*forward)(const double*, const double*, const double*, double*) noexcept;
  void (*id)(const double*, const double*, const double*, double*) noexcept;
  void (*batch)(int, const double*, const double*, const double*, double*) noexcept;
  const double* g;
};

// The functions of one generated namespace (a namespace cannot be a template argument).
#define CHESSARM_GENERATED_OF(NS)                                                 \
  Generated {                                                                     \
    NS::inverse_dynamics_derivatives, NS::jacobian, NS::fk, NS::forward_dynamics, \
        NS::inverse_dynamics, NS::inverse_dynamics_batch, NS::kGravity            \
  }

// max |a - b| / max(1, max |b|).
double rel_err(const std::vector<double>& a, const std::vector<double>& b) {
  double err = 0, scale = 1.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    err = std::max(err, std::abs(a[i] - b[i]));
    scale = std::max(scale, std::abs(b[i]));
  }
  return err / scale;
}

struct Sample {
  std::vector<double> q, qd, qdd;
};

Sample sample(const RobotModel& model, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(-1, 1);
  const int n = model.dof();
  Sample s{std::vector<double>(static_cast<std::size_t>(n)), std::vector<double>(s.q.size()),
           std::vector<double>(s.q.size())};
  for (int i = 0; i < n; ++i) {
    const double lo = model.limits().lower(i), hi = model.limits().upper(i);
    const auto k = static_cast<std::size_t>(i);
    s.q[k] = lo + (hi - lo) * (0.5 + 0.5 * U(rng));
    s.qd[k] = 2 * U(rng);
    s.qdd[k] = 5 * U(rng);
  }
  return s;
}

void check_derivatives(const RobotModel& model, const Generated& gen, unsigned seed) {
  const Dynamics dyn(model);
  const int n = model.dof();
  const auto N = static_cast<std::size_t>(n);
  std::mt19937_64 rng(seed);
  double worst_q = 0, worst_qd = 0;
  for (int trial = 0; trial < 50; ++trial) {
    const Sample s = sample(model, rng);
    std::vector<double> dq(N * N), dqd(N * N);
    gen.derivatives(s.q.data(), s.qd.data(), s.qdd.data(), dq.data(), dqd.data());
    // Central differences of the recursive inverse dynamics, column j = d tau / d x_j.
    std::vector<double> fq(N * N), fqd(N * N);
    const double h = 1e-6;
    for (std::size_t j = 0; j < N; ++j) {
      for (int which = 0; which < 2; ++which) {
        std::vector<double> xp = which == 0 ? s.q : s.qd, xm = xp;
        xp[j] += h;
        xm[j] -= h;
        std::vector<double> tp(N), tm(N);
        const double* qp = which == 0 ? xp.data() : s.q.data();
        const double* qm = which == 0 ? xm.data() : s.q.data();
        const double* vp = which == 0 ? s.qd.data() : xp.data();
        const double* vm = which == 0 ? s.qd.data() : xm.data();
        dyn.inverse_dynamics(qp, vp, s.qdd.data(), gen.g, nullptr, tp.data());
        dyn.inverse_dynamics(qm, vm, s.qdd.data(), gen.g, nullptr, tm.data());
        std::vector<double>& f = which == 0 ? fq : fqd;
        for (std::size_t i = 0; i < N; ++i) f[j * N + i] = (tp[i] - tm[i]) / (2 * h);
      }
    }
    worst_q = std::max(worst_q, rel_err(dq, fq));
    worst_qd = std::max(worst_qd, rel_err(dqd, fqd));
  }
  CHECK(worst_q < 1e-6);
  CHECK(worst_qd < 1e-6);
}

void check_jacobian(const RobotModel& model, const Generated& gen, unsigned seed) {
  const auto N = static_cast<std::size_t>(model.dof());
  std::mt19937_64 rng(seed);
  double worst = 0;
  for (int trial = 0; trial < 50; ++trial) {
    const Sample s = sample(model, rng);
    std::vector<double> J(6 * N), F(6 * N);
    gen.jacobian(s.q.data(), J.data());
    double X[16], Xp[16], Xm[16];
    gen.fk(s.q.data(), X);
    const Eigen::Map<const Eigen::Matrix4d> T(X);
    const double h = 1e-6;
    for (std::size_t j = 0; j < N; ++j) {
      std::vector<double> qp = s.q, qm = s.q;
      qp[j] += h;
      qm[j] -= h;
      gen.fk(qp.data(), Xp);
      gen.fk(qm.data(), Xm);
      const Eigen::Matrix4d dT =
          (Eigen::Map<const Eigen::Matrix4d>(Xp) - Eigen::Map<const Eigen::Matrix4d>(Xm)) / (2 * h);
      const Eigen::Matrix3d W = dT.topLeftCorner<3, 3>() * T.topLeftCorner<3, 3>().transpose();
      const double col[6] = {W(2, 1), W(0, 2), W(1, 0), dT(0, 3), dT(1, 3), dT(2, 3)};
      for (std::size_t r = 0; r < 6; ++r) F[j * 6 + r] = col[r];
    }
    worst = std::max(worst, rel_err(J, F));
  }
  CHECK(worst < 1e-6);
}

void check_forward(const RobotModel& model, const Generated& gen, unsigned seed) {
  const Dynamics dyn(model);
  const auto N = static_cast<std::size_t>(model.dof());
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  double worst = 0, worst_round_trip = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Sample s = sample(model, rng);
    std::vector<double> tau(N), qdd(N), back(N);
    for (double& t : tau) t = 10 * U(rng);
    gen.forward(s.q.data(), s.qd.data(), tau.data(), qdd.data());
    const Eigen::Map<const Eigen::VectorXd> q(s.q.data(), model.dof()),
        qd(s.qd.data(), model.dof()), t(tau.data(), model.dof());
    const Eigen::VectorXd ref =
        dyn.forward_dynamics(q, qd, t, Eigen::Vector3d(gen.g[0], gen.g[1], gen.g[2]));
    worst = std::max(worst, rel_err(qdd, std::vector<double>(ref.data(), ref.data() + N)));
    // And back through the generated inverse dynamics: tau again.
    gen.id(s.q.data(), s.qd.data(), qdd.data(), back.data());
    worst_round_trip = std::max(worst_round_trip, rel_err(back, tau));
  }
  CHECK(worst < 1e-9);
  CHECK(worst_round_trip < 1e-9);
}

void check_batch(const RobotModel& model, const Generated& gen, unsigned seed) {
  const auto N = static_cast<std::size_t>(model.dof());
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  for (const int count : {0, 1, 3, 4, 5, 64, 67}) {
    const auto C = static_cast<std::size_t>(count);
    std::vector<double> q, qd, qdd;
    for (std::size_t k = 0; k < C; ++k) {
      const Sample s = sample(model, rng);
      q.insert(q.end(), s.q.begin(), s.q.end());
      qd.insert(qd.end(), s.qd.begin(), s.qd.end());
      qdd.insert(qdd.end(), s.qdd.begin(), s.qdd.end());
    }
    // One block with an angle beyond the lanes' range (the scalar libm path takes it).
    if (C >= 8 && model.joint_types()[1] == JointType::kRevolute) q[4 * N + 1] = 3e5 * U(rng);
    std::vector<double> tau(C * N + 1, -7.0), one(C * N);
    gen.batch(count, q.data(), qd.data(), qdd.data(), tau.data());
    for (std::size_t k = 0; k < C; ++k) {
      gen.id(&q[k * N], &qd[k * N], &qdd[k * N], &one[k * N]);
    }
    CHECK(tau.back() == -7.0);  // nothing written past n states
    tau.pop_back();
    CHECK(rel_err(tau, one) < 1e-12);
  }
}

void check_all(const RobotModel& model, const Generated& gen, unsigned seed) {
  check_derivatives(model, gen, seed);
  check_jacobian(model, gen, seed + 1);
  check_forward(model, gen, seed + 2);
  check_batch(model, gen, seed + 3);
}

RobotModel urdf_arm(const std::string& path) {
  UrdfOptions o;
  o.tip_link = "flange";
  return RobotModel::from_urdf(std::string(CHESSARM_SOURCE_DIR) + path, o);
}

}  // namespace

TEST_CASE("Codegen: AR4 MK3 derivatives, Jacobian, forward dynamics and batch") {
  check_all(RobotModel::ar4(Ar4Variant::kMk3), CHESSARM_GENERATED_OF(generated::ar4_mk3), 201);
}

TEST_CASE("Codegen: 7-joint test arm (6R + 1P) derivatives, Jacobian, forward dynamics, batch") {
  check_all(urdf_arm("/tests/arm/dynamics_arm7.urdf"), CHESSARM_GENERATED_OF(generated::dyn_arm7),
            211);
}

TEST_CASE("Codegen: UR5e-DH and Panda-DH derivatives, Jacobian, forward dynamics and batch") {
  check_all(urdf_arm("/assets/robots/ur5e_dh.urdf"), CHESSARM_GENERATED_OF(generated::dyn_ur5e),
            221);
  check_all(urdf_arm("/assets/robots/panda_dh.urdf"), CHESSARM_GENERATED_OF(generated::dyn_panda),
            231);
}

// |a - b| in units of the last place of b (glibc's result, within 0.52 ulp of the exact one).
double ulps(double a, double b) {
  if (a == b) return 0.0;
  const double ulp = std::nextafter(std::abs(b), std::numeric_limits<double>::infinity()) -
                     std::abs(b);
  return std::abs(a - b) / ulp;
}

TEST_CASE("Codegen: generated sin/cos within 3.5 ulp of std::sin/std::cos, libm's beyond 1e5") {
  // Stated bound: the reduction rounds r = x - k pi/2 once (half an ulp of r), the polynomials
  // add about one ulp, glibc's own error is up to 0.52 ulp: 2.93 ulp measured against glibc over
  // 2e6 angles per range (2.41 against the exact value), so 3.5 ulp.
  namespace g = generated::ar4_mk3;
  std::mt19937_64 rng(41);
  constexpr double kPi = 3.141592653589793;
  std::vector<double> x;
  for (const double range : {kPi / 4, 2 * kPi, 300.0, 99999.0}) {
    std::uniform_real_distribution<double> U(-range, range);
    for (int i = 0; i < 20000; ++i) x.push_back(U(rng));
  }
  // Near multiples of pi/2, where r is small and a short reduction would lose its digits.
  std::uniform_int_distribution<long> K(-63000, 63000);
  for (int i = 0; i < 4000; ++i) {
    auto v = static_cast<double>(static_cast<long double>(K(rng)) *
                                 1.5707963267948966192313216916397514L);
    for (int d = 0; d < 3; ++d, v = std::nextafter(v, 1e6)) x.push_back(v);
  }
  x.push_back(0.0);
  x.push_back(-0.0);
  const std::size_t fast = x.size();
  // Beyond the polynomial's range: libm's values exactly.
  for (const double v : {1e5, -1e5, 3e5, 1e300, std::numeric_limits<double>::infinity(),
                         std::numeric_limits<double>::quiet_NaN()}) {
    x.push_back(v);
  }
  x.push_back(0.5);  // an odd count: the last angles go one by one
  std::vector<double> s(x.size()), c(x.size());
  g::sincos(static_cast<int>(x.size()), x.data(), s.data(), c.data());
  double worst_s = 0, worst_c = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    CAPTURE(x[i]);
    if (i >= fast && i + 1 < x.size()) {
      if (std::isnan(std::sin(x[i]))) {
        CHECK(std::isnan(s[i]));
        CHECK(std::isnan(c[i]));
      } else {
        CHECK(s[i] == std::sin(x[i]));
        CHECK(c[i] == std::cos(x[i]));
      }
      continue;
    }
    worst_s = std::max(worst_s, ulps(s[i], std::sin(x[i])));
    worst_c = std::max(worst_c, ulps(c[i], std::cos(x[i])));
  }
  CAPTURE(worst_s);
  CAPTURE(worst_c);
  CHECK(worst_s <= 3.5);
  CHECK(worst_c <= 3.5);
  CHECK(worst_s > 0.0);  // not libm itself
}
