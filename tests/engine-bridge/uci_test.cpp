#include <doctest/doctest.h>

#include "chessarm/engine/uci.hpp"

using namespace chessarm::engine;

TEST_CASE("Uci: tokenize splits on any whitespace including \\r and tabs") {
  const auto t = tokenize("  info\tdepth  3 \r");
  REQUIRE(t.size() == 3);
  CHECK(t[0] == "info");
  CHECK(t[1] == "depth");
  CHECK(t[2] == "3");
  CHECK(tokenize("   ").empty());
}

TEST_CASE("Uci: parses a Stockfish info line with every common field") {
  const auto info = parse_info(
      "info depth 12 seldepth 17 multipv 2 score cp -35 wdl 120 700 180 nodes 123456 nps "
      "987654 hashfull 12 tbhits 3 time 125 pv e2e4 e7e5 g1f3");
  REQUIRE(info);
  CHECK(info->depth == 12);
  CHECK(info->seldepth == 17);
  CHECK(info->multipv == 2);
  REQUIRE(info->score);
  CHECK(info->score->kind == Score::Kind::kCentipawns);
  CHECK(info->score->value == -35);
  REQUIRE(info->wdl);
  CHECK(info->wdl->win == 120);
  CHECK(info->wdl->draw == 700);
  CHECK(info->wdl->loss == 180);
  CHECK(info->nodes == 123456);
  CHECK(info->nps == 987654);
  CHECK(info->hashfull == 12);
  CHECK(info->tbhits == 3);
  CHECK(info->time_ms == 125);
  CHECK(info->pv == std::vector<std::string>{"e2e4", "e7e5", "g1f3"});
  CHECK(info->unknown_tokens == 0);
}

TEST_CASE("Uci: info fields in any order, bounds, mate scores and currmove") {
  auto a = parse_info("info pv d2d4 score mate -3 lowerbound depth 5");
  REQUIRE(a);
  CHECK(a->pv == std::vector<std::string>{"d2d4"});
  REQUIRE(a->score);
  CHECK(a->score->kind == Score::Kind::kMate);
  CHECK(a->score->value == -3);
  CHECK(a->score->lowerbound);
  CHECK_FALSE(a->score->upperbound);
  CHECK(a->depth == 5);
  CHECK(a->score->describe() == "#-3 (lowerbound)");

  auto b = parse_info("info depth 20 currmove e7e8Q currmovenumber 7 cpuload 500 sbhits 2");
  REQUIRE(b);
  CHECK(b->currmove == "e7e8q");
  CHECK(b->currmovenumber == 7);
  CHECK(b->cpuload == 500);
  CHECK(b->sbhits == 2);

  auto c = parse_info("info score cp 35 upperbound");
  REQUIRE(c);
  CHECK(c->score->upperbound);
  CHECK(c->score->describe() == "+0.35 (upperbound)");
}

TEST_CASE("Uci: info string takes the rest of the line verbatim") {
  auto info = parse_info("info depth 3 string NNUE  evaluation using nn.nnue  enabled  ");
  REQUIRE(info);
  CHECK(info->depth == 3);
  CHECK(info->string == "NNUE  evaluation using nn.nnue  enabled");
}

TEST_CASE("Uci: junk in an info line is skipped and counted, the rest still parsed") {
  auto info = parse_info("info depth x bogus 17 score cp notanumber nodes 99 pv e2e4 zz9 e7e5");
  REQUIRE(info);
  CHECK_FALSE(info->depth.has_value());
  CHECK_FALSE(info->score.has_value());
  CHECK(info->nodes == 99);
  CHECK(info->pv == std::vector<std::string>{"e2e4"});  // pv ends at the first non-move
  CHECK(info->unknown_tokens >= 4);
  CHECK_FALSE(parse_info("information depth 3").has_value());
  CHECK_FALSE(parse_info("").has_value());
}

TEST_CASE("Uci: bestmove with ponder, (none), NULL, upper-case promotion, extra spaces") {
  auto a = parse_bestmove("bestmove   e7e8Q   ponder  (none) \r");
  REQUIRE(a);
  CHECK(a->move == "e7e8q");
  CHECK_FALSE(a->ponder.has_value());
  auto b = parse_bestmove("bestmove g1f3 ponder d7d5");
  REQUIRE(b);
  CHECK(b->ponder == "d7d5");
  CHECK(parse_bestmove("bestmove (none)")->move == "(none)");
  CHECK(parse_bestmove("bestmove NULL")->move == "(none)");
  CHECK_FALSE(parse_bestmove("bestmove").has_value());
  CHECK_FALSE(parse_bestmove("info bestmove e2e4").has_value());
}

