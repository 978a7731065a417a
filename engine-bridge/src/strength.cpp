#include "chessarm/engine/strength.hpp"

#include <algorithm>
#include <cmath>

namespace chessarm::engine {
namespace {

const OptionSpec* find(const std::vector<OptionSpec>& options, std::string_view name,
                       OptionType type) {
  for (const auto& o : options) {
    if (o.type == type && iequals(o.name, name)) return &o;
  }
  return nullptr;
}

double cubic(double e) { return ((37.2473 * e - 40.8525) * e + 22.2943) * e - 0.311438; }

}  // namespace

double stockfish_skill_for_elo(double elo, double lo, double hi) {
  return std::clamp(cubic((elo - lo) / (hi - lo)), 0.0, 19.0);
}

double stockfish_elo_for_skill(double level, double lo, double hi) {
  double a = 0.0;
  double b = 1.0;
  if (level <= cubic(a)) return lo;
  if (level >= cubic(b)) return hi;
  for (int i = 0; i < 60; ++i) {
    const double m = 0.5 * (a + b);
    (cubic(m) < level ? a : b) = m;
  }
  return lo + 0.5 * (a + b) * (hi - lo);
}

Expected<StrengthPlan, Error<StrengthErrorCode>> plan_strength(
    const std::vector<OptionSpec>& options, const Strength& request) {
  using E = StrengthErrorCode;
  const OptionSpec* limit = find(options, "UCI_LimitStrength", OptionType::kCheck);
  const OptionSpec* elo = find(options, "UCI_Elo", OptionType::kSpin);
  const OptionSpec* skill = find(options, "Skill Level", OptionType::kSpin);
  const bool has_elo = limit && elo;
  StrengthPlan plan;
  auto add = [&](const OptionSpec* o, std::string value) {
    plan.description += (plan.description.empty() ? "" : ", ") + o->name + "=" + value;
    plan.settings.emplace_back(o->name, std::move(value));
  };
  auto full = [&] {
    if (limit) add(limit, "false");
    if (skill && skill->max) add(skill, std::to_string(*skill->max));
  };

  switch (request.kind) {
    case Strength::Kind::kFull:
      full();
      if (plan.settings.empty()) plan.description = "engine has no strength options; full strength";
      return plan;

    case Strength::Kind::kElo: {
      const int want = request.value;
      if (has_elo) {
        const auto lo = elo->min.value_or(0);
        const auto hi = elo->max.value_or(100000);
        if (want < lo || want > hi) {
          return fail(E::kOutOfRange, "Elo " + std::to_string(want) + " is outside what the "
                                      "engine can play (" + elo->name + " " +
                                          std::to_string(lo) + ".." + std::to_string(hi) + ")");
        }
        add(limit, "true");
        add(elo, std::to_string(want));
        return plan;
      }
      if (skill) {
        const double lo = kStockfishLowestElo;
        const double hi = kStockfishHighestElo;
        if (want < lo || want > hi) {
          return fail(E::kOutOfRange,
                      "Elo " + std::to_string(want) + " is outside the range " +
                          std::to_string(static_cast<int>(lo)) + ".." +
                          std::to_string(static_cast<int>(hi)) +
                          " that Skill Level can express (Stockfish's Elo anchors)");
        }
        const auto smin = skill->min.value_or(0);
        const auto smax = skill->max.value_or(20);
        const auto level = std::clamp<std::int64_t>(
            std::llround(stockfish_skill_for_elo(want, lo, hi)), smin, smax);
        add(skill, std::to_string(level));
        plan.description += " (Stockfish's mapping of Elo " + std::to_string(want) + ")";
        return plan;
      }
      return fail(E::kUnsupported,
                  "the engine offers neither UCI_LimitStrength+UCI_Elo nor 'Skill Level'; it "
                  "cannot play at Elo " + std::to_string(want));
    }

    case Strength::Kind::kLevel: {
      const int want = request.value;
      if (skill) {
        const auto smin = skill->min.value_or(0);
        const auto smax = skill->max.value_or(20);
        if (want < smin || want > smax) {
          return fail(E::kOutOfRange, "level " + std::to_string(want) + " is outside " +
                                          skill->name + " " + std::to_string(smin) + ".." +
                                          std::to_string(smax));
        }
        if (limit) add(limit, "false");
        add(skill, std::to_string(want));
        return plan;
      }
      if (has_elo) {
        if (want < 0 || want > 20) {
          return fail(E::kOutOfRange, "level " + std::to_string(want) + " is outside 0..20");
        }
        if (want == 20) {
          full();
          return plan;
        }
        const double lo = static_cast<double>(elo->min.value_or(1350));
        const double hi = static_cast<double>(elo->max.value_or(2850));
        const auto e = std::clamp<std::int64_t>(
            std::llround(stockfish_elo_for_skill(want, lo, hi)), elo->min.value_or(0),
            elo->max.value_or(100000));
        add(limit, "true");
        add(elo, std::to_string(e));
        plan.description += " (Stockfish's mapping of level " + std::to_string(want) + ")";
        return plan;
      }
      return fail(E::kUnsupported,
                  "the engine offers neither 'Skill Level' nor UCI_LimitStrength+UCI_Elo; it "
                  "cannot play at level " + std::to_string(want));
    }
  }
  return fail(E::kUnsupported, "unknown strength request");
}

}  // namespace chessarm::engine
