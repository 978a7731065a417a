// libFuzzer harness: replay manifests (vision::load_manifest on DIR/manifest.yaml, as
// `chessarm replay DIR` reads them). An accepted manifest must save and load back equal.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "chessarm/vision/replay.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > std::size_t{16} * 1024) return 0;
  static const std::string dir = [] {
    std::string d = "/tmp/chessarm_fuzz_" + std::to_string(::getpid()) + "_replay";
    std::filesystem::create_directories(d);
    return d;
  }();
  const std::string path = dir + "/manifest.yaml";
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size) std::fwrite(data, 1, size, f);
  std::fclose(f);
  auto m = chessarm::vision::load_manifest(dir);
  if (m) {
    if (auto st = chessarm::vision::save_manifest(dir, *m); !st) {
      std::fprintf(stderr, "save failed: %s\n", st.error().message.c_str());
      std::abort();
    }
    auto again = chessarm::vision::load_manifest(dir);
    if (!again || again->frames != m->frames || again->start_fen != m->start_fen ||
        again->promotions != m->promotions || again->stable_frames != m->stable_frames) {
      std::fprintf(stderr, "reload differs: %s\n",
                   again ? "fields changed" : again.error().message.c_str());
      if (again) {
        for (size_t i = 0; i < m->frames.size() && i < again->frames.size(); ++i) {
          if (m->frames[i] != again->frames[i]) {
            std::fprintf(stderr, "frame %zu: [%s] became [%s]\n", i, m->frames[i].c_str(),
                         again->frames[i].c_str());
          }
        }
      }
      std::abort();
    }
  }
  std::remove(path.c_str());
  return 0;
}
