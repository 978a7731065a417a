#pragma once
/// Perft: the number of leaf nodes of the legal move tree to a fixed depth (Chess
/// Programming Wiki, "Perft"), with bulk counting at depth 1 (the leaf count is the size of
/// the legal move list), the same method as Stockfish's `go perft`.

#include <cstdint>
#include <utility>
#include <vector>

#include "chessarm/board/position.hpp"

namespace chessarm::board {

/// Leaf nodes at `depth` plies. perft(pos, 0) == 1. @pre depth >= 0.
uint64_t perft(const Position& pos, int depth);

/// Per root move (generation order): the move and perft(pos.play(move), depth - 1).
/// @pre depth >= 1.
std::vector<std::pair<Move, uint64_t>> perft_divide(const Position& pos, int depth);

}  // namespace chessarm::board
