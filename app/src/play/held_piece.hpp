#pragma once
/// A game that stopped with a piece in the gripper (the arm off its planned path mid-carry:
/// lost steps or a collision, docs/play.md "Time scale and tracking"). The stop writes
/// `held_piece.json` into the game folder; `--resume` reads it before anything moves: on a
/// real arm the piece is still in the jaws, over the board, and a resumed game would plan
/// without it (collisions, torque) and look for it on its square, so the resume is refused
/// until the person has taken it out and removed the file; in simulation the world is rebuilt
/// from the record (the piece on its square) and the file is removed.

#include <filesystem>
#include <optional>
#include <string>

namespace chessarm::app {

inline constexpr const char* kHeldPieceFile = "held_piece.json";

struct HeldPiece {
  std::string piece;      ///< "black queen on a1" (planner::PlanStep::held of the grasp)
  std::string step;       ///< the step that stopped: "carry the black queen on a1 to b2"
  bool simulated = true;  ///< the stop was on the simulated arm
};

/// Writes `dir`/held_piece.json atomically; returns "" or what failed.
std::string write_held_piece(const std::filesystem::path& dir, const HeldPiece& h);

/// Reads `dir`/held_piece.json: nullopt when there is none; throws std::runtime_error naming
/// the file and what is wrong for a malformed one.
std::optional<HeldPiece> read_held_piece(const std::filesystem::path& dir);

}  // namespace chessarm::app
