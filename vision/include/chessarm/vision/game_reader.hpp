#pragma once
/// GameReader: follows a game from a stream of camera frames -- locate the board, read the
/// squares, wait for stable frames, infer the move, keep the game. The same loop serves
/// `chessarm replay` and the accuracy benchmark.
///
/// Two ways to read the squares (ReaderClassifier):
///   - kRenderer: squares.hpp's classifier against a reference made from the last accepted
///     frame, and infer_move() between two classifications (the simulated set, tags);
///   - kSet: a SetModel (set_model.hpp) learned from the first stable frame, which must show
///     the start position, and learned again from every accepted position; moves read from what
///     changed between the last accepted stable frame and the new one (square_changes +
///     infer_move_by_change), so it reads real boards and sets.

#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "chessarm/board/geometry.hpp"
#include "chessarm/board/position.hpp"
#include "chessarm/common/expected.hpp"
#include "chessarm/vision/board_pose.hpp"
#include "chessarm/vision/camera_model.hpp"
#include "chessarm/vision/move_inference.hpp"
#include "chessarm/vision/set_model.hpp"
#include "chessarm/vision/squares.hpp"
#include "chessarm/vision/stability.hpp"
#include "chessarm/vision/tags.hpp"

namespace chessarm::vision {

enum class ReaderClassifier {
  kRenderer,  ///< squares.hpp's classifier, tuned to the renderer's set
  kSet,       ///< a SetModel learned from the start position, moves by change
};

/// "renderer" / "set".
const char* to_string(ReaderClassifier classifier);
/// Parses "renderer" / "set"; nullopt otherwise.
std::optional<ReaderClassifier> parse_reader_classifier(const std::string& text);

struct GameReaderOptions {
  TagDetectorOptions tags;
  PoseOptions pose;
  SquareOptions squares;
  StabilityOptions stability{2, 0.002, 0.3, 8};
  InferenceOptions inference;
  /// Re-fit the board pose on every frame (true) or keep the first pose (fixed camera).
  /// Either way, a frame whose tags are hidden (a hand) falls back to the last good pose.
  bool relocate_every_frame = true;
  /// The board's pose when it is given rather than found (corners or a grid found once; the
  /// camera is fixed): no tags are looked for.
  std::optional<BoardPose> fixed_pose;
  ReaderClassifier classifier = ReaderClassifier::kRenderer;
  /// kSet: the model's options (require_same_size stays on: a fixed camera keeps its size).
  SetModelOptions set_model;
  /// kSet: where the board is in the image (corners or grid; the camera is fixed). Empty: the
  /// view of each frame's pose (view_from_pose through a PoseViewCache, tags).
  std::optional<BoardView> set_view;
  /// kSet: what an accepted position does to the model.
  enum class ModelUpdate {
    kRelearn,  ///< learned again from the accepted frame and its position (default: blending
               ///< is worse as SetModel::update stands, docs/vision_perception.md "Real sets")
    kBlend,    ///< SetModel::update
    kKeep,     ///< the start frame's model for the whole game
  };
  ModelUpdate set_model_update = ModelUpdate::kRelearn;
};

enum class ReaderErrorCode {
  kBadFrame,        ///< empty image or wrong size/type for the camera
  kBoardNotFound,   ///< no board pose in this frame and none before it
  kStartMismatch,   ///< the first stable frame does not show the start position
  kNoLegalMatch,    ///< stable frames show a change no legal move explains
  kAmbiguous,       ///< several moves fit
  kPromotionPiece,  ///< a promotion: ask the person which piece
  kUnreadable,      ///< the move needs a square that cannot be read from this view
  kSetModel,        ///< kSet: the set cannot be learned from the start frame (message says why)
};
using ReaderError = Error<ReaderErrorCode>;

/// What one frame did.
struct FrameResult {
  enum class Kind {
    kWaiting,   ///< not stable yet (motion, settling, occluded): `reason` says why
    kNoChange,  ///< stable and the same as the last accepted position
    kMove,      ///< a move was accepted (`move`, `san`)
  };
  Kind kind = Kind::kWaiting;
  std::string reason;
  std::optional<board::Move> move;
  std::string san;
  BoardPose pose;
  bool pose_reused = false;  ///< tags were not visible; the last good pose was used
  SquareObservations observation;
};

class GameReader {
 public:
  /// @throws std::invalid_argument for invalid camera, geometry or options.
  GameReader(CameraModel camera, board::BoardGeometry geometry, board::Position start,
             GameReaderOptions options = {});

  /// Processes one frame (BGR image of the camera). `promotion`: the person's answer when the
  /// previous call asked (kPromotionPiece); it is used for the next accepted promotion.
  /// An error leaves the game unchanged; later frames may still succeed (live play) or the
  /// caller stops (replay).
  Expected<FrameResult, ReaderError> feed(const cv::Mat& image,
                                          std::optional<board::PieceType> promotion = {});

  const board::Game& game() const { return game_; }
  const board::Position& position() const { return game_.position(); }

 private:
  CameraModel camera_;
  board::BoardGeometry geometry_;
  GameReaderOptions options_;
  TagDetector detector_;
  StabilityFilter stability_;
  board::Game game_;
  std::optional<BoardPose> last_pose_;
  std::optional<SquareReference> reference_;
  std::optional<SquareObservations> baseline_;  // observation of the current position
  cv::Mat previous_;
  // kSet: the model, and the stable frame of the last accepted position with its view.
  std::optional<SetModel> set_model_;
  cv::Mat baseline_image_;
  BoardView baseline_view_;
  PoseViewCache set_views_;  // tags: the view of the pose (built again when the pose moves)

  /// The stability gate of both classifiers: the stable observation, or nullopt with `out`
  /// set to kWaiting while the board moves or the readings disagree.
  std::optional<SquareObservations> stable_reading(const cv::Mat& image,
                                                   const Eigen::Isometry3d& X_CB,
                                                   FrameResult* out);
  /// Plays the inferred `move` (into `out`); `stable` becomes the baseline.
  void accept(const board::Move& move, const SquareObservations& stable, FrameResult* out);
  Expected<FrameResult, ReaderError> feed_set(const cv::Mat& image,
                                              std::optional<board::PieceType> promotion,
                                              FrameResult out);
};

}  // namespace chessarm::vision
