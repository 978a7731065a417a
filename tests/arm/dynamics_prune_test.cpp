// The generator's --prune-inertia option (codegen/prune_inertia.hpp): what it drops from the
// AR4 MK3 at the relative threshold 1e-6, the generated pruned AR4 (dyn_ar4_pruned, generated
// into the test build with PRUNE_INERTIA 1e-6) against the recursive dynamics of the same
// pruned model, and against the exact model within the bound the dropped terms give.

#include <doctest/doctest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <sys/wait.h>

#include "chessarm/arm/dynamics.hpp"
#include "chessarm/arm/generated/ar4_mk3.hpp"
#include "chessarm/arm/generated/dyn_ar4_pruned.hpp"
#include "chessarm/arm/robot_model.hpp"
#include "codegen/prune_inertia.hpp"

namespace {

using namespace chessarm::arm;
namespace P = chessarm::arm::generated::dyn_ar4_pruned;

constexpr double kEps = 1e-6;  // the PRUNE_INERTIA of dyn_ar4_pruned (tests/arm/CMakeLists.txt)

RobotModel pruned_ar4(std::vector<codegen::PrunedTerm>* dropped = nullptr) {
  RobotModel m = RobotModel::ar4(Ar4Variant::kMk3);
  const auto d = codegen::prune_inertia(m, kEps);
  if (dropped != nullptr) *dropped = d;
  return m;
}

struct State {
  double q[6], qd[6], qdd[6];
};

// The test states of dynamics_codegen_test.cpp: q within the limits, |qd| <= 2 rad/s,
// |qdd| <= 5 rad/s^2.
std::vector<State> states(const RobotModel& model, int count, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  std::vector<State> out(static_cast<std::size_t>(count));
  for (State& s : out) {
    for (int i = 0; i < 6; ++i) {
      const double lo = model.limits().lower(i), hi = model.limits().upper(i);
      s.q[i] = lo + (hi - lo) * (0.5 + 0.5 * U(rng));
      s.qd[i] = 2 * U(rng);
      s.qdd[i] = 5 * U(rng);
    }
  }
  return out;
}

double max_abs_diff(const double* a, const double* b, int n) {
  double e = 0;
  for (int i = 0; i < n; ++i) e = std::max(e, std::abs(a[i] - b[i]));
  return e;
}

// Upper bound of |tau_exact - tau_pruned| per joint from the dropped terms. Inverse dynamics
// is linear in each link's (m, h = m c, I_o = I_C - m [c]^2), so the difference is the
// Newton-Euler wrench of the differences alone: dn = dI_o wd + w x dI_o w + dh x a,
// df = wd x dh + w x (w x dh) (m unchanged), summed over the links outboard of the joint and
// moved to its axis. With W = sum |qd|, Wd = sum |qdd| + W^2 (|w| <= W, |wd| <= Wd), L the
// summed link offsets (every origin-to-origin distance and axis offset is <= L) and
// |a| <= g + L (Wd + W^2):
//   |dtau_j| <= sum_i ||dI_o,i|| (Wd + W^2) + |dh_i| (g + L (Wd + W^2)) + 2 L |dh_i| (Wd + W^2),
// ||dI_o,i|| <= ||dI_C,i||_F + m_i (2 |c_i| |dc_i| + |dc_i|^2).
double drop_bound(const RobotModel& exact, const RobotModel& pruned, const State& s) {
  double W = 0, Wd = 0;
  for (int i = 0; i < 6; ++i) {
    W += std::abs(s.qd[i]);
    Wd += std::abs(s.qdd[i]);
  }
  Wd += W * W;
  double L = exact.flange_in_last_link().translation().norm();
  for (int i = 0; i < exact.dof(); ++i) {
    L += exact.link_parent_offsets()[static_cast<std::size_t>(i)].translation().norm();
    const auto A = exact.screw_axes_link().col(i);
    L += 2 * A.head<3>().cross(A.tail<3>()).norm();
  }
  const double rot = Wd + W * W;
  const double a_max = 9.80665 + L * rot;
  double B = 0;
  for (int i = 0; i < exact.dof(); ++i) {
    const LinkInertia& e = exact.inertias()[static_cast<std::size_t>(i)];
    const LinkInertia& p = pruned.inertias()[static_cast<std::size_t>(i)];
    const double dc = (e.p_LC - p.p_LC).norm();
    const double dh = e.mass * dc;
    const double dI = (e.I_C - p.I_C).norm() + e.mass * (2 * e.p_LC.norm() * dc + dc * dc);
    B += dI * rot + dh * a_max + 2 * L * dh * rot;
  }
  return B;
}

}  // namespace

TEST_CASE("Prune inertia: a bad threshold is refused naming the option and the value") {
  CHECK(codegen::parse_prune_eps("1e-6") == 1e-6);
  CHECK(codegen::parse_prune_eps("0.001") == 1e-3);
  for (const char* bad : {"0", "-1e-6", "0.01", "nan", "inf"}) {
    const std::string msg = "--prune-inertia '" + std::string(bad) +
                            "': the relative threshold must be a number in (0, 0.001]";
    CHECK_THROWS_WITH_AS(codegen::parse_prune_eps(bad), doctest::Contains(msg.c_str()),
                         std::invalid_argument);
  }
  for (const char* bad : {"", "abc", "1e-6x"}) {
    const std::string msg = "--prune-inertia '" + std::string(bad) + "': expected a number";
    CHECK_THROWS_WITH_AS(codegen::parse_prune_eps(bad), doctest::Contains(msg.c_str()),
                         std::invalid_argument);
  }
  RobotModel m = RobotModel::ar4(Ar4Variant::kMk3);
  CHECK_THROWS_AS(codegen::prune_inertia(m, 0.5), std::invalid_argument);
  // The generator program (what chessarm_generate_dynamics(... PRUNE_INERTIA 0.5) runs, at
  // configure time with --check after find_package) exits 2 with the message.
  const std::string cmd = std::string(CHESSARM_BINARY_DIR) +
                          "/bin/chessarm_codegen --check --robot ar4-mk3 --prune-inertia 0.5 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  REQUIRE(pipe != nullptr);
  std::string out;
  char buf[256];
  while (std::fgets(buf, sizeof buf, pipe) != nullptr) out += buf;
  const int status = pclose(pipe);
  CHECK(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 2);
  CHECK(out.find("chessarm_codegen: --prune-inertia '0.5': the relative threshold must be a "
                 "number in (0, 0.001]") != std::string::npos);
}

