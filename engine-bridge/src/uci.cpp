#include "chessarm/engine/uci.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>

namespace chessarm::engine {
namespace {

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
}

char lower(char c) { return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c; }

std::string to_lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = lower(c);
  return out;
}

template <class Int>
std::optional<Int> parse_int(std::string_view s) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  Int v{};
  const auto* end = s.data() + s.size();
  const auto [ptr, ec] = std::from_chars(s.data(), end, v);
  if (ec != std::errc() || ptr != end || s.empty()) return std::nullopt;
  return v;
}

// A UCI move text: 4 or 5 characters, squares a1..h8, optional promotion letter; also the
// null move "0000". Used to decide where a pv/refutation list ends.
bool looks_like_move(std::string_view t) {
  if (t == "0000") return true;
  if (t.size() != 4 && t.size() != 5) return false;
  auto file = [](char c) { return c >= 'a' && c <= 'h'; };
  auto rank = [](char c) { return c >= '1' && c <= '8'; };
  if (!file(t[0]) || !rank(t[1]) || !file(lower(t[2])) || !rank(t[3])) return false;
  if (t.size() == 5) {
    const char p = lower(t[4]);
    return p == 'q' || p == 'r' || p == 'b' || p == 'n';
  }
  return true;
}

// The text of `line` from the start of token `tok` (a view into `line`) to the end,
// right-trimmed.
std::string rest_of_line(std::string_view line, std::string_view tok) {
  const auto start = static_cast<std::size_t>(tok.data() - line.data());
  std::string_view rest = line.substr(start);
  while (!rest.empty() && is_space(rest.back())) rest.remove_suffix(1);
  return std::string(rest);
}

}  // namespace

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (lower(a[i]) != lower(b[i])) return false;
  }
  return true;
}

