#pragma once
/// Stability gate: a move is read only from frames that agree over a short window and show no
/// motion in the board area (research/chess_robots.md §3.4 step 4: "two stable frames with no
/// hand in view"). A hand over the board means wait, never guess.

#include <cstddef>
#include <deque>
#include <optional>
#include <string>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "chessarm/board/geometry.hpp"
#include "chessarm/vision/camera_model.hpp"
#include "chessarm/vision/squares.hpp"

namespace chessarm::vision {

/// Fraction [0, 1] of pixels inside the board's image outline (playing area + border) whose
/// grey level differs by more than `threshold` between two frames of the same camera.
/// @throws std::invalid_argument when the frames differ in size or type.
double board_motion(const cv::Mat& previous, const cv::Mat& current, const CameraModel& camera,
                    const Eigen::Isometry3d& X_CB, const board::BoardGeometry& geometry,
                    int threshold = 25);

struct StabilityOptions {
  int window = 3;                ///< frames that must agree (>= 2)
  double max_motion = 0.002;     ///< board_motion above this = something is moving
  /// Squares read below this confidence are left out of the agreement test (a square hidden
  /// behind a tall piece stays unreadable; the move inference copes with that).
  double min_confidence = 0.3;
  /// More unreadable squares than this in any frame of the window = something covers the
  /// board: wait.
  int max_unreadable = 8;
  /// A square whose best class still fits worse than this colour distance
  /// (SquareObservation::fit_distance) looks like neither an empty square nor a piece.
  /// Measured (docs/vision_perception.md): normal frames have 0-2 squares above 80, frames
  /// with the renderer's hand over the board 6-8.
  double misfit_distance = 80.0;
  /// This many misfit squares or more in any frame of the window = something that is not a
  /// piece (a hand) is over the board, even if it does not move: wait. 0 disables the test.
  /// Off by default: with 4 it also fired on normal frames of the bright `italian_daylight`
  /// replay (not calibrated enough to be on everywhere; docs/vision_perception.md).
  int max_misfit_squares = 0;
  /// @throws std::invalid_argument
  void validate() const;
};

enum class StabilityState {
  kStable,    ///< the last `window` frames agree on every readable square, no motion
  kSettling,  ///< not enough agreeing frames yet
  kMotion,    ///< motion in the board area (hand in view): wait
  kUnreadable, ///< more than max_unreadable squares unreadable (occluded): wait
  kOccluded   ///< squares that fit neither empty nor a piece (a hand held still): wait
};

/// Feeds frames one by one; stable() says when the observation can be used.
class StabilityFilter {
 public:
  explicit StabilityFilter(StabilityOptions options = {});

  /// Adds one frame's observation and its motion relative to the previous frame.
  StabilityState push(const SquareObservations& obs, double motion);
  StabilityState state() const { return state_; }
  /// The agreed observation once state() == kStable.
  std::optional<SquareObservations> stable() const;
  /// Why the state is not kStable, e.g. "motion 4.1 % of the board area".
  const std::string& reason() const { return reason_; }
  void reset();

 private:
  StabilityOptions options_;
  std::deque<SquareObservations> frames_;
  std::deque<double> motion_;
  StabilityState state_ = StabilityState::kSettling;
  std::string reason_ = "no frames yet";
};

}  // namespace chessarm::vision
