// `chessarm vision accuracy`, run in-process: bad lists are refused with the option named, and a
// small sweep (real renderer, real AprilTag, real move inference) accounts for every ply.
#include <doctest/doctest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "cli_capture.hpp"
#include "commands/commands.hpp"

using chessarm::app::run_vision_accuracy;
using chessarm::test::Run;
using chessarm::test::run;

TEST_CASE("vision accuracy CLI: a bad --seeds or --games item is named with its option") {
  Run r = run(run_vision_accuracy, {"--seeds", "7,x"});
  CHECK(r.rc == 2);
  CHECK(r.err.find("--seeds: 'x' is not a non-negative integer") != std::string::npos);
  r = run(run_vision_accuracy, {"--seeds", "7", "--games", "3,-1"});
  CHECK(r.rc == 2);
  CHECK(r.err.find("--games: '-1' is not a non-negative integer") != std::string::npos);
  r = run(run_vision_accuracy, {"--seeds", "7,8,9", "--games", "1,2"});
  CHECK(r.rc == 2);
  CHECK(r.err.find("--games has 2 counts for 3 seeds") != std::string::npos);
  r = run(run_vision_accuracy, {"--plies", "0"});
  CHECK(r.rc == 2);
  CHECK(r.err.find("--plies must be an integer in [1, 500]") != std::string::npos);
}

TEST_CASE("vision accuracy CLI: a one-game sweep reads its plies and reports them in JSON") {
  const Run r = run(run_vision_accuracy, {"--seeds", "5", "--games", "1", "--plies", "3", "--json"});
  REQUIRE_MESSAGE(r.rc == 0, r.err);
  const auto j = nlohmann::json::parse(r.out);
  REQUIRE(j["runs"].size() == 1);
  CHECK(j["runs"][0]["seed"] == 5);
  CHECK(j["plies"] == 3);
  CHECK(j["wrong"] == 0);
  CHECK(j["correct"].get<int>() + j["refused"].get<int>() == 3);
}
