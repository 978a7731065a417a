// `chessarm play` on the physical world with a weak servo (sim.physics.grip_force_n 0.35 N per
// finger): at its full force the jaws hold 2 x 0.5 x 0.35 = 0.35 N of friction, enough for the
// 0.235 N king and the 0.196 N queen the arm carries in this endgame; `loose` halves it to
// 0.175 N, less than either weighs, so the king of the loose move slips in the jaws as they lift
// and is dragged, tipped or left behind (docs/sim_physics.md "Limits"). Nothing is faked: the
// physics loses the piece, the post-move check through the camera must see the board wrong, the
// person puts it right, the arm mates and the record is complete; the soak's assessment of the
// loose ply finds the slip journalled on that ply.
#include <doctest/doctest.h>

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "chessarm/board/notation.hpp"
#include "chessarm/board/pgn.hpp"
#include "cli_run.hpp"
#include "config/app_config.hpp"
#include "soak/assess.hpp"
#include "soak/checks.hpp"

namespace fs = std::filesystem;
using cli_run::Run;

namespace {

// Four plies of play_test.cpp's short endgame: the person (white, in check) moves its king,
// the arm's king goes f4-f3 (ply 2, the loose move) and its queen mates on g2 (ply 4).
constexpr const char* kFen = "8/8/8/8/5kP1/8/1q5K/8 w - - 0 3";

}  // namespace

TEST_SUITE("slow") {
TEST_CASE("Play: with a weak servo the loose king slips out of the carry, the camera sees it, the person fixes it, the arm mates") {
  const fs::path d = cli_run::game_scratch(CHESSARM_EXE, "slip_weak_grip");
  const fs::path weak = d / "weak.yaml";
  std::ofstream(weak) << "sim:\n  physics:\n    grip_force_n: 0.35\n";
  const fs::path game = d / "game";
  const Run r = cli_run::run(CHESSARM_EXE,
                             {"play", "--game-dir", game.string(), "--nodes", "20000", "--speed",
                              "3", "--quiet", "--max-plies", "20", "--fen", kFen, "--config",
                              weak.string(), "--inject", "loose@2"},
                             d, "game");
  INFO(r.out << r.err);
  REQUIRE(r.exit_code == 0);
  // The post-move check reports the loose move, and only it.
  const std::string report = "does not show the position after Kf3";
  CHECK(r.out.find(report) != std::string::npos);
  CHECK(r.out.find("does not show the position after") == r.out.find(report));
  CHECK(r.out.rfind("does not show the position after") == r.out.find(report));

  std::map<int, nlohmann::json> ply;
  for (const auto& j : cli_run::journal(game)) ply[j.at("ply").get<int>()] = j;
  REQUIRE(ply.size() == 4);
  REQUIRE(ply[2]["uci"] == "f4f3");
  REQUIRE(ply[4]["uci"] == "b2g2");
  CHECK(ply[2]["diagnostics"]["fault"] == "loose");
  CHECK_FALSE(ply[2]["diagnostics"].value("board_fixes", nlohmann::json::array()).empty());
  // What physics did, journalled on the ply it happened in: the king at 0.175 N per finger
  // slid in the jaws (or left them), the queen at 0.35 N held.
  const auto& king = ply[2]["sim_truth"]["carries"];
  REQUIRE(king.is_array());
  REQUIRE(king.size() == 1);
  CHECK(king[0]["piece"] == "k");
  CHECK((king[0]["dropped"].get<bool>() || king[0]["slip_m"].get<double>() > 0.01));
  CHECK(king[0]["peak_contact_force_n"].get<double>() < 0.7);  // below the full 2 x 0.35 N
  const auto& queen = ply[4]["sim_truth"]["carries"];
  REQUIRE(queen.is_array());
  REQUIRE(queen.size() == 1);
  CHECK(queen[0]["piece"] == "q");
  CHECK_FALSE(queen[0]["dropped"].get<bool>());
  CHECK(queen[0]["slip_m"].get<double>() < 0.002);
  CHECK(queen[0]["peak_contact_force_n"].get<double>() > 0.6);
  CHECK(queen[0]["peak_contact_force_n"].get<double>() < 1.0);

  // The game ends in the arm's mate with a complete record.
  const auto setup = nlohmann::json::parse(cli_run::slurp(game / "game.json"));
  CHECK(setup["result"] == "0-1");
  const auto games = chessarm::board::read_pgn(cli_run::slurp(game / "game.pgn"));
  REQUIRE(games.size() == 1);
  REQUIRE(games[0].game.has_value());
  const auto& nodes = games[0].game->mainline.nodes;
  REQUIRE(nodes.size() == 4);
  for (int i = 0; i < 4; ++i) {
    CHECK(chessarm::board::to_uci(nodes[static_cast<std::size_t>(i)].move) ==
          ply[i + 1]["uci"].get<std::string>());
  }

  // The soak's checks pass (the loose ply's slip is the fault's, not the arm's own), and its
  // assessment of the loose fault: injected, detected (the true board after the ply is the
  // recorded one), recovered, the evidence naming the king's slip and the fix asked.
  const auto planner = chessarm::app::AppConfig::defaults().planner;
  const auto verdict = chessarm::app::soak::check_game(game, planner, 20);
  for (const auto& v : verdict.violations) MESSAGE(v);
  CHECK(verdict.violations.empty());
  std::vector<nlohmann::json> journal;
  journal.reserve(ply.size());
  for (const auto& entry : ply) journal.push_back(entry.second);
  chessarm::app::soak::FaultOutcome f;
  f.fault.kind = "loose";
  f.fault.ply = 2;
  chessarm::app::soak::assess(f, journal, verdict.violations.empty(), 4);
  INFO(f.evidence);
  CHECK(f.injected);
  CHECK(f.detected);
  CHECK(f.recovered);
  CHECK(f.evidence.find("k slipped ") == 0);
  CHECK(f.evidence.find("1 board fix(es) asked") != std::string::npos);
  CHECK(f.evidence.find("the grip held") == std::string::npos);
}
}  // TEST_SUITE("slow")
