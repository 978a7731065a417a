#pragma once
/// Which order the pieces of a home rank stand in: the check of a set-up (a Chess960 start,
/// or the standard one with the king and queen swapped) against the array the program expects.
///
/// Not free classification: the occupancy is already known right (the squares read as the
/// expected colours), so the pieces of each home rank are known as a multiset (RRNNBBQK at a
/// start) and only their order is open. Every distinct order of that multiset is scored and
/// the expected one must be the best within a margin; otherwise the squares where the best
/// order differs are named with what it puts there.
///
/// Scores on the simulated camera (`home_rank_costs`): analysis by synthesis of silhouettes.
/// For every home-rank square and candidate type the piece's solid (the renderer's profile at
/// the configured dimensions, board::BoardGeometry::pieces) is ray-cast through the camera
/// model at the board pose; each pixel inside any candidate silhouette is read as showing the
/// rank's piece colour or not (the colour prototypes learned from this frame at the known
/// occupancy, squares.hpp); an order's cost is the number of pixels where "inside the union of
/// its silhouettes" and "shows the piece colour" disagree. docs/vision_perception.md "Piece
/// types at start-up" has the measured rates and the limits (a real set's profiles are not
/// the renderer's; on real photos a learned per-type model is measured instead).

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "chessarm/board/geometry.hpp"
#include "chessarm/board/position.hpp"
#include "chessarm/vision/camera_model.hpp"

namespace chessarm::vision {

/// The cost of each order of the pieces on some squares ("slots"): a sum of terms, each a table
/// over the types of up to three slots. A table is indexed by sum_k type(slot_k) * 6^k with
/// type = static_cast<int>(board::PieceType).
struct ArrangementCosts {
  struct Term {
    std::vector<int> slots;     ///< indices into the slot list, at most 3
    std::vector<double> table;  ///< 6^slots.size() entries
  };
  std::vector<Term> terms;
  /// The cost of `types` (one per slot).
  double cost(const std::vector<board::PieceType>& types) const;
};

/// The best order of a multiset of types over the slots, and the expected order's cost.
struct ArrangementFit {
  std::vector<board::PieceType> expected, best;
  double expected_cost = 0, best_cost = 0;
  /// expected_cost - best_cost (>= 0; 0 when the expected order is the best).
  double margin() const { return expected_cost - best_cost; }
};

/// Scores every distinct order of the multiset `expected` (at most 10 slots). Ties keep the
/// expected order.
ArrangementFit fit_arrangement(const ArrangementCosts& costs,
                               const std::vector<board::PieceType>& expected);

struct HomeRankOptions {
  /// An order is refused when the expected one costs more than the best by this fraction of
  /// the rank's mean projected square area (pixels); docs/vision_perception.md has the margins
  /// measured on correct and wrong set-ups.
  double refuse_margin = 0.03;
  /// @throws std::invalid_argument naming the field and rule.
  void validate() const;
};

/// One colour's home rank: its piece squares (by file), the expected and best orders.
struct HomeRankReading {
  board::Color color = board::Color::kWhite;
  std::vector<board::Square> squares;
  ArrangementFit fit;
  /// Mean projected area of one square of this rank [px^2]; the costs' unit.
  double square_area_px = 0;
  /// fit.margin() / square_area_px.
  double relative_margin() const { return square_area_px > 0 ? fit.margin() / square_area_px : 0; }
};

struct HomeRankCheck {
  std::vector<HomeRankReading> ranks;  ///< the colours whose home rank had >= 2 piece types
  HomeRankOptions options;
  /// True when no rank is refused.
  bool ok() const;
  /// "b1 expected B seen N, e1 expected N seen B" for the squares of the refused ranks where
  /// the best order differs from the expected one; "" when ok().
  std::string differences() const;
};

/// The term tables of one colour's home rank from the silhouettes (see the file comment).
/// `square_area_px` receives the rank's mean projected square area. Empty costs when the
/// rank holds fewer than two pieces (no order to check).
ArrangementCosts home_rank_costs(const cv::Mat& image, const CameraModel& camera,
                                 const Eigen::Isometry3d& X_CB,
                                 const board::BoardGeometry& geometry,
                                 const board::Position& position, board::Color color,
                                 std::vector<board::Square>* squares, double* square_area_px);

/// Checks both home ranks of `position` (rank 1 for White, 8 for Black: their pieces other
/// than pawns) in a frame whose occupancy already matches it.
/// @throws std::invalid_argument for a bad image or options.
HomeRankCheck check_home_ranks(const cv::Mat& image, const CameraModel& camera,
                               const Eigen::Isometry3d& X_CB,
                               const board::BoardGeometry& geometry,
                               const board::Position& position,
                               const HomeRankOptions& options = {});

}  // namespace chessarm::vision
