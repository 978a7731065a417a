// Dynamics and FK of the AR4 MK3, side by side on the same seeded random states:
//   generated straight-line code (chessarm::arm::generated::ar4_mk3),
//   the recursive implementation (chessarm::arm::Dynamics, raw-pointer path),
//   KDL (ChainIdSolver_RNE, ChainDynParam, ChainFkSolverPos_recursive) on the same model;
// and in the same run the UR5e-like and Panda-like arms (arm_dynamics_arms.cpp) and the
// derivatives, forward dynamics, Jacobian and batch functions (arm_dynamics_more.cpp).
// Prints the KDL / generated and recursive / generated ratios after the table
// (docs/arm_dynamics.md has the measured figures).

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "chessarm/arm/dynamics.hpp"
#include "chessarm/arm/generated/ar4_mk3.hpp"
#include "chessarm/arm/generated/ar4_mk3_base.hpp"
#include "chessarm/arm/generated/ar4_mk3_libm.hpp"
#include "chessarm/arm/generated/ar4_mk3_pruned.hpp"
#include "chessarm/arm/kinematics.hpp"
#include "dynamics_kdl.hpp"

namespace {

using namespace chessarm::arm;
namespace G = chessarm::arm::generated::ar4_mk3;

constexpr int kPool = 1024;  // distinct states, cycled through (not one cached state)

struct State {
  double q[6], qd[6], qdd[6];
};

const std::vector<State>& states() {
  static const std::vector<State> pool = [] {
    std::mt19937_64 rng(2026);
    std::uniform_real_distribution<double> Uq(-std::numbers::pi, std::numbers::pi), Uv(-2, 2), Ua(-5, 5);
    std::vector<State> v(kPool);
    for (State& s : v) {
      for (int i = 0; i < 6; ++i) {
        s.q[i] = Uq(rng);
        s.qd[i] = Uv(rng);
        s.qdd[i] = Ua(rng);
      }
    }
    return v;
  }();
  return pool;
}

const RobotModel& model() {
  static const RobotModel m = RobotModel::ar4(Ar4Variant::kMk3);
  return m;
}
const Dynamics& dyn() {
  static const Dynamics d(model());
  return d;
}
const KDL::Chain& chain() {
  static const KDL::Chain c = testing::kdl_chain_from_model(model());
  return c;
}

void BM_Trig_6sincos(benchmark::State& st) {
  const auto& S = states();
  std::size_t k = 0;
  for (auto _ : st) {
    const State& s = S[k++ & (kPool - 1)];
    double acc = 0;
    for (const double qi : s.q) acc += std::sin(qi) + std::cos(qi);
    benchmark::DoNotOptimize(acc);
  }
}

// One generated inverse dynamics over the state pool; a template argument, so the call is
// direct as in the product. Registered below under its variant's name:
// BM_ID_Generated: the AR4 MK3 as the product builds it.
// BM_ID_Generated_pruned: generated with --prune-inertia 1e-6 (docs/arm_dynamics.md "Pruning
//   negligible inertial terms"): the CAD's products of inertia and COM coordinates below 1e-6
//   of their link's scale are exact zeros there.
// BM_ID_Generated_baseline: the same code without the x86-64-v3 clones (SSE2, no FMA) only.
// BM_ID_Generated_libm: the same code with std::sin / std::cos (gcc fuses each pair into one
//   sincos).
template <void (*InverseDynamics)(const double*, const double*, const double*, double*) noexcept>
void BM_ID_GeneratedVariant(benchmark::State& st) {
  const auto& S = states();
  std::size_t k = 0;
  double tau[6];
  for (auto _ : st) {
    const State& s = S[k++ & (kPool - 1)];
    InverseDynamics(s.q, s.qd, s.qdd, tau);
    benchmark::DoNotOptimize(tau);
    benchmark::ClobberMemory();
  }
}

void BM_ID_Recursive(benchmark::State& st) {
  const auto& S = states();
  const Dynamics& d = dyn();
  std::size_t k = 0;
  double tau[6];
  for (auto _ : st) {
    const State& s = S[k++ & (kPool - 1)];
    d.inverse_dynamics(s.q, s.qd, s.qdd, G::kGravity, nullptr, tau);
    benchmark::DoNotOptimize(tau);
    benchmark::ClobberMemory();
  }
}

void BM_ID_KDL(benchmark::State& st) {
  const auto& S = states();
  KDL::ChainIdSolver_RNE solver(chain(), KDL::Vector(G::kGravity[0], G::kGravity[1],
                                                     G::kGravity[2]));
  KDL::JntArray q(6), qd(6), qdd(6), tau(6);
  KDL::Wrenches f(chain().getNrOfSegments(), KDL::Wrench::Zero());
  std::size_t k = 0;
  for (auto _ : st) {
    const State& s = S[k++ & (kPool - 1)];
    for (int i = 0; i < 6; ++i) {
      q(i) = s.q[i];
      qd(i) = s.qd[i];
      qdd(i) = s.qdd[i];
    }
    solver.CartToJnt(q, qd, qdd, f, tau);
    benchmark::DoNotOptimize(tau.data.data());
    benchmark::ClobberMemory();
  }
}

void BM_Mass_Generated(benchmark::State& st) {
  const auto& S = states();
  std::size_t k = 0;
  double M[36];
  for (auto _ : st) {
    G::mass_matrix(S[k++ & (kPool - 1)].q, M);
    benchmark::DoNotOptimize(M);
    benchmark::ClobberMemory();
  }
}

void BM_Mass_Recursive(benchmark::State& st) {
  const auto& S = states();
  const Dynamics& d = dyn();
  std::size_t k = 0;
  double M[36];
  for (auto _ : st) {
    d.mass_matrix(S[k++ & (kPool - 1)].q, M);
    benchmark::DoNotOptimize(M);
    benchmark::ClobberMemory();
  }
}

void BM_Mass_KDL(benchmark::State& st) {
  const auto& S = states();
  KDL::ChainDynParam solver(chain(), KDL::Vector(0, 0, -kStandardGravity));
  KDL::JntArray q(6);
  KDL::JntSpaceInertiaMatrix M(6);
  std::size_t k = 0;
  for (auto _ : st) {
    const State& s = S[k++ & (kPool - 1)];
    for (int i = 0; i < 6; ++i) q(i) = s.q[i];
    solver.JntToMass(q, M);
    benchmark::DoNotOptimize(M.data.data());
    benchmark::ClobberMemory();
  }
}

void BM_FK_Generated(benchmark::State& st) {
  const auto& S = states();
  std::size_t k = 0;
  double X[16];
  for (auto _ : st) {
    G::fk(S[k++ & (kPool - 1)].q, X);
    benchmark::DoNotOptimize(X);
    benchmark::ClobberMemory();
  }
}

void BM_FK_Recursive(benchmark::State& st) {
  const auto& S = states();
  const Dynamics& d = dyn();
  std::size_t k = 0;
  double X[16];
  for (auto _ : st) {
    d.fk(S[k++ & (kPool - 1)].q, X);
    benchmark::DoNotOptimize(X);
    benchmark::ClobberMemory();
  }
}

// The kinematics module's FK (arm-kin's recursive local product on Eigen types).
void BM_FK_Kinematics(benchmark::State& st) {
  const auto& S = states();
  const RobotModel& m = model();
  Eigen::VectorXd q(6);
  std::size_t k = 0;
  for (auto _ : st) {
    const State& s = S[k++ & (kPool - 1)];
    for (int i = 0; i < 6; ++i) q(i) = s.q[i];
    Eigen::Isometry3d X = fk(m, q);
    benchmark::DoNotOptimize(X.matrix().data());
    benchmark::ClobberMemory();
  }
}

void BM_FK_KDL(benchmark::State& st) {
  const auto& S = states();
  KDL::ChainFkSolverPos_recursive solver(chain());
  KDL::JntArray q(6);
  KDL::Frame F;
  std::size_t k = 0;
  for (auto _ : st) {
    const State& s = S[k++ & (kPool - 1)];
    for (int i = 0; i < 6; ++i) q(i) = s.q[i];
    solver.JntToCart(q, F);
    benchmark::DoNotOptimize(&F);
    benchmark::ClobberMemory();
  }
}

BENCHMARK(BM_Trig_6sincos);
BENCHMARK(BM_ID_GeneratedVariant<G::inverse_dynamics>)->Name("BM_ID_Generated");
BENCHMARK(BM_ID_GeneratedVariant<chessarm::arm::generated::ar4_mk3_pruned::inverse_dynamics>)
    ->Name("BM_ID_Generated_pruned");
BENCHMARK(BM_ID_GeneratedVariant<chessarm::arm::generated::ar4_mk3_base::inverse_dynamics>)
    ->Name("BM_ID_Generated_baseline");
BENCHMARK(BM_ID_GeneratedVariant<chessarm::arm::generated::ar4_mk3_libm::inverse_dynamics>)
    ->Name("BM_ID_Generated_libm");
BENCHMARK(BM_ID_Recursive);
BENCHMARK(BM_ID_KDL);
BENCHMARK(BM_Mass_Generated);
BENCHMARK(BM_Mass_Recursive);
BENCHMARK(BM_Mass_KDL);
BENCHMARK(BM_FK_Generated);
BENCHMARK(BM_FK_Recursive);
BENCHMARK(BM_FK_Kinematics);
BENCHMARK(BM_FK_KDL);

// Console output plus the ratios of each peer to the generated code of the same quantity,
// from the same run (medians when --benchmark_repetitions > 1, else the single run).
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      const std::string name = r.benchmark_name();
      const bool aggregate = r.run_type == Run::RT_Aggregate;
      if (aggregate && r.aggregate_name != "median") continue;
      std::string base = name.substr(0, name.find('/'));
      base = base.substr(0, base.find("_median"));
      if (aggregate || times_.count(base) == 0) {
        times_[base] = r.GetAdjustedRealTime();
        cpu_[base] = r.GetAdjustedCPUTime();
      }
    }
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    const auto ratio = [&](const char* a, const char* b) {
      if (times_.count(a) && times_.count(b) && times_[b] > 0 && cpu_[b] > 0) {
        std::printf("  %-24s / %-24s = %6.2fx real, %6.2fx CPU\n", a, b, times_[a] / times_[b],
                    cpu_[a] / cpu_[b]);
      }
    };
    std::printf("\nRatios (same run; real time and CPU time):\n");
    ratio("BM_ID_KDL", "BM_ID_Generated");
    ratio("BM_ID_KDL", "BM_ID_Generated_baseline");
    ratio("BM_ID_Generated", "BM_ID_Generated_pruned");
    ratio("BM_ID_Generated_baseline", "BM_ID_Generated");
    ratio("BM_ID_Generated_libm", "BM_ID_Generated");
    ratio("BM_ID_KDL", "BM_ID_Generated_libm");
    ratio("BM_ID_Recursive", "BM_ID_Generated");
    ratio("BM_ID_KDL", "BM_ID_Recursive");
    ratio("BM_Mass_KDL", "BM_Mass_Generated");
    ratio("BM_Mass_Recursive", "BM_Mass_Generated");
    ratio("BM_FK_KDL", "BM_FK_Generated");
    ratio("BM_FK_Recursive", "BM_FK_Generated");
    ratio("BM_FK_Kinematics", "BM_FK_Generated");
    ratio("BM_ID_Generated_payload", "BM_ID_Generated");
    for (const char* arm : {"ar4", "ur5e", "panda"}) {
      const std::string a = arm;
      ratio(("BM_Deriv_CentralDiff_" + a).c_str(), ("BM_Deriv_Generated_" + a).c_str());
      ratio(("BM_FwdDyn_Recursive_" + a).c_str(), ("BM_FwdDyn_Generated_" + a).c_str());
      ratio(("BM_FwdDyn_KDL_" + a).c_str(), ("BM_FwdDyn_Generated_" + a).c_str());
      ratio(("BM_Jac_KDL_" + a).c_str(), ("BM_Jac_Generated_" + a).c_str());
    }
    for (const char* arm : {"ur5e", "panda"}) {
      const std::string a = arm;
      ratio(("BM_ID_KDL_" + a).c_str(), ("BM_ID_Generated_" + a).c_str());
      ratio(("BM_ID_Recursive_" + a).c_str(), ("BM_ID_Generated_" + a).c_str());
      ratio(("BM_Mass_KDL_" + a).c_str(), ("BM_Mass_Generated_" + a).c_str());
      ratio(("BM_Mass_Recursive_" + a).c_str(), ("BM_Mass_Generated_" + a).c_str());
    }
    std::fflush(stdout);
  }

 private:
  std::map<std::string, double> times_, cpu_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
