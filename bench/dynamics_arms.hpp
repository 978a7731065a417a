#pragma once
// What the dynamics benchmarks of several arms share (arm_dynamics_arms.cpp,
// arm_dynamics_more.cpp): the seeded pool of random states each arm is measured on, the arm's
// model from its URDF in assets/robots/, a state copied into KDL's joint arrays, and KDL's
// recursive Newton-Euler solvers timed on the pool.

#include <benchmark/benchmark.h>

#include <cstddef>
#include <kdl/chain.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "chessarm/arm/dynamics.hpp"
#include "chessarm/arm/robot_model.hpp"

namespace chessarm::bench {

/// Distinct states per arm, cycled through (not one cached state); a power of two.
inline constexpr int kPool = 1024;

/// kPool states of a dof-joint arm, state-major: joint j of state s at [s * dof + j].
struct StatePool {
  std::vector<double> q, qd, qdd;  // rad, rad/s, rad/s^2
};

/// Seeded random states: q in [-pi, pi], qd in [-2, 2], qdd in [-5, 5] (std::mt19937_64 seed
/// 2026, drawn q, qd, qdd in turn for each joint of each state).
inline StatePool random_states(int dof) {
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> Uq(-std::numbers::pi, std::numbers::pi), Uv(-2, 2),
      Ua(-5, 5);
  StatePool s;
  for (int k = 0; k < kPool * dof; ++k) {
    s.q.push_back(Uq(rng));
    s.qd.push_back(Uv(rng));
    s.qdd.push_back(Ua(rng));
  }
  return s;
}

/// The offset in a StatePool of the k-th state (cycled through the pool); advances k.
inline std::size_t next_state(std::size_t& k, int dof) {
  return (k++ & (kPool - 1)) * static_cast<std::size_t>(dof);
}

/// assets/robots/<name>_dh.urdf (the UR5e-like "ur5e", the Panda-like "panda").
inline std::string urdf_path(const std::string& name) {
  return std::string(CHESSARM_SOURCE_DIR) + "/assets/robots/" + name + "_dh.urdf";
}

/// The RobotModel of urdf_path(name), tip link "flange".
inline arm::RobotModel urdf_model(const std::string& name) {
  arm::UrdfOptions uo;
  uo.tip_link = "flange";
  return arm::RobotModel::from_urdf(urdf_path(name), uo);
}

/// x[0 .. out.rows()) into out.
inline void copy_to_kdl(const double* x, KDL::JntArray& out) {
  for (unsigned i = 0; i < out.rows(); ++i) out(i) = x[i];
}

/// KDL's recursive Newton-Euler `Solver` on the arm's pool: ChainIdSolver_RNE takes (q, qd, qdd)
/// to tau, ChainFdSolver_RNE (q, qd, tau) to qdd, the pool's qdd array standing in for tau.
/// `Arm`: the benchmark's arm (chain, dof, q, qd, qdd).
template <class Solver, class Arm>
void time_kdl_rne(benchmark::State& st, const Arm& a) {
  Solver solver(a.chain, KDL::Vector(0, 0, -arm::kStandardGravity));
  const auto n = static_cast<unsigned>(a.dof);
  KDL::JntArray q(n), qd(n), in(n), out(n);
  KDL::Wrenches f(a.chain.getNrOfSegments(), KDL::Wrench::Zero());
  std::size_t k = 0;
  for (auto _ : st) {
    const std::size_t o = next_state(k, a.dof);
    copy_to_kdl(&a.q[o], q);
    copy_to_kdl(&a.qd[o], qd);
    copy_to_kdl(&a.qdd[o], in);
    solver.CartToJnt(q, qd, in, f, out);
    benchmark::DoNotOptimize(out.data.data());
    benchmark::ClobberMemory();
  }
}

}  // namespace chessarm::bench
