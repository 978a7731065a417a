#include "chessarm/vision/game_reader.hpp"

#include <stdexcept>

#include "chessarm/board/notation.hpp"
#include "start_check.hpp"

namespace chessarm::vision {

const char* to_string(ReaderClassifier classifier) {
  return classifier == ReaderClassifier::kSet ? "set" : "renderer";
}

std::optional<ReaderClassifier> parse_reader_classifier(const std::string& text) {
  if (text == "renderer") return ReaderClassifier::kRenderer;
  if (text == "set") return ReaderClassifier::kSet;
  return std::nullopt;
}

GameReader::GameReader(CameraModel camera, board::BoardGeometry geometry, board::Position start,
                       GameReaderOptions options)
    : camera_(std::move(camera)),
      geometry_(std::move(geometry)),
      options_(std::move(options)),
      detector_(options_.tags),
      stability_(options_.stability),
      game_(start) {
  camera_.validate();
  geometry_.validate();
  options_.pose.validate();
  options_.squares.validate();
  options_.inference.validate();
  if (options_.classifier == ReaderClassifier::kSet) set_model_.emplace(options_.set_model);
}

Expected<FrameResult, ReaderError> GameReader::feed(const cv::Mat& image,
                                                    std::optional<board::PieceType> promotion) {
  if (image.empty() || image.type() != CV_8UC3 || image.cols != camera_.width_px ||
      image.rows != camera_.height_px) {
    return fail(ReaderErrorCode::kBadFrame,
                "frame is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                    (image.empty() ? " (empty)" : "") + ", expected a " +
                    std::to_string(camera_.width_px) + "x" + std::to_string(camera_.height_px) +
                    " BGR image");
  }
  FrameResult out;
  if (options_.fixed_pose) {
    last_pose_ = *options_.fixed_pose;
  } else if (options_.relocate_every_frame || !last_pose_) {
    auto pose = locate_board(image, camera_, geometry_, detector_, options_.pose);
    if (pose) {
      last_pose_ = *pose;
    } else if (!last_pose_) {
      return fail(ReaderErrorCode::kBoardNotFound, pose.error().message);
    } else {
      out.pose_reused = true;
    }
  }
  out.pose = *last_pose_;
  if (set_model_) return feed_set(image, promotion, std::move(out));
  const Eigen::Isometry3d& X_CB = last_pose_->X_CB;

  if (!reference_) {
    // The first frame is taken to show the start position; it is checked below once stable.
    reference_ = make_reference(image, camera_, X_CB, geometry_, game_.position(),
                                options_.squares);
  }
  out.observation =
      observe_squares(image, camera_, X_CB, geometry_, &*reference_, options_.squares);
  const std::optional<SquareObservations> reading = stable_reading(image, X_CB, &out);
  if (!reading) return out;
  const SquareObservations& stable = *reading;

  if (!baseline_) {
    if (auto bad = detail::start_mismatch(stable, game_.position())) {
      return fail(ReaderErrorCode::kStartMismatch, *bad);
    }
    baseline_ = stable;
    out.kind = FrameResult::Kind::kNoChange;
    return out;
  }

  InferenceOptions inf = options_.inference;
  if (promotion) inf.promotion = promotion;
  auto move = infer_move(game_.position(), *baseline_, stable, inf);
  if (!move) {
    if (move.error().code == InferenceErrorCode::kNoChange) {
      out.kind = FrameResult::Kind::kNoChange;
      return out;
    }
    return fail(detail::reader_code(move.error().code), move.error().message);
  }
  accept(move->move, stable, &out);
  reference_ = make_reference(image, camera_, X_CB, geometry_, game_.position(),
                              options_.squares);
  return out;
}

void GameReader::accept(const board::Move& move, const SquareObservations& stable,
                        FrameResult* out) {
  out->kind = FrameResult::Kind::kMove;
  out->move = move;
  out->san = board::to_san(game_.position(), move);
  auto played = game_.play(move);
  CHESSARM_ASSERT(played.has_value());
  baseline_ = stable;
}

std::optional<SquareObservations> GameReader::stable_reading(const cv::Mat& image,
                                                             const Eigen::Isometry3d& X_CB,
                                                             FrameResult* out) {
  const double motion =
      previous_.empty() ? 0.0 : board_motion(previous_, image, camera_, X_CB, geometry_);
  previous_ = image.clone();
  if (stability_.push(out->observation, motion) != StabilityState::kStable) {
    out->kind = FrameResult::Kind::kWaiting;
    out->reason = stability_.reason();
    return std::nullopt;
  }
  return *stability_.stable();
}

}  // namespace chessarm::vision
