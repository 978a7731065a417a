// Video replay: videos written in the test with cv::VideoWriter (MJPG in AVI through Debian's
// FFmpeg) from the project's recorded renders and from real photos.
#include "chessarm/vision/video_replay.hpp"

#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "chessarm/test/files.hpp"
#include "chessarm/test/message_of.hpp"
#include "chessarm/vision/board_location.hpp"
#include "chessarm/vision/image_io.hpp"
#include "chessarm/vision/replay.hpp"
#include "real_data.hpp"

using chessarm::test::message_of;

using namespace chessarm;
using namespace chessarm::vision;
namespace fs = std::filesystem;

namespace {

const fs::path kReplays = fs::path(CHESSARM_SOURCE_DIR) / "assets" / "replays";

fs::path scratch(const std::string& name) { return chessarm::test::build_scratch_dir(name); }

// Writes `frames` (each held `hold` times) as an MJPG AVI at 10 fps.
void write_video(const fs::path& file, const std::vector<cv::Mat>& frames, int hold) {
  REQUIRE_FALSE(frames.empty());
  cv::VideoWriter w(file.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0,
                    frames.front().size());
  REQUIRE(w.isOpened());
  for (const auto& f : frames) {
    for (int k = 0; k < hold; ++k) w.write(f);
  }
}

// The frames of a recorded replay folder, in order.
std::vector<cv::Mat> folder_frames(const fs::path& dir, const ReplayManifest& m) {
  std::vector<cv::Mat> out;
  for (const auto& f : m.frames) out.push_back(read_image((dir / f).string()).value());
  return out;
}

// The rendered italian_daylight replay as an AVI in build scratch folder `name`, and the
// options that read it: its camera, every frame, 2 stable frames. Each frame is written once:
// a hand frame held still for several frames is a motionless hand, which the stability filter
// does not catch (docs/vision_perception.md, Limits).
struct ItalianVideo {
  ReplayManifest manifest;
  fs::path file;
  VideoReplayOptions options;
};

ItalianVideo italian_video(const std::string& name) {
  const fs::path dir = kReplays / "italian_daylight";
  ItalianVideo v{load_manifest(dir.string()).value(), scratch(name) / "italian.avi", {}};
  write_video(v.file, folder_frames(dir, v.manifest), 1);
  v.options.camera = CameraModel::load((dir / v.manifest.camera_file).string()).value();
  v.options.sample_fps = 0;
  v.options.stable_frames = 2;
  return v;
}

}  // namespace

TEST_CASE("Video replay: a rendered game as an AVI reads back to its recorded moves (tags)") {
  const ItalianVideo v = italian_video("video_render");
  const ReplayManifest& m = v.manifest;
  auto r = replay_video(v.file.string(), v.options);
  REQUIRE_MESSAGE(r, message_of(r));
  CHECK_MESSAGE(!r->stop, (r->stop ? r->stop->message : ""));
  REQUIRE(r->moves.size() == m.expected_uci.size());
  for (size_t i = 0; i < m.expected_uci.size(); ++i) CHECK(r->moves[i].uci == m.expected_uci[i]);
}

TEST_CASE("Video replay: a truncated file stops with a clear message and keeps the moves read") {
  const ItalianVideo v = italian_video("video_truncated");
  const ReplayManifest& m = v.manifest;
  const auto full = fs::file_size(v.file);
  fs::resize_file(v.file, full * 6 / 10);
  auto r = replay_video(v.file.string(), v.options);
  REQUIRE_MESSAGE(r, message_of(r));
  REQUIRE(r->stop);
  MESSAGE(r->stop->message);
  CHECK(r->stop->message.find("cannot be decoded (the file announces") != std::string::npos);
  CHECK(r->stop->message.find("truncated or damaged") != std::string::npos);
  CHECK_FALSE(r->moves.empty());
  CHECK(r->moves.size() < m.expected_uci.size());
  for (size_t i = 0; i < r->moves.size(); ++i) CHECK(r->moves[i].uci == m.expected_uci[i]);
  CHECK(r->pgn.find("1. e4") != std::string::npos);
}

