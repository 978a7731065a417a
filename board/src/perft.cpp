#include "chessarm/board/perft.hpp"

#include "chessarm/common/assert.hpp"
#include "movegen.hpp"

namespace chessarm::board {

namespace {

using A = detail::PositionAccess;

uint64_t perft_rec(const Position& pos, int depth) {
  if (depth == 1) return static_cast<uint64_t>(detail::count_legal(pos));
  detail::MoveList list;
  detail::legal_moves(pos, list);
  uint64_t nodes = 0;
  for (detail::Move16 m : list) {
    Position next = pos;
    A::do_move(next, m);
    nodes += perft_rec(next, depth - 1);
  }
  return nodes;
}

}  // namespace

uint64_t perft(const Position& pos, int depth) {
  CHESSARM_ASSERT(depth >= 0);
  if (depth == 0) return 1;
  return perft_rec(pos, depth);
}

std::vector<std::pair<Move, uint64_t>> perft_divide(const Position& pos, int depth) {
  CHESSARM_ASSERT(depth >= 1);
  std::vector<std::pair<Move, uint64_t>> out;
  for (const Move& m : pos.legal_moves()) {
    out.emplace_back(m, perft(pos.play(m), depth - 1));
  }
  return out;
}

}  // namespace chessarm::board
