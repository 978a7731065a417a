// The play loop's steps that have behaviour of their own (app/src/play/steps.hpp): the
// engine's restart and resignation rules, the post-move check's difference text, the tray
// bookkeeping, the placement error, the PGN, the fault schedule.
#include <doctest/doctest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "chessarm/board/notation.hpp"
#include "play/game.hpp"
#include "play/steps.hpp"

using namespace chessarm::app;
using chessarm::board::Color;
using chessarm::board::Position;
using chessarm::engine::EngineErrorCode;
using chessarm::engine::Score;

namespace {

chessarm::board::Move uci(const Position& p, const std::string& text) {
  auto m = chessarm::board::parse_uci(p, text);
  REQUIRE(m.has_value());
  return *m;
}

Score cp(int value) { return Score{Score::Kind::kCentipawns, value, false, false}; }

}  // namespace

TEST_CASE("Engine turn: a crashed, hung or silent engine is restarted, bad input is not") {
  CHECK(engine_error_restartable(EngineErrorCode::kCrashed));
  CHECK(engine_error_restartable(EngineErrorCode::kTimeout));
  CHECK(engine_error_restartable(EngineErrorCode::kNotRunning));
  CHECK(engine_error_restartable(EngineErrorCode::kNoMove));
  CHECK(engine_error_restartable(EngineErrorCode::kIllegalMove));
  CHECK_FALSE(engine_error_restartable(EngineErrorCode::kInvalidPosition));
  CHECK_FALSE(engine_error_restartable(EngineErrorCode::kNoLegalMoves));
  CHECK_FALSE(engine_error_restartable(EngineErrorCode::kNotFound));
  CHECK_FALSE(engine_error_restartable(EngineErrorCode::kBusy));
}

TEST_CASE("Engine turn: the arm resigns after resign_moves scores in a row below -resign_cp") {
  int low = 0;
  CHECK_FALSE(resign_by_score(low, cp(-600), 500, 3));
  CHECK_FALSE(resign_by_score(low, cp(-700), 500, 3));
  CHECK(low == 2);
  // A mate score neither counts nor resets; a better score resets.
  CHECK_FALSE(resign_by_score(low, Score{Score::Kind::kMate, -3, false, false}, 500, 3));
  CHECK(low == 2);
  CHECK_FALSE(resign_by_score(low, std::nullopt, 500, 3));
  CHECK(low == 2);
  CHECK(resign_by_score(low, cp(-501), 500, 3));
  low = 2;
  CHECK_FALSE(resign_by_score(low, cp(-500), 500, 3));  // not below the threshold
  CHECK(low == 0);
  CHECK_FALSE(resign_by_score(low, cp(-5000), 0, 1));  // resign_cp 0: never
  CHECK(low == 0);
}

TEST_CASE("Post-move check: the difference names each square, what was expected and seen") {
  const Position start = Position::start();
  const auto want = chessarm::vision::SquareObservations::from_position(start);
  const auto seen =
      chessarm::vision::SquareObservations::from_position(start.play(uci(start, "e2e4")));
  CHECK(occupancy_diff(want, want).empty());
  CHECK(occupancy_diff(want, seen) == "e2 expected w seen ., e4 expected . seen w");
}

TEST_CASE("Tray bookkeeping: a capture fills the plan's tray slot, a promotion empties a reserve") {
  chessarm::planner::PlannerConfig pcfg;
  pcfg.tray_occupancy.assign(pcfg.board.tray_slots_B.size(), std::nullopt);
  pcfg.reserve_available.assign(pcfg.board.reserve_slots.size(), true);
  REQUIRE(pcfg.reserve_available.size() > 1);
  auto p = Position::from_fen("1n5k/P7/8/8/8/8/8/K7 w - - 0 1");
  REQUIRE(p.has_value());
  chessarm::planner::MovePlan plan;
  plan.tray_slots_used = {4, 5};
  plan.reserve_slot_used = 1;
  nlohmann::json diag = nlohmann::json::object();
  const auto tray = book_tray(pcfg, *p, uci(*p, "a7b8q"), plan, diag);
  // The captured knight and the promoted pawn go to the tray, in the plan's slots.
  REQUIRE(tray.size() == 2);
  CHECK(tray[0] == nlohmann::json{{"slot", 4}, {"piece", "n"}});
  CHECK(tray[1] == nlohmann::json{{"slot", 5}, {"piece", "P"}});
  CHECK(pcfg.tray_occupancy[4]->to_char() == 'n');
  CHECK(pcfg.tray_occupancy[5]->to_char() == 'P');
  CHECK_FALSE(pcfg.tray_occupancy[0].has_value());
  CHECK(diag.at("reserve_slot") == 1);
  CHECK_FALSE(pcfg.reserve_available[1]);
  CHECK(pcfg.reserve_available[0]);
  // A quiet move touches nothing.
  nlohmann::json quiet = nlohmann::json::object();
  CHECK(book_tray(pcfg, *p, uci(*p, "a1b1"), chessarm::planner::MovePlan{}, quiet).empty());
  CHECK(quiet.empty());
}