TEST_CASE("Prune inertia: the AR4 MK3 at 1e-6 loses only terms below 1e-6 of its link's scale") {
  const RobotModel exact = RobotModel::ar4(Ar4Variant::kMk3);
  std::vector<codegen::PrunedTerm> dropped;
  const RobotModel pruned = pruned_ar4(&dropped);
  REQUIRE(!dropped.empty());
  for (const auto& t : dropped) {
    INFO(codegen::describe(t));
    CHECK(t.value != 0.0);
    CHECK(std::abs(t.value) < kEps * t.scale);
  }
  // Every element either kept exactly or dropped and listed.
  int zeroed = 0;
  for (int i = 0; i < 6; ++i) {
    const LinkInertia& e = exact.inertias()[static_cast<std::size_t>(i)];
    const LinkInertia& p = pruned.inertias()[static_cast<std::size_t>(i)];
    CHECK(p.mass == e.mass);
    for (int r = 0; r < 3; ++r) {
      CHECK(p.I_C(r, r) == e.I_C(r, r));
      if (p.p_LC(r) != e.p_LC(r)) {
        CHECK(p.p_LC(r) == 0.0);
        ++zeroed;
      }
      for (int c = r + 1; c < 3; ++c) {
        if (p.I_C(r, c) != e.I_C(r, c)) {
          CHECK(p.I_C(r, c) == 0.0);
          CHECK(p.I_C(c, r) == 0.0);
          ++zeroed;
        }
      }
    }
  }
  CHECK(zeroed == static_cast<int>(dropped.size()));
  // The CAD's link 6 product of 6.3e-9 kg m^2 (2.6e-3 of its 2.4e-6 principal moment) stays.
  bool kept = false;
  for (int r = 0; r < 3; ++r)
    for (int c = r + 1; c < 3; ++c)
      kept = kept || std::abs(std::abs(pruned.inertias()[5].I_C(r, c)) - 6.3369e-09) < 1e-12;
  CHECK(kept);
  // Pruning again drops nothing.
  RobotModel again = pruned;
  CHECK(codegen::prune_inertia(again, kEps).empty());
}

TEST_CASE("Prune inertia: generated pruned AR4 == recursive on the pruned model, and within the "
          "dropped terms' bound of the exact model") {
  const RobotModel exact = RobotModel::ar4(Ar4Variant::kMk3);
  const RobotModel pruned = pruned_ar4();
  const Dynamics dyn_pruned(pruned);
  const std::vector<State> S = states(exact, 2000, 211);
  double worst_same = 0, worst_diff = 0, worst_ratio = 0, worst_bound = 0;
  std::vector<double> q, qd, qdd, tau_batch(S.size() * 6);
  for (const State& s : S) {
    q.insert(q.end(), s.q, s.q + 6);
    qd.insert(qd.end(), s.qd, s.qd + 6);
    qdd.insert(qdd.end(), s.qdd, s.qdd + 6);
  }
  P::inverse_dynamics_batch(static_cast<int>(S.size()), q.data(), qd.data(), qdd.data(),
                            tau_batch.data());
  for (std::size_t k = 0; k < S.size(); ++k) {
    const State& s = S[k];
    double ref[6], gen[6], ex[6], M_ref[36], M_gen[36];
    dyn_pruned.inverse_dynamics(s.q, s.qd, s.qdd, P::kGravity, nullptr, ref);
    P::inverse_dynamics(s.q, s.qd, s.qdd, gen);
    double scale = 1.0;
    for (double x : ref) scale = std::max(scale, std::abs(x));
    worst_same = std::max(worst_same, max_abs_diff(gen, ref, 6) / scale);
    worst_same = std::max(worst_same, max_abs_diff(&tau_batch[k * 6], ref, 6) / scale);
    dyn_pruned.mass_matrix(s.q, M_ref);
    P::mass_matrix(s.q, M_gen);
    worst_same = std::max(worst_same, max_abs_diff(M_gen, M_ref, 36));
    chessarm::arm::generated::ar4_mk3::inverse_dynamics(s.q, s.qd, s.qdd, ex);
    const double d = max_abs_diff(gen, ex, 6);
    const double bound = drop_bound(exact, pruned, s) + 1e-12 * scale;
    worst_diff = std::max(worst_diff, d);
    worst_bound = std::max(worst_bound, bound);
    worst_ratio = std::max(worst_ratio, d / bound);
  }
  MESSAGE("pruned vs exact AR4 over 2000 states: max |dtau| = " << worst_diff
          << " N m, largest bound " << worst_bound << " N m, worst |dtau| / bound "
          << worst_ratio);
  CHECK(worst_same < 1e-12);
  CHECK(worst_ratio <= 1.0);
  CHECK(worst_diff > 0.0);  // the pruned code is not the exact one
  CHECK(worst_bound < 1e-6);  // negligible against the AR4's N m torques
}
