#include <doctest/doctest.h>

#include <cmath>

#include "chessarm/board/notation.hpp"
#include "sim_test_util.hpp"

using namespace chessarm;
using sim::test::move_line;
using sim::test::top_down;

namespace {

struct PickPlace {
  sim::PhysicalGripperOutcome close, open;
  bool held_in_air = false;
  double t_end = 0.0;
};

// The planner's pick and place, by tool poses: down open over `from`, close on the piece,
// lift 8 cm, carry, down over `to`, open, up; the arm's time starts at t0 [s].
PickPlace pick_place(sim::PhysicalWorld& w, board::Square from, board::Square to,
                     double close_offset_m = 0.002, double release_height_m = 0.0,
                     double carry_s = 1.0, double t0 = 0.0) {
  const board::BoardGeometry& g = w.geometry();
  const auto piece = w.occupancy()[static_cast<std::size_t>(from.index())];
  REQUIRE(piece.has_value());
  const board::PieceDimensions& d = g.piece(piece->type);
  const board::Point3 a = g.p_BS(from), b = g.p_BS(to);
  const double zg = d.grasp_height_m, up = zg + 0.08;
  PickPlace r;
  double t = t0;
  w.move_tool(t, top_down(a.x, a.y, up));
  w.gripper_at(d.grasp_diameter_m + 0.008, top_down(a.x, a.y, up));
  t = move_line(w, t, top_down(a.x, a.y, up), top_down(a.x, a.y, zg), 0.8);
  r.close = w.gripper_at(d.grasp_diameter_m - close_offset_m, top_down(a.x, a.y, zg));
  t = move_line(w, t, top_down(a.x, a.y, zg), top_down(a.x, a.y, up), 0.8);
  r.held_in_air = w.held().has_value() && w.scene().pieces.size() == w.pieces().size() - 1;
  if (r.held_in_air) {
    // Where it is: 8 cm up, out of the camera's scene.
    const auto h = w.held();
    r.held_in_air = std::hypot(h->x_m - a.x, h->y_m - a.y) < 0.002;
  }
  t = move_line(w, t, top_down(a.x, a.y, up), top_down(b.x, b.y, up), carry_s);
  t = move_line(w, t, top_down(b.x, b.y, up), top_down(b.x, b.y, zg + release_height_m), 0.8);
  r.open = w.gripper_at(d.grasp_diameter_m + 0.008, top_down(b.x, b.y, zg + release_height_m));
  r.t_end = move_line(w, t, top_down(b.x, b.y, zg + release_height_m), top_down(b.x, b.y, up), 0.8);
  return r;
}

board::Square sq(const char* s) { return *board::Square::parse(s); }

}  // namespace

TEST_CASE("PhysicalWorld: the fingers pick the e2 pawn by friction and put it upright on e4") {
  sim::PhysicalWorld w = sim::test::make_world();
  w.reset(board::Position::start());
  const PickPlace r = pick_place(w, sq("e2"), sq("e4"));
  CHECK(r.close.closed);
  REQUIRE(r.close.piece.has_value());
  CHECK(r.close.piece->type == board::PieceType::kPawn);
  CHECK(r.close.grip_force_n > 1.0);
  CHECK(r.close.note.empty());
  CHECK(r.held_in_air);
  CHECK_FALSE(r.open.closed);
  REQUIRE(r.open.piece.has_value());
  CHECK_FALSE(r.open.knocked_over);
  const auto occ = w.occupancy();
  CHECK_FALSE(occ[static_cast<std::size_t>(sq("e2").index())].has_value());
  REQUIRE(occ[static_cast<std::size_t>(sq("e4").index())].has_value());
  const board::Point3 c = w.geometry().p_BS(sq("e4"));
  for (const auto& p : w.pieces()) {
    if (std::hypot(p.x_m - c.x, p.y_m - c.y) < 0.02) {
      CHECK(p.upright);
      CHECK(std::hypot(p.x_m - c.x, p.y_m - c.y) < 0.001);
    }
  }
  // The piece settles about half a millimetre into the grip as it leaves the board.
  CHECK(w.carry().slip_m < 0.002);
  CHECK(w.carry().peak_contact_force_n > 10.0);
  CHECK_FALSE(w.carry().dropped);
}

TEST_CASE("PhysicalWorld: two runs with the same seed end with identical poses") {
  auto run = [] {
    sim::PhysicalWorld w = sim::test::make_world(7);
    w.reset(board::Position::start());
    pick_place(w, sq("g1"), sq("f3"));
    const board::Position start = board::Position::start();
    w.person_move(start, *board::parse_uci(start, "e2e4"));
    return w.pieces();
  };
  const auto a = run(), b = run();
  REQUIRE(a.size() == b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    CHECK(a[i].x_m == b[i].x_m);
    CHECK(a[i].y_m == b[i].y_m);
    CHECK(a[i].yaw_rad == b[i].yaw_rad);
    CHECK(a[i].upright == b[i].upright);
  }
}

