// libFuzzer harness: camera image files as the project decodes them (vision::decode_image,
// behind read_image for replays and `chessarm vision`), then AprilTag detection on what
// decodes, as the pipeline's first step. Any decoded image must be 8-bit BGR of a sane size.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "chessarm/vision/image_io.hpp"
#include "chessarm/vision/tags.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > std::size_t{256} * 1024) return 0;
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  auto image = chessarm::vision::decode_image(bytes);
  if (!image) return 0;
  if (image->type() != CV_8UC3 || image->empty() ||
      static_cast<long long>(image->cols) * image->rows > chessarm::vision::kMaxImagePixels) {
    std::abort();
  }
  if (static_cast<long long>(image->cols) * image->rows <= 640LL * 480) {
    static const chessarm::vision::TagDetector detector;
    (void)detector.detect(*image);
  }
  return 0;
}
