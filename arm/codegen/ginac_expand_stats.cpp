// chessarm_ginac_stats: what the "expand and simplify" route of issue 4 would cost. Traces the
// same recursive Newton–Euler template (arm/src/dynamics_impl.hpp) with GiNaC expressions
// instead of the hash-consed graph, expands each joint torque of the AR4 MK3 into a sum of
// monomials in q, qd, qdd, sin and cos, and counts the terms and the multiplications and
// additions a naive evaluation of the expanded sums needs (docs/arm_dynamics.md compares them
// with the 674 flops of the generated code). Built with -DCHESSARM_BENCH=ON when GiNaC
// (Debian libginac-dev) is found. Exit 0.
#include <ginac/ginac.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "chessarm/arm/dynamics.hpp"
#include "dynamics_impl.hpp"

namespace {

// Multiplications of one monomial: its factors with integer powers counted by exponent, minus 1.
long multiplications(const GiNaC::ex& t) {
  const auto factor = [](const GiNaC::ex& u) -> long {
    if (GiNaC::is_a<GiNaC::power>(u) && GiNaC::is_a<GiNaC::numeric>(u.op(1)))
      return GiNaC::ex_to<GiNaC::numeric>(u.op(1)).to_long();
    return 1;
  };
  long f = 0;
  if (GiNaC::is_a<GiNaC::mul>(t)) {
    for (std::size_t j = 0; j < t.nops(); ++j) f += factor(t.op(j));
  } else {
    f = factor(t);
  }
  return f - 1;
}

}  // namespace

int main() {
  using GiNaC::ex;
  const chessarm::arm::Dynamics dyn(chessarm::arm::RobotModel::ar4(chessarm::arm::Ar4Variant::kMk3));
  std::vector<ex> q, qd, qdd;
  for (int i = 0; i < 6; ++i) {
    q.emplace_back(GiNaC::symbol("q" + std::to_string(i)));
    qd.emplace_back(GiNaC::symbol("qd" + std::to_string(i)));
    qdd.emplace_back(GiNaC::symbol("qdd" + std::to_string(i)));
  }
  const ex g[3] = {0, 0, -chessarm::arm::kStandardGravity};
  std::vector<ex> tau(6);
  const auto t0 = std::chrono::steady_clock::now();
  chessarm::arm::detail::rne<ex>(dyn.params(), q.data(), qd.data(), qdd.data(), g, nullptr,
                                 tau.data());
  long terms = 0, muls = 0, adds = 0;
  for (int i = 0; i < 6; ++i) {
    const ex e = tau[static_cast<std::size_t>(i)].expand();
    const long n = GiNaC::is_a<GiNaC::add>(e) ? static_cast<long>(e.nops()) : 1;
    long m = 0;
    for (long k = 0; k < n; ++k) m += multiplications(n > 1 ? e.op(static_cast<std::size_t>(k)) : e);
    std::printf("tau[%d]: %ld terms, %ld mul, %ld add\n", i, n, m, n - 1);
    terms += n;
    muls += m;
    adds += n - 1;
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("AR4 MK3 inverse dynamics expanded by GiNaC %d.%d: %ld terms, %ld mul + %ld add = "
              "%ld flops (naive evaluation), %.1f s\n",
              GiNaC::version_major, GiNaC::version_minor, terms, muls, adds, muls + adds, s);
  return 0;
}
