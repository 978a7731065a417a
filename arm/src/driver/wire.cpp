#include "driver/wire.hpp"

#include <cstdarg>
#include <cstdio>
#include <cstdlib>

namespace chessarm::arm::driver::wire {

std::string quote(std::string_view bytes) {
  std::string out;
  for (char c : bytes.substr(0, 80)) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '\r') {
      out += "\\r";
    } else if (c == '\n') {
      out += "\\n";
    } else if (u < 0x20 || u >= 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", u);
      out += buf;
    } else {
      out += c;
    }
  }
  if (bytes.size() > 80) out += "...";
  return "'" + out + "'";
}

std::string format(const char* fmt, ...) {
  char buf[512];
  va_list ap;
  va_start(ap, fmt);
  const int n = std::vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  if (n < 0) return {};
  return {buf, static_cast<std::size_t>(n) < sizeof buf ? static_cast<std::size_t>(n)
                                                        : sizeof buf - 1};
}

std::string lettered(const std::array<double, 6>& values, int decimals) {
  std::string out;
  for (int i = 0; i < 6; ++i) {
    out += static_cast<char>('A' + i);
    out += format("%.*f", decimals, values[static_cast<std::size_t>(i)]);
  }
  return out;
}

bool parse_number(std::string_view text, double& out) {
  if (text.empty() || text.size() > 40) return false;
  std::size_t i = 0;
  if (text[i] == '-' || text[i] == '+') ++i;
  bool digits = false, dot = false;
  for (; i < text.size(); ++i) {
    if (text[i] >= '0' && text[i] <= '9') {
      digits = true;
    } else if (text[i] == '.' && !dot) {
      dot = true;
    } else {
      return false;
    }
  }
  if (!digits) return false;
  const std::string s(text);
  out = std::strtod(s.c_str(), nullptr);
  return true;
}

bool parse_lettered(std::string_view body, std::array<double, 6>& out) {
  std::size_t pos = 0;
  for (int i = 0; i < 6; ++i) {
    if (pos >= body.size() || body[pos] != static_cast<char>('A' + i)) return false;
    ++pos;
    std::size_t end = (i == 5) ? body.size() : body.find(static_cast<char>('A' + i + 1), pos);
    if (end == std::string_view::npos) return false;
    if (!parse_number(body.substr(pos, end - pos), out[static_cast<std::size_t>(i)])) {
      return false;
    }
    pos = end;
  }
  return true;
}

bool parse_annin_position(std::string_view text, AnninPosition& out) {
  // Fields in order; numbers for A..L and P..R, free text for M, N, O.
  static constexpr char kLetters[] = "ABCDEFGHIJKLMNOPQR";
  std::size_t pos = 0;
  std::array<std::string_view, 18> fields;
  for (int i = 0; i < 18; ++i) {
    if (pos >= text.size() || text[pos] != kLetters[i]) return false;
    ++pos;
    std::size_t end = text.size();
    if (i < 17) {
      end = text.find(kLetters[i + 1], pos);
      // The O (flag) field may contain letters such as "EB"/"EC..."; P follows it.
      if (end == std::string_view::npos) return false;
    }
    fields[static_cast<std::size_t>(i)] = text.substr(pos, end - pos);
    pos = end;
  }
  for (std::size_t i = 0; i < 6; ++i) {
    if (!parse_number(fields[i], out.joints_deg[i])) return false;
    if (!parse_number(fields[i + 6], out.pose[i])) return false;
  }
  out.speed_violation = std::string(fields[12]);
  out.debug = std::string(fields[13]);
  out.flag = std::string(fields[14]);
  for (std::size_t i = 0; i < 3; ++i) {
    if (!parse_number(fields[15 + i], out.external[i])) return false;
  }
  if (out.speed_violation != "0" && out.speed_violation != "1") return false;
  return true;
}

std::string format_annin_position(const AnninPosition& p) {
  std::string s;
  for (int i = 0; i < 6; ++i) s += format("%c%.3f", 'A' + i, p.joints_deg[static_cast<std::size_t>(i)]);
  for (int i = 0; i < 6; ++i) s += format("%c%.3f", 'G' + i, p.pose[static_cast<std::size_t>(i)]);
  s += "M" + p.speed_violation + "N" + p.debug + "O" + p.flag;
  // Arduino String(float) prints two decimals (J7_pos etc.).
  for (int i = 0; i < 3; ++i) s += format("%c%.2f", 'P' + i, p.external[static_cast<std::size_t>(i)]);
  return s;
}

}  // namespace chessarm::arm::driver::wire
