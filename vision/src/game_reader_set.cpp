// GameReader with ReaderClassifier::kSet (game_reader.hpp): a SetModel learned from the start
// position, moves read from what changed between stable frames.
#include <utility>

#include "start_check.hpp"
#include "chessarm/vision/board_change.hpp"
#include "chessarm/vision/game_reader.hpp"

namespace chessarm::vision {
namespace {

using detail::reader_code;

ReaderErrorCode reader_code(SetModelErrorCode code) {
  switch (code) {
    case SetModelErrorCode::kBadImage:
    case SetModelErrorCode::kImageSize: return ReaderErrorCode::kBadFrame;
    case SetModelErrorCode::kBadView: return ReaderErrorCode::kBoardNotFound;
    default: return ReaderErrorCode::kSetModel;
  }
}

}  // namespace

Expected<FrameResult, ReaderError> GameReader::feed_set(const cv::Mat& image,
                                                        std::optional<board::PieceType> promotion,
                                                        FrameResult out) {
  const Eigen::Isometry3d& X_CB = last_pose_->X_CB;
  const BoardView view =
      options_.set_view
          ? *options_.set_view
          : set_views_.view(camera_, X_CB, geometry_, options_.set_model.px_per_square);
  const bool started = !baseline_image_.empty();
  if (!started) {
    // Until the start is confirmed every frame is taken to show the start position: the model
    // is learned from it, and the stability gate (motion, agreeing frames) decides which frame
    // becomes the reference.
    auto learned = set_model_->learn(image, view, square_pieces(game_.position()));
    if (!learned) {
      return fail(reader_code(learned.error().code),
                  "cannot learn the board and set from this frame as the start position " +
                      game_.position().to_fen() + ": " + learned.error().message);
    }
  }
  auto obs = set_model_->classify(image, view);
  if (!obs) return fail(reader_code(obs.error().code), obs.error().message);
  out.observation = *obs;
  const std::optional<SquareObservations> reading = stable_reading(image, X_CB, &out);
  if (!reading) return out;
  const SquareObservations& stable = *reading;

  if (!started) {
    // The model was learned from this frame; squares it still reads confidently otherwise
    // mean the frame cannot be the start position (or the set cannot be told apart).
    if (auto bad = detail::start_mismatch(stable, game_.position())) {
      return fail(ReaderErrorCode::kStartMismatch, *bad);
    }
    baseline_ = stable;
    baseline_image_ = image.clone();
    baseline_view_ = view;
    out.kind = FrameResult::Kind::kNoChange;
    return out;
  }

  auto changes = square_changes(baseline_image_, baseline_view_, image, view, options_.set_model);
  if (!changes) return fail(reader_code(changes.error().code), changes.error().message);
  InferenceOptions inf = options_.inference;
  if (promotion) inf.promotion = promotion;
  auto move = infer_move_by_change(game_.position(), stable, *changes, inf);
  if (!move) {
    if (move.error().code == InferenceErrorCode::kNoChange) {
      out.kind = FrameResult::Kind::kNoChange;
      return out;
    }
    return fail(reader_code(move.error().code), move.error().message);
  }
  accept(move->move, stable, &out);
  baseline_image_ = image.clone();
  baseline_view_ = view;
  using Update = GameReaderOptions::ModelUpdate;
  if (options_.set_model_update != Update::kKeep) {
    // Learned on a copy: when this frame cannot teach it (the set's colours alike in it) the
    // game goes on with the model of the earlier position.
    const auto pieces = square_pieces(game_.position());
    SetModel next = options_.set_model_update == Update::kBlend ? *set_model_
                                                                : SetModel(options_.set_model);
    auto up = options_.set_model_update == Update::kBlend ? next.update(image, view, pieces)
                                                          : next.learn(image, view, pieces);
    if (up) {
      set_model_ = std::move(next);
    } else {
      out.reason = "the model keeps the earlier position's: " + up.error().message;
    }
  }
  return out;
}

}  // namespace chessarm::vision
