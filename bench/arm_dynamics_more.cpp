// Derivatives, forward dynamics, Jacobian and batch inverse dynamics of the generated code, in
// the same run as bench/arm_dynamics.cpp, for the AR4 MK3 and the UR5e-like and Panda-like
// URDFs of assets/robots/, on 1024 seeded random states per arm:
//   BM_Deriv_*    generated inverse_dynamics_derivatives vs central differences of the generated
//                 inverse_dynamics (4 kDof calls: what a caller without derivatives does);
//   BM_FwdDyn_*   generated forward_dynamics vs Dynamics::forward_dynamics (LDLT) vs KDL's
//                 ChainFdSolver_RNE;
//   BM_Jac_*      generated jacobian vs KDL's ChainJntToJacSolver;
//   BM_Batch_*/N  generated inverse_dynamics_batch over N consecutive states (eight AVX-512
//                 lanes on this CPU) vs a loop of inverse_dynamics over the same states, its
//                 four-lane kernel alone (AVX2, x86-64-v3 clone) and the baseline-only build
//                 (four lanes as SSE2 pairs); the same two kernels of the AR4 generated with
//                 --prune-inertia 1e-6 (`_ar4_pruned`); the per_state counter is CPU time per
//                 state.

#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <cstddef>
#include <kdl/chainfdsolver_recursive_newton_euler.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <string>
#include <vector>

#include "chessarm/arm/dynamics.hpp"
#include "chessarm/arm/generated/ar4_mk3.hpp"
#include "chessarm/arm/generated/ar4_mk3_base.hpp"
#include "chessarm/arm/generated/ar4_mk3_pruned.hpp"
#include "chessarm/arm/generated/bench_panda.hpp"
#include "chessarm/arm/generated/bench_ur5e.hpp"
#include "chessarm/arm/robot_model.hpp"
#include "dynamics_arms.hpp"
#include "dynamics_kdl.hpp"

// The four-lane kernel behind inverse_dynamics_batch (generated, not in the header): on a CPU
// with AVX-512 the batch call takes the eight-lane kernel, so this measures the AVX2 lanes (its
// x86-64-v3 clone) on the same CPU.
namespace chessarm::arm::generated::ar4_mk3 {
std::size_t batch_lanes4(std::size_t count, const double* q, const double* qd, const double* qdd,
                         double* tau) noexcept;
}  // namespace chessarm::arm::generated::ar4_mk3
namespace chessarm::arm::generated::ar4_mk3_pruned {
std::size_t batch_lanes4(std::size_t count, const double* q, const double* qd, const double* qdd,
                         double* tau) noexcept;
}  // namespace chessarm::arm::generated::ar4_mk3_pruned

