#pragma once
/// Move-detection accuracy sweep: random legal games rendered with random lighting, noise and
/// camera pose, read back through GameReader, compared with the moves really played. Shared by
/// the `slow` test suite and bench/vision_perception.cpp.

#include <cstdint>
#include <string>
#include <vector>

#include "chessarm/vision/camera_model.hpp"

namespace chessarm::vision {

struct AccuracyOptions {
  int games = 10;
  int plies_per_game = 20;
  uint64_t seed = 1;
  CameraModel camera;  ///< must be valid
  /// Camera pose ranges (look_at toward the board centre): height above the board, offset
  /// toward the person, sideways offset [m].
  double height_min_m = 0.65, height_max_m = 0.80;
  double back_min_m = 0.05, back_max_m = 0.22;
  double side_max_m = 0.10;
  double noise_max = 4.0;      ///< sensor noise sigma drawn from [0, noise_max]
  double gradient_max = 0.3;   ///< brightness gradient drawn from [0, gradient_max]
  double jitter_max_m = 0.004; ///< off-centre piece placement
  double quad_decimate = 2.0;
  /// When not empty, the frames of every refused or wrong ply are written there as
  /// `g<game>_p<ply>_<k>.png` (k = 0 before, 1.. after) for inspection.
  std::string failure_dir;
};

struct AccuracyReport {
  int plies = 0;      ///< moves played
  int correct = 0;    ///< accepted and equal to the move played
  int wrong = 0;      ///< accepted but different (must be 0)
  int refused = 0;    ///< not accepted (a reason was given); the game is then stopped
  std::vector<std::string> failures;  ///< "game 3 ply 7 e2e4: <reason>" for wrong + refused
};

/// Runs the sweep. Promotions are answered with the piece really chosen (as the person would).
AccuracyReport run_accuracy_sweep(const AccuracyOptions& options);

}  // namespace chessarm::vision
