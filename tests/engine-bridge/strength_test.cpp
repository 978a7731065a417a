#include <doctest/doctest.h>
#include <cmath>

#include "chessarm/engine/strength.hpp"

using namespace chessarm::engine;

namespace {

std::vector<OptionSpec> stockfish15_options() {
  return {*parse_option("option name Skill Level type spin default 20 min 0 max 20"),
          *parse_option("option name UCI_LimitStrength type check default false"),
          *parse_option("option name UCI_Elo type spin default 1350 min 1350 max 2850")};
}

}  // namespace

TEST_CASE("Strength: Elo maps to UCI_LimitStrength + UCI_Elo when offered") {
  auto plan = plan_strength(stockfish15_options(), Strength::elo(1700));
  REQUIRE(plan);
  REQUIRE(plan->settings.size() == 2);
  CHECK(plan->settings[0] == std::pair<std::string, std::string>{"UCI_LimitStrength", "true"});
  CHECK(plan->settings[1] == std::pair<std::string, std::string>{"UCI_Elo", "1700"});
  CHECK(plan->description == "UCI_LimitStrength=true, UCI_Elo=1700");
}

TEST_CASE("Strength: Elo outside the engine's UCI_Elo range is an error naming the range") {
  auto plan = plan_strength(stockfish15_options(), Strength::elo(800));
  REQUIRE_FALSE(plan);
  CHECK(plan.error().code == StrengthErrorCode::kOutOfRange);
  CHECK(plan.error().message == "Elo 800 is outside what the engine can play (UCI_Elo 1350..2850)");
}

TEST_CASE("Strength: Elo on an engine with only Skill Level uses Stockfish's mapping") {
  const std::vector<OptionSpec> opts = {
      *parse_option("option name skill level type spin default 20 min 0 max 20")};
  // Stockfish's cubic at the bottom anchor is -0.31 -> clamped 0; at the top 18.38 -> 18.
  CHECK(plan_strength(opts, Strength::elo(1320))->settings[0].second == "0");
  CHECK(plan_strength(opts, Strength::elo(3190))->settings[0].second == "18");
  auto mid = plan_strength(opts, Strength::elo(2000));
  REQUIRE(mid);
  const double expected = stockfish_skill_for_elo(2000, kStockfishLowestElo, kStockfishHighestElo);
  CHECK(mid->settings[0].second == std::to_string(static_cast<int>(std::lround(expected))));
  CHECK(mid->settings[0].first == "skill level");  // the engine's own spelling
}

TEST_CASE("Strength: level maps to Skill Level and switches UCI_LimitStrength off") {
  auto plan = plan_strength(stockfish15_options(), Strength::level(5));
  REQUIRE(plan);
  CHECK(plan->description == "UCI_LimitStrength=false, Skill Level=5");
  CHECK(plan_strength(stockfish15_options(), Strength::level(21)).error().code ==
        StrengthErrorCode::kOutOfRange);
}

TEST_CASE("Strength: level on an engine with only UCI_Elo inverts the mapping") {
  const std::vector<OptionSpec> opts = {
      *parse_option("option name UCI_LimitStrength type check default false"),
      *parse_option("option name UCI_Elo type spin default 1350 min 1350 max 2850")};
  auto plan = plan_strength(opts, Strength::level(10));
  REQUIRE(plan);
  REQUIRE(plan->settings.size() == 2);
  const int elo = std::stoi(plan->settings[1].second);
  CHECK(elo > 1350);
  CHECK(elo < 2850);
  // Round trip through the forward mapping lands on level 10.
  CHECK(stockfish_skill_for_elo(elo, 1350, 2850) == doctest::Approx(10.0).epsilon(0.01));
  CHECK(plan_strength(opts, Strength::level(20))->description == "UCI_LimitStrength=false");
}

TEST_CASE("Strength: an engine without strength options gives a clear message") {
  const std::vector<OptionSpec> opts = {
      *parse_option("option name Hash type spin default 16 min 1 max 64")};
  auto plan = plan_strength(opts, Strength::elo(1500));
  REQUIRE_FALSE(plan);
  CHECK(plan.error().code == StrengthErrorCode::kUnsupported);
  CHECK(plan.error().message.find("neither UCI_LimitStrength+UCI_Elo nor 'Skill Level'") !=
        std::string::npos);
  CHECK(plan_strength(opts, Strength::full()).has_value());
}

TEST_CASE("Strength: the Elo/skill mapping is monotonic and inverts exactly") {
  double prev = -1.0;
  for (int elo = 1320; elo <= 3190; elo += 10) {
    const double s = stockfish_skill_for_elo(elo, 1320, 3190);
    CHECK(s >= prev);
    prev = s;
    if (s > 0.0 && s < 18.3) {
      CHECK(stockfish_elo_for_skill(s, 1320, 3190) == doctest::Approx(elo).epsilon(1e-6));
    }
  }
}
