#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "chessarm/test/message_of.hpp"
#include "chessarm/vision/board_pose.hpp"
#include "chessarm/vision/squares.hpp"
#include "chessarm/vision/tags.hpp"
#include "pose_fixture.hpp"

using chessarm::test::message_of;

using namespace chessarm;
using namespace chessarm::vision;
using namespace chessarm::vision::testing;

namespace {

struct RimCase {
  const char* fen;      // the position, the tipped piece included (standing on `square`)
  const char* square;   // where the piece stood before it tipped over
  double yaw_deg;       // toward where its top fell
  bool oblique;
  double base_r;        // its base's centre this many base radii from the square centre
};

// Renders `fen` with the piece of `square` tipped over (the physical world's `tip`: it pivots
// on its base's rim, so the base's centre ends up to one base radius from the square centre
// toward yaw, the top further out) and counts what find_lying_pieces reports: whether the
// square is flagged, and the flags elsewhere, not counting a square the lying piece covers (a
// queen tipped toward a pawn two squares away lies across it). Prints one line.
struct RimResult {
  bool found = false;
  int false_flags = 0;
};

RimResult check_rim_case(const RimCase& rc, uint64_t seed) {
  const auto cam = shipped_sim_camera();
  const board::BoardGeometry g;
  const auto pos = fen(rc.fen);
  const board::Square sq = board::Square::parse(rc.square).value();
  const auto piece = pos.piece_on(sq).value();
  const auto& dims = g.piece(piece.type);
  SceneDescription scene = SceneDescription::from_position(pos, g);
  const auto c = g.p_BS(sq);
  const double yaw = rc.yaw_deg * std::numbers::pi / 180;
  const Eigen::Vector2d u(std::cos(yaw), std::sin(yaw));
  const Eigen::Vector2d base =
      Eigen::Vector2d(c.x, c.y) + rc.base_r * 0.5 * dims.base_diameter_m * u;
  for (auto& p : scene.pieces) {
    if (std::abs(p.x_m - c.x) < 1e-9 && std::abs(p.y_m - c.y) < 1e-9) {
      p = {piece, base.x(), base.y(), false, yaw};
    }
  }
  RenderOptions ro;
  ro.noise_sigma = 2.0;
  ro.seed = seed;
  const Eigen::Isometry3d X_CB = rc.oblique ? oblique_view() : play_view();
  const cv::Mat img = render(scene, cam, X_CB, ro);
  TagDetector det;
  auto located = locate_board(img, cam, g, det);
  REQUIRE_MESSAGE(located, message_of(located));
  const auto pieces = square_pieces(pos);
  RimResult out;
  std::string flagged;
  for (const auto& s : find_lying_pieces(img, cam, located->X_CB, g, pieces)) {
    flagged += s.square.to_string() + " ";
    const auto o = g.p_BS(s.square);
    const Eigen::Vector2d q(o.x, o.y);
    const double along = std::clamp((q - base).dot(u), 0.0, dims.height_m);
    const bool covered = (q - base - along * u).norm() < 0.5 * g.square_size_m;
    if (s.square == sq) {
      out.found = true;
    } else if (!covered) {
      ++out.false_flags;
    }
  }
  for (const auto& s : lying_scores(img, cam, located->X_CB, g, pieces)) {
    if (s.square != sq) continue;
    std::printf("%s %c yaw %4.0f base %.2f R %-7s: body %2d of %2d, base %2d of %2d, shape %6.3f; flagged %s\n",
                rc.square, piece.to_char(), rc.yaw_deg, rc.base_r, rc.oblique ? "oblique" : "play",
                s.hits, s.points, s.base_board, s.base_points, s.shape_gain, flagged.c_str());
  }
  return out;
}

void check_rim_cases(const std::vector<RimCase>& cases) {
  int found = 0, false_flags = 0;
  uint64_t seed = 1;
  for (const auto& rc : cases) {
    const RimResult r = check_rim_case(rc, seed++);
    found += r.found ? 1 : 0;
    false_flags += r.false_flags;
  }
  std::printf("tipped over the rim: found %d of %zu, false flags %d\n", found, cases.size(),
              false_flags);
  CHECK(found == static_cast<int>(cases.size()));
  CHECK(false_flags == 0);
}

// The soak's case: after 1. d4 Nf6 2. Nf3 e6 3. Bf4 c5 4. c3 d5 the black pawn on d5 tipped
// toward the white pawn on d4 and lies propped on it, its base's centre a third of its radius
// off d5's centre (the physical world drew it so): the rings fit it as a pawn standing 10 mm
// toward d4, its head hidden in d4's silhouette; only its whole shape shows it lying.
const char* kSoakGame = "rnbqkb1r/pp3ppp/4pn2/2pp4/3P1B2/2P2N2/PP2PPPP/RN1QKB1R w KQkq - 0 5";

}  // namespace

TEST_CASE("Lying: a pawn tipped against its neighbour is found (the rings alone miss it)") {
  check_rim_cases({{kSoakGame, "d5", -90, false, 0.33},
                   {kSoakGame, "d5", -90, true, 0.33},
                   {kSoakGame, "d5", -90, false, 1.0},
                   {kSoakGame, "d5", -90, true, 1.0}});
}

TEST_SUITE("slow") {
  TEST_CASE("Lying: every piece type tipped over its base rim on d4 is found, six yaws, two views") {
    std::vector<RimCase> cases;
    for (const bool oblique : {false, true}) {
      for (const double yaw : {0.0, 45.0, 90.0, -90.0, 180.0, -135.0}) {
        for (const char* f : {"rnbqkbnr/pppppppp/8/8/3Q4/4P3/PPPP1PPP/RNB1KBNR w KQkq - 0 1",
                              "rnbqkbnr/ppp1pppp/8/8/3p4/4P3/PPPP1PPP/RNBQKBNR w KQkq - 0 1",
                              "rnbqkbnr/pppppppp/8/8/3N4/4P3/PPPP1PPP/R1BQKBNR w KQkq - 0 1",
                              "rn1qkbnr/pppppppp/8/8/3b4/4P3/PPPP1PPP/RNBQKBNR w KQkq - 0 1",
                              "1nbqkbnr/pppppppp/8/8/3r4/4P3/PPPP1PPP/RNBQKBNR w KQk - 0 1",
                              "rnbqkbnr/pppppppp/8/8/3K4/4P3/PPPP1PPP/RNBQ1BNR w kq - 0 1",
                              "rnbqkbnr/pppppppp/8/8/3P4/8/PPP1PPPP/RNBQKBNR w KQkq - 0 1",
                              "rnbqkb1r/pppppppp/8/8/3n4/4P3/PPPP1PPP/RNBQKBNR w KQkq - 0 1"}) {
          for (const double base_r : {0.33, 1.0}) cases.push_back({f, "d4", yaw, oblique, base_r});
        }
      }
    }
    check_rim_cases(cases);
  }
}
