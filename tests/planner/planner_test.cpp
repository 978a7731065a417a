#include "chessarm/planner/planner.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "chessarm/arm/kinematics.hpp"
#include "chessarm/board/notation.hpp"
#include "chessarm/planner/recovery.hpp"
#include "chessarm/test/message_of.hpp"
#include "planner_fixture.hpp"

using chessarm::test::message_of;

using namespace chessarm;
using planner::PlanErrorCode;
using planner::PlannerConfig;

namespace {

using planner::test::cfg;
using planner::test::home;
using planner::test::fen;
using planner::test::uci;
using planner::test::top_down_at;

// Plans and independently verifies one move; returns the plan.
planner::MovePlan plan_ok(const PlannerConfig& c, const board::Position& p, board::Move m) {
  auto plan = planner::plan_move(c, p, m, home());
  REQUIRE_MESSAGE(plan.has_value(), board::to_uci(m)
                                        << " in " << p.to_fen() << ": " << message_of(plan));
  auto v = planner::verify(c, p, m, *plan, home());
  REQUIRE_MESSAGE(v.has_value(), board::to_uci(m) << " in " << p.to_fen() << ": " << message_of(v));
  return std::move(*plan);
}

void every_legal_move(const PlannerConfig& c, const board::Position& p) {
  for (const board::Move& m : p.legal_moves()) plan_ok(c, p, m);
}

constexpr const char* kStart = "rnbqkbnr/pppppppp/8/8/8/8/PPPPPPPP/RNBQKBNR w KQkq - 0 1";
constexpr const char* kMiddlegame =
    "r1bq1rk1/pppnbppp/4pn2/3p2B1/2PP4/2N1PN2/PP3PPP/R2QKB1R w KQ - 3 7";
constexpr const char* kCastleWhite =
    "r3k2r/pppq1ppp/2npbn2/2b1p3/2B1P3/2NPBN2/PPPQ1PPP/R3K2R w KQkq - 0 1";
constexpr const char* kCastleBlack =
    "r3k2r/pppq1ppp/2npbn2/2b1p3/2B1P3/2NPBN2/PPPQ1PPP/R3K2R b KQkq - 0 1";
constexpr const char* kEnPassant = "rnbqkbnr/ppp1p1pp/8/3pPp2/8/8/PPPP1PPP/RNBQKBNR w KQkq f6 0 3";
constexpr const char* kPromotion = "1r2k3/P7/8/8/8/8/8/4K3 w - - 0 1";
constexpr const char* kPromotionBlack = "4k3/8/8/8/8/8/p7/1R2K3 b - - 0 1";

}  // namespace

TEST_CASE("Planner: the default config is valid and every square is reachable top-down") {
  CHECK_NOTHROW(cfg().validate());
  const Eigen::VectorXd q0 = home();
  for (int s = 0; s < 64; ++s) {
    const auto p_B = cfg().board.p_BS(board::Square(s));
    const Eigen::Vector3d p =
        cfg().X_RB * Eigen::Vector3d(p_B.x, p_B.y, 0.0) + Eigen::Vector3d(0, 0, 0.02);
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;
    X.translation() = p;
    auto q = arm::ik_nearest(cfg().model, X, q0);
    CHECK_MESSAGE(q.has_value(), board::Square(s).to_string() << ": "
                                                              << (q ? "" : q.error().message));
  }
}

TEST_CASE("Planner: config validation names the field") {
  PlannerConfig c = cfg();
  c.transit_margin_m = 0.0;
  CHECK_THROWS_WITH_AS(c.validate(), "planner.transit_margin_m = 0: must be in [0.005, 0.2] m",
                       std::invalid_argument);
  c = cfg();
  c.tray_occupancy.resize(3);
  CHECK_THROWS_WITH_AS(c.validate(),
                       "planner.tray_occupancy.size = 3: must be 0 or the number of tray slots "
                       "(32)",
                       std::invalid_argument);
  c = cfg();
  auto r = planner::plan_move(c, board::Position::start(), uci(board::Position::start(), "e2e4"),
                              Eigen::VectorXd::Zero(5));
  REQUIRE_FALSE(r.has_value());
  CHECK(r.error().code == PlanErrorCode::kBadInput);
  CHECK(r.error().message.find("q_start has 5") != std::string::npos);
}

