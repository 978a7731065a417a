#pragma once
/// Reading OpenCV FileStorage YAML files (camera intrinsics, replay manifests, hand-eye results)
/// without OpenCV's own YAML parser. OpenCV 4.6's parser never returns on some malformed input
/// (a line "----" or "- --" after an indented mapping; found by fuzz/fuzz_camera.cpp, inputs in
/// assets/testdata/fuzz/camera/), and these files come from users. The text is parsed with
/// yaml-cpp after the FileStorage header ("%YAML:1.0", not standard YAML) is dropped. Files are
/// still written with cv::FileStorage, so OpenCV programs read what chessarm writes and chessarm
/// reads what OpenCV's calibration tools write (YAML only, not FileStorage XML/JSON).

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "chessarm/common/expected.hpp"

namespace chessarm::vision {

/// One parsed document: a top-level mapping. Accessors return a message naming the key and the
/// rule on failure; callers prefix the file name.
class OpenCvYaml {
 public:
  /// Reads and parses `path`. Errors: missing or unreadable file, over 1 MiB, not YAML, top
  /// level not a mapping.
  static Expected<OpenCvYaml, std::string> load(const std::string& path);
  /// Parses a document held in memory (same rules as load()).
  static Expected<OpenCvYaml, std::string> parse(std::string_view text);

  /// True when `key` is present with a non-null value.
  bool has(std::string_view key) const;
  Expected<int, std::string> integer(std::string_view key) const;
  Expected<double, std::string> real(std::string_view key) const;  ///< finite numbers only
  Expected<std::string, std::string> text(std::string_view key) const;
  /// A sequence of scalars as strings; an absent or null key is an empty list.
  Expected<std::vector<std::string>, std::string> list(std::string_view key) const;
  /// An `!!opencv-matrix` mapping (rows, cols, dt, data), or a flat sequence of numbers read as
  /// one row, as CV_64F. The declared rows x cols must not exceed `max_elements` and must match
  /// the data's length; every entry must be a finite number.
  Expected<cv::Mat, std::string> matrix(std::string_view key, int max_elements) const;

 private:
  struct Impl;
  explicit OpenCvYaml(std::shared_ptr<const Impl> impl) : impl_(std::move(impl)) {}
  std::shared_ptr<const Impl> impl_;
};

}  // namespace chessarm::vision
