#include <doctest/doctest.h>

#include <string>

#include "chessarm/common/expected.hpp"

namespace {
enum class Code { kBad, kWorse };

chessarm::Expected<int, chessarm::Error<Code>> half(int x) {
  if (x % 2 != 0) return chessarm::fail(Code::kBad, std::to_string(x) + " is odd");
  return x / 2;
}
}  // namespace

TEST_CASE("Expected: holds a value or an error with its message") {
  auto ok = half(4);
  REQUIRE(ok.has_value());
  CHECK(*ok == 2);
  auto bad = half(3);
  REQUIRE_FALSE(bad.has_value());
  CHECK(bad.error().code == Code::kBad);
  CHECK(bad.error().message == "3 is odd");
  CHECK(bad.value_or(-1) == -1);
}

TEST_CASE("Status: success by default, error when built from fail()") {
  chessarm::Status<chessarm::Error<Code>> good;
  CHECK(good.has_value());
  chessarm::Status<chessarm::Error<Code>> bad = chessarm::fail(Code::kWorse, "worse");
  REQUIRE_FALSE(bad.has_value());
  CHECK(bad.error().code == Code::kWorse);
  CHECK(bad.error().message == "worse");
}