TEST_CASE("Planner: a quiet opening move is pick, carry, place, home and verifies") {
  const auto p = fen(kStart);
  const auto plan = plan_ok(cfg(), p, uci(p, "g1f3"));
  // open, approach, close, carry, release, home
  REQUIRE(plan.steps.size() == 6);
  CHECK(plan.steps[0].kind == planner::PlanStep::Kind::kGripper);
  CHECK(plan.steps[1].description == "approach the white knight on g1");
  CHECK(plan.steps[2].grasp);
  CHECK(plan.steps[2].held == "white knight on g1");
  CHECK(plan.steps[3].description == "carry the white knight on g1 to f3");
  CHECK_FALSE(plan.steps[4].grasp);
  CHECK(plan.steps[4].held.empty());
  CHECK(plan.steps[5].description == "return to the rest pose");
  CHECK(plan.tray_slots_used.empty());
  CHECK(plan.min_clearance_m > 0.0);
  CHECK(plan.total_arm_time_s > 1.0);
  for (const auto& s : plan.steps) {
    if (s.kind == planner::PlanStep::Kind::kMotion) {
      MESSAGE(s.description << ": " << s.trajectory.duration() << " s, "
                            << s.trajectory.points.size() << " samples");
    }
  }
  MESSAGE("g1f3 arm time " << plan.total_arm_time_s << " s, " << plan.collision_checks
                           << " collision checks, min clearance "
                           << plan.min_clearance_m * 1000 << " mm (" << plan.min_clearance_pair
                           << "), planned in " << plan.planning_time_s * 1000 << " ms");
}

TEST_CASE("Planner: a capture sends the victim to the first free tray slot first") {
  const auto p = fen("rnbqkbnr/ppp1pppp/8/3p4/4P3/8/PPPP1PPP/RNBQKBNR w KQkq d6 0 2");
  const auto plan = plan_ok(cfg(), p, uci(p, "e4d5"));
  REQUIRE(plan.tray_slots_used.size() == 1);
  CHECK(plan.tray_slots_used[0] == 0);
  CHECK(plan.steps[1].description == "approach the black pawn on d5");
  CHECK(plan.steps[3].description == "carry the black pawn on d5 to tray slot 0");
  CHECK(plan.steps[7].description == "carry the white pawn on e4 to d5");
}

TEST_CASE("Planner: castling moves the king, then the rook") {
  const auto p = fen(kCastleWhite);
  const auto plan = plan_ok(cfg(), p, uci(p, "e1c1"));
  CHECK(plan.steps[3].description == "carry the white king on e1 to c1");
  CHECK(plan.steps[7].description == "carry the white rook on a1 to d1");
  const auto pb = fen(kCastleBlack);
  const auto plan_b = plan_ok(cfg(), pb, uci(pb, "e8g8"));
  CHECK(plan_b.steps[3].description == "carry the black king on e8 to g8");
  CHECK(plan_b.steps[7].description == "carry the black rook on h8 to f8");
}

TEST_CASE("Planner: Chess960 castling with any king and rook squares, checked by verify") {
  struct Case {
    const char* fen;
    const char* move;
    std::vector<std::string> carries;  // the "carry ..." steps in order
  };
  const Case cases[] = {
      // The king already on g1: only the rook moves.
      {"4k3/8/8/8/8/8/8/6KR w H - 0 1", "g1h1", {"carry the white rook on h1 to f1"}},
      // The rook already on f1: only the king moves (through the rook's square).
      {"4k3/8/8/8/8/8/8/4KR2 w F - 0 1", "e1f1", {"carry the white king on e1 to g1"}},
      // The king lands where the rook stands: the rook goes first.
      {"4k3/8/8/8/8/8/8/4K1R1 w G - 0 1", "e1g1",
       {"carry the white rook on g1 to f1", "carry the white king on e1 to g1"}},
      // They swap squares: the rook waits in the tray.
      {"4k3/8/8/8/8/8/8/5KR1 w G - 0 1", "f1g1",
       {"carry the white rook on g1 to tray slot 0", "carry the white king on f1 to g1",
        "carry the white rook in tray slot 0 to f1"}},
      // Black, long: king b8 -> c8 first, then rook a8 -> d8.
      {"rk6/8/8/8/8/8/8/4K3 b a - 0 1", "b8a8",
       {"carry the black king on b8 to c8", "carry the black rook on a8 to d8"}},
  };
  for (const Case& c : cases) {
    INFO(c.fen << " " << c.move);
    auto p = board::Position::from_fen(c.fen, board::Variant::kChess960);
    REQUIRE(p.has_value());
    const auto plan = plan_ok(cfg(), *p, uci(*p, c.move));
    std::vector<std::string> carries;
    for (const auto& step : plan.steps) {
      if (step.description.rfind("carry ", 0) == 0) carries.push_back(step.description);
    }
    CHECK(carries == c.carries);
    CHECK(plan.tray_slots_used.empty());
  }
}

