// libFuzzer harness: SAN and UCI move strings (board::parse_san / parse_uci) on a few fixed
// positions. A parsed move must be legal, and to_san/parse_san and to_uci/parse_uci must
// round-trip to the same move.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "chessarm/board/notation.hpp"
#include "chessarm/board/position.hpp"

namespace {
using chessarm::board::Position;

const std::array<Position, 5>& positions() {
  static const std::array<Position, 5> kPositions = {
      Position::start(),
      // Kiwipete (Chess Programming Wiki, "Perft Results", position 2): castling, pins, checks.
      Position::from_fen("r3k2r/p1ppqpb1/bn2pnp1/3PN3/1p2P3/2N2Q1p/PPPBBPPP/R3K2R w KQkq - 0 1").value(),
      // Promotions with and without capture, under-promotion.
      Position::from_fen("r3k3/1P6/8/8/8/8/6p1/4K2R b K - 0 1").value(),
      // En passant available.
      Position::from_fen("4k3/8/8/3pP3/8/8/8/4K3 w - d6 0 2").value(),
      // Ambiguous knights/rooks (disambiguation by file, rank and both).
      Position::from_fen("4k3/8/1N5N/8/1N5N/8/8/R3K2R w - - 0 1").value(),
  };
  return kPositions;
}
}  // namespace

// The rules tables (magic bitboards) are built once on first use; under the sanitizers that
// takes seconds, so do it before the first input instead of inside it (libFuzzer's timeout).
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  (void)chessarm::board::Position::start();
  (void)positions();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace chessarm::board;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  for (const Position& pos : positions()) {
    if (auto m = parse_san(pos, text)) {
      if (!pos.is_legal(*m)) std::abort();
      const std::string san = to_san(pos, *m);
      auto back = parse_san(pos, san);
      if (!back || !(*back == *m)) std::abort();
    }
    if (auto m = parse_uci(pos, text)) {
      if (!pos.is_legal(*m)) std::abort();
      auto back = parse_uci(pos, to_uci(*m));
      if (!back || !(*back == *m)) std::abort();
    }
  }
  return 0;
}
