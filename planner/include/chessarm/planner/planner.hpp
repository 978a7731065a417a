#pragma once
/// Chess move -> checked, time-parameterized pick-and-place plan for the arm.
///
/// Physical layout (defaults of `default_planner_config`, all in the robot base frame R: x
/// forward from the arm, y to its left, z up, origin on the table under J1):
///
///        y_R ^        person (rank 1 side)
///            |   +----------------+
///   tray  -> |   | h1 ....... h8  |       The arm sits behind rank 8 facing rank 1:
///   (h side) |   |    board B     |       x_B (a->h) = +y_R, y_B (1->8) = -x_R.
///            |   | a1 ....... a8  |       B's origin (outer corner by a1) lies at
///  reserve-> |   +----------------+       x_R = x_board_centre + L/2, y_R = -L/2 + y_offset.
///   (a side) O----------------------------> x_R  (arm base at the origin, looking at +x_R)
///
/// (the drawing is seen from above with x_R to the right; rank 8 is the board edge nearest
/// the arm). Table top at z_R = 0; the board's playing surface at z_R = board thickness.
///
/// Each transfer is: [retreat up from the previous place] -> TRANSIT at a safe height ->
/// DESCEND straight down to the grasp, close; LIFT straight up -> TRANSIT -> DESCEND to the
/// place, open. Vertical legs are Cartesian lines (IK on a continuous branch); transits try the
/// direct joint segment first and use RRTConnect only when it collides. Consecutive legs
/// between two gripper actions are one trajectory with blended corners (the arm does not stop
/// at the top of a lift); if the blended trajectory collides the corner is taken at rest.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "chessarm/arm/robot_model.hpp"
#include "chessarm/arm/trajectory.hpp"
#include "chessarm/board/geometry.hpp"
#include "chessarm/board/position.hpp"
#include "chessarm/common/expected.hpp"
#include "chessarm/planner/motion.hpp"
#include "chessarm/planner/scene.hpp"
#include "chessarm/planner/timing.hpp"
#include "chessarm/planner/torque.hpp"

namespace chessarm::planner {

/// Everything the planner needs about the robot and its surroundings. Construct with
/// `default_planner_config()` and modify; `validate()` checks it.
struct PlannerConfig {
  /// The arm (joint limits are the velocity/acceleration bounds of every trajectory) with its
  /// tool frame G at the fingertip centre (default: AR4 MK3, tool = flange + gripper length).
  arm::RobotModel model = arm::RobotModel::ar4(arm::Ar4Variant::kMk3);
  GripperGeometry gripper;
  board::BoardGeometry board;
  /// Board frame B in R [m]: default yaw +90 deg (x_B = +y_R), see the drawing above.
  Eigen::Isometry3d X_RB = Eigen::Isometry3d::Identity();
  /// Table top height in R [m] (the board and the tray stand on it).
  double table_z_m = 0.0;
  /// What is in each tray slot now (size 0 = all empty, else = board.tray_slots_B.size()).
  std::vector<std::optional<board::Piece>> tray_occupancy;
  /// Which reserve slots still hold their piece (size 0 = all, else = reserve_slots.size()).
  std::vector<bool> reserve_available;

  /// Gap [m] per side between an open finger and the grasp diameter of the piece.
  double finger_clearance_m = 0.004;
  /// Release height of a placed piece above its surface [m] (the piece drops this far).
  double place_drop_m = 0.001;
  /// Vertical margin [m] between the lowest point of the gripper or carried piece and the top
  /// of the tallest piece during transit.
  double transit_margin_m = 0.02;
  /// Rest configuration [rad] (the arm waits here between moves); empty = computed from
  /// `home_tcp_B` and `home_height_m` by IK. Default: TCP 0.12 m above the board between
  /// ranks 6 and 7, near the middle of the arm's work (short moves; see docs/planner.md) --
  /// move it off the board if the camera must see every square with the arm at rest.
  Eigen::VectorXd q_home;
  /// TCP point of the home pose in B [m] (x, y) and its height above the surface.
  Eigen::Vector2d home_tcp_B = Eigen::Vector2d(0.195, 0.25);
  double home_height_m = 0.12;
  /// Return to q_home at the end of every move plan.
  bool return_home = true;

  MotionOptions motion;
  TimingOptions timing;
  /// Stepper torque limits and payloads: a constraint of the time parameterization and a
  /// check of every trajectory (planner, verify, before streaming).
  TorqueConfig torque = default_torque_config(GripperGeometry{});
  /// Joint-space corner blending radius for legs between two gripper actions [rad].
  double blend_radius_rad = 0.15;
  /// Resolution of `verify` [m of robot-point travel].
  double verify_resolution_m = 0.001;

