#pragma once
/// The home-rank order check (piece_types.hpp) over rendered Chess960 starts: per start a
/// random view, light, noise and placement jitter (the ranges of the move-accuracy sweep,
/// accuracy.hpp), the start set up right and with two pieces of one home rank swapped
/// (knight-bishop, king-rook, queen-king). Used by `chessarm vision types`.

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "chessarm/vision/camera_model.hpp"
#include "chessarm/vision/piece_types.hpp"

namespace chessarm::vision {

struct HomeRankSweepOptions {
  int starts = 20;
  uint64_t seed = 1;
  CameraModel camera;  ///< must be valid
  /// Camera pose ranges as AccuracyOptions; `play_view`: the play loop's camera instead
  /// (assets/config/default.yaml sim.camera_eye_B, target_B) for every start.
  double height_min_m = 0.65, height_max_m = 0.80;
  double back_min_m = 0.05, back_max_m = 0.22;
  double side_max_m = 0.10;
  bool play_view = false;
  double noise_max = 4.0;
  double gradient_max = 0.3;
  double jitter_max_m = 0.004;
  HomeRankOptions check;
};

struct HomeRankSweepReport {
  int right_setups = 0, right_accepted = 0;
  /// By swap kind: 0 knight-bishop, 1 king-rook, 2 queen-king.
  std::array<int, 3> swapped{}, refused{};
  /// Of the refused: the differences named exactly the two swapped squares and their pieces.
  std::array<int, 3> named{};
  /// The largest relative margin of a rank set up right; the smallest of a swapped rank.
  double max_right_margin = 0, min_swapped_margin = 1e9;
  /// Every rank checked: (-1 set up right, else the swap kind of the swapped rank), its
  /// relative margin.
  std::vector<std::pair<int, double>> margins;
  std::vector<std::string> failures;  ///< "start 404 white b1<->e1: accepted (margin 0.03)"
};

/// Renders and checks every start; the swapped rank alternates White / Black.
HomeRankSweepReport run_home_rank_sweep(const HomeRankSweepOptions& options);

}  // namespace chessarm::vision