TEST_CASE("Planner: en passant removes the pawn beside the target square") {
  const auto p = fen(kEnPassant);
  const auto plan = plan_ok(cfg(), p, uci(p, "e5f6"));
  CHECK(plan.steps[3].description == "carry the black pawn on f5 to tray slot 0");
  CHECK(plan.steps[7].description == "carry the white pawn on e5 to f6");
}

TEST_CASE("Planner: promotion uses the reserve, or asks the person") {
  const auto p = fen(kPromotion);
  SUBCASE("quiet promotion to a queen from the reserve") {
    const auto plan = plan_ok(cfg(), p, uci(p, "a7a8q"));
    CHECK(plan.steps[3].description == "carry the white pawn on a7 to tray slot 0");
    REQUIRE(plan.reserve_slot_used.has_value());
    CHECK(cfg().board.reserve_slots[*plan.reserve_slot_used].piece ==
          board::Piece{board::Color::kWhite, board::PieceType::kQueen});
    CHECK(plan.person_request.empty());
  }
  SUBCASE("capturing promotion to a knight") {
    const auto plan = plan_ok(cfg(), p, uci(p, "a7b8n"));
    CHECK(plan.steps[3].description == "carry the black rook on b8 to tray slot 0");
    CHECK(plan.steps[7].description == "carry the white pawn on a7 to tray slot 1");
    REQUIRE(plan.reserve_slot_used.has_value());
    CHECK(plan.tray_slots_used == std::vector<int>{0, 1});
  }
  SUBCASE("the reserve has no white knight left") {
    PlannerConfig c = cfg();
    c.reserve_available.assign(c.board.reserve_slots.size(), true);
    for (std::size_t i = 0; i < c.board.reserve_slots.size(); ++i) {
      if (c.board.reserve_slots[i].piece ==
          board::Piece{board::Color::kWhite, board::PieceType::kKnight}) {
        c.reserve_available[i] = false;
      }
    }
    const auto plan = plan_ok(c, p, uci(p, "a7a8n"));
    CHECK(plan.person_request == "place a white knight on a8: the reserve has none");
    CHECK_FALSE(plan.reserve_slot_used.has_value());
  }
  SUBCASE("black promotes") {
    const auto pb = fen(kPromotionBlack);
    plan_ok(cfg(), pb, uci(pb, "a2b1q"));
  }
}

TEST_CASE("Planner: a capture into an almost full tray takes the last free slot") {
  PlannerConfig c = cfg();
  const int slots = static_cast<int>(c.board.tray_slots_B.size());
  c.tray_occupancy.assign(slots, std::nullopt);
  // Fill the first 20 slots with pawns: the capture must go to slot 20.
  for (int i = 0; i < 20; ++i) {
    c.tray_occupancy[i] = board::Piece{i % 2 ? board::Color::kWhite : board::Color::kBlack,
                                       board::PieceType::kPawn};
  }
  const auto p = fen("rnbqkbnr/ppp1pppp/8/3p4/4P3/8/PPPP1PPP/RNBQKBNR w KQkq d6 0 2");
  const auto plan = plan_ok(c, p, uci(p, "e4d5"));
  REQUIRE(plan.tray_slots_used.size() == 1);
  CHECK(plan.tray_slots_used[0] == 20);
  SUBCASE("and a full tray is reported") {
    for (int i = 0; i < slots; ++i) {
      c.tray_occupancy[i] = board::Piece{board::Color::kBlack, board::PieceType::kPawn};
    }
    auto r = planner::plan_move(c, p, uci(p, "e4d5"), home());
    REQUIRE_FALSE(r.has_value());
    CHECK(r.error().code == PlanErrorCode::kTrayFull);
    CHECK(r.error().message.find("black pawn on d5") != std::string::npos);
  }
}

