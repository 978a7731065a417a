// AR4 kinematics timings, side by side with KDL on the same chain and the same random inputs:
//   FK          chessarm fk (recursive local PoE) / fk_space / fk_dh  vs  KDL ChainFkSolverPos_recursive
//   IK          chessarm ik_analytic (all 8 OPW branches), ik_lm, ik_bfgs  vs  KDL ChainIkSolverPos_LMA
// The numeric solvers also report success rate and median / p90 time per solve as counters
// (success = converged, FK(q) within 1e-9 of the target and q within the joint limits for
// chessarm; rc >= 0 and FK(q) within 1e-4 for KDL, which ignores limits).
// Run: build-<you>/bin/bench_arm_kinematics   (docs/arm_kinematics.md has figures and ratios)
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <random>
#include <vector>

#include "chessarm/arm/kinematics.hpp"

namespace {

using namespace chessarm::arm;

constexpr int kInputs = 1000;

const RobotModel& model() {
  static const RobotModel m = RobotModel::ar4(Ar4Variant::kMk3);
  return m;
}

KDL::Frame to_kdl(const Eigen::Isometry3d& X) {
  const Eigen::Matrix3d& R = X.linear();
  return {KDL::Rotation(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2)),
          KDL::Vector(X.translation().x(), X.translation().y(), X.translation().z())};
}

// The same chain in KDL: a fixed segment to link frame 1, then per joint "rotate about z of the
// link frame, then the constant offset to the next link frame" (the AR4's link frames are its
// modified-DH frames, so every joint axis is z through the link origin), ending at the tool G.
KDL::Chain kdl_chain() {
  const RobotModel& m = model();
  KDL::Chain c;
  const auto& T = m.link_parent_offsets();
  c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), to_kdl(T[0])));
  for (int i = 0; i < m.dof(); ++i) {
    const Eigen::Isometry3d next = i + 1 < m.dof() ? T[static_cast<size_t>(i) + 1] : m.flange_in_last_link() * m.X_EG();
    c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ), to_kdl(next)));
  }
  return c;
}

struct Inputs {
  std::vector<Eigen::VectorXd> q;
  std::vector<Eigen::Isometry3d> X_RG;
};

const Inputs& inputs() {
  static const Inputs in = [] {
    Inputs r;
    std::mt19937_64 rng(2024);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const JointLimits& L = model().limits();
    for (int k = 0; k < kInputs; ++k) {
      Eigen::VectorXd q(6);
      for (int i = 0; i < 6; ++i) q[i] = L.lower[i] + (L.upper[i] - L.lower[i]) * u(rng);
      r.q.push_back(q);
      r.X_RG.push_back(fk_tool(model(), q));
    }
    return r;
  }();
  return in;
}

double pose_distance(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return std::max((a.translation() - b.translation()).norm(), (a.linear() - b.linear()).norm() / std::sqrt(2.0));
}

bool within(const Eigen::VectorXd& q) {
  const JointLimits& L = model().limits();
  return ((q.array() >= L.lower.array() - 1e-12) && (q.array() <= L.upper.array() + 1e-12)).all();
}

void report(benchmark::State& state, std::vector<double>& us, int ok, int total) {
  std::sort(us.begin(), us.end());
  state.counters["success_pct"] = 100.0 * ok / std::max(total, 1);
  state.counters["median_us"] = us.empty() ? 0.0 : us[us.size() / 2];
  state.counters["p90_us"] = us.empty() ? 0.0 : us[us.size() * 9 / 10];
}

// ---- FK -------------------------------------------------------------------------------------

void BM_Fk_Tool(benchmark::State& state) {
  const auto& in = inputs();
  size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(fk_tool(model(), in.q[k]));
    k = (k + 1) % in.q.size();
  }
}
BENCHMARK(BM_Fk_Tool);

void BM_Fk_SpacePoE(benchmark::State& state) {
  const auto& in = inputs();
  size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(fk_space(model(), in.q[k]));
    k = (k + 1) % in.q.size();
  }
}
BENCHMARK(BM_Fk_SpacePoE);

void BM_Fk_Dh(benchmark::State& state) {
  const auto& in = inputs();
  size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(fk_dh(model(), in.q[k]));
    k = (k + 1) % in.q.size();
  }
}
BENCHMARK(BM_Fk_Dh);

