#pragma once
/// Piece types on real photos: a per-type appearance model learned from labelled photos of one
/// set (Raspberry Turk, assets/testdata/real/raspberry-turk) and measured on photos of other
/// positions of the same set, per square and as the home-rank order check of piece_types.hpp
/// (`fit_arrangement` on the model's per-square costs). Used by `chessarm vision types --real`
/// and tests/vision/real_types_test.cpp; docs/vision_perception.md "Piece types at start-up".
///
/// Features of an occupied square (pre-warped top-down image): a window of 1.6 x 1.6 squares
/// turned so that the direction away from the image centre (where a piece leans in an overhead
/// view) points up and moved that way by a quarter square; the piece's pixels (saturation above
/// ~0.55: the set's pieces are orange and green, its board cream and black), the connected blob
/// nearest the centre, downscaled to 12 x 12, its brightness likewise, 4 x 4 cells of 8
/// gradient-orientation bins of the brightness, the blob's area and extents; PCA to 40
/// dimensions fitted on the training photos; k nearest neighbours (k = 15) of the training
/// squares. A square's cost for type t is -log((votes for t + 0.5) / (k + 3)).
/// Measured: it does not read types (docs/vision_perception.md); it is the measurement, not a
/// reader the play loop uses.

#include <array>
#include <string>
#include <vector>

#include "chessarm/board/types.hpp"
#include "chessarm/vision/real_dataset.hpp"

namespace chessarm::vision {

struct RealTypesOptions {
  /// Photos of positions below this index train the model; the others are tested.
  int first_test_position = 32;
  int neighbours = 15;
  /// The order check refuses when the labelled order costs more than the best by this [nats].
  double refuse_margin = 2.0;
};

struct RealTypesResult {
  int train_squares = 0, test_squares = 0;
  int test_images = 0;
  /// Test squares whose most voted type is the labelled one, all types and without pawns.
  int right = 0, pieces = 0, pieces_right = 0;
  /// confusion[labelled type][read type] over the test squares.
  std::array<std::array<int, 6>, 6> confusion{};
  /// The order check per test photo and colour over that colour's pieces other than pawns
  /// (their squares as labelled, their types as a multiset): the labelled order accepted, and
  /// the printed order with two pieces of different types swapped (knight-bishop, king-rook,
  /// queen-king: every such pair) refused.
  int orders = 0, orders_accepted = 0;
  int swaps = 0, swaps_refused = 0;
  std::array<int, 3> swaps_by_kind{}, refused_by_kind{};  ///< N-B, K-R, Q-K
};

/// Learns from the photos of positions < first_test_position and measures on the rest.
/// @throws std::runtime_error when an image cannot be read.
RealTypesResult run_real_types(const RealDataset& set, const RealTypesOptions& options = {});

}  // namespace chessarm::vision