TEST_CASE("PhysicalWorld: jaws closing over an empty square report closed on nothing") {
  sim::PhysicalWorld w = sim::test::make_world();
  w.reset(board::Position::start());
  const board::Point3 c = w.geometry().p_BS(sq("e4"));
  w.gripper_at(0.022, top_down(c.x, c.y, 0.02));
  const sim::PhysicalGripperOutcome o = w.gripper_at(0.010, top_down(c.x, c.y, 0.02));
  CHECK(o.closed);
  CHECK_FALSE(o.piece.has_value());
  CHECK(o.note.rfind("closed on nothing at", 0) == 0);
}

TEST_CASE("PhysicalWorld: a grip of 0.05 N cannot lift a king: it stays on its square") {
  sim::PhysicsConfig cfg;
  cfg.grip_force_n = 0.05;
  sim::PhysicalWorld w = sim::test::make_world(1, cfg);
  w.reset(board::Position::start());
  const PickPlace r = pick_place(w, sq("e1"), sq("e3"));
  CHECK(r.close.closed);
  CHECK_FALSE(r.held_in_air);
  CHECK(w.carry().dropped);
}

TEST_CASE("PhysicalWorld: pieces put down at rest sleep until the fingers touch them") {
  sim::PhysicalWorld w = sim::test::make_world();
  w.reset(board::Position::start());
  CHECK(w.awake_pieces() == 0);
  const PickPlace r = pick_place(w, sq("g1"), sq("f3"));
  REQUIRE(r.open.piece.has_value());
  CHECK(r.open.piece->type == board::PieceType::kKnight);
  CHECK(w.occupancy()[static_cast<std::size_t>(sq("f3").index())].has_value());
  CHECK(w.awake_pieces() >= 1);  // the knight just put down
  w.settle(3.0);
  CHECK(w.awake_pieces() == 0);
}

TEST_CASE(
    "PhysicalWorld: a piece put down inside another is pushed clear instead of sleeping in it") {
  sim::PhysicalWorld w = sim::test::make_world();
  w.reset(*board::Position::from_fen("7k/8/8/8/8/8/8/K7 w - - 0 1"));
  const board::Point3 c = w.geometry().p_BS(sq("d4"));
  const board::Piece pawn{board::Color::kWhite, board::PieceType::kPawn};
  w.place(pawn, c.x, c.y);
  w.place(pawn, c.x + 0.008, c.y);
  CHECK(w.awake_pieces() >= 1);
  w.settle(1.0);
  std::vector<vision::PhysicalPiece> pawns;
  for (const auto& p : w.pieces())
    if (p.piece == pawn) pawns.push_back(p);
  REQUIRE(pawns.size() == 2);
  // Bases 22 mm across: centres at least about a diameter apart once pushed clear.
  CHECK(std::hypot(pawns[0].x_m - pawns[1].x_m, pawns[0].y_m - pawns[1].y_m) > 0.02);
}

TEST_CASE("World: with a PhysicsConfig every call is the physical world's, without one the rules'") {
  const arm::RobotModel model = arm::RobotModel::ar4(arm::Ar4Variant::kMk3);
  sim::World rules(board::BoardGeometry{}, Eigen::Isometry3d::Identity(), model, 1);
  sim::World physics(board::BoardGeometry{}, Eigen::Isometry3d::Identity(), model, 1,
                     sim::PhysicsConfig{});
  CHECK_FALSE(rules.physical());
  REQUIRE(physics.physical());
  for (sim::World* w : {&rules, &physics}) {
    w->reset(board::Position::start());
    const auto occ = w->occupancy();
    for (int i = 0; i < 64; ++i) {
      CHECK(occ[static_cast<std::size_t>(i)] == board::Position::start().piece_on(board::Square(i)));
    }
    REQUIRE(w->knock_over(sq("e2"), /*in_place=*/true));
    CHECK_FALSE(w->occupancy()[static_cast<std::size_t>(sq("e2").index())].has_value());
  }
  // Both draw the pawn lying over e2 (the physical one where Bullet let it settle).
  const auto lying = [](const sim::World& w) {
    for (const auto& p : w.scene().pieces)
      if (!p.upright) return p;
    return vision::PhysicalPiece{};
  };
  const vision::PhysicalPiece a = lying(rules), b = lying(physics);
  CHECK(a.piece.type == board::PieceType::kPawn);
  CHECK(b.piece.type == board::PieceType::kPawn);
  const board::Point3 e2 = rules.geometry().p_BS(sq("e2"));
  CHECK(std::hypot(a.x_m - e2.x, a.y_m - e2.y) < 0.04);
  CHECK(std::hypot(b.x_m - e2.x, b.y_m - e2.y) < 0.04);
  // The rule world has no carry and no time.
  rules.move_arm(1.0, Eigen::VectorXd::Zero(6));
  CHECK(rules.carry().peak_contact_force_n == 0.0);
  // A bad physics config is refused by the constructor, naming the key.
  sim::PhysicsConfig bad;
  bad.friction_felt = 0;
  CHECK_THROWS_WITH_AS(sim::World(board::BoardGeometry{}, Eigen::Isometry3d::Identity(), model, 1,
                                  bad),
                       "sim.physics.friction_felt = 0: must be > 0 and finite",
                       std::invalid_argument);
}

