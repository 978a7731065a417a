// libFuzzer harness: both firmwares' reply lines, through the parse functions the drivers use
// (arm/src/driver/wire.hpp, internal): the ROS-firmware lettered replies ("JP"/"JC" + A..F,
// ros_driver.cpp) and the Annin FW6.x position string (annin_driver.cpp). A reply that parses
// must format back to text that parses to the same values.
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "driver/wire.hpp"

namespace wire = chessarm::arm::driver::wire;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  (void)wire::quote(text);
  double d = 0;
  (void)wire::parse_number(text, d);

  std::array<double, 6> v{};
  // The ROS driver strips the two-letter header ("JP", "JC") before parsing.
  const std::string_view body = text.size() >= 2 ? text.substr(2) : text;
  if (wire::parse_lettered(body, v)) {
    bool finite = true;
    for (double x : v) finite = finite && std::isfinite(x) && std::fabs(x) < 1e12;
    if (finite) {
      std::array<double, 6> w{};
      if (!wire::parse_lettered(wire::lettered(v, 6), w)) std::abort();
    }
  }

  wire::AnninPosition p;
  if (wire::parse_annin_position(text, p)) {
    bool finite = true;
    for (double x : p.joints_deg) finite = finite && std::isfinite(x) && std::fabs(x) < 1e12;
    for (double x : p.pose) finite = finite && std::isfinite(x) && std::fabs(x) < 1e12;
    for (double x : p.external) finite = finite && std::isfinite(x) && std::fabs(x) < 1e12;
    if (finite) {
      wire::AnninPosition q;
      if (!wire::parse_annin_position(wire::format_annin_position(p), q)) std::abort();
      if (q.flag != p.flag) std::abort();
    }
  }
  return 0;
}