void BM_Fk_Kdl(benchmark::State& state) {
  const auto& in = inputs();
  const KDL::Chain chain = kdl_chain();
  KDL::ChainFkSolverPos_recursive fk(chain);
  std::vector<KDL::JntArray> qs;
  for (const auto& q : in.q) {
    KDL::JntArray j(6);
    j.data = q;
    qs.push_back(j);
  }
  // The same poses as ours (checked once, outside the timed loop).
  KDL::Frame f;
  fk.JntToCart(qs[0], f);
  if ((Eigen::Vector3d(f.p.x(), f.p.y(), f.p.z()) - in.X_RG[0].translation()).norm() > 1e-12) {
    state.SkipWithError("KDL chain differs from the model");
    return;
  }
  size_t k = 0;
  for (auto _ : state) {
    fk.JntToCart(qs[k], f);
    benchmark::DoNotOptimize(f);
    k = (k + 1) % qs.size();
  }
}
BENCHMARK(BM_Fk_Kdl);

// ---- IK -------------------------------------------------------------------------------------

void BM_Ik_Analytic_AllBranches(benchmark::State& state) {
  const auto& in = inputs();
  IkAnalyticOptions o;
  o.target = state.range(0) == 0 ? IkTarget::kFlange : IkTarget::kTool;
  std::vector<Eigen::Isometry3d> targets = in.X_RG;
  if (o.target == IkTarget::kFlange)
    for (auto& X : targets) X = X * model().X_EG().inverse();
  size_t k = 0;
  for (auto _ : state) {
    auto r = ik_analytic(model(), targets[k], o);
    benchmark::DoNotOptimize(r);
    k = (k + 1) % targets.size();
  }
  state.SetLabel(o.target == IkTarget::kFlange ? "flange target" : "tool target");
}
BENCHMARK(BM_Ik_Analytic_AllBranches)->Arg(0)->Arg(1);

void BM_Ik_Nearest(benchmark::State& state) {
  const auto& in = inputs();
  const Eigen::VectorXd seed = Eigen::VectorXd::Zero(6);
  size_t k = 0;
  for (auto _ : state) {
    auto r = ik_nearest(model(), in.X_RG[k], seed);
    benchmark::DoNotOptimize(r);
    k = (k + 1) % in.X_RG.size();
  }
}
BENCHMARK(BM_Ik_Nearest);

template <bool kBfgs>
void BM_Ik_Numeric(benchmark::State& state) {
  const auto& in = inputs();
  const Eigen::VectorXd seed = (model().limits().lower + model().limits().upper) / 2;
  std::vector<double> us;
  int ok = 0, total = 0;
  size_t k = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    auto r = kBfgs ? ik_bfgs(model(), in.X_RG[k], seed) : ik_lm(model(), in.X_RG[k], seed);
    const auto t1 = std::chrono::steady_clock::now();
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    ++total;
    if (r && pose_distance(fk_tool(model(), r->q), in.X_RG[k]) < 1e-9 && within(r->q)) ++ok;
    k = (k + 1) % in.X_RG.size();
  }
  report(state, us, ok, total);
}
BENCHMARK(BM_Ik_Numeric<false>)->Name("BM_Ik_LM");
BENCHMARK(BM_Ik_Numeric<true>)->Name("BM_Ik_BFGS");

void BM_Ik_Kdl_LMA(benchmark::State& state) {
  const auto& in = inputs();
  const KDL::Chain chain = kdl_chain();
  // research/dynamics_perf.md §2: L = identity, eps 1e-5, 500 iterations.
  Eigen::Matrix<double, 6, 1> L = Eigen::Matrix<double, 6, 1>::Ones();
  KDL::ChainIkSolverPos_LMA ik(chain, L, 1e-5, 500);
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::JntArray seed(6), out(6);
  seed.data = (model().limits().lower + model().limits().upper) / 2;
  std::vector<KDL::Frame> targets;
  for (const auto& X : in.X_RG) targets.push_back(to_kdl(X));
  std::vector<double> us;
  int ok = 0, total = 0;
  size_t k = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const int rc = ik.CartToJnt(seed, targets[k], out);
    const auto t1 = std::chrono::steady_clock::now();
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    ++total;
    KDL::Frame f;
    fk.JntToCart(out, f);
    const double dp = (f.p - targets[k].p).Norm();
    const double dr = KDL::diff(f.M, targets[k].M).Norm();
    if (rc >= 0 && dp < 1e-4 && dr < 1e-4) ++ok;
    k = (k + 1) % targets.size();
  }
  report(state, us, ok, total);
}
BENCHMARK(BM_Ik_Kdl_LMA);

}  // namespace

BENCHMARK_MAIN();
