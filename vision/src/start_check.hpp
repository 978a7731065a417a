#pragma once
/// What both GameReader classifiers share (game_reader.cpp, game_reader_set.cpp): the
/// start-position check and the reader's error for an inference error.

#include <optional>
#include <string>

#include "chessarm/board/types.hpp"
#include "chessarm/board/position.hpp"
#include "chessarm/vision/game_reader.hpp"
#include "chessarm/vision/move_inference.hpp"
#include "chessarm/vision/squares.hpp"

namespace chessarm::vision::detail {

/// The squares (", "-separated) that `seen` reads with confidence >= 0.5 in another state than
/// `expected`; "" when none.
inline std::string confident_differences(const SquareObservations& seen,
                                         const SquareObservations& expected) {
  std::string bad;
  for (int i = 0; i < 64; ++i) {
    const auto& o = seen.squares[static_cast<size_t>(i)];
    if (o.confidence >= 0.5 && o.state != expected.squares[static_cast<size_t>(i)].state) {
      bad += (bad.empty() ? "" : ", ") + board::Square(i).to_string();
    }
  }
  return bad;
}

/// Why the stable observation `seen` cannot be the start position `start` (kStartMismatch's
/// message); nullopt when no square reads confidently otherwise.
inline std::optional<std::string> start_mismatch(const SquareObservations& seen,
                                                 const board::Position& start) {
  const std::string bad = confident_differences(seen, SquareObservations::from_position(start));
  if (bad.empty()) return std::nullopt;
  return "the board does not show the start position " + start.to_fen() + " (squares " + bad + ")";
}

/// The reader's error code for a failed move inference (kNoChange is no error: not mapped).
inline ReaderErrorCode reader_code(InferenceErrorCode code) {
  switch (code) {
    case InferenceErrorCode::kAmbiguous: return ReaderErrorCode::kAmbiguous;
    case InferenceErrorCode::kPromotionPiece: return ReaderErrorCode::kPromotionPiece;
    case InferenceErrorCode::kUnreadable: return ReaderErrorCode::kUnreadable;
    default: return ReaderErrorCode::kNoLegalMatch;
  }
}

}  // namespace chessarm::vision::detail
