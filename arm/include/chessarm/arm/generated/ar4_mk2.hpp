#pragma once
/// Generated straight-line dynamics and kinematics of the AR4 MK2 (RobotModel::ar4(kMk2),
/// Annin's joint convention), link with `chessarm::arm_generated`.
/// MK1 and MK2 share one geometry (d6 = 36.25 mm, shared/research/ar4.md) and inertia model,
/// so ar4_mk1 and ar4_mk2 compute the same values; both exist so callers can name their variant.
///
/// The definitions are written at build time by `chessarm_codegen` (arm/codegen/), which traces
/// the recursive Newton–Euler, composite-rigid-body and link-frame recursions of the `arm`
/// module symbolically with the robot's constants folded in (docs/arm_dynamics.md). They agree
/// with `chessarm::arm::Dynamics` for the same model to ~1e-15 relative.
///
/// Frames and units: R robot base (x forward, z up), E flange (J6 face). Joint arrays have
/// kDof = 6 entries in Annin's convention: q [rad], qd [rad/s], qdd [rad/s^2], tau [N m].
/// Plain double arrays (no Eigen), no allocation, no exceptions, reentrant. Built with GCC on
/// x86-64, each function exists as a baseline and an x86-64-v3 (AVX2 + FMA) variant, and the
/// dynamic loader picks the one the CPU runs (an ifunc); results agree to rounding.
///
/// Example:
///   double tau[6];
///   chessarm::arm::generated::ar4_mk2::inverse_dynamics(q, qd, qdd, tau);

namespace chessarm::arm::generated::ar4_mk2 {

/// Number of joints.
inline constexpr int kDof = 6;
/// Gravity compiled into inverse_dynamics and gravity_torques, in R [m/s^2] (standard gravity).
inline constexpr double kGravity[3] = {0.0, 0.0, (-9.8066499999999994)};

/// Inverse dynamics tau = M(q) qdd + c(q, qd) + g(q) with gravity kGravity [N m].
void inverse_dynamics(const double* q, const double* qd, const double* qdd,
                      double* tau) noexcept;

/// Inverse dynamics with a tip wrench: tau = M qdd + c + g + J_b^T wrench_E [N m].
/// wrench_E = (moment [N m], force [N]) the flange exerts on the environment, expressed in the
/// flange frame E about its origin (6 entries).
void inverse_dynamics_wrench(const double* q, const double* qd, const double* qdd,
                             const double* wrench_E, double* tau) noexcept;

/// Gravity torques g(q) with gravity kGravity [N m].
void gravity_torques(const double* q, double* tau) noexcept;

/// Coriolis and centrifugal torques c(q, qd) = C(q, qd) qd [N m].
void coriolis(const double* q, const double* qd, double* c) noexcept;

/// Joint-space mass matrix M(q), 6 x 6, column-major (symmetric) [kg m^2].
void mass_matrix(const double* q, double* M) noexcept;

/// Flange pose X_RE(q) (frame E in R) as a 4x4 homogeneous matrix, column-major
/// (Eigen::Map<Eigen::Matrix4d> compatible) [m].
void fk(const double* q, double* X_RE) noexcept;

}  // namespace chessarm::arm::generated::ar4_mk2