TEST_CASE("Planner: unreachable layouts, illegal moves and a start in collision are named") {
  const auto p = fen(kStart);
  SUBCASE("board too far away") {
    PlannerConfig c = cfg();
    c.X_RB = planner::board_pose(0.75, 0.0, c.board.thickness_m, c.board.outer_size_m());
    c.return_home = false;
    auto r = planner::plan_move(c, p, uci(p, "e2e4"), home());
    REQUIRE_FALSE(r.has_value());
    CHECK(r.error().code == PlanErrorCode::kUnreachable);
    CHECK(r.error().message.find("white pawn on e2") != std::string::npos);
    MESSAGE(r.error().message);
  }
  SUBCASE("illegal move") {
    auto r = planner::plan_move(cfg(), p, board::Move{board::Square(12), board::Square(36), {}},
                                home());
    REQUIRE_FALSE(r.has_value());
    CHECK(r.error().code == PlanErrorCode::kIllegalMove);
    CHECK(r.error().message.find("e2e5") != std::string::npos);
  }
  SUBCASE("start in collision") {
    // Fingers pushed down into the board over e4.
    const auto p_B = cfg().board.p_BS(board::Square(28));
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;
    X.translation() = cfg().X_RB * Eigen::Vector3d(p_B.x, p_B.y, -0.005);
    auto q = arm::ik_nearest(cfg().model, X, home());
    REQUIRE(q.has_value());
    auto r = planner::plan_move(cfg(), p, uci(p, "e2e4"), *q);
    REQUIRE_FALSE(r.has_value());
    CHECK(r.error().code == PlanErrorCode::kStartInCollision);
    CHECK(r.error().message.find("touches board") != std::string::npos);
    MESSAGE(r.error().message);
  }
}

TEST_CASE("Planner: verify rejects a tampered plan") {
  const auto p = fen(kStart);
  auto plan = planner::plan_move(cfg(), p, uci(p, "e2e4"), home());
  REQUIRE(plan.has_value());
  SUBCASE("too fast") {
    auto bad = *plan;
    for (auto& pt : bad.steps[3].trajectory.points) pt.t *= 0.5;
    auto v = planner::verify(cfg(), p, uci(p, "e2e4"), bad, home());
    REQUIRE_FALSE(v.has_value());
    CHECK(v.error().code == planner::VerifyErrorCode::kLimits);
  }
  SUBCASE("descending into the board") {
    auto bad = *plan;
    // Replace the carry by one that ends 30 mm lower (into the board surface).
    auto& pts = bad.steps[3].trajectory.points;
    Eigen::Isometry3d X = arm::fk_tool(cfg().model, pts.back().q);
    X.translation().z() -= 0.03;
    auto q_low = arm::ik_nearest(cfg().model, X, pts.back().q);
    REQUIRE(q_low.has_value());
    const Eigen::VectorXd dq = *q_low - pts.back().q;
    const double T = pts.back().t;
    for (auto& pt : pts) pt.q += dq * (pt.t / T);
    auto v = planner::verify(cfg(), p, uci(p, "e2e4"), bad, home());
    REQUIRE_FALSE(v.has_value());
    MESSAGE(v.error().message);
  }
  SUBCASE("the piece ends on the wrong square") {
    auto other = planner::plan_move(cfg(), p, uci(p, "e2e3"), home());
    REQUIRE(other.has_value());
    auto v = planner::verify(cfg(), p, uci(p, "e2e4"), *other, home());
    REQUIRE_FALSE(v.has_value());
    CHECK(v.error().code == planner::VerifyErrorCode::kWrongResult);
    CHECK(v.error().message.find("e3 should be empty") != std::string::npos);
  }
}

TEST_CASE("Planner: a sample of legal moves of each test position plans and verifies") {
  // Every 5th legal move here; all of them in the "slow" suite.
  for (const char* f : {kStart, kMiddlegame, kCastleWhite, kCastleBlack, kEnPassant, kPromotion,
                        kPromotionBlack}) {
    const auto p = fen(f);
    const auto moves = p.legal_moves();
    for (std::size_t i = 0; i < moves.size(); i += 5) plan_ok(cfg(), p, moves[i]);
  }
}

TEST_SUITE("slow") {
  TEST_CASE("Planner: every legal move of the test positions plans and verifies") {
    for (const char* f : {kStart, kMiddlegame, kCastleWhite, kCastleBlack, kEnPassant,
                          kPromotion, kPromotionBlack}) {
      every_legal_move(cfg(), fen(f));
    }
  }
}

