// libFuzzer harness: camera calibration YAML (vision::CameraModel::load on a temp file, as
// `--camera <file>` loads it). An accepted model must save and load back.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "chessarm/vision/camera_model.hpp"

namespace {
std::string temp_path(const char* suffix) {
  return "/tmp/chessarm_fuzz_" + std::to_string(::getpid()) + suffix;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > std::size_t{16} * 1024) return 0;
  static const std::string path = temp_path("_camera.yaml");
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size) std::fwrite(data, 1, size, f);
  std::fclose(f);
  auto model = chessarm::vision::CameraModel::load(path);
  std::remove(path.c_str());
  if (model) {
    static const std::string saved = temp_path("_camera_saved.yaml");
    if (auto st = model->save(saved); !st) {
      std::fprintf(stderr, "save failed: %s\n", st.error().message.c_str());
      std::abort();
    }
    auto again = chessarm::vision::CameraModel::load(saved);
    std::remove(saved.c_str());
    if (!again) {  // a model we accepted and wrote must load back
      std::fprintf(stderr, "reload failed: %s\n", again.error().message.c_str());
      std::abort();
    }
  }
  return 0;
}
