// `chessarm play --camera VIDEO` with camera.board_corners_px: a video made in the test from the
// real photos of a game (assets/testdata/real/chess-ray-vision, sequence A) is played as the
// camera. No tags, no intrinsics, no hand-eye calibration: the squares are read by a model of
// the set learned from the start position and updated after every confirmed ply, moves by what
// changed. The person's moves come from the video; the arm's moves (simulated arm, firmware
// emulator on a pty) from a scripted UCI peer playing the same game, so that the video, which
// shows them too, confirms them. A truncated video stops the game with the frame named and the
// record kept.
#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "../vision/real_data.hpp"
#include "cli_run.hpp"

namespace fs = std::filesystem;
using cli_run::Run;

namespace {

// Sequence A: the start position and five single moves.
const std::vector<std::string> kImages = {
    "images/rnbqkbnr-pppppppp-8-8-8-8-PPPPPPPP-RNBQKBNR.jpg",
    "images/rnbqkbnr-pppppppp-8-8-3P4-8-PPP1PPPP-RNBQKBNR.jpg",
    "images/rnbqkbnr-ppp1pppp-8-3p4-3P4-8-PPP1PPPP-RNBQKBNR.jpg",
    "images/rnbqkbnr-ppp1pppp-8-3p4-2PP4-8-PP2PPPP-RNBQKBNR.jpg",
    "images/rnbqkbnr-ppp2ppp-4p3-3p4-2PP4-8-PP2PPPP-RNBQKBNR.jpg",
    "images/rnbqkbnr-ppp2ppp-4p3-3p4-2PP4-4P3-PP3PPP-RNBQKBNR.jpg"};
const std::vector<std::string> kPlies = {"d2d4", "d7d5", "c2c4", "e7e6", "e2e3"};

// Each photo warped by its corners onto the fixed 800x800 view (ray_vision_in_view: the board's
// corners at a1 (100, 700), h1 (700, 700), h8 (700, 100), a8 (100, 100)). Each held 8
// frames, with 3 frames of a drawn hand (skin-coloured ellipse and arm) over the board before
// the next photo.
void write_game_video(const fs::path& file, size_t photos = kImages.size()) {
  cv::VideoWriter w(file.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0,
                    {800, 800});
  REQUIRE(w.isOpened());
  cv::Mat previous;
  for (size_t n = 0; n < photos; ++n) {
    const cv::Mat view = chessarm::vision::testing::ray_vision_in_view(kImages[n]);
    for (int k = 0; !previous.empty() && k < 3; ++k) {
      cv::Mat h = previous.clone();
      const cv::Point c(300 + 60 * k, 380 + 30 * k);
      cv::ellipse(h, c, {110, 80}, 20.0 * k, 0, 360, cv::Scalar(120, 160, 215), cv::FILLED);
      cv::line(h, c, {799, 799}, cv::Scalar(110, 150, 205), 120);
      w.write(h);
    }
    for (int k = 0; k < 8; ++k) w.write(view);
    previous = view;
  }
}

struct Played {
  Run run;
  std::vector<nlohmann::json> journal;
  std::string pgn;
};

// `camera_yaml`: the config's camera section (the board by corners unless told otherwise).
Played play_video(const fs::path& d, const fs::path& video, int max_plies = 5,
                  const std::string& camera_yaml =
                      "  board_corners_px: [100, 700, 700, 700, 700, 100, 100, 100]\n") {
  const fs::path engine = cli_run::scripted_engine(d, SCRIPTED_UCI_EXE, kPlies);
  {
    std::ofstream cfg(d / "config.yaml");
    cfg << "camera:\n" << camera_yaml;
  }
  const std::vector<std::string> args = {
      "play", "--config", (d / "config.yaml").string(), "--camera", video.string(),
      "--engine", engine.string(), "--game-dir", (d / "game").string(), "--speed", "3",
      "--max-plies", std::to_string(max_plies), "--quiet"};
  Played p{cli_run::run(CHESSARM_EXE, args, d, "play"), {}, {}};
  p.journal = cli_run::journal(d / "game");
  p.pgn = cli_run::slurp(d / "game" / "game.pgn");
  return p;
}

}  // namespace

// camera.board_grid: the grid found in the first frame, a1 told by the start position's pieces.
// The video: the start photo and the photo after d2d4; one ply.
TEST_CASE("Play: board_grid finds the board in the first frame of a real-photo video and reads the start position and d2d4") {
  const fs::path d = cli_run::scratch("recorded_grid");
  write_game_video(d / "game.avi", 2);
  const Played p = play_video(d, d / "game.avi", 1, "  board_grid: true\n");
  INFO(p.run.out << p.run.err);
  CHECK(p.run.exit_code == 5);  // --max-plies
  const std::string key = "board: found by its grid at ";
  const size_t at = p.run.out.find(key);
  REQUIRE(at != std::string::npos);
  double v[8] = {};
  REQUIRE(std::sscanf(p.run.out.c_str() + at + key.size(), "%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &v[0],
                      &v[1], &v[2], &v[3], &v[4], &v[5], &v[6], &v[7]) == 8);
  // The video's board corners (write_game_video): a1 (100, 700), h1, h8, a8.
  const double truth[8] = {100, 700, 700, 700, 700, 100, 100, 100};
  for (size_t k = 0; k < 8; ++k) {
    CAPTURE(k);
    CHECK(std::abs(v[k] - truth[k]) < 4.0);
  }
  REQUIRE(p.journal.size() == 1);
  CHECK(p.journal[0].at("uci") == "d2d4");
  CHECK(p.journal[0].at("by") == "person");
}

TEST_SUITE("slow") {
TEST_CASE("Play: a video of real photos as the camera, board by corners: the person's moves read, the arm's confirmed") {
  const fs::path d = cli_run::scratch("recorded");
  write_game_video(d / "game.avi");
  const Played p = play_video(d, d / "game.avi");
  INFO(p.run.out << p.run.err);
  CHECK(p.run.exit_code == 5);  // --max-plies
  REQUIRE(p.journal.size() == kPlies.size());
  for (size_t i = 0; i < kPlies.size(); ++i) {
    CAPTURE(i);
    CHECK(p.journal[i].at("uci") == kPlies[i]);
    CHECK(p.journal[i].at("by") == (i % 2 == 0 ? "person" : "arm"));
  }
  CHECK(p.run.out.find("hand-eye: not used") != std::string::npos);
  CHECK(p.pgn.find("1. d4 d5 2. c4 e6 3. e3") != std::string::npos);
}

TEST_CASE("Play: a truncated video as the camera stops the game naming the frame, the record kept") {
  const fs::path d = cli_run::scratch("recorded_truncated");
  write_game_video(d / "game.avi");
  fs::resize_file(d / "game.avi", fs::file_size(d / "game.avi") * 45 / 100);
  const Played p = play_video(d, d / "game.avi");
  INFO(p.run.out << p.run.err);
  CHECK(p.run.exit_code == 1);
  const std::string all = p.run.out + p.run.err;
  CHECK(all.find("cannot be decoded (the file announces") != std::string::npos);
  CHECK(all.find("truncated or damaged") != std::string::npos);
  REQUIRE_FALSE(p.journal.empty());
  REQUIRE(p.journal.size() < kPlies.size());
  for (size_t i = 0; i < p.journal.size(); ++i) CHECK(p.journal[i].at("uci") == kPlies[i]);
  CHECK(p.pgn.find("1. d4") != std::string::npos);
}
}  // TEST_SUITE("slow")