TEST_CASE("PhysicalWorld: a carry is reported once it ends, and what the arm did not grasp is listed when moved") {
  sim::PhysicalWorld w = sim::test::make_world();
  w.reset(board::Position::start());
  w.mark_displacements();
  CHECK_FALSE(w.take_carry().has_value());
  const double t_end = pick_place(w, sq("e2"), sq("e4")).t_end;
  const auto carry = w.take_carry();
  REQUIRE(carry.has_value());
  CHECK(carry->piece == board::Piece{board::Color::kWhite, board::PieceType::kPawn});
  CHECK(carry->peak_contact_force_n > 10.0);  // both fingers at the servo's 8 N limit
  CHECK(carry->slip_m < 0.002);
  CHECK_FALSE(carry->dropped);
  CHECK_FALSE(w.take_carry().has_value());  // once
  // Released 6 mm above the board: the pawn drops when the jaws open; the carry's slip is the
  // grip's (up to the release stroke), the drop is the placement's.
  const PickPlace high = pick_place(w, sq("e4"), sq("e5"), 0.002, 0.006, 1.0, t_end);
  INFO(high.close.note, " / ", high.open.note);
  CHECK(high.close.closed);
  CHECK_FALSE(high.open.knocked_over);
  const auto dropped_high = w.take_carry();
  REQUIRE(dropped_high.has_value());
  CHECK(dropped_high->slip_m < 0.002);
  CHECK_FALSE(dropped_high->dropped);
  REQUIRE(w.occupancy()[static_cast<std::size_t>(sq("e5").index())].has_value());
  // The carried pawn moved 8 cm; nothing else did.
  CHECK(w.displaced().empty());
  // A push the arm did not make: the d1 queen falls, and it is listed.
  REQUIRE(w.knock_over(sq("d1")));
  const auto moved = w.displaced();
  REQUIRE_FALSE(moved.empty());
  bool queen = false;
  for (const auto& d : moved) {
    CHECK((d.to_B - d.from_B).norm() > 0.002);
    queen = queen || (d.piece.type == board::PieceType::kQueen && !d.upright);
  }
  CHECK(queen);
}

// The game's loose king with a weak servo (0.35 N per finger, halved: 0.175 N of friction per
// finger against the king's 0.235 N weight): the jaws slide up it as they lift 2 cm, and the
// king, still between the fingers, leans across them. Opening the jaws releases it and ends the
// carry there (before, the world kept it held and the carry was reported on the next grasp).
TEST_CASE("PhysicalWorld: a piece that slipped in a weak grip and leans across the opened jaws is released, its carry reported") {
  sim::PhysicsConfig cfg;
  cfg.grip_force_n = 0.35;
  sim::PhysicalWorld w = sim::test::make_world(1, cfg);
  w.reset(*board::Position::from_fen("8/8/8/8/5kP1/8/1q5K/8 w - - 0 3"));
  const board::PieceDimensions& d = w.geometry().piece(board::PieceType::kKing);
  const board::Point3 a = w.geometry().p_BS(sq("f4")), b = w.geometry().p_BS(sq("f3"));
  const double zg = d.grasp_height_m, up = zg + 0.02;
  double t = 0;
  w.move_tool(t, top_down(a.x, a.y, up + 0.03));
  w.gripper_at(d.grasp_diameter_m + 0.008, top_down(a.x, a.y, up + 0.03));
  t = move_line(w, t, top_down(a.x, a.y, up + 0.03), top_down(a.x, a.y, zg), 0.8);
  w.set_grip_scale(0.5);
  const auto close = w.gripper_at(d.grasp_diameter_m - 0.002, top_down(a.x, a.y, zg));
  CHECK(close.closed);
  t = move_line(w, t, top_down(a.x, a.y, zg), top_down(a.x, a.y, up), 0.8);
  t = move_line(w, t, top_down(a.x, a.y, up), top_down(b.x, b.y, up), 2.0);
  t = move_line(w, t, top_down(b.x, b.y, up), top_down(b.x, b.y, zg), 0.8);
  const auto open = w.gripper_at(d.grasp_diameter_m + 0.008, top_down(b.x, b.y, zg));
  CHECK_FALSE(open.closed);
  CHECK_FALSE(w.held().has_value());
  const auto carry = w.take_carry();
  REQUIRE(carry.has_value());
  CHECK(carry->piece.type == board::PieceType::kKing);
  CHECK(carry->slip_m > 0.01);  // it did not travel with the jaws
  move_line(w, t, top_down(b.x, b.y, zg), top_down(b.x, b.y, zg + 0.08), 0.8);
  CHECK_FALSE(w.take_carry().has_value());
  CHECK(w.scene().pieces.size() == w.pieces().size());  // on the surface, drawn
}

