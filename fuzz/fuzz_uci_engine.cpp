// libFuzzer harness: UCI engine output lines (engine::parse_info / parse_bestmove /
// parse_option / validate_option_value), one line per input as the engine reader feeds them.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "chessarm/engine/uci.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace chessarm::engine;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  // The reader splits on '\n'; feed each line like it does.
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    (void)tokenize(line);
    (void)parse_info(line);
    (void)parse_bestmove(line);
    if (auto spec = parse_option(line)) {
      (void)validate_option_value(*spec, "");
      (void)validate_option_value(*spec, "true");
      (void)validate_option_value(*spec, "-2147483649");
      (void)validate_option_value(*spec, spec->name);
      for (const auto& v : spec->vars) (void)validate_option_value(*spec, v);
    }
    start = end + 1;
  }
  return 0;
}
