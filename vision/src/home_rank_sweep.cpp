// The home-rank order check over rendered Chess960 starts (home_rank_sweep.hpp).
#include "chessarm/vision/home_rank_sweep.hpp"

#include <algorithm>
#include <random>
#include <string>

#include "chessarm/vision/board_pose.hpp"
#include "chessarm/vision/renderer.hpp"
#include "chessarm/vision/replay.hpp"
#include "chessarm/vision/scene.hpp"
#include "chessarm/vision/tags.hpp"

namespace chessarm::vision {
namespace {

using board::PieceType;

// The first square of `rank` holding `type` of `colour`, from file `from` on.
std::optional<board::Square> find_on(const board::Position& p, int rank, board::Color colour,
                                     PieceType type, int skip = 0) {
  for (int f = 0; f < 8; ++f) {
    const board::Square s = board::Square::at(f, rank);
    const auto pc = p.piece_on(s);
    if (pc && pc->color == colour && pc->type == type && skip-- == 0) return s;
  }
  return std::nullopt;
}

}  // namespace

HomeRankSweepReport run_home_rank_sweep(const HomeRankSweepOptions& o) {
  HomeRankSweepReport report;
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto range = [&](double a, double b) { return a + (b - a) * u(rng); };
  Renderer renderer;
  TagDetector detector;
  const board::BoardGeometry g;
  const double L = g.outer_size_m();
  const std::array<std::pair<PieceType, PieceType>, 3> kinds = {
      {{PieceType::kKnight, PieceType::kBishop},
       {PieceType::kKing, PieceType::kRook},
       {PieceType::kQueen, PieceType::kKing}}};
  for (int k = 0; k < o.starts; ++k) {
    const int number = static_cast<int>(u(rng) * 960) % 960;
    const board::Position start = board::Position::chess960_start(number);
    const Eigen::Isometry3d X_CB =
        o.play_view ? look_at({0.195, 0.115, 0.80}, {0.195, 0.195, 0.0})
                    : look_at({L / 2 + range(-o.side_max_m, o.side_max_m),
                               L / 2 - range(o.back_min_m, o.back_max_m),
                               range(o.height_min_m, o.height_max_m)},
                              {L / 2, L / 2, 0});
    const RenderOptions ro = random_sweep_light(range, o.gradient_max, o.noise_max);
    const double jitter = range(0.0, o.jitter_max_m);
    const std::string name = "start " + std::to_string(number);
    // One frame of the start with the pieces on `swap` exchanged, checked against the start.
    const auto check = [&](std::optional<std::pair<board::Square, board::Square>> swap,
                           uint64_t seed) -> std::optional<HomeRankCheck> {
      RenderOptions r = ro;
      r.seed = seed;
      SceneDescription scene = jittered_scene(start, g, jitter, seed);
      if (swap) {
        for (PhysicalPiece& p : scene.pieces) {
          const auto s = g.square_at(p.x_m, p.y_m);
          if (s == swap->first) {
            p.piece = *start.piece_on(swap->second);
          } else if (s == swap->second) {
            p.piece = *start.piece_on(swap->first);
          }
        }
      }
      const cv::Mat img = renderer.render(scene, o.camera, X_CB, r);
      const auto pose = locate_board(img, o.camera, g, detector);
      if (!pose) {
        report.failures.push_back(name + ": board not located: " + pose.error().message);
        return std::nullopt;
      }
      return check_home_ranks(img, o.camera, pose->X_CB, g, start, o.check);
    };
    const uint64_t base = o.seed * 100003 + static_cast<uint64_t>(k) * 17;
    if (const auto c = check(std::nullopt, base)) {
      ++report.right_setups;
      report.right_accepted += c->ok() ? 1 : 0;
      for (const auto& r : c->ranks) {
        report.max_right_margin = std::max(report.max_right_margin, r.relative_margin());
        report.margins.emplace_back(-1, r.relative_margin());
      }
      if (!c->ok()) report.failures.push_back(name + " set up right: refused (" + c->differences() + ")");
    }
    const board::Color colour = k % 2 == 0 ? board::Color::kWhite : board::Color::kBlack;
    const int rank = colour == board::Color::kWhite ? 0 : 7;
    for (size_t kind = 0; kind < kinds.size(); ++kind) {
      const auto a = find_on(start, rank, colour, kinds[kind].first, static_cast<int>(u(rng) * 2) % 2);
      const auto b = find_on(start, rank, colour, kinds[kind].second, static_cast<int>(u(rng) * 2) % 2);
      const auto sa = a ? a : find_on(start, rank, colour, kinds[kind].first);
      const auto sb = b ? b : find_on(start, rank, colour, kinds[kind].second);
      if (!sa || !sb) continue;
      const board::Piece pa = *start.piece_on(*sa), pb = *start.piece_on(*sb);
      const std::string what = name + (colour == board::Color::kWhite ? " white " : " black ") +
                               sa->to_string() + "<->" + sb->to_string();
      const auto c = check(std::make_pair(*sa, *sb), base + 1 + kind);
      if (!c) continue;
      ++report.swapped[kind];
      double margin = 0;
      for (const auto& r : c->ranks) {
        if (r.color == colour) margin = r.relative_margin();
      }
      report.min_swapped_margin = std::min(report.min_swapped_margin, margin);
      report.margins.emplace_back(static_cast<int>(kind), margin);
      if (c->ok()) {
        report.failures.push_back(what + ": accepted (margin " + std::to_string(margin) + ")");
        continue;
      }
      ++report.refused[kind];
      const auto first = std::min(*sa, *sb, [](board::Square x, board::Square y) { return x.index() < y.index(); });
      const auto second = first == *sa ? *sb : *sa;
      const board::Piece at_first = first == *sa ? pa : pb, at_second = first == *sa ? pb : pa;
      const std::string want = first.to_string() + " expected " + at_first.to_char() + " seen " +
                               at_second.to_char() + ", " + second.to_string() + " expected " +
                               at_second.to_char() + " seen " + at_first.to_char();
      if (c->differences() == want) {
        ++report.named[kind];
      } else {
        report.failures.push_back(what + ": refused naming " + c->differences());
      }
    }
  }
  return report;
}

}  // namespace chessarm::vision
