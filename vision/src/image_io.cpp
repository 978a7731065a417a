#include "chessarm/vision/image_io.hpp"

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <utility>

#include <opencv2/imgcodecs.hpp>

namespace chessarm::vision {
namespace {

Unexpected<std::string> error(std::string message) {
  return Unexpected<std::string>(std::move(message));
}

std::uint32_t be16(const std::string& b, std::size_t i) {
  return (static_cast<std::uint32_t>(static_cast<unsigned char>(b[i])) << 8) |
         static_cast<unsigned char>(b[i + 1]);
}

std::uint32_t be32(const std::string& b, std::size_t i) { return (be16(b, i) << 16) | be16(b, i + 2); }

struct Size {
  std::uint32_t width = 0, height = 0;
};

/// PNG: the first chunk is IHDR with width and height (PNG spec, ISO/IEC 15948 §11.2.2).
Expected<Size, std::string> png_size(const std::string& b) {
  if (b.size() < 24 || b.compare(12, 4, "IHDR") != 0) return error("PNG without an IHDR header");
  return Size{be32(b, 16), be32(b, 20)};
}

/// JPEG: walks the marker segments to the first start-of-frame (ITU-T T.81 §B.2.2).
Expected<Size, std::string> jpeg_size(const std::string& b) {
  std::size_t i = 2;
  while (i + 4 <= b.size()) {
    if (static_cast<unsigned char>(b[i]) != 0xFF) return error("corrupt JPEG marker structure");
    const unsigned marker = static_cast<unsigned char>(b[i + 1]);
    if (marker == 0xFF) {  // fill byte
      ++i;
      continue;
    }
    if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD8)) {  // segments without length
      i += 2;
      continue;
    }
    const std::uint32_t length = be16(b, i + 2);
    if (length < 2) return error("corrupt JPEG segment length");
    const bool sof = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 &&
                     marker != 0xCC;
    if (sof) {
      if (length < 7 || i + 9 > b.size()) return error("truncated JPEG frame header");
      return Size{be16(b, i + 7), be16(b, i + 5)};
    }
    if (marker == 0xDA || marker == 0xD9) break;  // scan data or end before any frame header
    i += 2 + length;
  }
  return error("JPEG without a frame header");
}

}  // namespace

Expected<cv::Mat, std::string> decode_image(const std::string& bytes) {
  static const std::string kPng("\x89PNG\r\n\x1a\n", 8);
  Expected<Size, std::string> size = error("");
  if (bytes.compare(0, kPng.size(), kPng) == 0) {
    size = png_size(bytes);
  } else if (bytes.size() >= 3 && static_cast<unsigned char>(bytes[0]) == 0xFF &&
             static_cast<unsigned char>(bytes[1]) == 0xD8 &&
             static_cast<unsigned char>(bytes[2]) == 0xFF) {
    size = jpeg_size(bytes);
  } else {
    return error("not a PNG or JPEG image");
  }
  if (!size) return error(size.error());
  if (size->width == 0 || size->height == 0) return error("declares an empty image");
  if (size->width > kMaxImagePixels / size->height) {  // w * h > max, without overflow
    return error("declares " + std::to_string(size->width) + " x " +
                 std::to_string(size->height) + " pixels: more than 8192 x 8192");
  }
  const cv::Mat buffer(1, static_cast<int>(bytes.size()), CV_8U,
                       const_cast<char*>(bytes.data()));  // imdecode only reads it
  cv::Mat image;
  try {
    image = cv::imdecode(buffer, cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    return error("cannot be decoded: " + e.msg);
  }
  if (image.empty()) return error("corrupt image data (the decoder gave up)");
  return image;
}

Expected<cv::Mat, std::string> read_image(const std::string& path) {
  std::error_code ec;
  const auto bytes_on_disk = std::filesystem::file_size(path, ec);
  if (ec) return error("no such file or not readable");
  if (bytes_on_disk > (256u << 20)) return error("larger than 256 MiB: not a camera image");
  std::ifstream in(path, std::ios::binary);
  if (!in) return error("not readable");
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return decode_image(bytes);
}

}  // namespace chessarm::vision
