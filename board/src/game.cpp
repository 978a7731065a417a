#include <algorithm>
#include <string>

#include "chessarm/board/notation.hpp"
#include "chessarm/board/position.hpp"

namespace chessarm::board {

std::string_view to_string(Termination t) {
  switch (t) {
    case Termination::kNone:
      return "none";
    case Termination::kCheckmate:
      return "checkmate";
    case Termination::kStalemate:
      return "stalemate";
    case Termination::kInsufficientMaterial:
      return "insufficient material";
    case Termination::kFivefoldRepetition:
      return "fivefold repetition";
    case Termination::kSeventyFiveMoveRule:
      return "75-move rule";
    case Termination::kThreefoldRepetition:
      return "threefold repetition";
    case Termination::kFiftyMoveRule:
      return "50-move rule";
  }
  return "?";
}

std::string_view to_string(GameResult r) {
  switch (r) {
    case GameResult::kOngoing:
      return "*";
    case GameResult::kWhiteWins:
      return "1-0";
    case GameResult::kBlackWins:
      return "0-1";
    case GameResult::kDraw:
      return "1/2-1/2";
  }
  return "*";
}

Game::Game() : Game(Position::start()) {}

Game::Game(const Position& start) { positions_.push_back(start); }

Status<MoveError> Game::play(const Move& m) {
  const Position& pos = position();
  if (!pos.is_legal(m))
    return fail(MoveErrorCode::kIllegal,
                "illegal move " + to_uci(m) + " in position " + pos.to_fen());
  positions_.push_back(pos.play(m));
  moves_.push_back(m);
  return {};
}

void Game::undo() {
  CHESSARM_ASSERT_MSG(!moves_.empty(), "Game::undo with no moves");
  moves_.pop_back();
  positions_.pop_back();
}

int Game::repetition_count() const {
  const Position& now = positions_.back();
  const uint64_t key = now.zobrist();
  int count = 1;
  // Only positions since the last capture or pawn move can repeat (the halfmove clock counts
  // them); the side to move must match, so step back two plies at a time.
  const long last = static_cast<long>(positions_.size()) - 1;
  const long earliest = std::max(0L, last - now.halfmove_clock());
  for (long i = last - 2; i >= earliest; i -= 2) {
    const Position& p = positions_[static_cast<size_t>(i)];
    if (p.zobrist() == key && p.castling_rights() == now.castling_rights()) ++count;
  }
  return count;
}

Outcome Game::outcome() const {
  const Position& pos = position();
  if (pos.legal_moves().empty()) {
    if (pos.in_check()) {
      return {Termination::kCheckmate,
              pos.side_to_move() == Color::kWhite ? GameResult::kBlackWins : GameResult::kWhiteWins,
              false};
    }
    return {Termination::kStalemate, GameResult::kDraw, false};
  }
  if (pos.insufficient_material())
    return {Termination::kInsufficientMaterial, GameResult::kDraw, false};
  const int reps = repetition_count();
  if (reps >= 5) return {Termination::kFivefoldRepetition, GameResult::kDraw, false};
  if (pos.halfmove_clock() >= 150)
    return {Termination::kSeventyFiveMoveRule, GameResult::kDraw, false};
  if (reps >= 3) return {Termination::kThreefoldRepetition, GameResult::kDraw, true};
  if (pos.halfmove_clock() >= 100) return {Termination::kFiftyMoveRule, GameResult::kDraw, true};
  return {};
}

}  // namespace chessarm::board