TEST_CASE("Planner: a joint motion with a held tool plate treats the plate as part of the arm") {
  // A 120 mm square plate 0..30 mm beyond the TCP: its circumscribed cylinder.
  const double plate_r = 0.120 / std::sqrt(2.0), plate_top = 0.0, plate_bottom = 0.03;
  const planner::HeldTool plate =
      planner::HeldTool::cylinder("tag plate", plate_r, plate_top, plate_bottom);
  SUBCASE("a goal whose plate overlaps pieces is refused, the bare gripper's is not") {
    // Over e4 (empty), 45 mm up: the plate (z 15..45 mm) reaches the rank-2 pawns (80 mm away,
    // 35 mm tall); the fingers end 10 mm above their tops.
    const auto p = fen(kStart);
    const Eigen::VectorXd goal = top_down_at(28, 0.045);
    auto bare = planner::plan_joint_motion(cfg(), p, home(), goal);
    CHECK_MESSAGE(bare.has_value(), (bare ? "" : bare.error().message));
    auto held = planner::plan_joint_motion(cfg(), p, home(), goal, plate);
    REQUIRE_FALSE(held.has_value());
    CHECK(held.error().code == PlanErrorCode::kNoPath);
    CHECK(held.error().message.find("tag plate touches") != std::string::npos);
    MESSAGE(held.error().message);
    auto start = planner::plan_joint_motion(cfg(), p, goal, home(), plate);
    REQUIRE_FALSE(start.has_value());
    CHECK(start.error().code == PlanErrorCode::kStartInCollision);
  }
  SUBCASE("the plate may not touch the board (it is no piece being put down)") {
    const auto p = fen("4k3/8/8/8/8/8/8/4K3 w - - 0 1");
    const Eigen::VectorXd goal = top_down_at(28, 0.025);  // plate z -5..25 mm
    auto bare = planner::plan_joint_motion(cfg(), p, home(), goal);
    CHECK_MESSAGE(bare.has_value(), (bare ? "" : bare.error().message));
    auto held = planner::plan_joint_motion(cfg(), p, home(), goal, plate);
    REQUIRE_FALSE(held.has_value());
    CHECK(held.error().message.find("tag plate touches board") != std::string::npos);
    MESSAGE(held.error().message);
  }
  SUBCASE("a motion whose straight line sweeps the plate through a piece goes around it") {
    // A rook (40 mm tall) on e4; from b4 to h4 at 60 mm: the fingers pass 20 mm above the
    // rook, the plate (z 30..60 mm) would go through it.
    const auto p = fen("7k/8/8/8/4R3/8/8/K7 w - - 0 1");
    const Eigen::VectorXd q0 = top_down_at(25, 0.06), q1 = top_down_at(31, 0.06);
    const auto e4 = cfg().board.p_BS(board::Square(28));
    const Eigen::Vector3d rook = cfg().X_RB * Eigen::Vector3d(e4.x, e4.y, 0.0);
    const double rook_top = rook.z() + cfg().board.piece(board::PieceType::kRook).height_m;
    const double rook_r = 0.5 * cfg().board.piece(board::PieceType::kRook).base_diameter_m;
    // True if a point of the plate's cylinder at q (sampled on its faces every 5 mm / 10 deg)
    // lies inside the rook's cylinder.
    auto plate_hits_rook = [&](const Eigen::VectorXd& q) {
      const Eigen::Isometry3d X = arm::fk_tool(cfg().model, q);
      for (double z : {plate_top, 0.5 * (plate_top + plate_bottom), plate_bottom}) {
        for (double r = 0; r <= plate_r + 1e-9; r += 0.005) {
          for (int k = 0; k < 36; ++k) {
            const double a = k * std::numbers::pi / 18;
            const Eigen::Vector3d p_R = X * Eigen::Vector3d(r * std::cos(a), r * std::sin(a), z);
            if ((p_R.head<2>() - rook.head<2>()).norm() < rook_r && p_R.z() > rook.z() &&
                p_R.z() < rook_top) {
              return true;
            }
          }
        }
      }
      return false;
    };
    bool straight_hits = false;
    for (int i = 0; i <= 100; ++i) straight_hits |= plate_hits_rook(q0 + (q1 - q0) * (i / 100.0));
    REQUIRE(straight_hits);  // the case is meaningful: a straight joint line would collide
    auto bare = planner::plan_joint_motion(cfg(), p, q0, q1);
    CHECK_MESSAGE(bare.has_value(), (bare ? "" : bare.error().message));
    auto held = planner::plan_joint_motion(cfg(), p, q0, q1, plate);
    REQUIRE_MESSAGE(held.has_value(), message_of(held));
    int hits = 0;
    for (const auto& pt : held->points) hits += plate_hits_rook(pt.q) ? 1 : 0;
    CHECK(hits == 0);
  }
  SUBCASE("a malformed tool is bad input") {
    const auto bad = planner::HeldTool::cylinder("tag plate", plate_r, 0.0, -0.01);
    auto r = planner::plan_joint_motion(cfg(), fen(kStart), home(), top_down_at(28, 0.1), bad);
    REQUIRE_FALSE(r.has_value());
    CHECK(r.error().code == PlanErrorCode::kBadInput);
    CHECK(r.error().message == "held tool 'tag plate': needs finite sizes > 0");
  }
}
