#pragma once
/// Motions the play loop needs besides chess moves: a checked joint motion in the world of a
/// position (moving to the rest pose at start-up, calibration poses) and the continuation of
/// a move plan that was interrupted (serial fault, E-stop) with the arm stopped off its path.

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <string>

#include "chessarm/planner/planner.hpp"

namespace chessarm::planner {

/// A rigid tool held in the gripper (e.g. the hand-eye calibration plate): one collision
/// shape (scene.hpp) fixed in the tool frame G. It may touch the fingers and palm that hold
/// it; every other contact -- pieces, board, table, tray, the arm's links -- is a collision.
/// plan_joint_motion checks the fingers fully open (max_opening_m, 28 mm) although they are
/// closed on the tool: for the 4 mm hand-eye plate the real fingers span 2-8 mm either side of
/// the plate's mid-plane, the checked ones 14-20 mm, the plate's box (2 mm per face) 0-4 mm.
/// This errs on the safe side for anything wider than the open jaws' gap, which meets the
/// open fingers first; only a body thinner than that gap entering it could touch the closed
/// fingers' outer 4 mm unchecked.
struct HeldTool {
  std::string name = "held tool";
  Shape shape;  ///< centred at the origin of its frame S
  Eigen::Isometry3d X_GS = Eigen::Isometry3d::Identity();  ///< S in G [m]

  /// A cylinder about the tool axis z_G from z_G = `z_top_G` to `z_bottom_G` [m] (z_G points
  /// down the tool axis from the TCP), radius `radius_m` [m] (a square plate of side a lying
  /// in the x_G-y_G plane: a / sqrt(2), its circumscribed circle).
  static HeldTool cylinder(std::string name, double radius_m, double z_top_G, double z_bottom_G);
  /// A box of full side lengths `size_m` along the axes of S, S at X_GS in G [m] (e.g. a plate
  /// held by one edge, its plane containing the tool axis).
  static HeldTool box(std::string name, const Eigen::Vector3d& size_m,
                      const Eigen::Isometry3d& X_GS);
};

/// Collision-free, time-parameterized joint motion q0 -> q1 [rad] with the open gripper,
/// empty or holding `tool`, in the world of `position` (pieces on their squares, tray and
/// reserve as in `config`). Errors: kStartInCollision, kNoPath, kBadInput (limits, a tool
/// with a non-positive or non-finite size or a pose that is not a finite rigid transform).
Expected<arm::JointTrajectory, PlanError> plan_joint_motion(
    const PlannerConfig& config, const board::Position& position, const Eigen::VectorXd& q0,
    const Eigen::VectorXd& q1, const std::optional<HeldTool>& tool = std::nullopt);

/// The rest of `plan` after its steps [0, next_step) were executed and the arm stopped at
/// q_now: a collision-free motion from q_now to where step `next_step` starts (with the
/// world as those executed steps left it, the held piece attached), then the remaining steps
/// unchanged. The plan was made from `position` and `q_start`. Errors: kBadInput (step index
/// or plan inconsistent), kStartInCollision, kNoPath.
Expected<MovePlan, PlanError> resume_plan(const PlannerConfig& config,
                                          const board::Position& position, const MovePlan& plan,
                                          const Eigen::VectorXd& q_start, std::size_t next_step,
                                          const Eigen::VectorXd& q_now);

}  // namespace chessarm::planner