TEST_CASE("Video replay: a file that is not a video, and a missing file, are named") {
  const fs::path d = scratch("video_bad");
  std::ofstream(d / "notes.mp4") << "this is not a video";
  auto r = replay_video((d / "notes.mp4").string(), {});
  REQUIRE_FALSE(r);
  CHECK(r.error().code == ReplayErrorCode::kFrame);
  CHECK(r.error().message == (d / "notes.mp4").string() +
                                 ": cannot be opened as a video (not a video file, or "
                                 "damaged/truncated before its index)");
  auto none = replay_video((d / "missing.avi").string(), {});
  REQUIRE_FALSE(none);
  CHECK(none.error().message.find("no such file") != std::string::npos);
  VideoReplayOptions bad;
  bad.stable_frames = 1;
  auto opt = replay_video((d / "notes.mp4").string(), bad);
  REQUIRE_FALSE(opt);
  CHECK(opt.error().message == "video.stable_frames = 1: must be in [2, 10]");
}

namespace {

// The real photos of chess-ray-vision's sequence B, each warped by its hand-checked corners
// (corners.json) onto one fixed 800x800 view (board corners at kCanon): the photos were taken
// with the board moved between them, a video has a fixed camera. What is synthetic: that warp,
// the holding of each photo for 8 frames, and 3 frames with a drawn "hand" (a skin-coloured
// ellipse and arm) over the board between the positions.
const std::array<cv::Point2d, 4>& kCanon = testing::kRayVisionView;

std::vector<cv::Mat> real_sequence_frames(const std::vector<std::string>& images) {
  std::vector<cv::Mat> out;
  out.reserve(images.size());
  for (const auto& name : images) out.push_back(testing::ray_vision_in_view(name));
  return out;
}

cv::Mat with_hand(const cv::Mat& frame, int k) {
  cv::Mat h = frame.clone();
  const cv::Point c(300 + 60 * k, 380 + 30 * k);
  cv::ellipse(h, c, {110, 80}, 20.0 * k, 0, 360, cv::Scalar(120, 160, 215), cv::FILLED);
  cv::line(h, c, {799, 799}, cv::Scalar(110, 150, 205), 120);
  return h;
}

}  // namespace

// Photos shown in order, each held 8 frames, with 3 hand frames over the board before each
// new photo.
std::vector<cv::Mat> game_video_frames(const std::vector<cv::Mat>& views) {
  std::vector<cv::Mat> frames;
  for (size_t i = 0; i < views.size(); ++i) {
    if (i > 0) {
      for (int k = 0; k < 3; ++k) frames.push_back(with_hand(views[i - 1], k));
    }
    for (int k = 0; k < 8; ++k) frames.push_back(views[i]);
  }
  return frames;
}

std::string uci_list(const ReplayResult& r) {
  std::string read;
  for (const auto& m : r.moves) read += (read.empty() ? "" : " ") + m.uci;
  return read;
}

