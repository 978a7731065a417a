#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>

#include "chessarm/test/message_of.hpp"
#include "chessarm/vision/board_pose.hpp"
#include "chessarm/vision/replay.hpp"
#include "chessarm/vision/squares.hpp"
#include "chessarm/vision/tags.hpp"
#include "pose_fixture.hpp"

using chessarm::test::message_of;

using namespace chessarm;
using namespace chessarm::vision;
using namespace chessarm::vision::testing;

namespace {

Eigen::Isometry3d locate(const cv::Mat& img, const CameraModel& cam, const board::BoardGeometry& g) {
  TagDetector det;
  auto pose = locate_board(img, cam, g, det);
  REQUIRE_MESSAGE(pose, message_of(pose));
  return pose->X_CB;
}

// A position with a queen moved out to d4 (1. e3, Qd4), without that queen; the piece under
// test goes on d4.
const char* kAroundD4 = "rnbqkbnr/pppppppp/8/8/8/4P3/PPPP1PPP/RNB1KBNR w KQkq - 0 1";

std::string flagged(const std::vector<LyingScore>& found) {
  std::string out;
  for (const auto& f : found) out += f.square.to_string() + " ";
  return out;
}

}  // namespace

TEST_CASE("Lying: options are validated with the field named") {
  LyingOptions o;
  o.min_hit_fraction = 0;
  CHECK_THROWS_WITH_AS(o.validate(), doctest::Contains("lying.min_hit_fraction"),
                       std::invalid_argument);
  o = {};
  o.placement_tolerance_m = -0.001;
  CHECK_THROWS_WITH_AS(o.validate(), doctest::Contains("lying.placement_tolerance_m"),
                       std::invalid_argument);
  o = {};
  o.min_points = 0;
  CHECK_THROWS_WITH_AS(o.validate(), doctest::Contains("lying.min_points"), std::invalid_argument);
}

namespace {

struct LyingCase {
  bool oblique;
  board::PieceType type;
  board::Color colour;
  double yaw_deg;
};

// Renders each case (the piece lying with its middle on d4 of kAroundD4) and checks that d4,
// and only d4, is reported lying. Prints one line per case.
void check_lying_cases(const std::vector<LyingCase>& cases) {
  const auto cam = shipped_sim_camera();
  const board::BoardGeometry g;
  const auto base = fen(kAroundD4);
  const board::Square d4 = board::Square::parse("d4").value();
  const auto c = g.p_BS(d4);
  int found = 0, total = 0, false_flags = 0;
  for (const auto& [oblique, type, colour, yaw_deg] : cases) {
    const Eigen::Isometry3d X_CB = oblique ? oblique_view() : play_view();
    const board::Piece piece{colour, type};
    SceneDescription scene = SceneDescription::from_position(base, g);
    const double yaw = yaw_deg * std::numbers::pi / 180, h = 0.5 * g.piece(type).height_m;
    scene.pieces.push_back({piece, c.x - h * std::cos(yaw), c.y - h * std::sin(yaw), false, yaw});
    RenderOptions ro;
    ro.noise_sigma = 2.0;
    ro.seed = static_cast<uint64_t>(total) + 1;
    const cv::Mat img = render(scene, cam, X_CB, ro);
    SquarePieces pieces = square_pieces(base);
    pieces[static_cast<size_t>(d4.index())] = piece;
    const Eigen::Isometry3d X = locate(img, cam, g);
    const auto scores = lying_scores(img, cam, X, g, pieces);
    const auto lying = find_lying_pieces(img, cam, X, g, pieces);
    double d4_fraction = 0, other = 0, other_base = 0;
    int d4_points = 0, d4_base = 0, d4_base_points = 0;
    for (const auto& s : scores) {
      if (s.square == d4) {
        d4_fraction = s.fraction(), d4_points = s.points;
        d4_base = s.base_board, d4_base_points = s.base_points;
      } else if (s.points >= LyingOptions{}.min_points) {
        other = std::max(other, s.fraction());
      }
      if (s.square != d4 && s.base_points > 0) {
        other_base = std::max(other_base, static_cast<double>(s.base_board) / s.base_points);
      }
    }
    const bool hit = !lying.empty() && lying.front().square == d4;
    found += hit ? 1 : 0;
    false_flags += static_cast<int>(lying.size()) - (hit ? 1 : 0);
    ++total;
    std::printf("%-8s %c yaw %4.0f: d4 %.2f of %2d, base %2d of %2d; others max %.2f, base %.2f; flagged %s\n",
                oblique ? "oblique" : "play", piece.to_char(), yaw_deg, d4_fraction, d4_points,
                d4_base, d4_base_points, other, other_base, flagged(lying).c_str());
  }
  std::printf("found %d of %d, false flags %d\n", found, total, false_flags);
  CHECK(found == total);
  CHECK(false_flags == 0);
}

std::vector<LyingCase> all_cases() {
  std::vector<LyingCase> out;
  for (const bool oblique : {false, true}) {
    for (const auto type : {board::PieceType::kQueen, board::PieceType::kRook,
                            board::PieceType::kBishop, board::PieceType::kKnight,
                            board::PieceType::kPawn, board::PieceType::kKing}) {
      for (const auto colour : {board::Color::kWhite, board::Color::kBlack}) {
        for (const double yaw_deg : {0.0, 45.0, 90.0, -90.0, 180.0}) {
          out.push_back({oblique, type, colour, yaw_deg});
        }
      }
    }
  }
  return out;
}

}  // namespace

