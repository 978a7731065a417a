// Piece types on real photographs (real_types.hpp): a per-type model learned from Raspberry
// Turk positions 0-31, measured on positions 32-63 (other arrangements of the same set, every
// piece on other squares). It does not read types (about 52 % per square, pawns being 47 % of
// the squares): the test pins the split and the measured figure (docs/vision_perception.md
// "Piece types at start-up"), so a change of it is seen.
#include <doctest/doctest.h>

#include <cstdio>

#include "chessarm/vision/real_types.hpp"
#include "real_data.hpp"

using namespace chessarm;
using namespace chessarm::vision;

TEST_CASE("Real types: Raspberry Turk, learned on positions 0-31, read on 32-63") {
  const RealDataset set = testing::load(testing::kRaspberryTurk);
  const RealTypesResult r = run_real_types(set);
  std::printf("real types: train %d squares, test %d squares in %d photos\n", r.train_squares,
              r.test_squares, r.test_images);
  std::printf("  per square %d / %d (%.1f %%), pieces other than pawns %d / %d (%.1f %%)\n",
              r.right, r.test_squares, 100.0 * r.right / r.test_squares, r.pieces_right, r.pieces,
              100.0 * r.pieces_right / r.pieces);
  const char* names = "PNBRQK";
  for (size_t t = 0; t < 6; ++t) {
    std::printf("  %c read as P N B R Q K:", names[t]);
    for (size_t u = 0; u < 6; ++u) std::printf(" %4d", r.confusion[t][u]);
    std::printf("\n");
  }
  std::printf("  order check: labelled order accepted %d / %d; swapped refused %d / %d "
              "(N-B %d / %d, K-R %d / %d, Q-K %d / %d)\n",
              r.orders_accepted, r.orders, r.swaps_refused, r.swaps, r.refused_by_kind[0],
              r.swaps_by_kind[0], r.refused_by_kind[1], r.swaps_by_kind[1], r.refused_by_kind[2],
              r.swaps_by_kind[2]);
  CHECK(r.test_images == 128);
  CHECK(r.train_squares == 6256);
  CHECK(r.test_squares == 4352);
  CHECK(r.right >= 2200);  // measured 2278 of 4352
}
