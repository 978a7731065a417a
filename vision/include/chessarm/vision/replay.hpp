#pragma once
/// Recorded games: a folder of frames in order plus `manifest.yaml` (OpenCV FileStorage YAML),
/// replayed through GameReader, and the recorder that renders such a folder with the simulated
/// camera.
///
/// manifest.yaml keys:
///   name           text shown in reports
///   camera         camera file (CameraModel::load format), relative to the folder; optional
///                  when board_corners_px is given (no intrinsics are needed then)
///   board_corners_px  optional "x1,y1,...,x4,y4": raw pixels of the outer corners of a1, h1,
///                  h8, a8 (the camera is fixed); without it the tags, else the grid on the
///                  first frame (board_location.hpp, grid_finder.hpp)
///   classifier     optional "renderer" | "set" (game_reader.hpp's ReaderClassifier); default
///                  "set" when the board is located by board_corners_px or the grid,
///                  "renderer" with tags
///   start_fen      the position in the first frame
///   square_size_m, border_width_m   board geometry (the rest: board::BoardGeometry defaults)
///   quad_decimate  AprilTag decimation for these frames (optional, default of TagDetectorOptions)
///   stable_frames  frames that must agree before a move is read (optional, default 2)
///   frames         list of image files in order
///   promotions     the person's answers for promotions in order, as "q", "r", "b", "n"
///   expected_uci   optional ground truth (the recorder writes it; replay compares if present)

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "chessarm/board/geometry.hpp"
#include "chessarm/board/position.hpp"
#include "chessarm/common/expected.hpp"
#include "chessarm/vision/camera_model.hpp"
#include "chessarm/vision/game_reader.hpp"
#include "chessarm/vision/renderer.hpp"

namespace chessarm::vision {

struct ReplayManifest {
  std::string name;
  std::string camera_file = "camera.yaml";
  std::string board_corners_px;  ///< "x1,y1,...,x4,y4" or empty
  std::string classifier;        ///< "renderer", "set" or empty (by how the board is located)
  std::string start_fen = "rnbqkbnr/pppppppp/8/8/8/8/PPPPPPPP/RNBQKBNR w KQkq - 0 1";
  double square_size_m = 0.040;
  double border_width_m = 0.035;
  double quad_decimate = 2.0;
  int stable_frames = 2;
  std::vector<std::string> frames;
  std::vector<std::string> promotions;
  std::vector<std::string> expected_uci;
};

enum class ReplayErrorCode {
  kManifest,  ///< missing/unreadable manifest or a bad key (message names it)
  kCamera,    ///< the camera file does not load
  kFrame,     ///< a frame cannot be read or understood (replay stops there)
};
using ReplayError = Error<ReplayErrorCode>;

/// Reads and validates DIR/manifest.yaml.
Expected<ReplayManifest, ReplayError> load_manifest(const std::string& dir);
/// Writes DIR/manifest.yaml.
Status<ReplayError> save_manifest(const std::string& dir, const ReplayManifest& manifest);

/// One accepted move of a replay.
struct ReplayMove {
  int frame = 0;  ///< index into manifest.frames where it was accepted
  board::Move move{board::Square(0), board::Square(0), std::nullopt};
  std::string uci, san;
};

struct ReplayResult {
  ReplayManifest manifest;
  board::Position start = board::Position::start();
  std::vector<ReplayMove> moves;
  /// Set when the replay stopped early: frame index, file and the reason.
  std::optional<ReplayError> stop;
  int stop_frame = -1;
  /// PGN of the moves read (complete or up to the stop).
  std::string pgn;
};

/// Replays DIR. A frame that cannot be used stops the replay with `stop` set (the moves read
/// so far are kept); manifest or camera errors are returned as errors.
/// @param on_move called after each accepted move (for live printing); may be empty.
/// @param on_frame called for every frame read (index, what the reader made of it).
Expected<ReplayResult, ReplayError> replay(
    const std::string& dir, const std::function<void(const ReplayMove&)>& on_move = {},
    const std::function<void(int, const FrameResult&)>& on_frame = {});

/// How to render a recorded game.
struct RecordOptions {
  CameraModel camera;                 ///< must be valid
  Eigen::Isometry3d X_CB = Eigen::Isometry3d::Identity();
  RenderOptions render;               ///< lighting/noise; the seed is varied per frame
  board::BoardGeometry geometry;
  int frames_per_ply = 2;             ///< identical scenes with fresh noise
  /// Every n-th ply (0 = never) gets an extra frame first with a hand over the board.
  int hand_every = 0;
  int jpeg_quality = 85;              ///< 0 = PNG
  std::string name;
  double quad_decimate = 2.0;
  /// Off-centre placement noise of every piece [m] (uniform in a disc; 0 = centred).
  double placement_jitter_m = 0.0;
};

/// Renders the game start + `moves_uci` into DIR (created if missing): frames, camera.yaml and
/// manifest.yaml with expected_uci. @throws std::invalid_argument for an illegal move.
Status<ReplayError> record_game(const std::string& dir, const board::Position& start,
                                const std::vector<std::string>& moves_uci,
                                const RecordOptions& options);

/// The scene for a position with every piece displaced by up to `jitter_m` (seeded), so
/// pieces are not always perfectly centred.
SceneDescription jittered_scene(const board::Position& position,
                                const board::BoardGeometry& geometry, double jitter_m,
                                uint64_t seed);

/// The light of one frame of a rendered accuracy sweep (run_accuracy_sweep, the home-rank
/// sweep): intensity 0.6..1.3, ambient 0.25..0.45, gradient 0..`gradient_max`, sensor noise
/// 0..`noise_max`, the light direction tilted up to 0.6 each way; `range(a, b)` draws one
/// number in [a, b), called in that order (so a seeded sweep keeps its frames).
template <class Range>
RenderOptions random_sweep_light(Range&& range, double gradient_max, double noise_max) {
  RenderOptions ro;
  ro.light_intensity = range(0.6, 1.3);
  ro.ambient = range(0.25, 0.45);
  ro.gradient = range(0.0, gradient_max);
  ro.noise_sigma = range(0.0, noise_max);
  ro.light_dir_B = {range(-0.6, 0.6), range(-0.6, 0.6), 1.0};
  return ro;
}

}  // namespace chessarm::vision
