#pragma once
/// Reading camera images from files (replays, `chessarm vision ...`, calibration folders).
/// Only PNG and JPEG are decoded, and the size declared in the file's header is checked before
/// OpenCV allocates it: a 100-byte PNG may declare 60000 x 60000 pixels, and cv::imread would
/// ask for 10 GB (OpenCV's own cap is 2^30 pixels). Found by fuzz/fuzz_image.cpp.

#include <string>

#include <opencv2/core/mat.hpp>

#include "chessarm/common/expected.hpp"

namespace chessarm::vision {

/// Largest image read: 8192 x 8192 pixels (a 64 MP camera frame).
inline constexpr long long kMaxImagePixels = 8192LL * 8192LL;

/// Decodes a PNG or JPEG file as 8-bit BGR. The error says why ("no such file", "not a PNG or
/// JPEG image", "declares 60000 x 60000 pixels: more than ...", "corrupt PNG data").
Expected<cv::Mat, std::string> read_image(const std::string& path);

/// The same for bytes in memory (the file's contents).
Expected<cv::Mat, std::string> decode_image(const std::string& bytes);

}  // namespace chessarm::vision
