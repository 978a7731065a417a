#pragma once
/// AprilTag detection: a thin wrapper over the apriltag 3.3 C library (AprilRobotics) that keeps
/// apriltag types out of the public API, filters detections by expected id and decision margin,
/// and undistorts the corners after detecting on the raw image (apriltag#146: the detector does
/// not model lens distortion, so undistort the corners, not the image).
///
/// Corner order of a detection (apriltag 3 `apriltag_detection_t::p`), in the tag's own pattern
/// picture as printed (u right, v down, viewed from the front):
///
///        v=-1   3 ---------- 2
///               |   tag id   |
///        v=+1   0 ---------- 1
///             u=-1         u=+1
///
/// i.e. 0 bottom-left, 1 bottom-right, 2 top-right, 3 top-left, counter-clockwise in the image of
/// a front-facing tag. The corners are the outer corners of the black border (the "tag size" of
/// apriltag's pose API), not of the white quiet zone.

#include <array>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "chessarm/common/expected.hpp"

namespace chessarm::vision {

/// Detector settings. Defaults are the values measured in docs/vision_perception.md.
struct TagDetectorOptions {
  /// Tag family; only "tag36h11" (default; research/chess_robots.md §4.1) and "tag25h9" and
  /// "tag16h5" are wired.
  std::string family = "tag36h11";
  /// apriltag quad_decimate: quad detection on an image decimated by this factor; decoding stays
  /// at full resolution, so corner accuracy is unaffected (apriltag README "Tuning").
  /// 2 is the measured choice for 1280x720 (bench/vision_perception.cpp): 3 loses the far,
  /// small tags; 1 costs ~4x more.
  double quad_decimate = 2.0;
  /// apriltag quad_sigma: Gaussian blur sigma [px] of the image used for quad detection only
  /// (0 = none). 0.8 is the value apriltag.h suggests for noisy images; measured here it also
  /// makes quad detection ~6x cheaper on a noisy 1280x720 frame (fewer spurious edge
  /// segments) with the same 8 tags and corner error (docs/vision_perception.md).
  double quad_sigma = 0.8;
  /// apriltag decode_sharpening (library default 0.25).
  double decode_sharpening = 0.25;
  /// Worker threads inside the detector.
  int threads = 1;
  /// Maximum corrected bits. 1 keeps the tag36h11 quick-decode table at 0.78 MB instead of
  /// 27 MB for 2 bits (allwpilib#6516).
  int max_hamming = 1;
  /// Detections with a smaller apriltag decision_margin are rejected (ghost tags; apriltag#361).
  double min_decision_margin = 25.0;

  /// @throws std::invalid_argument naming the field, value and rule.
  void validate() const;
};

/// One decoded tag.
struct TagDetection {
  int id = -1;
  int hamming = 0;             ///< bits corrected
  double decision_margin = 0;  ///< apriltag's decoding confidence (larger is better)
  /// Corners in the raw (distorted) image [px], order as drawn at the top of this file, in
  /// OpenCV's pixel convention (centre of the top-left pixel at (0, 0)): apriltag's own
  /// coordinates minus 0.5 px (AprilRobotics/apriltag#121).
  std::array<cv::Point2d, 4> corners_px{};
  /// The same corners undistorted into the ideal pinhole image of the same camera matrix K
  /// [px]; equal to corners_px when no distortion was given.
  std::array<cv::Point2d, 4> corners_undistorted_px{};
  cv::Point2d center_px{};  ///< raw image [px]
};

/// Why a detection was not used.
struct TagRejection {
  int id = -1;
  std::string reason;  ///< e.g. "id 17 not in the board layout", "decision margin 12.1 < 25"
};

/// All detections of one image, split into accepted and rejected.
struct TagDetections {
  std::vector<TagDetection> accepted;
  std::vector<TagRejection> rejected;
};

enum class TagErrorCode {
  kBadImage,  ///< empty image or unsupported pixel type
};

/// Owns one apriltag detector and family. Not thread-safe (one per thread).
class TagDetector {
 public:
  /// @throws std::invalid_argument for bad options (TagDetectorOptions::validate).
  explicit TagDetector(TagDetectorOptions options = {});
  ~TagDetector();
  TagDetector(const TagDetector&) = delete;
  TagDetector& operator=(const TagDetector&) = delete;
  TagDetector(TagDetector&&) noexcept;
  TagDetector& operator=(TagDetector&&) noexcept;

  const TagDetectorOptions& options() const { return options_; }

  /// Detects tags in `image` (8-bit grey, BGR or BGRA; detection on the raw image).
  /// @param expected_ids  ids to accept; empty = accept all ids of the family.
  /// @param K, dist  OpenCV camera matrix (3x3) and distortion coefficients used to undistort
  ///                 the corners; empty dist = no distortion. Empty K = corners copied as is.
  /// Detections with an id outside `expected_ids` or a decision margin below the option are
  /// returned in `rejected` with the reason; duplicates of one id are all rejected.
  Expected<TagDetections, Error<TagErrorCode>> detect(const cv::Mat& image,
                                                      const std::set<int>& expected_ids = {},
                                                      const cv::Mat& K = {},
                                                      const cv::Mat& dist = {}) const;

 private:
  struct Impl;
  TagDetectorOptions options_;
  std::unique_ptr<Impl> impl_;
};

/// The printed picture of one tag of a family (black border, data bits, 1-cell white quiet
/// zone), one pixel per cell (10x10 for tag36h11), white 255 / black 0, in the orientation of
/// the corner drawing above. Used by tests and tools to draw tags; the production renderer
/// has its own drawing.
/// @throws std::invalid_argument for an unknown family or id out of range.
cv::Mat tag_pattern(const std::string& family, int id);

}  // namespace chessarm::vision
