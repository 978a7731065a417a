#include "chessarm/vision/tags.hpp"

#include <cmath>
#include <map>
#include <stdexcept>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

extern "C" {
#include <apriltag/apriltag.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h11.h>
#include <apriltag/common/image_u8.h>
}

namespace chessarm::vision {
namespace {

struct FamilyFns {
  apriltag_family_t* (*create)();
  void (*destroy)(apriltag_family_t*);
};

const FamilyFns* family_fns(const std::string& name) {
  static const std::map<std::string, FamilyFns> table = {
      {"tag36h11", {tag36h11_create, tag36h11_destroy}},
      {"tag25h9", {tag25h9_create, tag25h9_destroy}},
      {"tag16h5", {tag16h5_create, tag16h5_destroy}},
  };
  auto it = table.find(name);
  return it == table.end() ? nullptr : &it->second;
}

constexpr double kApriltagPixelOffset = 0.5;

std::string fmt1(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

}  // namespace

void TagDetectorOptions::validate() const {
  if (family_fns(family) == nullptr) {
    throw std::invalid_argument("tags.family = \"" + family +
                                "\": must be one of tag36h11, tag25h9, tag16h5");
  }
  if (!(quad_decimate >= 1.0 && quad_decimate <= 8.0)) {
    throw std::invalid_argument("tags.quad_decimate = " + std::to_string(quad_decimate) +
                                ": must be in [1, 8]");
  }
  if (!(quad_sigma >= 0.0 && quad_sigma <= 10.0)) {
    throw std::invalid_argument("tags.quad_sigma = " + std::to_string(quad_sigma) +
                                ": must be in [0, 10] px");
  }
  if (!(decode_sharpening >= 0.0 && decode_sharpening <= 10.0)) {
    throw std::invalid_argument("tags.decode_sharpening = " + std::to_string(decode_sharpening) +
                                ": must be in [0, 10]");
  }
  if (threads < 1 || threads > 64) {
    throw std::invalid_argument("tags.threads = " + std::to_string(threads) +
                                ": must be in [1, 64]");
  }
  if (max_hamming < 0 || max_hamming > 2) {
    throw std::invalid_argument("tags.max_hamming = " + std::to_string(max_hamming) +
                                ": must be 0, 1 or 2 (3 needs ~1 GB for tag36h11)");
  }
  if (!(min_decision_margin >= 0.0)) {
    throw std::invalid_argument("tags.min_decision_margin = " +
                                std::to_string(min_decision_margin) + ": must be >= 0");
  }
}

struct TagDetector::Impl {
  const FamilyFns* fns = nullptr;
  apriltag_family_t* family = nullptr;
  apriltag_detector_t* detector = nullptr;
  ~Impl() {
    if (detector != nullptr) apriltag_detector_destroy(detector);
    if (family != nullptr) fns->destroy(family);
  }
};

TagDetector::TagDetector(TagDetectorOptions options) : options_(std::move(options)) {
  options_.validate();
  impl_ = std::make_unique<Impl>();
  impl_->fns = family_fns(options_.family);
  impl_->family = impl_->fns->create();
  impl_->detector = apriltag_detector_create();
  apriltag_detector_add_family_bits(impl_->detector, impl_->family, options_.max_hamming);
  impl_->detector->quad_decimate = static_cast<float>(options_.quad_decimate);
  impl_->detector->quad_sigma = static_cast<float>(options_.quad_sigma);
  impl_->detector->decode_sharpening = options_.decode_sharpening;
  impl_->detector->nthreads = options_.threads;
  impl_->detector->refine_edges = true;
}

TagDetector::~TagDetector() = default;
TagDetector::TagDetector(TagDetector&&) noexcept = default;
TagDetector& TagDetector::operator=(TagDetector&&) noexcept = default;

Expected<TagDetections, Error<TagErrorCode>> TagDetector::detect(const cv::Mat& image,
                                                                 const std::set<int>& expected_ids,
                                                                 const cv::Mat& K,
                                                                 const cv::Mat& dist) const {
  if (image.empty()) return fail(TagErrorCode::kBadImage, "tag detection: the image is empty");
  if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3 &&
                                 image.channels() != 4)) {
    return fail(TagErrorCode::kBadImage,
                "tag detection: image must be 8-bit grey, BGR or BGRA (got type " +
                    std::to_string(image.type()) + ")");
  }
  cv::Mat grey;
  if (image.channels() == 1) {
    grey = image.isContinuous() ? image : image.clone();
  } else {
    cv::cvtColor(image, grey, image.channels() == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
  }
  // Zero-copy view of the OpenCV buffer (apriltag README, "OpenCV Integration").
  image_u8_t view{grey.cols, grey.rows, static_cast<int32_t>(grey.step[0]), grey.data};
  zarray_t* found = apriltag_detector_detect(impl_->detector, &view);

  TagDetections out;
  std::map<int, int> count;
  std::vector<TagDetection> candidates;
  for (int i = 0; i < zarray_size(found); ++i) {
    apriltag_detection_t* det = nullptr;
    zarray_get(found, i, &det);
    TagDetection d;
    d.id = det->id;
    d.hamming = det->hamming;
    d.decision_margin = det->decision_margin;
    // apriltag 3 puts the centre of the top-left pixel at (0.5, 0.5) (AprilRobotics/apriltag
    // #121); OpenCV, CameraModel and the renderer put it at (0, 0). Measured on renders of
    // known geometry: +0.49 / +0.45 px before this shift, tests/vision/tags_test.cpp.
    d.center_px = {det->c[0] - kApriltagPixelOffset, det->c[1] - kApriltagPixelOffset};
    for (int k = 0; k < 4; ++k) {
      d.corners_px[k] = {det->p[k][0] - kApriltagPixelOffset, det->p[k][1] - kApriltagPixelOffset};
    }
    d.corners_undistorted_px = d.corners_px;
    if (!expected_ids.empty() && expected_ids.count(d.id) == 0) {
      out.rejected.push_back({d.id, "id " + std::to_string(d.id) + " is not in the board layout"});
      continue;
    }
    if (d.decision_margin < options_.min_decision_margin) {
      out.rejected.push_back({d.id, "id " + std::to_string(d.id) + ": decision margin " +
                                        fmt1(d.decision_margin) + " < " +
                                        fmt1(options_.min_decision_margin)});
      continue;
    }
    ++count[d.id];
    candidates.push_back(d);
  }
  apriltag_detections_destroy(found);

  for (auto& d : candidates) {
    if (count[d.id] > 1) {
      out.rejected.push_back({d.id, "id " + std::to_string(d.id) + " seen " +
                                        std::to_string(count[d.id]) + " times"});
      continue;
    }
    if (!K.empty() && !dist.empty() && cv::countNonZero(dist != 0) > 0) {
      std::vector<cv::Point2d> raw(d.corners_px.begin(), d.corners_px.end()), und;
      // P = K maps the normalised undistorted points back to pixels of the ideal camera.
      cv::undistortPoints(raw, und, K, dist, cv::noArray(), K);
      for (int k = 0; k < 4; ++k) d.corners_undistorted_px[k] = und[k];
    }
    out.accepted.push_back(d);
  }
  return out;
}

cv::Mat tag_pattern(const std::string& family, int id) {
  const FamilyFns* fns = family_fns(family);
  if (fns == nullptr) throw std::invalid_argument("tag family \"" + family + "\" is not wired");
  apriltag_family_t* fam = fns->create();
  if (id < 0 || static_cast<uint32_t>(id) >= fam->ncodes) {
    const uint32_t n = fam->ncodes;
    fns->destroy(fam);
    throw std::invalid_argument("tag id " + std::to_string(id) + ": must be in [0, " +
                                std::to_string(n - 1) + "] for " + family);
  }
  image_u8_t* img = apriltag_to_image(fam, id);
  cv::Mat out(img->height, img->width, CV_8UC1);
  for (int y = 0; y < img->height; ++y) {
    for (int x = 0; x < img->width; ++x) out.at<uint8_t>(y, x) = img->buf[y * img->stride + x];
  }
  image_u8_destroy(img);
  fns->destroy(fam);
  return out;
}

}  // namespace chessarm::vision