TEST_CASE("Placement error: from the nearest square centre on the board, the tray slot off it") {
  const chessarm::board::BoardGeometry b;
  const chessarm::board::Point3 e4 = b.p_BS(chessarm::board::Square::at(4, 3));
  CHECK(placement_error_m(b, e4.x, e4.y) == doctest::Approx(0.0));
  CHECK(placement_error_m(b, e4.x + 0.003, e4.y - 0.004) == doctest::Approx(0.005));
  const chessarm::board::Point3 t = b.tray_slots_B.front();
  CHECK(placement_error_m(b, t.x + 0.006, t.y) == doctest::Approx(0.006));
}

TEST_CASE("Game PGN: players by the person's colour, the set-up of a non-standard start") {
  chessarm::board::Game g(Position::start());
  (void)g.play(uci(g.position(), "e2e4"));
  const std::string w = game_pgn(g, Color::kWhite, true, "*");
  CHECK(w.find("[Site \"chessarm simulation\"]") != std::string::npos);
  CHECK(w.find("[White \"Person\"]") != std::string::npos);
  CHECK(w.find("[Black \"chessarm\"]") != std::string::npos);
  CHECK(w.find("SetUp") == std::string::npos);
  CHECK(w.find("1. e4 *") != std::string::npos);
  const std::string fen = "8/8/8/8/8/4k3/6P1/q6K w - - 0 1";
  chessarm::board::Game e(*Position::from_fen(fen));
  const std::string b = game_pgn(e, Color::kBlack, false, "1/2-1/2");
  CHECK(b.find("[Site \"chessarm AR4\"]") != std::string::npos);
  CHECK(b.find("[White \"chessarm\"]") != std::string::npos);
  CHECK(b.find("[SetUp \"1\"]") != std::string::npos);
  CHECK(b.find("[FEN \"" + fen + "\"]") != std::string::npos);
  CHECK(b.find("[Result \"1/2-1/2\"]") != std::string::npos);
}

TEST_CASE("Injected faults: KIND@PLY parsed, struck only at that ply, bad text named") {
  const InjectedFault f = parse_injected_fault("garble@7");
  CHECK(f.kind == "garble");
  CHECK(f.ply == 7);
  PlayOptions o;
  o.faults = {f, parse_injected_fault("tip@2")};
  std::ostringstream out;
  std::istringstream in;
  const PlayContext c(o, out, in);
  CHECK(c.fault_at("garble", 7));
  CHECK_FALSE(c.fault_at("garble", 6));
  CHECK(c.fault_at("tip", 2));
  CHECK_FALSE(c.fault_at("knock", 2));
  CHECK_THROWS_WITH_AS(parse_injected_fault("garble"),
                       doctest::Contains("expected KIND@PLY (kinds: engine-crash, engine-hang"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(parse_injected_fault("smoke@3"), doctest::Contains("unknown kind"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(parse_injected_fault("drop@0"),
                       "--inject 'drop@0': PLY must be a number >= 1", std::invalid_argument);
  CHECK_THROWS_WITH_AS(parse_injected_fault("drop@2x"),
                       "--inject 'drop@2x': PLY must be a number >= 1", std::invalid_argument);
  CHECK(parse_injected_fault("loose@4").kind == "loose");
  CHECK(parse_injected_fault("fling@2").kind == "fling");
}

TEST_CASE("Injected faults: loose and fling without the physical world are refused before anything starts") {
  for (const char* f : {"loose@4", "fling@2"}) {
    CAPTURE(f);
    PlayOptions o;
    o.config.sim.physics_enabled = false;
    o.faults = {parse_injected_fault(f)};
    std::ostringstream out, err;
    std::istringstream in;
    CHECK(play(o, out, err, in) == kPlayBadInput);
    CHECK(err.str() == std::string("error: --inject ") + f +
                           ": needs the simulated arm on the physical world "
                           "(sim.physics.enabled: true)\n");
  }
}

TEST_CASE("Play context: say() prints its parts as an ostream would, as one Note") {
  PlayOptions o;
  std::ostringstream out;
  std::istringstream in;
  PlayContext c(o, out, in);
  std::vector<std::string> notes;
  c.bus.subscribe([&](const PlayEvent& e) {
    if (const auto* n = std::get_if<Note>(&e)) notes.push_back(n->text);
  });
  c.say("residual ", 0.5 * 1e-3 * 1e3, " mm, ", 3, " tags, ", 1.0 / 3);
  REQUIRE(notes.size() == 1);
  CHECK(notes[0] == "residual 0.5 mm, 3 tags, 0.333333");
}
