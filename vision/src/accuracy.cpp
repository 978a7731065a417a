#include "chessarm/vision/accuracy.hpp"

#include <filesystem>
#include <random>
#include <string>
#include <utility>

#include <opencv2/imgcodecs.hpp>

#include "chessarm/board/notation.hpp"
#include "chessarm/vision/game_reader.hpp"
#include "chessarm/vision/renderer.hpp"
#include "chessarm/vision/replay.hpp"
#include "chessarm/vision/scene.hpp"

namespace chessarm::vision {

AccuracyReport run_accuracy_sweep(const AccuracyOptions& o) {
  AccuracyReport report;
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto range = [&](double a, double b) { return a + (b - a) * u(rng); };
  Renderer renderer;
  const board::BoardGeometry g;
  const double L = g.outer_size_m();
  for (int game = 0; game < o.games; ++game) {
    const Eigen::Isometry3d X_CB =
        look_at({L / 2 + range(-o.side_max_m, o.side_max_m),
                 L / 2 - range(o.back_min_m, o.back_max_m), range(o.height_min_m, o.height_max_m)},
                {L / 2, L / 2, 0});
    const RenderOptions ro = random_sweep_light(range, o.gradient_max, o.noise_max);
    const double jitter = range(0.0, o.jitter_max_m);
    GameReaderOptions gro;
    gro.tags.quad_decimate = o.quad_decimate;
    GameReader reader(o.camera, g, board::Position::start(), gro);
    board::Position pos = board::Position::start();
    uint64_t frame_seed = o.seed * 1000003 + static_cast<uint64_t>(game) * 101;
    const auto shoot = [&](const board::Position& p, int ply) {
      const uint64_t scene_seed =
          o.seed * 7777 + static_cast<uint64_t>(game) * 131 + static_cast<uint64_t>(ply);
      const auto scene = jittered_scene(p, g, jitter, scene_seed);
      RenderOptions r = ro;
      r.seed = ++frame_seed;
      return renderer.render(scene, o.camera, X_CB, r);
    };
    // Start position: two frames to settle.
    bool ok = true;
    for (int k = 0; k < 2 && ok; ++k) {
      auto r = reader.feed(shoot(pos, 0));
      if (!r) {
        report.failures.push_back("game " + std::to_string(game) + " start: " + r.error().message);
        ok = false;
      }
    }
    cv::Mat last_frame;
    for (int ply = 1; ok && ply <= o.plies_per_game; ++ply) {
      const auto moves = pos.legal_moves();
      if (moves.empty()) break;
      const auto pick = static_cast<size_t>(u(rng) * static_cast<double>(moves.size()));
      const board::Move truth = moves[pick % moves.size()];
      const board::Position next = pos.play(truth);
      ++report.plies;
      std::optional<board::Move> accepted;
      std::string reason;
      std::string waiting;  // the reader's last "not stable yet" reason
      std::vector<cv::Mat> shots;
      for (int k = 0; k < 2 && !accepted && reason.empty(); ++k) {
        const cv::Mat img = shoot(next, ply);
        shots.push_back(img);
        auto r = reader.feed(img);
        if (!r && r.error().code == ReaderErrorCode::kPromotionPiece) {
          r = reader.feed(img, truth.promotion);
        }
        if (!r) {
          reason = r.error().message;
        } else if (r->kind == FrameResult::Kind::kMove) {
          accepted = r->move;
        } else if (r->kind == FrameResult::Kind::kWaiting) {
          waiting = r->reason;
        }
      }
      if (!(accepted && *accepted == truth) && !o.failure_dir.empty()) {
        std::filesystem::create_directories(o.failure_dir);
        const std::string stem = o.failure_dir + "/g" + std::to_string(game) + "_p" +
                                 std::to_string(ply) + "_";
        if (!last_frame.empty()) cv::imwrite(stem + "0.png", last_frame);
        for (size_t k = 0; k < shots.size(); ++k) {
          cv::imwrite(stem + std::to_string(k + 1) + ".png", shots[k]);
        }
      }
      if (!shots.empty()) last_frame = shots.back();
      const std::string tag = "game " + std::to_string(game) + " ply " + std::to_string(ply) +
                              " " + board::to_uci(truth) + ": ";
      if (accepted && *accepted == truth) {
        ++report.correct;
      } else if (accepted) {
        ++report.wrong;
        report.failures.push_back(tag + "WRONG, accepted " + board::to_uci(*accepted));
        ok = false;
      } else {
        ++report.refused;
        std::string failure = tag;
        if (reason.empty()) {
          failure.append("no move after 2 frames (").append(waiting).append(")");
        } else {
          failure += reason;
        }
        failure.append(" [before: ").append(pos.to_fen()).append("]");
        report.failures.push_back(std::move(failure));
        ok = false;
      }
      pos = next;
    }
  }
  return report;
}

}  // namespace chessarm::vision
