#include "chessarm/vision/tag36h11.hpp"

#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>

#include <memory>
#include <stdexcept>
#include <string>

namespace chessarm::vision {
namespace {

struct FamilyDeleter {
  void operator()(apriltag_family_t* f) const { tag36h11_destroy(f); }
};

const apriltag_family_t& family() {
  static const std::unique_ptr<apriltag_family_t, FamilyDeleter> f(tag36h11_create());
  return *f;
}

}  // namespace

int tag36h11_size() { return static_cast<int>(family().ncodes); }

TagPattern tag36h11_pattern(int id) {
  const apriltag_family_t& f = family();
  if (id < 0 || id >= static_cast<int>(f.ncodes)) {
    throw std::invalid_argument("tag id = " + std::to_string(id) + ": tag36h11 has ids 0.." +
                                std::to_string(f.ncodes - 1));
  }
  TagPattern p;
  // White outer ring, black inner ring; then the data bits as apriltag_to_image() places them:
  // bit i (MSB first) at (bit_x[i] + border_start, bit_y[i] + border_start) with
  // border_start = (total_width - width_at_border) / 2 = 1.
  for (int r = 0; r < 10; ++r) {
    for (int c = 0; c < 10; ++c) p.white[r][c] = r == 0 || r == 9 || c == 0 || c == 9;
  }
  const int border_start = (f.total_width - f.width_at_border) / 2;
  const uint64_t code = f.codes[id];
  for (uint32_t i = 0; i < f.nbits; ++i) {
    if (code & (uint64_t{1} << (f.nbits - i - 1))) {
      p.white[f.bit_y[i] + border_start][f.bit_x[i] + border_start] = true;
    }
  }
  return p;
}

}  // namespace chessarm::vision
