// `chessarm perft` and `chessarm pgn` (board's subcommands), run in-process with stdout and
// stderr captured.
#include <doctest/doctest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "chessarm/board/pgn.hpp"
#include "cli_capture.hpp"
#include "commands/commands.hpp"

namespace {

using chessarm::test::Run;
using chessarm::test::run;

std::string pgn_file(const char* name) {
  return std::string(CHESSARM_SOURCE_DIR) + "/assets/testdata/pgn/" + name;
}

}  // namespace

TEST_CASE("Cli perft: prints the total alone, or one line per root move then the total") {
  using chessarm::app::run_perft;
  Run r = run(run_perft, {"3"});
  CHECK(r.rc == 0);
  CHECK(r.out == "8902\n");
  r = run(run_perft, {"2", "--divide", "--fen", "8/2p5/3p4/KP5r/1R3p1k/8/4P1P1/8 w - - 0 1"});
  CHECK(r.rc == 0);
  CHECK(r.out.find("e2e4: 16\n") != std::string::npos);
  CHECK(r.out.size() >= 4);
  CHECK(r.out.substr(r.out.size() - 4) == "191\n");
  CHECK(std::count(r.out.begin(), r.out.end(), '\n') == 15);  // 14 root moves + total
  r = run(run_perft, {"1", "--json"});
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["nodes"] == 20);
  CHECK(j["depth"] == 1);
}

TEST_CASE("Cli perft: a bad FEN or depth exits 2 with the reason") {
  using chessarm::app::run_perft;
  Run r = run(run_perft, {"2", "--fen", "8/8/8/8/8/8/8/8 w - - 0 1"});
  CHECK(r.rc == 2);
  CHECK(r.out.empty());
  CHECK(r.err == "error: FEN field 1 (piece placement): no white king (must be exactly one)\n");
  r = run(run_perft, {"deep"});
  CHECK(r.rc == 2);
  CHECK(r.err.find("DEPTH 'deep' must be an integer in 0..12") != std::string::npos);
  r = run(run_perft, {"13"});
  CHECK(r.rc == 2);
}

TEST_CASE("Cli pgn: re-emits in export format; --check reports per game; exit 1 on a bad game") {
  using chessarm::app::run_pgn;
  Run r = run(run_pgn, {pgn_file("features.pgn")});
  CHECK(r.rc == 0);
  CHECK(r.err.empty());
  const auto again = chessarm::board::read_pgn(r.out);
  CHECK(again.size() == 5);
  for (const auto& g : again) CHECK(g.game.has_value());

  r = run(run_pgn, {"--check", pgn_file("mixed_bad.pgn")});
  CHECK(r.rc == 1);
  CHECK(std::count(r.out.begin(), r.out.end(), '\n') == 9);
  CHECK(r.out.find("game 1 (line 1): OK") != std::string::npos);
  CHECK(r.out.find("game 2 (line 6): line 9, column 13: move 'Ke3'") != std::string::npos);

  r = run(run_pgn, {pgn_file("mixed_bad.pgn"), "--json", "--check"});
  CHECK(r.rc == 1);
  const auto j = nlohmann::json::parse(r.out);
  REQUIRE(j.size() == 9);
  CHECK(j[0]["ok"] == true);
  CHECK(j[1]["ok"] == false);
  CHECK(j[1]["error"]["line"] == 9);
  CHECK(j[1]["error"]["column"] == 13);

  r = run(run_pgn, {"/nonexistent/file.pgn"});
  CHECK(r.rc == 2);
  CHECK(r.err.find("cannot read '/nonexistent/file.pgn'") != std::string::npos);
}
