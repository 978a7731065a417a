// The home ranks' order of piece types at start-up (piece_types.hpp): the arrangement search on
// given costs, and the silhouette check on renders of the play loop's camera.
#include <doctest/doctest.h>

#include <cstdio>
#include <string>
#include <utility>

#include "chessarm/test/message_of.hpp"
#include "chessarm/vision/board_pose.hpp"
#include "chessarm/vision/piece_types.hpp"
#include "chessarm/vision/renderer.hpp"
#include "chessarm/vision/scene.hpp"
#include "chessarm/vision/tags.hpp"
#include "pose_fixture.hpp"

using chessarm::test::message_of;
using namespace chessarm;
using namespace chessarm::vision;
using chessarm::vision::testing::play_view;
using board::PieceType;

namespace {

// `start` with the pieces on squares a and b swapped.
board::Position swapped(const board::Position& start, const char* a, const char* b) {
  const auto sa = board::Square::parse(a).value(), sb = board::Square::parse(b).value();
  std::string placement;
  for (int r = 7; r >= 0; --r) {
    int gap = 0;
    for (int f = 0; f < 8; ++f) {
      board::Square s = board::Square::at(f, r);
      if (s == sa) {
        s = sb;
      } else if (s == sb) {
        s = sa;
      }
      const auto p = start.piece_on(s);
      if (!p) {
        ++gap;
        continue;
      }
      if (gap > 0) placement += std::to_string(gap);
      gap = 0;
      placement += p->to_char();
    }
    if (gap > 0) placement += std::to_string(gap);
    if (r > 0) placement += '/';
  }
  auto p = board::Position::from_fen(placement + " w - - 0 1", board::Variant::kChess960);
  REQUIRE_MESSAGE(p, message_of(p));
  return *p;
}

// Renders `shown` and checks it against `expected` at the tag-located pose.
HomeRankCheck check_render(const board::Position& shown, const board::Position& expected,
                           uint64_t seed) {
  const auto cam = testing::shipped_sim_camera();
  const board::BoardGeometry g;
  RenderOptions ro;
  ro.noise_sigma = 2.0;
  ro.light_dir_B = {-0.3, -0.4, 1.0};
  ro.seed = seed;
  const cv::Mat img = render(SceneDescription::from_position(shown, g), cam, play_view(), ro);
  TagDetector det;
  auto pose = locate_board(img, cam, g, det);
  REQUIRE_MESSAGE(pose, message_of(pose));
  return check_home_ranks(img, cam, pose->X_CB, g, expected);
}

void print(const char* what, const HomeRankCheck& c) {
  for (const auto& r : c.ranks) {
    std::printf("%s: %s rank margin %.3f (expected %.0f, best %.0f px; square %.0f px^2)\n", what,
                r.color == board::Color::kWhite ? "white" : "black", r.relative_margin(),
                r.fit.expected_cost, r.fit.best_cost, r.square_area_px);
  }
}

}  // namespace

TEST_CASE("Arrangement: the cheapest order of the multiset wins, ties keep the expected order") {
  // Slots 0..3 expected R N N R; per-slot costs that prefer N R R N, plus a pair term.
  ArrangementCosts costs;
  const auto one = [](int slot, PieceType cheap) {
    ArrangementCosts::Term t{{slot}, std::vector<double>(6, 1.0)};
    t.table[static_cast<size_t>(cheap)] = 0.0;
    return t;
  };
  costs.terms = {one(0, PieceType::kKnight), one(1, PieceType::kRook), one(2, PieceType::kRook),
                 one(3, PieceType::kKnight)};
  const std::vector<PieceType> expected = {PieceType::kRook, PieceType::kKnight, PieceType::kKnight,
                                           PieceType::kRook};
  const ArrangementFit fit = fit_arrangement(costs, expected);
  CHECK(fit.expected_cost == doctest::Approx(4.0));
  CHECK(fit.best_cost == doctest::Approx(0.0));
  CHECK(fit.best == std::vector<PieceType>{PieceType::kKnight, PieceType::kRook, PieceType::kRook,
                                           PieceType::kKnight});
  CHECK(fit.margin() == doctest::Approx(4.0));
  // All orders cost the same: the expected one is kept.
  const ArrangementFit flat = fit_arrangement(ArrangementCosts{}, expected);
  CHECK(flat.best == expected);
  CHECK(flat.margin() == 0.0);
  HomeRankOptions o;
  o.refuse_margin = 0;
  CHECK_THROWS_WITH_AS(o.validate(), doctest::Contains("home_ranks.refuse_margin"),
                       std::invalid_argument);
}

TEST_CASE("Home ranks: a Chess960 array set up right is accepted, one with two pieces swapped is refused naming them") {
  const board::Position start = board::Position::chess960_start(404);  // RBBQNNKR
  const HomeRankCheck right = check_render(start, start, 1);
  print("404 right", right);
  REQUIRE(right.ranks.size() == 2);
  CHECK(right.ok());
  // White's b1 bishop and e1 knight swapped on the board.
  const HomeRankCheck nb = check_render(swapped(start, "b1", "e1"), start, 2);
  print("404 b1<->e1", nb);
  CHECK_FALSE(nb.ok());
  CHECK(nb.differences() == "b1 expected B seen N, e1 expected N seen B");
}

TEST_CASE("Home ranks: the standard start with Black's king and queen swapped is refused") {
  const board::Position start = board::Position::start();
  const HomeRankCheck kq = check_render(swapped(start, "d8", "e8"), start, 3);
  print("standard d8<->e8", kq);
  CHECK_FALSE(kq.ok());
  CHECK(kq.differences() == "d8 expected q seen k, e8 expected k seen q");
  const HomeRankCheck nb = check_render(swapped(start, "b1", "c1"), start, 4);
  print("standard b1<->c1", nb);
  CHECK(nb.differences() == "b1 expected N seen B, c1 expected B seen N");
}