std::vector<std::string_view> tokenize(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_space(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !is_space(line[i])) ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

std::string Score::describe() const {
  std::string out;
  if (kind == Kind::kMate) {
    out = "#" + std::to_string(value);
  } else {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%+.2f", value / 100.0);
    out = buf;
  }
  if (lowerbound) out += " (lowerbound)";
  if (upperbound) out += " (upperbound)";
  return out;
}

std::optional<Info> parse_info(std::string_view line) {
  const auto tok = tokenize(line);
  if (tok.empty() || tok[0] != "info") return std::nullopt;
  Info info;
  const std::size_t n = tok.size();
  std::size_t i = 1;
  // Reads tok[i+1] as an integer into `field` and advances; a malformed value counts as
  // unknown and the value token is consumed only when it is not itself a keyword-like word.
  auto take_int = [&](auto& field) {
    using T = typename std::decay_t<decltype(field)>::value_type;
    if (i + 1 < n) {
      if (auto v = parse_int<T>(tok[i + 1])) {
        field = *v;
        i += 2;
        return;
      }
    }
    ++info.unknown_tokens;
    ++i;
  };
  auto take_moves = [&](std::vector<std::string>& out) {
    ++i;
    while (i < n && looks_like_move(tok[i])) out.push_back(to_lower(tok[i++]));
  };
  while (i < n) {
    const std::string_view k = tok[i];
    if (k == "depth") {
      take_int(info.depth);
    } else if (k == "seldepth") {
      take_int(info.seldepth);
    } else if (k == "time") {
      take_int(info.time_ms);
    } else if (k == "nodes") {
      take_int(info.nodes);
    } else if (k == "nps") {
      take_int(info.nps);
    } else if (k == "multipv") {
      take_int(info.multipv);
    } else if (k == "currmovenumber") {
      take_int(info.currmovenumber);
    } else if (k == "hashfull") {
      take_int(info.hashfull);
    } else if (k == "tbhits") {
      take_int(info.tbhits);
    } else if (k == "sbhits") {
      take_int(info.sbhits);
    } else if (k == "cpuload") {
      take_int(info.cpuload);
    } else if (k == "currmove") {
      if (i + 1 < n && looks_like_move(tok[i + 1])) {
        info.currmove = to_lower(tok[i + 1]);
        i += 2;
      } else {
        ++info.unknown_tokens;
        ++i;
      }
    } else if (k == "pv") {
      take_moves(info.pv);
    } else if (k == "refutation") {
      info.refutation.clear();
      take_moves(info.refutation);
    } else if (k == "currline") {
      // currline [cpunr] move...: skipped (only sent with UCI_ShowCurrLine).
      ++i;
      if (i < n && parse_int<int>(tok[i])) ++i;
      while (i < n && looks_like_move(tok[i])) ++i;
    } else if (k == "score") {
      Score s;
      bool ok = false;
      if (i + 2 < n && (tok[i + 1] == "cp" || tok[i + 1] == "mate")) {
        if (auto v = parse_int<int>(tok[i + 2])) {
          s.kind = tok[i + 1] == "cp" ? Score::Kind::kCentipawns : Score::Kind::kMate;
          s.value = *v;
          ok = true;
          i += 3;
          // Bounds may follow the value (spec) -- accept them in any number and order.
          while (i < n && (tok[i] == "lowerbound" || tok[i] == "upperbound")) {
            (tok[i] == "lowerbound" ? s.lowerbound : s.upperbound) = true;
            ++i;
          }
        }
      }
      if (ok) {
        info.score = s;
      } else {
        ++info.unknown_tokens;
        ++i;
      }
    } else if (k == "lowerbound" || k == "upperbound") {
      // A bound that appears away from its score (some engines put it before `cp`).
      if (info.score) (k == "lowerbound" ? info.score->lowerbound : info.score->upperbound) = true;
      ++i;
    } else if (k == "wdl") {
      std::optional<int> w, d, l;
      if (i + 3 < n) {
        w = parse_int<int>(tok[i + 1]);
        d = parse_int<int>(tok[i + 2]);
        l = parse_int<int>(tok[i + 3]);
      }
      if (w && d && l) {
        info.wdl = Wdl{*w, *d, *l};
        i += 4;
      } else {
        ++info.unknown_tokens;
        ++i;
      }
    } else if (k == "string") {
      info.string = i + 1 < n ? rest_of_line(line, tok[i + 1]) : std::string();
      break;
    } else {
      ++info.unknown_tokens;
      ++i;
    }
  }
  return info;
}

std::optional<BestMove> parse_bestmove(std::string_view line) {
  const auto tok = tokenize(line);
  if (tok.size() < 2 || tok[0] != "bestmove") return std::nullopt;
  BestMove bm;
  bm.move = to_lower(tok[1]);
  if (bm.move == "null") bm.move = "(none)";
  for (std::size_t i = 2; i + 1 < tok.size(); ++i) {
    if (tok[i] == "ponder") {
      const std::string p = to_lower(tok[i + 1]);
      if (p != "(none)" && p != "null") bm.ponder = p;
      break;
    }
  }
  return bm;
}

const char* to_string(OptionType type) {
  switch (type) {
    case OptionType::kCheck: return "check";
    case OptionType::kSpin: return "spin";
    case OptionType::kCombo: return "combo";
    case OptionType::kButton: return "button";
    case OptionType::kString: return "string";
  }
  return "?";
}

Expected<OptionSpec, Error<UciParseErrorCode>> parse_option(std::string_view line) {
  using E = UciParseErrorCode;
  const auto tok = tokenize(line);
  if (tok.empty() || tok[0] != "option") return fail(E::kNotAnOption, "not an option line");
  // name ... type: the name is every token between them, joined by single spaces.
  std::size_t i = 1;
  while (i < tok.size() && tok[i] != "name") ++i;
  if (i >= tok.size()) return fail(E::kMissingName, "option line without 'name': " + std::string(line));
  ++i;
  std::string name;
  while (i < tok.size() && tok[i] != "type") {
    if (!name.empty()) name += ' ';
    name += tok[i++];
  }
  if (name.empty()) return fail(E::kMissingName, "option line with an empty name: " + std::string(line));
  if (i + 1 >= tok.size()) {
    return fail(E::kMissingType, "option '" + name + "' has no 'type'");
  }
  OptionSpec spec;
  spec.name = name;
  const std::string_view type = tok[i + 1];
  if (type == "check") {
    spec.type = OptionType::kCheck;
  } else if (type == "spin") {
    spec.type = OptionType::kSpin;
  } else if (type == "combo") {
    spec.type = OptionType::kCombo;
  } else if (type == "button") {
    spec.type = OptionType::kButton;
  } else if (type == "string") {
    spec.type = OptionType::kString;
  } else {
    return fail(E::kUnknownType,
                "option '" + name + "' has unknown type '" + std::string(type) + "'");
  }
  i += 2;
  if (spec.type == OptionType::kString) {
    // The default of a string is the rest of the line (it may contain any word).
    while (i < tok.size() && tok[i] != "default") ++i;
    if (i + 1 < tok.size()) spec.default_value = rest_of_line(line, tok[i + 1]);
    if (spec.default_value == "<empty>") spec.default_value.clear();
    return spec;
  }
  // Other types: keyword/value sections; `var` repeats.
  std::string_view section;
  std::string current;
  auto flush = [&]() -> Status<Error<UciParseErrorCode>> {
    if (section == "default") {
      spec.default_value = current == "<empty>" ? std::string() : current;
    } else if (section == "min" || section == "max") {
      const auto v = parse_int<std::int64_t>(current);
      if (!v) {
        return fail(E::kBadBound, "option '" + name + "': " + std::string(section) + " '" +
                                      current + "' is not an integer");
      }
      (section == "min" ? spec.min : spec.max) = *v;
    } else if (section == "var") {
      spec.vars.push_back(current);
    }
    current.clear();
    return {};
  };
  for (; i < tok.size(); ++i) {
    const std::string_view t = tok[i];
    if (t == "default" || t == "min" || t == "max" || t == "var") {
      if (!section.empty()) {
        if (auto st = flush(); !st) return Unexpected(st.error());
      }
      section = t;
      continue;
    }
    if (section.empty()) continue;  // junk between type and the first keyword
    if (!current.empty()) current += ' ';
    current += t;
  }
  if (!section.empty()) {
    if (auto st = flush(); !st) return Unexpected(st.error());
  }
  if (spec.type == OptionType::kSpin) {
    if (spec.min && spec.max && *spec.min > *spec.max) {
      return fail(E::kBadBound, "option '" + name + "': min " + std::to_string(*spec.min) +
                                    " > max " + std::to_string(*spec.max));
    }
    if (!spec.default_value.empty() && !parse_int<std::int64_t>(spec.default_value)) {
      return fail(E::kBadBound, "option '" + name + "': default '" + spec.default_value +
                                    "' is not an integer");
    }
  }
  return spec;
}

Expected<std::string, Error<OptionValueErrorCode>> validate_option_value(const OptionSpec& spec,
                                                                         std::string_view value) {
  using E = OptionValueErrorCode;
  const std::string quoted = "option '" + spec.name + "' = '" + std::string(value) + "'";
  switch (spec.type) {
    case OptionType::kCheck:
      if (iequals(value, "true")) return std::string("true");
      if (iequals(value, "false")) return std::string("false");
      return fail(E::kBadCheck, quoted + ": a check option takes true or false");
    case OptionType::kSpin: {
      const auto v = parse_int<std::int64_t>(value);
      if (!v) return fail(E::kNotInteger, quoted + ": a spin option takes an integer");
      if ((spec.min && *v < *spec.min) || (spec.max && *v > *spec.max)) {
        return fail(E::kOutOfRange,
                    quoted + ": must be in [" +
                        (spec.min ? std::to_string(*spec.min) : std::string("-inf")) + ", " +
                        (spec.max ? std::to_string(*spec.max) : std::string("inf")) + "]");
      }
      return std::to_string(*v);
    }
    case OptionType::kCombo: {
      for (const auto& var : spec.vars) {
        if (iequals(var, value)) return var;
      }
      std::string choices;
      for (const auto& var : spec.vars) choices += (choices.empty() ? "" : ", ") + var;
      return fail(E::kNotAChoice, quoted + ": must be one of {" + choices + "}");
    }
    case OptionType::kButton:
      if (!value.empty()) {
        return fail(E::kButtonValue,
                    quoted + ": a button takes no value (pass just the name)");
      }
      return std::string();
    case OptionType::kString:
      if (value.find_first_of("\r\n") != std::string_view::npos) {
        return fail(E::kBadString, "option '" + spec.name + "': a string value must not contain "
                                   "a line break");
      }
      return value.empty() ? std::string("<empty>") : std::string(value);
  }
  return fail(E::kBadString, quoted + ": unknown option type");
}

}  // namespace chessarm::engine
