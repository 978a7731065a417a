#pragma once
/// Playing strength for people: one "Elo" or "level" number mapped onto whatever the engine
/// offers (`UCI_LimitStrength` + `UCI_Elo`, or `Skill Level`).
///
/// Mapping between Elo and Stockfish's Skill Level: Stockfish converts UCI_Elo to a fractional
/// skill level with the cubic fit
///     e = (elo - lo) / (hi - lo),  level = clamp(((37.2473 e - 40.8525) e + 22.2943) e - 0.311438, 0, 19)
/// (official-stockfish/Stockfish `src/skill.h`, struct Skill, fit by vondele in PR #2225 and
/// later re-anchored). Stockfish 15.1 (Debian) uses lo = 1350, hi = 2850 and declares exactly
/// that as its UCI_Elo range; current Stockfish uses lo = 1320, hi = 3190. We take lo/hi from
/// the engine's declared UCI_Elo range when it has one, else the current Stockfish anchors.
/// The cubic is strictly increasing on [0, 1] (its derivative has no real root), so it is
/// inverted by bisection.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "chessarm/common/expected.hpp"
#include "chessarm/engine/uci.hpp"

namespace chessarm::engine {

/// A strength request.
struct Strength {
  enum class Kind : std::uint8_t {
    kFull,   ///< no limit (UCI_LimitStrength false, Skill Level at its maximum)
    kElo,    ///< a rating, e.g. 1500
    kLevel,  ///< a Stockfish-style skill level 0..20 (20 = full strength)
  };
  Kind kind = Kind::kFull;
  int value = 0;

  static Strength full() { return {}; }
  static Strength elo(int e) { return {Kind::kElo, e}; }
  static Strength level(int l) { return {Kind::kLevel, l}; }
};

enum class StrengthErrorCode {
  kUnsupported,  ///< the engine has no strength option that can express the request
  kOutOfRange,   ///< the Elo/level lies outside what the engine's options can express
};

/// The option settings that realise a Strength on one engine, plus a sentence for people.
struct StrengthPlan {
  std::vector<std::pair<std::string, std::string>> settings;  ///< (declared name, value) in order
  std::string description;  ///< e.g. "UCI_LimitStrength=true, UCI_Elo=1500"
};

/// Plans `request` for an engine that declared `options`. Errors name the request and the
/// engine's range ("Elo 800 is below the lowest this engine can play (UCI_Elo 1350..2850)").
Expected<StrengthPlan, Error<StrengthErrorCode>> plan_strength(
    const std::vector<OptionSpec>& options, const Strength& request);

/// Stockfish's Elo -> fractional skill level (see the file comment), anchored to [lo, hi].
double stockfish_skill_for_elo(double elo, double lo, double hi);

/// Inverse of stockfish_skill_for_elo for a level in [skill(lo), skill(hi)] (bisection).
double stockfish_elo_for_skill(double level, double lo, double hi);

/// Current Stockfish anchors (src/skill.h: LowestElo, HighestElo).
inline constexpr double kStockfishLowestElo = 1320.0;
inline constexpr double kStockfishHighestElo = 3190.0;

}  // namespace chessarm::engine
