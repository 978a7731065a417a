// libFuzzer harness: PGN files (board::read_pgn) as `chessarm pgn` and --resume read them.
// Every game read must be written (write_pgn) and re-read to the same start and main line.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "chessarm/board/pgn.hpp"

// The rules tables (magic bitboards) are built once on first use; under the sanitizers that
// takes seconds, so do it before the first input instead of inside it (libFuzzer's timeout).
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  (void)chessarm::board::Position::start();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace chessarm::board;
  if (size > std::size_t{64} * 1024) return 0;  // keep executions fast; files of this size are covered by tests
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  for (const auto& r : read_pgn(text)) {
    if (!r.game) continue;
    const PgnGame& game = *r.game;
    const std::string written = write_pgn(game);
    const auto again = read_pgn(written);
    if (again.size() != 1 || !again[0].game) std::abort();
    const PgnGame& g2 = *again[0].game;
    if (!(g2.start == game.start) || g2.result != game.result) std::abort();
    const auto& a = game.mainline.nodes;
    const auto& b = g2.mainline.nodes;
    if (a.size() != b.size()) std::abort();
    for (size_t i = 0; i < a.size(); ++i) {
      if (!(a[i].move == b[i].move) || a[i].san != b[i].san) std::abort();
    }
  }
  return 0;
}
