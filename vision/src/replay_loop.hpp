#pragma once
// The loop shared by replay(DIR) and replay_video(FILE): frames in, moves and PGN out; the board
// located on the first frame (corners, tags, or the grid) -- replay_loop.cpp.

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "chessarm/vision/game_reader.hpp"
#include "chessarm/vision/grid_finder.hpp"
#include "chessarm/vision/replay.hpp"

namespace chessarm::vision::detail {

enum class FrameRead { kFrame, kEnd, kError };

/// Reads frame `index` (0, 1, ... in order) into `frame`; `label` names it in messages ("012.jpg",
/// "video frame 57 (t = 11.40 s)"); on kError `error` says why.
using FrameSource =
    std::function<FrameRead(int index, cv::Mat* frame, std::string* label, std::string* error)>;

struct LoopSetup {
  board::Position start = board::Position::start();
  board::BoardGeometry geometry;
  GameReaderOptions options;
  /// How the squares are read; empty: kSet when the board is located by corners or the grid
  /// (a real board, no intrinsics), kRenderer with tags.
  std::optional<ReaderClassifier> classifier;
  /// Intrinsics, when known; used for the tags when its size is the frames' size.
  std::optional<CameraModel> camera;
  /// The board's corners (a1, h1, h8, a8 raw px); the camera is fixed.
  std::optional<std::array<cv::Point2d, 4>> corners;
  /// Without corners and tags: find the grid on the first frame (a1 from the start position's
  /// pieces or grid_hints.white_side).
  bool grid = true;
  GridHints grid_hints;
  std::vector<std::string> promotions;
  std::string event, site;
};

/// The promotion piece a manifest names: "q", "r", "b" or "n"; nullopt for anything else.
std::optional<board::PieceType> parse_piece(const std::string& s);

/// Runs the frames; result->stop is set at the first frame that cannot be used (moves so far
/// kept, PGN written up to there).
void run_replay(const LoopSetup& setup, const FrameSource& source,
                const std::function<void(const ReplayMove&)>& on_move,
                const std::function<void(int, const FrameResult&)>& on_frame,
                ReplayResult* result);

}  // namespace chessarm::vision::detail
