#include "replay_loop.hpp"

#include <memory>

#include "chessarm/board/notation.hpp"
#include "chessarm/board/pgn.hpp"
#include "chessarm/vision/board_location.hpp"

namespace chessarm::vision::detail {
namespace {

std::string placement_of(const board::Position& pos) {
  std::string s(64, '.');
  for (int i = 0; i < 64; ++i) {
    if (const auto pc = pos.piece_on(board::Square(i))) s[static_cast<size_t>(i)] = pc->to_char();
  }
  return s;
}

// The reader for a fixed board location (corners or grid): the classifier's camera + pose.
Expected<std::unique_ptr<GameReader>, std::string> fixed_reader(const LoopSetup& setup,
                                                                const BoardLocation& loc,
                                                                cv::Size size) {
  BoardLocation l = loc;
  if (!l.X_CB && setup.camera && setup.camera->width_px == size.width &&
      setup.camera->height_px == size.height) {
    auto with_pose = location_from_corners(l.corners_px, size, *setup.camera, setup.geometry);
    if (with_pose) l = *with_pose;
  }
  const ClassifierPose cp =
      classifier_pose(l, setup.camera.value_or(CameraModel{}), setup.geometry, size);
  GameReaderOptions o = setup.options;
  o.classifier = setup.classifier.value_or(ReaderClassifier::kSet);
  if (o.classifier == ReaderClassifier::kSet) {
    auto view = view_from_corners(l.corners_px);
    if (!view) return Unexpected<std::string>("the board's corners: " + view.error().message);
    o.set_view = *view;
  }
  BoardPose pose;
  pose.X_CB = cp.X_CB;
  pose.manual = true;
  o.fixed_pose = pose;
  return std::make_unique<GameReader>(cp.camera, setup.geometry, setup.start, o);
}

// Locates the board on the first frame. Error text when no board is found.
Expected<std::unique_ptr<GameReader>, std::string> make_reader(const LoopSetup& setup, const cv::Mat& frame) {
  const cv::Size size(frame.cols, frame.rows);
  if (setup.corners) {
    auto loc = location_from_corners(*setup.corners, size);
    if (!loc) return Unexpected<std::string>(loc.error().message);
    return fixed_reader(setup, *loc, size);
  }
  std::string tags_failed;
  if (setup.camera && setup.camera->width_px == size.width && setup.camera->height_px == size.height) {
    TagDetector det(setup.options.tags);
    auto pose = locate_board(frame, *setup.camera, setup.geometry, det, setup.options.pose);
    if (pose) {
      GameReaderOptions o = setup.options;
      o.classifier = setup.classifier.value_or(ReaderClassifier::kRenderer);
      return std::make_unique<GameReader>(*setup.camera, setup.geometry, setup.start, o);
    }
    tags_failed = "no tags: " + pose.error().message;
  } else {
    tags_failed = setup.camera ? "no tags tried: the frames are " + std::to_string(size.width) +
                                     "x" + std::to_string(size.height) + ", the camera " +
                                     std::to_string(setup.camera->width_px) + "x" +
                                     std::to_string(setup.camera->height_px)
                               : "no tags tried: no camera file";
  }
  if (!setup.grid) return Unexpected<std::string>("no board found: " + tags_failed);
  GridHints hints = setup.grid_hints;
  if (hints.placement.empty()) hints.placement = placement_of(setup.start);
  auto grid = find_grid(frame, hints);
  if (!grid) {
    return Unexpected<std::string>("no board found: " + tags_failed + "; " + grid.error().message);
  }
  if (!grid->orientation_known) {
    return Unexpected<std::string>("board grid found, but which corner is a1 is " +
                                   grid->orientation);
  }
  return fixed_reader(setup, *grid, size);
}

}  // namespace

std::optional<board::PieceType> parse_piece(const std::string& s) {
  if (s == "q") return board::PieceType::kQueen;
  if (s == "r") return board::PieceType::kRook;
  if (s == "b") return board::PieceType::kBishop;
  if (s == "n") return board::PieceType::kKnight;
  return std::nullopt;
}

void run_replay(const LoopSetup& setup, const FrameSource& source,
                const std::function<void(const ReplayMove&)>& on_move,
                const std::function<void(int, const FrameResult&)>& on_frame,
                ReplayResult* result) {
  std::unique_ptr<GameReader> reader;
  size_t next_promotion = 0;
  const auto finish = [&](std::optional<ReplayError> stop, int frame) {
    result->stop = std::move(stop);
    result->stop_frame = frame;
    board::PgnGame pgn;
    pgn.start = setup.start;
    pgn.set_tag("Event", setup.event);
    pgn.set_tag("Site", setup.site);
    if (setup.start.to_fen() != board::Position::start().to_fen()) {
      pgn.set_tag("SetUp", "1");
      pgn.set_tag("FEN", setup.start.to_fen());
    }
    for (const auto& m : result->moves) {
      board::PgnNode node{m.move, m.san, {}, {}, {}};
      pgn.mainline.nodes.push_back(node);
    }
    pgn.result = "*";
    if (reader && !result->stop) {
      const auto outcome = reader->game().outcome();
      if (!outcome.claimable) pgn.result = std::string(board::to_string(outcome.result));
    }
    result->pgn = board::write_pgn(pgn);
  };
  const auto stop_at = [&](int i, const std::string& label, const std::string& why) {
    finish(ReplayError{ReplayErrorCode::kFrame, "frame " + std::to_string(i) + " (" + label +
                                                    "): " + why},
           i);
  };
  for (int i = 0;; ++i) {
    cv::Mat img;
    std::string label, error;
    const FrameRead got = source(i, &img, &label, &error);
    if (got == FrameRead::kEnd) break;
    if (got == FrameRead::kError) return stop_at(i, label, error);
    if (!reader) {
      auto made = make_reader(setup, img);
      if (!made) return stop_at(i, label, made.error());
      reader = std::move(*made);
    }
    std::optional<board::PieceType> promo;
    auto r = reader->feed(img);
    if (!r && r.error().code == ReaderErrorCode::kPromotionPiece) {
      if (next_promotion >= setup.promotions.size()) {
        return stop_at(i, label, r.error().message + " -- the manifest has no answer left in "
                                                     "'promotions'");
      }
      promo = parse_piece(setup.promotions[next_promotion++]);
      // Same frame again with the answer (the stability window already holds it).
      r = reader->feed(img, promo);
    }
    if (!r) return stop_at(i, label, r.error().message);
    if (on_frame) on_frame(i, *r);
    if (r->kind == FrameResult::Kind::kMove) {
      ReplayMove m;
      m.frame = i;
      m.move = *r->move;
      m.uci = board::to_uci(*r->move);
      m.san = r->san;
      result->moves.push_back(m);
      if (on_move) on_move(m);
    }
  }
  finish(std::nullopt, -1);
}

}  // namespace chessarm::vision::detail
