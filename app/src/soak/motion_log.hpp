#pragma once
/// The motion log of a game: every plan the play loop hands to the arm, written to
/// `<game_dir>/motions/NNNN.json` (atomically) BEFORE its first byte is streamed, with the
/// context the planner used (estimated board pose X_RB, tray and reserve bookkeeping, the
/// position, the arm's start joints). `chessarm soak` re-checks each file independently of
/// the play loop (planner::verify and arm::check_limits on exactly what was streamed).
///
/// File kinds:
///   "move"   the checked plan of one chess move (started at q_start in `fen`);
///   "resume" the continuation after a link fault: `plan` starts at `q_now`; `done` steps of
///            the plan in file `original` had completed;
///   "joint"  a single joint motion (the rest pose at start-up, a retried motion).
/// Joints in rad, times in s, X_RB as a 4x4 row-major matrix [m].

#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "chessarm/board/position.hpp"
#include "chessarm/planner/planner.hpp"

namespace chessarm::app {

/// One motion-log file, as written by the play loop and read back by the soak.
struct MotionRecord {
  int seq = 0;                 ///< file number (0-based, continues across --resume)
  int ply = 0;                 ///< the ply being played (0 = start-up)
  std::string kind;            ///< "move", "resume" or "joint"
  std::string what;            ///< human description
  std::string fen;             ///< position the plan was made in
  std::string move_uci;        ///< "move" and "resume": the chess move; "" for "joint"
  Eigen::VectorXd q_start;     ///< joints where the plan starts [rad]
  Eigen::Matrix4d X_RB = Eigen::Matrix4d::Identity();  ///< the program's estimate [m]
  std::vector<std::optional<board::Piece>> tray;       ///< planner tray occupancy
  std::vector<bool> reserve;                           ///< planner reserve availability
  planner::MovePlan plan;      ///< steps exactly as streamed (trajectories and gripper steps)
  int original = -1;           ///< "resume": seq of the interrupted "move" file
  int done = 0;                ///< "resume": steps of the original plan completed
  /// The joints' acceleration limits x this were the plan's and the stream's (fault `fling`;
  /// "accel_scale" in the file only when not 1).
  double accel_scale = 1.0;
};

nlohmann::json to_json(const MotionRecord& record);
/// @throws std::invalid_argument naming the missing or malformed field.
MotionRecord motion_record_from_json(const nlohmann::json& j);

/// Writes `<game_dir>/motions/` files with increasing numbers.
class MotionLog {
 public:
  /// Continues after the highest-numbered file already in `game_dir/motions`.
  explicit MotionLog(const std::filesystem::path& game_dir);
  /// Writes one record (assigns its seq); returns the seq, or -1 with `error` set.
  int write(MotionRecord record, std::string* error);

 private:
  std::filesystem::path dir_;
  int next_ = 0;
};

/// Every record in `game_dir/motions`, in seq order. @throws std::invalid_argument naming
/// the file on a parse error.
std::vector<MotionRecord> read_motion_log(const std::filesystem::path& game_dir);

}  // namespace chessarm::app