TEST_CASE("Lying: a piece lying across its square is found, the hardest cases") {
  // Short pieces lying toward the oblique camera (their body hides inside the standing
  // silhouette; only the base ring sees them), a knight and a pawn lying away from it (the
  // rings fit them standing off centre; only the whole-shape fit sees them), a queen along and
  // across the play camera's view.
  using board::Color;
  using board::PieceType;
  check_lying_cases({{true, PieceType::kPawn, Color::kWhite, -90},
                     {true, PieceType::kPawn, Color::kBlack, -90},
                     {true, PieceType::kKnight, Color::kWhite, -90},
                     {true, PieceType::kKnight, Color::kBlack, -90},
                     {true, PieceType::kBishop, Color::kBlack, -90},
                     {true, PieceType::kBishop, Color::kBlack, 180},
                     {true, PieceType::kKnight, Color::kWhite, 90},
                     {true, PieceType::kPawn, Color::kBlack, 45},
                     {false, PieceType::kQueen, Color::kWhite, 90},
                     {false, PieceType::kQueen, Color::kBlack, 0}});
}

TEST_SUITE("slow") {
  TEST_CASE("Lying: every piece type lying across d4 is found at five yaws, both colours, two views") {
    check_lying_cases(all_cases());
  }
}

namespace {

// Counts the pieces reported lying in normal positions: 3 positions x 2 views x 2 lights, then
// `random_views` views drawn like the accuracy sweep's. Prints the worst scores.
void check_normal_positions(int random_views) {
  const auto cam = shipped_sim_camera();
  const board::BoardGeometry g;
  int flags = 0, views = 0;
  double worst = 0, worst_base = 0;
  // One rendered view: its worst scores and the pieces flagged lying (printed as `label`).
  const auto check_view = [&](const cv::Mat& img, const board::Position& pos,
                              const std::string& label) {
    const auto pieces = square_pieces(pos);
    const auto X = locate(img, cam, g);
    for (const auto& s : lying_scores(img, cam, X, g, pieces)) {
      if (s.points >= LyingOptions{}.min_points) worst = std::max(worst, s.fraction());
      if (s.base_points > 0) {
        worst_base = std::max(worst_base, static_cast<double>(s.base_board) / s.base_points);
      }
    }
    const auto lying = find_lying_pieces(img, cam, X, g, pieces);
    flags += static_cast<int>(lying.size());
    for (const auto& l : lying) {
      std::printf("%s flagged %s: body %d of %d, base %d of %d\n", label.c_str(),
                  l.square.to_string().c_str(), l.hits, l.points, l.base_board, l.base_points);
    }
  };
  for (const char* text : {"r1bq1rk1/pp2bppp/2n1pn2/3p4/2PP4/2N1PN2/PP3PPP/R2QKB1R w KQ - 0 8",
                           "r2q1rk1/1b1nbppp/p2ppn2/1p6/3NP3/1BN1BP2/PPPQ2PP/2KR3R w - - 0 11",
                           "rnbqkbnr/pppppppp/8/8/3Q4/4P3/PPPP1PPP/RNB1KBNR w KQkq - 0 1"}) {
    const auto pos = fen(text);
    for (const bool oblique : {false, true}) {
      for (const uint64_t seed : {1, 2}) {
        const Eigen::Isometry3d X_CB = oblique ? oblique_view() : play_view();
        RenderOptions ro;
        ro.noise_sigma = 2.0;
        ro.seed = seed;
        ro.light_dir_B = seed == 1 ? Eigen::Vector3d(-0.2, -0.6, 1.0) : Eigen::Vector3d(0.5, 0.4, 1.0);
        ro.ambient = seed == 1 ? 0.7 : 0.3;
        ro.light_intensity = seed == 1 ? 0.45 : 1.2;
        ++views;
        check_view(render(jittered_scene(pos, g, 0.004, seed * 17), cam, X_CB, ro), pos,
                   "view " + std::to_string(views));
      }
    }
  }
  // Views drawn like the accuracy sweep's (vision/src/accuracy.cpp ranges): camera 0.65-0.80 m
  // high, 0.05-0.22 m toward the person, +-0.10 m sideways; light, ambient, gradient, noise;
  // every piece up to 4 mm off its centre.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto range = [&](double a, double b) { return a + (b - a) * u(rng); };
  const char* middlegames[] = {"r1bq1rk1/pp2bppp/2n1pn2/3p4/2PP4/2N1PN2/PP3PPP/R2QKB1R w KQ - 0 8",
                               "r2q1rk1/1b1nbppp/p2ppn2/1p6/3NP3/1BN1BP2/PPPQ2PP/2KR3R w - - 0 11",
                               "2rq1rk1/pp1bppbp/3p1np1/4n3/3NP3/1BN1BP2/PPPQ2PP/2KR3R w - - 0 12",
                               "r4rk1/1pp1qppp/p1np1n2/2b1p1B1/2B1P1b1/P1NP1N2/1PP1QPPP/R4RK1 w - - 0 10"};
  for (int v = 0; v < random_views; ++v) {
    const double L = g.outer_size_m();
    const Eigen::Isometry3d X_CB = look_at(
        {L / 2 + range(-0.10, 0.10), L / 2 - range(0.05, 0.22), range(0.65, 0.80)}, {L / 2, L / 2, 0});
    RenderOptions ro;
    ro.light_intensity = range(0.6, 1.3);
    ro.ambient = range(0.25, 0.45);
    ro.gradient = range(0.0, 0.3);
    ro.noise_sigma = range(0.0, 4.0);
    ro.light_dir_B = {range(-0.6, 0.6), range(-0.6, 0.6), 1.0};
    ro.seed = static_cast<uint64_t>(v) + 100;
    const auto pos = fen(middlegames[v % 4]);
    ++views;
    check_view(render(jittered_scene(pos, g, 0.004, static_cast<uint64_t>(v) + 7), cam, X_CB, ro),
               pos, "random view " + std::to_string(v));
  }
  std::printf("normal positions: %d views, %d flags, worst fraction %.2f, worst base %.2f\n", views,
              flags, worst, worst_base);
  CHECK(flags == 0);
}

}  // namespace

