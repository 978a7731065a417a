#pragma once
/// UCI protocol text: parsing of the engine's lines and validation of option values.
///
/// Reference: S. Meyer-Kahlen, "Description of the universal chess interface (UCI)", April 2006
/// (Debian: /usr/share/doc/stockfish/engine-interface.txt.gz). The parsers follow the spec's
/// tolerance rules: arbitrary whitespace between tokens (spaces, tabs, a stray '\r'), unknown
/// tokens are skipped, and a line that is not understood is reported as such instead of
/// aborting. Moves stay as text here; the engine bridge checks them against `board`.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "chessarm/common/expected.hpp"

namespace chessarm::engine {

/// Splits on any run of ASCII whitespace (space, \t, \r, \n, \v, \f).
std::vector<std::string_view> tokenize(std::string_view line);

/// An engine evaluation from the side to move's point of view.
struct Score {
  enum class Kind : std::uint8_t { kCentipawns, kMate };
  Kind kind = Kind::kCentipawns;
  /// Centipawns, or moves (not plies) to mate: > 0 the side to move mates, < 0 it gets mated,
  /// 0 = it is mated now ("score mate 0", Stockfish in a mated position).
  int value = 0;
  bool lowerbound = false;  ///< the true score is >= value
  bool upperbound = false;  ///< the true score is <= value

  /// "+0.35", "-1.20", "#3", "#-2" (with " (lowerbound)"/" (upperbound)" if set).
  std::string describe() const;
};

/// Win/draw/loss per mille from the side to move's point of view (`info ... wdl W D L`).
struct Wdl {
  int win = 0;
  int draw = 0;
  int loss = 0;
};

/// One `info` line. Absent fields stay empty; unknown tokens are counted in `unknown_tokens`.
struct Info {
  std::optional<int> depth;
  std::optional<int> seldepth;
  std::optional<std::int64_t> time_ms;  ///< search time so far [ms]
  std::optional<std::int64_t> nodes;
  std::optional<std::int64_t> nps;      ///< nodes per second
  std::optional<int> multipv;           ///< 1-based line index
  std::optional<Score> score;
  std::optional<Wdl> wdl;
  std::optional<std::string> currmove;  ///< UCI text, not validated
  std::optional<int> currmovenumber;
  std::optional<int> hashfull;          ///< per mille
  std::optional<std::int64_t> tbhits;
  std::optional<std::int64_t> sbhits;
  std::optional<int> cpuload;           ///< per mille
  std::vector<std::string> pv;          ///< UCI move texts, not validated
  std::vector<std::string> refutation;  ///< UCI move texts
  std::optional<std::string> string;    ///< `info string`: the rest of the line, verbatim
  int unknown_tokens = 0;               ///< tokens skipped because they were not understood
};

/// Parses a line whose first token is `info`; std::nullopt if it is not an info line.
/// Never fails otherwise: a field with a malformed value is skipped and counted as unknown.
std::optional<Info> parse_info(std::string_view line);

/// `bestmove <move> [ponder <move>]` with the texts as sent (lower-cased; AnMon sends upper-case
/// promotion letters, python-chess `chess/engine.py` L1853ff).
struct BestMove {
  std::string move;                   ///< may be "(none)", "0000", "NULL" or an illegal move
  std::optional<std::string> ponder;  ///< absent, or as sent ("(none)" dropped)
};

/// Parses a `bestmove` line; std::nullopt if the first token is not `bestmove` or no move
/// follows it.
std::optional<BestMove> parse_bestmove(std::string_view line);

/// The declared type of an engine option (UCI spec, "option").
enum class OptionType : std::uint8_t { kCheck, kSpin, kCombo, kButton, kString };

/// "check", "spin", ...
const char* to_string(OptionType type);

/// An option as the engine declared it in `option name ... type ...`.
struct OptionSpec {
  std::string name;           ///< exactly as the engine spelled it (may contain spaces)
  OptionType type = OptionType::kString;
  std::string default_value;  ///< "" when none or `<empty>`
  std::optional<std::int64_t> min;  ///< spin only
  std::optional<std::int64_t> max;  ///< spin only
  std::vector<std::string> vars;    ///< combo only, as declared
};

enum class UciParseErrorCode {
  kNotAnOption,  ///< the line does not start with `option`
  kMissingName,  ///< no `name` or an empty name
  kMissingType,  ///< no `type`
  kUnknownType,  ///< a type other than check/spin/combo/button/string
  kBadBound,     ///< spin min/max/default not an integer, or min > max
};

/// Parses an `option` line. String defaults keep their inner spacing; `<empty>` becomes "".
Expected<OptionSpec, Error<UciParseErrorCode>> parse_option(std::string_view line);

enum class OptionValueErrorCode {
  kBadCheck,     ///< not true/false
  kNotInteger,   ///< spin value is not an integer
  kOutOfRange,   ///< spin value outside [min, max]
  kNotAChoice,   ///< combo value is not one of the declared vars
  kButtonValue,  ///< a value was given for a button
  kBadString,    ///< string value contains a line break
};

/// Checks `value` against the declaration and returns the text to send after `value`
/// (check: "true"/"false"; combo: the var as the engine spelled it; string: "" -> "<empty>";
/// button: ""). The error message names the option, the value and the rule.
Expected<std::string, Error<OptionValueErrorCode>> validate_option_value(const OptionSpec& spec,
                                                                         std::string_view value);

/// ASCII case-insensitive equality (UCI option names "should not be case sensitive").
bool iequals(std::string_view a, std::string_view b);

}  // namespace chessarm::engine
