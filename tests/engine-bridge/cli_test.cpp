// `chessarm engine ...` end to end: the real binary, run as a child, against stockfish and the
// fault engine; checks output and the documented exit codes 0/2/3/4.

#include <doctest/doctest.h>

#include <cstdlib>

#include "chessarm/engine/process.hpp"
#include "test_support.hpp"

using namespace chessarm::engine;
using namespace chessarm::engine::test;
using namespace std::chrono_literals;

namespace {

struct Run {
  int code = -1;
  std::string out;
  std::string err;
};

Run run_cli(const std::vector<std::string>& args) {
  std::vector<std::string> argv = {"engine"};
  argv.insert(argv.end(), args.begin(), args.end());
  auto p = ChildProcess::spawn(CHESSARM_CLI, argv);
  REQUIRE(p);
  Run r;
  const auto deadline = Clock::now() + 20s;
  while (true) {
    auto line = (*p)->read_line(deadline);
    if (!line) break;
    r.out += *line + "\n";
  }
  auto st = (*p)->wait_exit(deadline);
  REQUIRE(st);
  REQUIRE(st->exited);
  r.code = st->code;
  for (const auto& l : (*p)->stderr_tail()) r.err += l + "\n";
  return r;
}

}  // namespace

TEST_CASE("Cli: engine bestmove prints UCI, SAN and score, exit 0") {
  auto r = run_cli({"bestmove", "--fen", "7k/4P1pp/8/8/8/8/8/K7", "w", "-", "-", "0", "1",
                    "--depth", "6"});
  CHECK(r.code == 0);
  CHECK(r.out.rfind("bestmove e7e8", 0) == 0);
  CHECK(r.out.find("(e8=") != std::string::npos);
  CHECK(r.out.find("score #1") != std::string::npos);
}

TEST_CASE("Cli: engine analyse --multipv 2 --json lists two lines") {
  auto r = run_cli({"analyse", "--moves", "e2e4", "--depth", "6", "--multipv", "2", "--json"});
  CHECK(r.code == 0);
  CHECK(r.out.find("\"multipv\":2") != std::string::npos);
  CHECK(r.out.find("\"engine\":\"Stockfish") != std::string::npos);
}

TEST_CASE("Cli: no legal move exits 3 with the reason, without an engine") {
  auto mate = run_cli({"--engine", "no-such-engine", "bestmove", "--fen",
                       "R5k1/5ppp/8/8/8/8/5PPP/6K1 b - - 1 1"});
  CHECK(mate.code == 3);
  CHECK(mate.out == "no legal move: checkmate\n");
  auto stale = run_cli({"bestmove", "--fen", "k7/2Q5/1K6/8/8/8/8/8 b - - 0 1", "--json"});
  CHECK(stale.code == 3);
  CHECK(stale.out.find("\"reason\":\"stalemate\"") != std::string::npos);
}

TEST_CASE("Cli: engine failures exit 4 with why") {
  auto missing = run_cli({"--engine", "no-such-engine", "bestmove", "--depth", "1"});
  CHECK(missing.code == 4);
  CHECK(missing.err.find("engine 'no-such-engine' not found") != std::string::npos);
  ::setenv("FAULT_ENGINE_MODE", "bestmove", 1);
  ::setenv("FAULT_ENGINE_ARG", "a1a1", 1);
  auto illegal = run_cli({"--engine", fault_engine(), "bestmove", "--depth", "1"});
  ::unsetenv("FAULT_ENGINE_MODE");
  ::unsetenv("FAULT_ENGINE_ARG");
  CHECK(illegal.code == 4);
  CHECK(illegal.err.find("illegal engine move") != std::string::npos);
  CHECK(illegal.err.find("'a1a1'") != std::string::npos);
}

TEST_CASE("Cli: bad input exits 2 naming the problem") {
  auto fen = run_cli({"bestmove", "--fen", "8/8/8/8/8/8/8/8 w - - 0 1"});
  CHECK(fen.code == 2);
  CHECK(fen.err.find("--fen:") != std::string::npos);
  auto opt = run_cli({"--option", "Hash=0", "bestmove", "--depth", "1"});
  CHECK(opt.code == 2);
  CHECK(opt.err.find("option 'Hash' = '0': must be in [1, 33554432]") != std::string::npos);
  auto sub = run_cli({"ponder"});
  CHECK(sub.code == 2);
  CHECK(sub.err.find("unknown subcommand 'ponder'") != std::string::npos);
}

TEST_CASE("Cli: engine info lists the declared options") {
  auto r = run_cli({"info"});
  CHECK(r.code == 0);
  CHECK(r.out.find("name:   Stockfish") == 0);
  CHECK(r.out.find("  Hash (spin) default '16' range 1..") != std::string::npos);
}
