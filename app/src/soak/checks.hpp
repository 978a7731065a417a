#pragma once
/// The soak's after-game checks, independent of the play loop's own claims: they read only
/// the game folder (game.json, game.pgn, journal.jsonl, motions/) and re-derive everything
/// with the board rules, the planner's verify and the arm's limit check.

#include <filesystem>
#include <string>
#include <vector>

#include "chessarm/board/position.hpp"
#include "chessarm/planner/planner.hpp"

namespace chessarm::app::soak {

/// What the checks found for one game.
struct GameVerdict {
  std::vector<std::string> violations;  ///< empty = the game passed
  std::string result;                   ///< PGN result: "1-0", "0-1", "1/2-1/2", "*"
  std::string reason;                   ///< game.json reason ("" while unfinished)
  int plies = 0;
  int motions_verified = 0;     ///< motion files fully re-checked by planner::verify
  int motions_limits_only = 0;  ///< motion files re-checked against the limits only
};

/// Checks the record in `game_dir`:
/// - game.pgn parses as one legal game whose moves are exactly the journal's, each journal
///   FEN follows from the previous by the recorded move, the Result tag is game.json's result
///   (and agrees with the rules for checkmate/stalemate/draw endings), or "*" with exactly
///   `max_plies` plies when the game was capped;
/// - simulation ground truth (journal `sim_truth`): the person's true move equals the move
///   accepted from vision, and the true board after every ply equals the recorded FEN's; on
///   the physical world no arm ply without an injected knock/tip/loose/fling dropped or slipped
///   (> 2 mm) its piece or displaced one it did not grasp (sim_truth.carries, displaced);
/// - every motion file (soak/motion_log.hpp): "move" plans and "resume" plans that start
///   before the first grasp pass planner::verify in `base` with the recorded X_RB, tray
///   and reserve; the others pass arm::check_limits and their tail equals the original plan;
///   a file streamed at other acceleration limits (accel_scale) is checked at those, and must
///   be of a ply with the fault `fling` at kFlingAccelScale; every arm ply in the journal has
///   its "move" file with the same move.
/// `base` is the planner configuration the program ran with (AppConfig's planner section).
/// 64 characters a1, b1, ..., h8 ('.' = empty) of a position's piece placement (the journal's
/// sim_truth "board").
std::string board_string(const board::Position& p);

GameVerdict check_game(const std::filesystem::path& game_dir, const planner::PlannerConfig& base,
                       int max_plies);

}  // namespace chessarm::app::soak