TEST_CASE("PhysicalWorld: knock and tip are pushes: every piece type falls, knocked off its square, tipped beside it") {
  // A lone piece of each type on d4 (kings on a1/h8 far away): the pushes of the faults.
  for (int t = 0; t < 6; ++t) {
    const auto type = static_cast<board::PieceType>(t);
    for (const bool in_place : {false, true}) {
      for (const std::uint64_t seed : {1u, 2u}) {
        CAPTURE(t);
        CAPTURE(in_place);
        CAPTURE(seed);
        sim::PhysicalWorld w = sim::test::make_world(seed);
        w.reset(*board::Position::from_fen("7k/8/8/8/8/8/8/K7 w - - 0 1"));
        const board::Point3 c = w.geometry().p_BS(sq("d4"));
        const board::Piece piece{board::Color::kWhite, type};
        w.place(piece, c.x, c.y);
        w.mark_displacements();
        REQUIRE(w.knock_over(sq("d4"), in_place));
        CHECK_FALSE(w.occupancy()[static_cast<std::size_t>(sq("d4").index())].has_value());
        const auto moved = w.displaced();
        REQUIRE(moved.size() == 1);
        CHECK(moved[0].piece == piece);
        CHECK_FALSE(moved[0].upright);
        // At rest when the camera looks: two more seconds move it less than a millimetre.
        w.mark_displacements();
        w.settle(2.0);
        CHECK(w.displaced(0.001).empty());
        const double off = std::hypot(moved[0].to_B.x() - c.x, moved[0].to_B.y() - c.y);
        if (in_place) {
          // It pivots on its base's rim: the base stays at about the square's edge.
          CHECK(off < 0.03);
        } else {
          CHECK(off > 0.03);
          CHECK(off < 0.08);
        }
      }
    }
  }
  CHECK_FALSE(sim::test::make_world().knock_over(sq("d4")));  // nothing on an empty board
}

TEST_CASE("World: the person castles in Chess960 with the king or the rook standing still, or the two swapping, in both worlds") {
  const arm::RobotModel model = arm::RobotModel::ar4(arm::Ar4Variant::kMk3);
  struct Case {
    const char* fen;
    const char* move;
    const char* after;
  };
  const Case cases[] = {{"4k3/8/8/8/8/8/8/6KR w H - 0 1", "g1h1", "4k3/8/8/8/8/8/8/5RK1 b - - 0 1"},
                        {"4k3/8/8/8/8/8/8/4KR2 w F - 0 1", "e1f1", "4k3/8/8/8/8/8/8/5RK1 b - - 0 1"},
                        {"4k3/8/8/8/8/8/8/5KR1 w G - 0 1", "f1g1", "4k3/8/8/8/8/8/8/5RK1 b - - 0 1"},
                        {"4k3/8/8/8/8/8/8/2RK4 w C - 0 1", "d1c1", "4k3/8/8/8/8/8/8/2KR4 b - - 0 1"}};
  for (const Case& c : cases) {
    const auto before = board::Position::from_fen(c.fen, board::Variant::kChess960).value();
    const auto after = board::Position::from_fen(c.after).value();
    for (const bool physical : {false, true}) {
      CAPTURE(c.fen);
      CAPTURE(physical);
      sim::World w(board::BoardGeometry{}, Eigen::Isometry3d::Identity(), model, 1,
                   physical ? std::optional<sim::PhysicsConfig>(sim::PhysicsConfig{}) : std::nullopt);
      w.reset(before);
      w.person_move(before, *board::parse_uci(before, c.move));
      const auto occ = w.occupancy();
      for (int i = 0; i < 64; ++i) {
        CAPTURE(board::Square(i).to_string());
        CHECK(occ[static_cast<std::size_t>(i)] == after.piece_on(board::Square(i)));
      }
    }
  }
}
