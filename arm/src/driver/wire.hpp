#pragma once
// Wire-format helpers shared by the drivers and the emulator (not installed).

#include <array>
#include <string>
#include <string_view>
#include <vector>

namespace chessarm::arm::driver::wire {

/// Printable rendering of bytes for error messages: 'ES0\r\n' with \xNN escapes, cut at 80.
std::string quote(std::string_view bytes);

/// "A<v0>B<v1>...F<v5>" with `decimals` digits (like Arduino String(x, d) / std::to_string).
std::string lettered(const std::array<double, 6>& values, int decimals);

/// Strictly parses "A<num>B<num>...F<num>" (exactly six numbers, letters in order, nothing
/// else). False on any deviation (garbled bytes).
bool parse_lettered(std::string_view body, std::array<double, 6>& out);

/// Parses a whole decimal number (optional sign, digits, optional fraction); false otherwise.
bool parse_number(std::string_view text, double& out);

/// printf into a std::string.
std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));

/// Annin FW6.x position string (sendRobotPos): "A<j1>...F<j6>G<x>H<y>I<z>J<rz>K<ry>L<rx>
/// M<speedViolation>N<debug>O<flag>P<j7>Q<j8>R<j9>".
struct AnninPosition {
  std::array<double, 6> joints_deg{};
  std::array<double, 6> pose{};  ///< X, Y, Z [mm], Rz, Ry, Rx [deg]
  std::string speed_violation;
  std::string debug;
  std::string flag;  ///< "" | "EB" (E-stop) | "EC<6 digits>" (collision) | ...
  std::array<double, 3> external{};
};
bool parse_annin_position(std::string_view text, AnninPosition& out);
std::string format_annin_position(const AnninPosition& p);

}  // namespace chessarm::arm::driver::wire
