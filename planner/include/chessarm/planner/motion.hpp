#pragma once
/// Motion building blocks of the planner: collision checks of joint segments and trajectories
/// at a resolution stated in metres of robot-point travel, Cartesian straight lines solved by
/// IK on a continuous branch, and the transit planner (direct joint segment first, OMPL
/// RRTConnect + path simplification only when that collides).
///
/// Resolution: between two checked states no point of the robot's collision geometry (nor of
/// a held piece) moves more than `resolution_m`, bounded by sum_j r_j |dq_j| with r_j the
/// lever arm of joint j (CollisionScene::lever_arms). This bounds gripper-tip travel too.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <vector>

#include "chessarm/arm/robot_model.hpp"
#include "chessarm/arm/trajectory.hpp"
#include "chessarm/common/expected.hpp"
#include "chessarm/planner/scene.hpp"

namespace chessarm::planner {

struct MotionOptions {
  /// Largest travel of any robot point between checked states [m] (default 4 mm, well under
  /// the smallest gap between neighbouring pieces the fingers pass).
  double check_resolution_m = 0.004;
  /// Wall-clock budget of one RRTConnect query [s].
  double rrt_time_budget_s = 0.5;
  /// Wall-clock budget of path simplification [s].
  double simplify_time_s = 0.05;
  /// Seed of OMPL's RNG (set before each query: reproducible paths, research/planning.md §3.4).
  std::uint32_t seed = 42;

  /// @throws std::invalid_argument naming the field.
  void validate() const;
};

enum class MotionErrorCode {
  kStartInCollision,  ///< the start state touches something (message names both)
  kGoalInCollision,   ///< the goal state touches something
  kNoPath,            ///< no collision-free path found within the time budget
  kUnreachable,       ///< IK failed for a pose of a Cartesian line (message has IK's reason)
  kBranchFlip,        ///< consecutive IK solutions of a line jump (wrist/elbow flip)
};
using MotionError = Error<MotionErrorCode>;

/// A found collision: where along the motion and which pair.
struct CollisionHit {
  double at = 0.0;  ///< segment: fraction in [0, 1]; trajectory: time [s]
  Contact contact;
  Eigen::VectorXd q;
};

/// Number of intermediate checks so that no robot point moves more than `resolution_m`
/// between checked states of the straight joint segment q0 -> q1.
int segment_steps(CollisionScene& scene, const Eigen::VectorXd& q0, const Eigen::VectorXd& q1,
                  double resolution_m);

/// First colliding state on the straight joint segment q0 -> q1 (both ends included).
std::optional<CollisionHit> first_collision_on_segment(CollisionScene& scene,
                                                       const Eigen::VectorXd& q0,
                                                       const Eigen::VectorXd& q1,
                                                       double resolution_m);

/// First colliding state of a time-parameterized trajectory, evaluating the interpolant
/// (JointTrajectory::at) densely enough for `resolution_m`.
std::optional<CollisionHit> first_collision_on_trajectory(CollisionScene& scene,
                                                          const arm::JointTrajectory& trajectory,
                                                          double resolution_m);

/// Smallest clearance [m] over every `stride`-th trajectory sample and the last one, with the
/// pair that achieves it (distance queries are ~10x dearer than yes/no checks).
std::pair<double, Contact> min_clearance_on_trajectory(CollisionScene& scene,
                                                       const arm::JointTrajectory& trajectory,
                                                       int stride = 4);

/// Cartesian straight line of the tool frame G from X_RG0 to X_RG1 (positions interpolated
/// linearly, orientation by slerp) solved by IK nearest to the previous solution, starting
/// from `q_seed` (the solution at X_RG0 is the nearest to q_seed). Steps of at most `step_m`
/// along the line. Fails with kUnreachable (IK's reason, and which point of the line) or
/// kBranchFlip when a step's joint change exceeds `max_joint_step_rad`.
Expected<std::vector<Eigen::VectorXd>, MotionError> cartesian_line(
    const arm::RobotModel& model, const Eigen::Isometry3d& X_RG0, const Eigen::Isometry3d& X_RG1,
    const Eigen::VectorXd& q_seed, double step_m = 0.005, double max_joint_step_rad = 0.25);

/// How a transit was found.
struct TransitResult {
  std::vector<Eigen::VectorXd> path;  ///< joint waypoints, first = q0, last = q1
  bool used_rrt = false;
  double planning_time_s = 0.0;  ///< RRT + simplification wall time (0 for the direct segment)
};

/// Collision-free joint path q0 -> q1: the straight segment if it is free at the resolution,
/// else RRTConnect (OMPL 1.5) + shortcutting, each returned edge free at the resolution.
Expected<TransitResult, MotionError> plan_transit(CollisionScene& scene, const Eigen::VectorXd& q0,
                                                  const Eigen::VectorXd& q1,
                                                  const arm::JointLimits& limits,
                                                  const MotionOptions& options = {});

}  // namespace chessarm::planner