TEST_CASE("Video replay: real photos of a game (sequence B) as a video with hands, by --corners") {
  const std::vector<std::string> images = {
      "images/rnbqkbnr-ppp1pppp-8-3p4-8-6P1-PPPPPPBP-RNBQK1NR.jpg",
      "images/rnbqkbnr-ppp2ppp-8-3pp3-8-6P1-PPPPPPBP-RNBQK1NR.jpg",
      "images/rnbqkbnr-ppp2ppp-8-3pp3-8-5NP1-PPPPPPBP-RNBQK2R.jpg",
      "images/r1bqkbnr-ppp2ppp-2n5-3pp3-8-5NP1-PPPPPPBP-RNBQK2R.jpg",
      "images/r1bqkbnr-ppp2ppp-2n5-3pp3-8-4PNP1-PPPP1PBP-RNBQK2R.jpg"};
  const fs::path video = scratch("video_real") / "sequence_b.avi";
  write_video(video, game_video_frames(real_sequence_frames(images)), 1);
  VideoReplayOptions o;
  o.start = board::Position::from_fen("rnbqkbnr/ppp1pppp/8/3p4/8/6P1/PPPPPPBP/RNBQK1NR b KQkq - 1 2").value();
  o.corners = kCanon;
  o.sample_fps = 0;
  o.stable_frames = 3;
  // With corners the default classifier is the set learned from the first stable frame.
  auto r = replay_video(video.string(), o);
  REQUIRE_MESSAGE(r, message_of(r));
  CHECK_MESSAGE(!r->stop, r->stop->message);
  CHECK(uci_list(*r) == "e7e5 g1f3 b8c6 e2e3");
  CHECK(r->pgn.find("2... e5 3. Nf3 Nc6 4. e3") != std::string::npos);
  // The same video without corners: the grid is found on the first frame (a1 from the start
  // position's pieces) and the replay reads the same.
  VideoReplayOptions g = o;
  g.corners.reset();
  auto q = replay_video(video.string(), g);
  REQUIRE_MESSAGE(q, message_of(q));
  CHECK_MESSAGE(!q->stop, q->stop->message);
  CHECK(uci_list(*q) == "e7e5 g1f3 b8c6 e2e3");
}

TEST_CASE("Video replay: real photos from the start position (sequence A) read 5 moves, a step of "
          "two moves stops the replay with the reason, the PGN keeps the game read") {
  const std::vector<std::string> images = {
      "images/rnbqkbnr-pppppppp-8-8-8-8-PPPPPPPP-RNBQKBNR.jpg",
      "images/rnbqkbnr-pppppppp-8-8-3P4-8-PPP1PPPP-RNBQKBNR.jpg",
      "images/rnbqkbnr-ppp1pppp-8-3p4-3P4-8-PPP1PPPP-RNBQKBNR.jpg",
      "images/rnbqkbnr-ppp1pppp-8-3p4-2PP4-8-PP2PPPP-RNBQKBNR.jpg",
      "images/rnbqkbnr-ppp2ppp-4p3-3p4-2PP4-8-PP2PPPP-RNBQKBNR.jpg",
      "images/rnbqkbnr-ppp2ppp-4p3-3p4-2PP4-4P3-PP3PPP-RNBQKBNR.jpg",
      // Two plies later (...Nf6 and ...dxc4 with White's move between): not one legal move.
      "images/rnbqkb1r-ppp2ppp-4pn2-8-2pP4-4P3-PP3PPP-RNBQKBNR.jpg"};
  const fs::path dir = scratch("video_real_a");
  const fs::path video = dir / "sequence_a.avi";
  write_video(video, game_video_frames(real_sequence_frames(images)), 1);
  VideoReplayOptions o;  // the start position, by default
  o.corners = kCanon;
  o.sample_fps = 0;
  o.stable_frames = 3;
  o.classifier = ReaderClassifier::kSet;
  auto r = replay_video(video.string(), o);
  REQUIRE_MESSAGE(r, message_of(r));
  CHECK(uci_list(*r) == "d2d4 d7d5 c2c4 e7e6 e2e3");
  REQUIRE(r->stop);
  MESSAGE(r->stop->message);
  CHECK(r->stop->code == ReplayErrorCode::kFrame);
  CHECK(r->stop->message.find("video frame") != std::string::npos);
  CHECK(r->pgn.find("1. d4 d5 2. c4 e6 3. e3 *") != std::string::npos);

  // The renderer's classifier on the same real video, for comparison: it does not get through.
  VideoReplayOptions rend = o;
  rend.classifier = ReaderClassifier::kRenderer;
  auto w = replay_video(video.string(), rend);
  REQUIRE_MESSAGE(w, message_of(w));
  MESSAGE("renderer classifier: " << uci_list(*w) << " / "
                                  << (w->stop ? w->stop->message : std::string("complete")));
  CHECK(w->moves.size() < 5);
}
