#pragma once
/// Inverse kinematics: analytic (OPW, all 8 branches) for the AR4's arm class, and damped
/// Levenberg–Marquardt and BFGS for any chain. Included by kinematics.hpp.
///
/// Targets are poses of the flange X_RE or of the tool X_RG in the robot base R [m]; joint
/// vectors are in the model's convention, radians / metres.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "chessarm/arm/robot_model.hpp"
#include "chessarm/common/expected.hpp"

namespace chessarm::arm {

enum class IkErrorCode {
  kBadInput,       ///< wrong size, non-finite values, not a rigid transform
  kNotSupported,   ///< analytic IK requested for a model without OPW structure
  kOutOfReach,     ///< the wrist centre / pose cannot be reached by any branch
  kWristSingular,  ///< J5 at 0 (J4 and J6 aligned); rejected because options say so
  kJointLimits,    ///< solutions exist, but none within the joint limits
  kNoConvergence,  ///< a numeric solver did not reach the tolerance within its budget
};
using IkError = Error<IkErrorCode>;

/// Which target frame the pose names.
enum class IkTarget { kTool, kFlange };

/// Labels of an OPW branch (Brandstötter et al. 2014). Shoulder front: J1 turns the arm toward
/// the wrist centre (back: 180 deg away, reaching over). Elbow up: the upper arm is turned from
/// the shoulder-wrist line away from the reach direction, so the elbow lies above that line
/// whenever the wrist centre is on the reaching side of J2 (elbow down: below). Wrist flipped:
/// OPW theta5 < 0 (for the AR4 in Annin's convention: q5 < 0).
struct IkBranchLabel {
  bool shoulder_back = false;
  bool elbow_down = false;
  bool wrist_flipped = false;
  /// "front/up/noflip" style text for people.
  std::string text() const;
  /// 0..7: shoulder_back*4 + elbow_down*2 + wrist_flipped.
  int index() const { return (shoulder_back ? 4 : 0) + (elbow_down ? 2 : 0) + (wrist_flipped ? 1 : 0); }
};

/// One analytic branch. q is in the model's convention, wrapped to (-pi, pi].
struct IkBranch {
  Eigen::Matrix<double, 6, 1> q = Eigen::Matrix<double, 6, 1>::Zero();
  IkBranchLabel label;
  bool reachable = false;       ///< false: this branch has no real solution (q undefined)
  bool wrist_singular = false;  ///< |sin(theta5)| below the tolerance (q4 chosen = seed's)
  bool within_limits = false;   ///< some 2*pi copy of q lies within the model's limits
};

/// All 8 branches, fixed size, no allocation.
struct IkBranches {
  std::array<IkBranch, 8> branch;
  int reachable_count() const;
};

struct IkAnalyticOptions {
  IkTarget target = IkTarget::kTool;
  /// |sin(theta5)| below this marks the branch wrist-singular [-].
  double wrist_singular_tol = 1e-6;
  /// If set, q4 of a wrist-singular branch is taken from here (else 0), and q6 absorbs the rest.
  const Eigen::Matrix<double, 6, 1>* q_seed = nullptr;
};

/// Every OPW branch for the target pose. Fills `within_limits` using the model's limits.
/// @returns kNotSupported if !model.opw(), kBadInput for a non-rigid/non-finite pose.
Expected<IkBranches, IkError> ik_analytic(const RobotModel& model, const Eigen::Isometry3d& X_target,
                                         const IkAnalyticOptions& options = {});

/// Every distinct solution within the limits, including the 2*pi copies of each branch (e.g. the
/// MK3's J4/J6 span 360 deg, so q4 and q4 - 2 pi may both be valid). Each entry keeps its branch
/// label. Empty when none.
std::vector<std::pair<Eigen::VectorXd, IkBranchLabel>> ik_all_within_limits(
    const RobotModel& model, const Eigen::Isometry3d& X_target,
    const IkAnalyticOptions& options = {});

struct IkNearestOptions {
  IkTarget target = IkTarget::kTool;
  double wrist_singular_tol = 1e-6;
  /// false: fail with kWristSingular when every in-limit solution is wrist-singular.
  bool allow_wrist_singular = false;
  /// Per-joint weights of the distance to the seed (empty = all 1).
  Eigen::VectorXd weights;
};

/// The in-limit solution nearest (weighted Euclidean in joint space) to `q_seed`, analytic when
/// the model has OPW parameters, else LM from the seed.
/// Failure reasons: kOutOfReach ("wrist centre 0.81 m from J2, reach 0.53 m"), kWristSingular,
/// kJointLimits ("4 branches reachable, none within limits: J3 = 75.2 deg > 52 deg ..."),
/// kNoConvergence (numeric fallback), kBadInput.
Expected<Eigen::VectorXd, IkError> ik_nearest(const RobotModel& model,
                                              const Eigen::Isometry3d& X_target,
                                              const Eigen::VectorXd& q_seed,
                                              const IkNearestOptions& options = {});

/// Options of the numeric solvers (both minimise the pose error of the target frame).
struct IkNumericOptions {
  IkTarget target = IkTarget::kTool;
  int max_iterations = 100;      ///< per attempt
  int max_restarts = 20;         ///< extra attempts from seeded random in-limit configurations
  double tolerance = 1e-12;      ///< on |log(X^-1 X_target)| (rad and m mixed, see below)
  double length_scale_m = 0.1;   ///< rotation error weight: 1 rad counts like this many metres
  bool respect_limits = true;    ///< clamp to limits each iteration (LM) / reject outside (BFGS)
  std::uint64_t seed = 1;        ///< RNG seed of the restarts (deterministic)
};

/// Result of a numeric solve.
struct IkNumericResult {
  Eigen::VectorXd q;
  int iterations = 0;  ///< total over attempts
  int attempts = 0;
  double error = 0.0;  ///< final weighted pose error
};

/// Damped least squares / Levenberg–Marquardt on the body twist error (Wampler 1986; Nakamura &
/// Hanafusa 1986; adaptive damping after Nielsen 1999), any chain, starting at q_seed.
Expected<IkNumericResult, IkError> ik_lm(const RobotModel& model, const Eigen::Isometry3d& X_target,
                                         const Eigen::VectorXd& q_seed,
                                         const IkNumericOptions& options = {});

/// BFGS quasi-Newton on f(q) = 1/2 |p(q) - p*|^2 + L^2 (3 - tr(R*^T R(q))) / 2 with an Armijo
/// backtracking line search (Nocedal & Wright, "Numerical Optimization", 2nd ed., Alg. 6.1),
/// exact gradient from the space Jacobian, any chain.
Expected<IkNumericResult, IkError> ik_bfgs(const RobotModel& model,
                                           const Eigen::Isometry3d& X_target,
                                           const Eigen::VectorXd& q_seed,
                                           const IkNumericOptions& options = {});

/// OPW forward kinematics (the same parameterization ik_analytic inverts), X_RE from q.
Eigen::Isometry3d opw_forward(const OpwParameters& opw, const Eigen::Matrix<double, 6, 1>& q);

}  // namespace chessarm::arm