  /// @throws std::invalid_argument naming the field, the value and the rule (also validates
  /// the board geometry, gripper, motion and timing options).
  void validate() const;
};

/// The defaults described in planner/README.md: AR4 MK3 with the chess gripper, the board
/// centred 0.40 m in front of J1 and shifted 0.03 m toward the a-file side, yaw 90 deg.
PlannerConfig default_planner_config();

/// Board frame B in R for a board whose centre is `x_centre_m` in front of J1 and
/// `y_offset_m` to its left, surface at `surface_z_m`, arm behind rank 8 (yaw +90 deg).
Eigen::Isometry3d board_pose(double x_centre_m, double y_offset_m, double surface_z_m,
                             double outer_size_m);

enum class PlanErrorCode {
  kBadInput,         ///< config/position/move/q_start not usable (message says which)
  kIllegalMove,      ///< the move is not legal in the position
  kUnreachable,      ///< a grasp/place/lift pose has no IK solution (joint and limit named)
  kStartInCollision, ///< q_start touches something (what touches what)
  kNoPath,           ///< no collision-free path within the time budget
  kTrayFull,         ///< no free, reachable tray slot for a captured piece
  kTooHeavy,         ///< a motion needs more torque than a stepper gives (joint, torque named)
  kInternal,         ///< a produced trajectory failed its own check (a bug: please report)
};

/// Relative tolerance of the torque checks of planned trajectories (planner, verify, stream).
inline constexpr double kTorqueRelTol = 1e-3;
using PlanError = Error<PlanErrorCode>;

/// One step of a plan: a motion or a gripper action.
struct PlanStep {
  enum class Kind { kMotion, kGripper };
  Kind kind = Kind::kMotion;
  std::string description;  ///< "carry black knight g8 -> f6", "close on white pawn at e2"
  arm::JointTrajectory trajectory;  ///< kMotion: checked against limits and collisions
  double gripper_width_m = 0.0;     ///< kGripper: inner jaw distance to move to
  bool grasp = false;               ///< kGripper: true = closing on a piece, false = release
  double min_clearance_m = 0.0;     ///< kMotion: smallest gap to anything not allowed to touch
  bool used_rrt = false;            ///< kMotion: a transit needed RRTConnect
  std::string held;                 ///< kGripper, grasp: the piece, "black queen on a1"
};

/// The plan of one chess move.
struct MovePlan {
  std::vector<PlanStep> steps;
  double total_arm_time_s = 0.0;  ///< sum of motion durations [s] (gripper time excluded)
  double min_clearance_m = 0.0;   ///< over all motions [m]
  /// Per joint over all motions: the smallest allowed / needed stepper torque (time from the
  /// plan's first motion, gripper time excluded).
  TorqueMargin torque_margin;
  std::string min_clearance_pair; ///< "left finger / white pawn on d2"
  std::vector<int> tray_slots_used;  ///< 0-based indices into board.tray_slots_B, in order
  std::optional<int> reserve_slot_used;
  /// Non-empty when the person must act, e.g. the reserve lacks the promotion piece:
  /// "place a white knight on e8: the reserve has none".
  std::string person_request;
  Eigen::VectorXd q_end;          ///< the arm's configuration after the last motion
  double planning_time_s = 0.0;   ///< wall time of plan_move
  long long collision_checks = 0; ///< collision / distance queries made while planning
};

/// The configuration where the arm rests (config.q_home, or IK of the home TCP pose).
Expected<Eigen::VectorXd, PlanError> home_configuration(const PlannerConfig& config);

/// Plans the arm's part of `move` in `position` starting at joint state q_start [rad].
/// @returns the plan, or kIllegalMove / kUnreachable / kStartInCollision / kNoPath / kTrayFull
/// with a message naming the square, piece, joint, limit or colliding pair.
Expected<MovePlan, PlanError> plan_move(const PlannerConfig& config,
                                        const board::Position& position, board::Move move,
                                        const Eigen::VectorXd& q_start);

enum class VerifyErrorCode {
  kLimits,      ///< a trajectory violates position/velocity/acceleration limits
  kTorque,      ///< a trajectory needs more stepper torque than allowed (joint, time named)
  kCollision,   ///< a sampled state collides (time and pair named)
  kDiscontinuous,  ///< a motion does not start where the previous one ended
  kGraspMiss,   ///< the gripper closes where there is no piece
  kWrongResult, ///< the pieces do not end where the move puts them
};
using VerifyError = Error<VerifyErrorCode>;

/// Independent re-check of a plan, used by tests and by the play loop before streaming: builds
/// the world from `position`, replays the steps (a close grasps whatever piece stands at the
/// TCP, an open puts it down under the TCP), checks every trajectory against the limits and
/// for collisions at `config.verify_resolution_m`, and finally that the board matches
/// position.play(move) (pieces within 2 mm of their square centres) unless the plan contains a
/// person request. Does not use the planner's bookkeeping.
Status<VerifyError> verify(const PlannerConfig& config, const board::Position& position,
                           board::Move move, const MovePlan& plan,
                           const Eigen::VectorXd& q_start);

}  // namespace chessarm::planner
