#pragma once
// The real photographs of assets/testdata/real/ (README there) as the vision tests load them.
#include <doctest/doctest.h>

#include <array>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "chessarm/test/message_of.hpp"
#include "chessarm/vision/real_dataset.hpp"

namespace chessarm::vision::testing {

inline const std::string kRaspberryTurk =
    CHESSARM_SOURCE_DIR "/assets/testdata/real/raspberry-turk";
inline const std::string kRayVision = CHESSARM_SOURCE_DIR "/assets/testdata/real/chess-ray-vision";

/// The data set in `dir`; the test stops naming the error if it does not load.
inline RealDataset load(const std::string& dir) {
  auto set = load_real_dataset(dir);
  REQUIRE_MESSAGE(set, chessarm::test::message_of(set));
  return *set;
}

/// The board's corners a1, h1, h8, a8 [px] in the fixed 800x800 view the chess-ray-vision
/// photos are warped onto: they were taken hand-held with the board turned between them; a
/// camera over a board (a video) is fixed.
inline const std::array<cv::Point2d, 4> kRayVisionView = {
    cv::Point2d(100, 700), cv::Point2d(700, 700), cv::Point2d(700, 100), cv::Point2d(100, 100)};

/// The chess-ray-vision photo `image` (its path in the set, as corners.json names it) warped by
/// its hand-checked corners onto kRayVisionView; the test stops when either is missing.
inline cv::Mat ray_vision_in_view(const std::string& image) {
  static const nlohmann::json corners =
      nlohmann::json::parse(std::ifstream(kRayVision + "/corners.json"));
  std::vector<cv::Point2f> src, dst;
  for (const auto& i : corners["images"]) {
    if (i["image"] != image) continue;
    for (size_t k = 0; k < 4; ++k) {
      src.emplace_back(i["corners"][2 * k].get<float>(), i["corners"][2 * k + 1].get<float>());
      dst.emplace_back(kRayVisionView[k]);
    }
  }
  REQUIRE(src.size() == 4);
  const cv::Mat photo = cv::imread(kRayVision + "/" + image);
  REQUIRE_FALSE(photo.empty());
  cv::Mat view;
  cv::warpPerspective(photo, view, cv::getPerspectiveTransform(src, dst), {800, 800},
                      cv::INTER_AREA);
  return view;
}

}  // namespace chessarm::vision::testing
