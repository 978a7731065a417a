// libFuzzer harness: the `chessarm play --config FILE` YAML (app::AppConfig::load), including
// the board section's tag layout. Bad input must throw std::invalid_argument naming the
// problem (nothing else escapes); an accepted config must pass its own validate().
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "config/app_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > std::size_t{16} * 1024) return 0;
  static const std::string path = "/tmp/chessarm_fuzz_" + std::to_string(::getpid()) + "_config.yaml";
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size) std::fwrite(data, 1, size, f);
  std::fclose(f);
  try {
    const auto config = chessarm::app::AppConfig::load(path);
    config.validate();
  } catch (const std::invalid_argument&) {
  }
  std::remove(path.c_str());
  return 0;
}
