#include "chessarm/board/geometry.hpp"

#include <doctest/doctest.h>

#include <limits>
#include <stdexcept>
#include <string>

using namespace chessarm::board;

namespace {

std::string rejection(const BoardGeometry& g) {
  try {
    g.validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  FAIL("validate() accepted an invalid geometry");
  return "";
}

}  // namespace

TEST_CASE("Geometry: defaults validate and square centres follow the board frame") {
  const BoardGeometry g;
  CHECK_NOTHROW(g.validate());
  CHECK(g.outer_size_m() == doctest::Approx(0.39));
  const Point3 a1 = g.p_BS(*Square::parse("a1"));
  CHECK(a1.x == doctest::Approx(0.055));
  CHECK(a1.y == doctest::Approx(0.055));
  CHECK(a1.z == 0.0);
  const Point3 h8 = g.p_BS(*Square::parse("h8"));
  CHECK(h8.x == doctest::Approx(0.335));
  CHECK(h8.y == doctest::Approx(0.335));
  const Point3 e2 = g.p_BS(*Square::parse("e2"));
  CHECK(e2.x == doctest::Approx(0.035 + 4.5 * 0.04));
  CHECK(e2.y == doctest::Approx(0.035 + 1.5 * 0.04));
  for (int i = 0; i < 64; ++i) {
    const Point3 c = g.p_BS(Square(i));
    CHECK(g.square_at(c.x, c.y) == Square(i));
    CHECK(g.square_at(c.x + 0.019, c.y - 0.019) == Square(i));
  }
  CHECK_FALSE(g.square_at(0.01, 0.2).has_value());  // in the border
  CHECK_FALSE(g.square_at(0.2, 0.38).has_value());
}

TEST_CASE("Geometry: default tags sit in the border, ids 0..7, corners then mid-edges") {
  const BoardGeometry g;
  REQUIRE(g.tags.size() == 8);
  CHECK(g.tag_family == "tag36h11");
  for (int i = 0; i < 8; ++i) CHECK(g.tags[static_cast<size_t>(i)].id == i);
  CHECK(g.tags[0].p_BM.x == doctest::Approx(0.0175));
  CHECK(g.tags[0].p_BM.y == doctest::Approx(0.0175));
  CHECK(g.tags[2].p_BM.x == doctest::Approx(0.3725));
  CHECK(g.tags[6].p_BM.x == doctest::Approx(0.195));  // rank-8 side, middle
  CHECK(g.tags[6].p_BM.y == doctest::Approx(0.3725));
  const auto c = BoardGeometry::tag_corners_B(g.tags[0]);
  CHECK(c[0].x == doctest::Approx(0.005));
  CHECK(c[0].y == doctest::Approx(0.005));
  CHECK(c[2].x == doctest::Approx(0.030));
  CHECK(c[2].y == doctest::Approx(0.030));
  // Yaw 90 deg rotates the corners counter-clockwise: bottom-left goes to bottom-right.
  TagPlacement t = g.tags[0];
  t.yaw_rad = 1.5707963267948966;
  const auto r = BoardGeometry::tag_corners_B(t);
  CHECK(r[0].x == doctest::Approx(0.030));
  CHECK(r[0].y == doctest::Approx(0.005));
}

TEST_CASE("Geometry: tray and reserve slots lie outside the board") {
  const BoardGeometry g;
  CHECK(g.tray_slots_B.size() == 32);
  for (const Point3& p : g.tray_slots_B) CHECK(p.x > g.outer_size_m());
  CHECK(g.reserve_slots.size() == 10);
  for (const ReserveSlot& s : g.reserve_slots) {
    CHECK(s.p_B.x < 0.0);
    CHECK(s.piece.type != PieceType::kKing);
  }
  CHECK(g.piece(PieceType::kKing).height_m > g.piece(PieceType::kPawn).height_m);
}

TEST_CASE("Geometry: validate names the field, the value and the rule") {
  BoardGeometry g;
  g.square_size_m = -0.04;
  CHECK(rejection(g) == "board.square_size_m = -0.04: must be a finite number > 0");
  g = BoardGeometry();
  g.border_width_m = 0.0;
  CHECK(rejection(g).rfind("board.border_width_m = 0: must be", 0) == 0);
  g = BoardGeometry();
  g.pieces[static_cast<size_t>(PieceType::kQueen)].grasp_height_m = 0.07;
  CHECK(rejection(g) ==
        "board.pieces.queen.grasp_height_m = 0.07: must be below the piece "
        "height 0.065 m");
  g = BoardGeometry();
  g.pieces[static_cast<size_t>(PieceType::kRook)].base_diameter_m = 0.05;
  CHECK(rejection(g).find("board.pieces.rook.base_diameter_m = 0.05: must be smaller") == 0);
  g = BoardGeometry();
  g.tags[3].id = 1;
  CHECK(rejection(g) == "board.tags[3].id = 1: duplicates tags[1].id");
  g = BoardGeometry();
  g.tags[4].p_BM.y = 0.06;  // into the squares
  CHECK(rejection(g).find("board.tags[4].p_BM = (0.195, 0.06, 0): tag corner") == 0);
  CHECK(rejection(g).find("covers the squares") != std::string::npos);
  g = BoardGeometry();
  g.tags[4].size_m = 0.05;  // wider than the border
  CHECK(rejection(g).find("board.tags[4].") == 0);
  g = BoardGeometry();
  g.tray_slots_B[5] = {0.2, 0.2, 0.0};
  CHECK(rejection(g) == "board.tray_slots_B[5] = (0.2, 0.2, 0): is on or within one base "
                        "radius of the board outline [0, 0.39] m (slots must lie outside the "
                        "board)");
  g = BoardGeometry();
  g.tray_slots_B[1] = g.tray_slots_B[0];
  CHECK(rejection(g).find("board.tray_slots_B[1] = (0.42, 0.36, 0): only 0 m from "
                          "tray_slots_B[0]") == 0);
  g = BoardGeometry();
  g.reserve_slots[0].piece.type = PieceType::kKing;
  CHECK(rejection(g) == "board.reserve_slots[0].piece = white king: must be a knight, bishop, "
                        "rook or queen (promotion pieces)");
  g = BoardGeometry();
  g.thickness_m = std::numeric_limits<double>::quiet_NaN();
  CHECK(rejection(g).find("board.thickness_m = nan") == 0);
}