namespace {

using namespace chessarm::arm;
namespace bench = chessarm::bench;

using bench::kPool;

using IdFn = void (*)(const double*, const double*, const double*, double*) noexcept;
using BatchFn = void (*)(int, const double*, const double*, const double*, double*) noexcept;

struct Arm {
  std::string name;
  int dof;
  IdFn id;
  void (*deriv)(const double*, const double*, const double*, double*, double*) noexcept;
  void (*fwd)(const double*, const double*, const double*, double*) noexcept;
  void (*jac)(const double*, double*) noexcept;
  BatchFn batch;
  KDL::Chain chain;
  Dynamics recursive;
  std::vector<double> q, qd, qdd;  // kPool * dof each
};

Arm make(const std::string& name, int dof, IdFn id, decltype(Arm::deriv) deriv,
         decltype(Arm::fwd) fwd, decltype(Arm::jac) jac, BatchFn batch) {
  RobotModel model = RobotModel::ar4(Ar4Variant::kMk3);
  KDL::Chain chain;
  if (name == "ar4") {
    chain = testing::kdl_chain_from_model(model);
  } else {
    model = bench::urdf_model(name);
    chain = testing::kdl_chain_from_urdf(bench::urdf_path(name), "base", "flange");
  }
  bench::StatePool s = bench::random_states(dof);
  return Arm{name,
             dof,
             id,
             deriv,
             fwd,
             jac,
             batch,
             chain,
             Dynamics(model),
             std::move(s.q),
             std::move(s.qd),
             std::move(s.qdd)};
}

#define CHESSARM_BENCH_ARM(NAME, NS)                                           \
  make(NAME, NS::kDof, NS::inverse_dynamics, NS::inverse_dynamics_derivatives, \
       NS::forward_dynamics, NS::jacobian, NS::inverse_dynamics_batch)

const std::vector<Arm>& arms() {
  static const std::vector<Arm> v = {
      CHESSARM_BENCH_ARM("ar4", chessarm::arm::generated::ar4_mk3),
      CHESSARM_BENCH_ARM("ur5e", chessarm::arm::generated::bench_ur5e),
      CHESSARM_BENCH_ARM("panda", chessarm::arm::generated::bench_panda)};
  return v;
}

void deriv_generated(benchmark::State& st, const Arm& a) {
  std::size_t k = 0;
  double dq[144], dqd[144];
  for (auto _ : st) {
    const std::size_t o = bench::next_state(k, a.dof);
    a.deriv(&a.q[o], &a.qd[o], &a.qdd[o], dq, dqd);
    benchmark::DoNotOptimize(dq);
    benchmark::DoNotOptimize(dqd);
    benchmark::ClobberMemory();
  }
}

void deriv_central_differences(benchmark::State& st, const Arm& a) {
  std::size_t k = 0;
  const auto n = static_cast<std::size_t>(a.dof);
  double dq[144], dqd[144], x[12], tp[12], tm[12];
  const double h = 1e-6;
  for (auto _ : st) {
    const std::size_t o = bench::next_state(k, a.dof);
    for (int which = 0; which < 2; ++which) {
      const double* base = which == 0 ? &a.q[o] : &a.qd[o];
      double* out = which == 0 ? dq : dqd;
      for (std::size_t j = 0; j < n; ++j) {
        for (std::size_t i = 0; i < n; ++i) x[i] = base[i];
        x[j] = base[j] + h;
        a.id(which == 0 ? x : &a.q[o], which == 0 ? &a.qd[o] : x, &a.qdd[o], tp);
        x[j] = base[j] - h;
        a.id(which == 0 ? x : &a.q[o], which == 0 ? &a.qd[o] : x, &a.qdd[o], tm);
        for (std::size_t i = 0; i < n; ++i) out[j * n + i] = (tp[i] - tm[i]) / (2 * h);
      }
    }
    benchmark::DoNotOptimize(dq);
    benchmark::DoNotOptimize(dqd);
    benchmark::ClobberMemory();
  }
}

void fwd_generated(benchmark::State& st, const Arm& a) {
  std::size_t k = 0;
  double qdd[12];
  for (auto _ : st) {
    const std::size_t o = bench::next_state(k, a.dof);
    a.fwd(&a.q[o], &a.qd[o], &a.qdd[o], qdd);  // the qdd pool serves as torques
    benchmark::DoNotOptimize(qdd);
    benchmark::ClobberMemory();
  }
}

void fwd_recursive(benchmark::State& st, const Arm& a) {
  std::size_t k = 0;
  const int n = a.dof;
  Eigen::VectorXd q(n), qd(n), tau(n);
  for (auto _ : st) {
    const std::size_t o = bench::next_state(k, a.dof);
    q = Eigen::Map<const Eigen::VectorXd>(&a.q[o], n);
    qd = Eigen::Map<const Eigen::VectorXd>(&a.qd[o], n);
    tau = Eigen::Map<const Eigen::VectorXd>(&a.qdd[o], n);
    Eigen::VectorXd qdd = a.recursive.forward_dynamics(q, qd, tau);
    benchmark::DoNotOptimize(qdd.data());
    benchmark::ClobberMemory();
  }
}

void fwd_kdl(benchmark::State& st, const Arm& a) {
  bench::time_kdl_rne<KDL::ChainFdSolver_RNE>(st, a);
}

void jac_generated(benchmark::State& st, const Arm& a) {
  std::size_t k = 0;
  double J[72];
  for (auto _ : st) {
    a.jac(&a.q[bench::next_state(k, a.dof)], J);
    benchmark::DoNotOptimize(J);
    benchmark::ClobberMemory();
  }
}

void jac_kdl(benchmark::State& st, const Arm& a) {
  KDL::ChainJntToJacSolver solver(a.chain);
  const auto n = static_cast<unsigned>(a.dof);
  KDL::JntArray q(n);
  KDL::Jacobian J(n);
  std::size_t k = 0;
  for (auto _ : st) {
    const std::size_t o = bench::next_state(k, a.dof);
    bench::copy_to_kdl(&a.q[o], q);
    solver.JntToJac(q, J);
    benchmark::DoNotOptimize(J.data.data());
    benchmark::ClobberMemory();
  }
}

// N consecutive states of the pool per call, starting at a moving offset.
template <class Call>
void batch_run(benchmark::State& st, const Arm& a, Call call) {
  const int count = static_cast<int>(st.range(0));
  std::vector<double> tau(static_cast<std::size_t>(count * a.dof));
  std::size_t start = 0;
  for (auto _ : st) {
    const std::size_t o = start * static_cast<std::size_t>(a.dof);
    call(count, &a.q[o], &a.qd[o], &a.qdd[o], tau.data());
    benchmark::DoNotOptimize(tau.data());
    benchmark::ClobberMemory();
    start = (start + static_cast<std::size_t>(count)) % static_cast<std::size_t>(kPool - count + 1);
  }
  st.counters["per_state"] =
      benchmark::Counter(static_cast<double>(count), benchmark::Counter::kIsIterationInvariantRate |
                                                         benchmark::Counter::kInvert);
}

void batch_generated(benchmark::State& st, const Arm& a) { batch_run(st, a, a.batch); }

void batch_loop(benchmark::State& st, const Arm& a) {
  const auto n = static_cast<std::size_t>(a.dof);
  batch_run(st, a,
            [&](int count, const double* q, const double* qd, const double* qdd, double* tau) {
              for (std::size_t s = 0; s < static_cast<std::size_t>(count); ++s) {
                a.id(q + s * n, qd + s * n, qdd + s * n, tau + s * n);
              }
            });
}

void batch_avx2(benchmark::State& st, const Arm& a) {
  batch_run(st, a,
            [](int count, const double* q, const double* qd, const double* qdd, double* tau) {
              chessarm::arm::generated::ar4_mk3::batch_lanes4(static_cast<std::size_t>(count), q,
                                                              qd, qdd, tau);
            });
}

void batch_pruned(benchmark::State& st, const Arm& a) {
  batch_run(st, a, chessarm::arm::generated::ar4_mk3_pruned::inverse_dynamics_batch);
}

void batch_avx2_pruned(benchmark::State& st, const Arm& a) {
  batch_run(st, a,
            [](int count, const double* q, const double* qd, const double* qdd, double* tau) {
              chessarm::arm::generated::ar4_mk3_pruned::batch_lanes4(
                  static_cast<std::size_t>(count), q, qd, qdd, tau);
            });
}

void batch_baseline(benchmark::State& st, const Arm& a) {
  batch_run(st, a, chessarm::arm::generated::ar4_mk3_base::inverse_dynamics_batch);
}

[[maybe_unused]] const bool registered = [] {
  for (const Arm& a : arms()) {
    const std::string s = "_" + a.name;
    benchmark::RegisterBenchmark(("BM_Deriv_Generated" + s).c_str(), deriv_generated, a);
    benchmark::RegisterBenchmark(("BM_Deriv_CentralDiff" + s).c_str(), deriv_central_differences,
                                 a);
    benchmark::RegisterBenchmark(("BM_FwdDyn_Generated" + s).c_str(), fwd_generated, a);
    benchmark::RegisterBenchmark(("BM_FwdDyn_Recursive" + s).c_str(), fwd_recursive, a);
    benchmark::RegisterBenchmark(("BM_FwdDyn_KDL" + s).c_str(), fwd_kdl, a);
    benchmark::RegisterBenchmark(("BM_Jac_Generated" + s).c_str(), jac_generated, a);
    benchmark::RegisterBenchmark(("BM_Jac_KDL" + s).c_str(), jac_kdl, a);
    benchmark::RegisterBenchmark(("BM_Batch_Generated" + s).c_str(), batch_generated, a)
        ->Arg(4)
        ->Arg(64)
        ->Arg(1024);
    benchmark::RegisterBenchmark(("BM_Batch_Loop" + s).c_str(), batch_loop, a)
        ->Arg(4)
        ->Arg(64)
        ->Arg(1024);
    if (a.name == "ar4") {
      benchmark::RegisterBenchmark("BM_Batch_AVX2_ar4", batch_avx2, a)->Arg(4)->Arg(64)->Arg(1024);
      benchmark::RegisterBenchmark("BM_Batch_Generated_ar4_pruned", batch_pruned, a)
          ->Arg(4)
          ->Arg(64)
          ->Arg(1024);
      benchmark::RegisterBenchmark("BM_Batch_AVX2_ar4_pruned", batch_avx2_pruned, a)
          ->Arg(4)
          ->Arg(64)
          ->Arg(1024);
      benchmark::RegisterBenchmark("BM_Batch_Baseline_ar4", batch_baseline, a)
          ->Arg(4)
          ->Arg(64)
          ->Arg(1024);
    }
  }
  return true;
}();

}  // namespace