TEST_CASE("Lying: no piece of a normal position is reported lying") { check_normal_positions(8); }

TEST_SUITE("slow") {
  TEST_CASE("Lying: no piece of 300 sweep-like views of middlegames is reported lying") {
    check_normal_positions(300);
  }
}

namespace {

// Renders every piece type and colour standing upright on d4 of kAroundD4, `offset_m` off the
// square centre in eight directions (the knight's head turned with it), in both views, and
// counts the squares reported lying (none may be). Occupancy accepts a piece up to a quarter
// square (10 mm) off centre. Every `direction_step`-th direction. Prints the flagged cases.
int count_off_centre_flags(const std::vector<double>& offsets_m, int direction_step) {
  const auto cam = shipped_sim_camera();
  const board::BoardGeometry g;
  const auto base = fen(kAroundD4);
  const board::Square d4 = board::Square::parse("d4").value();
  const auto c = g.p_BS(d4);
  int flags = 0, views = 0;
  for (const bool oblique : {false, true}) {
    const Eigen::Isometry3d X_CB = oblique ? oblique_view() : play_view();
    for (const auto type : {board::PieceType::kQueen, board::PieceType::kRook,
                            board::PieceType::kBishop, board::PieceType::kKnight,
                            board::PieceType::kPawn, board::PieceType::kKing}) {
      for (const auto colour : {board::Color::kWhite, board::Color::kBlack}) {
        for (int k = 0; k < 8; k += direction_step) {
          const double a = std::numbers::pi * k / 4;
          const double r = offsets_m[static_cast<size_t>(views) % offsets_m.size()];
          const board::Piece piece{colour, type};
          SceneDescription scene = SceneDescription::from_position(base, g);
          scene.pieces.push_back({piece, c.x + r * std::cos(a), c.y + r * std::sin(a), true, a});
          RenderOptions ro;
          ro.noise_sigma = 2.0;
          ro.seed = static_cast<uint64_t>(views) + 1;
          const cv::Mat img = render(scene, cam, X_CB, ro);
          SquarePieces pieces = square_pieces(base);
          pieces[static_cast<size_t>(d4.index())] = piece;
          const auto lying = find_lying_pieces(img, cam, locate(img, cam, g), g, pieces);
          ++views;
          flags += static_cast<int>(lying.size());
          for (const auto& l : lying) {
            std::printf("%-8s %c %2.0f mm toward %3d deg: flagged %s body %d of %d, base %d of %d\n",
                        oblique ? "oblique" : "play", piece.to_char(), r * 1000, 45 * k,
                        l.square.to_string().c_str(), l.hits, l.points, l.base_board,
                        l.base_points);
          }
        }
      }
    }
  }
  std::printf("off centre: %d views, %d flags\n", views, flags);
  return flags;
}

}  // namespace

TEST_CASE("Lying: an upright piece 10 mm off its square centre is not reported lying") {
  CHECK(count_off_centre_flags({0.010}, 2) == 0);
}

TEST_SUITE("slow") {
  TEST_CASE("Lying: upright pieces 6, 8 and 10 mm off centre are not reported lying") {
    CHECK(count_off_centre_flags({0.006, 0.008, 0.010}, 1) == 0);
  }
}