TEST_CASE("Uci: option lines of every type") {
  auto spin = parse_option("option name Hash type spin default 16 min 1 max 33554432");
  REQUIRE(spin);
  CHECK(spin->name == "Hash");
  CHECK(spin->type == OptionType::kSpin);
  CHECK(spin->default_value == "16");
  CHECK(spin->min == 1);
  CHECK(spin->max == 33554432);

  auto check = parse_option("option name UCI_ShowWDL type check default false");
  REQUIRE(check);
  CHECK(check->type == OptionType::kCheck);
  CHECK(check->default_value == "false");

  auto button = parse_option("option name Clear Hash type button");
  REQUIRE(button);
  CHECK(button->name == "Clear Hash");
  CHECK(button->type == OptionType::kButton);

  auto combo = parse_option(
      "option name Analysis Contempt type combo default Both var Off var White var Black var Both");
  REQUIRE(combo);
  CHECK(combo->name == "Analysis Contempt");
  CHECK(combo->vars == std::vector<std::string>{"Off", "White", "Black", "Both"});
  CHECK(combo->default_value == "Both");

  auto str = parse_option("option name SyzygyPath type string default <empty>");
  REQUIRE(str);
  CHECK(str->type == OptionType::kString);
  CHECK(str->default_value.empty());
  auto str2 = parse_option("option name Debug Log File type string default ");
  REQUIRE(str2);
  CHECK(str2->name == "Debug Log File");
  CHECK(str2->default_value.empty());
  auto str3 = parse_option("option name Book type string default my  min book.bin");
  REQUIRE(str3);
  CHECK(str3->default_value == "my  min book.bin");
}

TEST_CASE("Uci: malformed option lines are rejected with the reason") {
  CHECK(parse_option("option type check").error().code == UciParseErrorCode::kMissingName);
  CHECK(parse_option("option name X").error().code == UciParseErrorCode::kMissingType);
  auto unk = parse_option("option name X type slider default 3");
  CHECK(unk.error().code == UciParseErrorCode::kUnknownType);
  CHECK(unk.error().message == "option 'X' has unknown type 'slider'");
  CHECK(parse_option("option name X type spin default 1 min 5 max 2").error().code ==
        UciParseErrorCode::kBadBound);
  CHECK(parse_option("option name X type spin default x min 1 max 2").error().code ==
        UciParseErrorCode::kBadBound);
  CHECK(parse_option("id name X").error().code == UciParseErrorCode::kNotAnOption);
}

TEST_CASE("Uci: option values are validated against the declaration") {
  const auto spin = *parse_option("option name Hash type spin default 16 min 1 max 1024");
  CHECK(*validate_option_value(spin, "64") == "64");
  auto over = validate_option_value(spin, "2048");
  CHECK(over.error().code == OptionValueErrorCode::kOutOfRange);
  CHECK(over.error().message == "option 'Hash' = '2048': must be in [1, 1024]");
  CHECK(validate_option_value(spin, "12abc").error().code == OptionValueErrorCode::kNotInteger);
  CHECK(validate_option_value(spin, "").error().code == OptionValueErrorCode::kNotInteger);

  const auto check = *parse_option("option name Ponder type check default false");
  CHECK(*validate_option_value(check, "TRUE") == "true");
  CHECK(validate_option_value(check, "yes").error().code == OptionValueErrorCode::kBadCheck);

  const auto combo = *parse_option("option name Style type combo default Normal var Solid var Normal");
  CHECK(*validate_option_value(combo, "solid") == "Solid");  // the engine's spelling is sent
  auto bad = validate_option_value(combo, "Wild");
  CHECK(bad.error().code == OptionValueErrorCode::kNotAChoice);
  CHECK(bad.error().message == "option 'Style' = 'Wild': must be one of {Solid, Normal}");

  const auto button = *parse_option("option name Clear Hash type button");
  CHECK(validate_option_value(button, "").has_value());
  CHECK(validate_option_value(button, "1").error().code == OptionValueErrorCode::kButtonValue);

  const auto str = *parse_option("option name SyzygyPath type string default <empty>");
  CHECK(*validate_option_value(str, "") == "<empty>");
  CHECK(*validate_option_value(str, "/tb/a b") == "/tb/a b");
  CHECK(validate_option_value(str, "a\nquit").error().code == OptionValueErrorCode::kBadString);
}
