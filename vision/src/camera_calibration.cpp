#include "chessarm/vision/camera_calibration.hpp"

#include <charconv>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

namespace chessarm::vision {
namespace {

Eigen::Isometry3d to_pose(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) X.linear()(r, c) = R.at<double>(r, c);
    X.translation()(r) = tvec.at<double>(r);
  }
  return X;
}

}  // namespace

Expected<CalibrationPattern, CalibrationError> CalibrationPattern::parse(std::string_view text) {
  const auto bad = [&](const std::string& why) {
    return fail(CalibrationErrorCode::kBadPattern,
                "pattern '" + std::string(text) + "': " + why +
                    " (expected chessboard:COLSxROWS:SQUARE_M, e.g. chessboard:9x6:0.025)");
  };
  const size_t c1 = text.find(':');
  if (c1 == std::string_view::npos) return bad("missing ':'");
  const std::string_view kind = text.substr(0, c1);
  if (kind != "chessboard") {
    return bad("unknown pattern kind '" + std::string(kind) + "' (supported: chessboard)");
  }
  const size_t c2 = text.find(':', c1 + 1);
  if (c2 == std::string_view::npos) return bad("missing the square size");
  const std::string_view dims = text.substr(c1 + 1, c2 - c1 - 1);
  const size_t x = dims.find('x');
  if (x == std::string_view::npos) return bad("size '" + std::string(dims) + "' is not COLSxROWS");
  CalibrationPattern p;
  const auto parse_int = [](std::string_view s, int* out) {
    auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), *out);
    return ec == std::errc() && ptr == s.data() + s.size();
  };
  if (!parse_int(dims.substr(0, x), &p.cols) || !parse_int(dims.substr(x + 1), &p.rows)) {
    return bad("size '" + std::string(dims) + "' is not COLSxROWS with integers");
  }
  if (p.cols < 3 || p.rows < 3) return bad("needs at least 3x3 inner corners");
  if (p.cols == p.rows) {
    return bad("a square pattern is rotationally ambiguous; use different COLS and ROWS");
  }
  const std::string sq(text.substr(c2 + 1));
  try {
    size_t used = 0;
    p.square_m = std::stod(sq, &used);
    if (used != sq.size()) return bad("square size '" + sq + "' is not a number");
  } catch (const std::exception&) {
    return bad("square size '" + sq + "' is not a number");
  }
  if (!(std::isfinite(p.square_m) && p.square_m > 0.0 && p.square_m < 1.0)) {
    return bad("square size " + sq + " m must be in (0, 1) m");
  }
  return p;
}

std::vector<cv::Point3f> CalibrationPattern::object_points() const {
  std::vector<cv::Point3f> pts;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      pts.emplace_back(static_cast<float>(c * square_m), static_cast<float>(r * square_m), 0.0f);
    }
  }
  return pts;
}

int CalibrationResult::used_views() const {
  int n = 0;
  for (const auto& v : views) n += v.used ? 1 : 0;
  return n;
}

Expected<CalibrationResult, CalibrationError> calibrate_camera(
    const std::vector<CalibrationImage>& images, const CalibrationPattern& pattern,
    const CalibrationOptions& options) {
  if (images.empty()) return fail(CalibrationErrorCode::kNoImages, "no calibration images given");
  const cv::Size size = images.front().image.size();
  CalibrationResult result;
  std::vector<std::vector<cv::Point2f>> image_points;
  std::vector<size_t> used_index;
  const cv::Size pattern_size(pattern.cols, pattern.rows);
  const std::string pattern_name =
      "chessboard " + std::to_string(pattern.cols) + "x" + std::to_string(pattern.rows);
  for (size_t i = 0; i < images.size(); ++i) {
    const CalibrationImage& im = images[i];
    CalibrationView view;
    view.name = im.name;
    if (im.image.empty()) {
      view.reason = "empty or unreadable image";
    } else if (im.image.size() != size) {
      return fail(CalibrationErrorCode::kImageSizeMismatch,
                  "image " + im.name + " is " + std::to_string(im.image.cols) + "x" +
                      std::to_string(im.image.rows) + " but " + images.front().name + " is " +
                      std::to_string(size.width) + "x" + std::to_string(size.height));
    } else {
      cv::Mat grey;
      if (im.image.channels() == 3) {
        cv::cvtColor(im.image, grey, cv::COLOR_BGR2GRAY);
      } else {
        grey = im.image;
      }
      std::vector<cv::Point2f> corners;
      const bool found = cv::findChessboardCorners(
          grey, pattern_size, corners,
          cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK);
      if (!found) {
        view.reason = pattern_name + " not found";
      } else {
        cv::cornerSubPix(grey, corners, cv::Size(5, 5), cv::Size(-1, -1),
                         cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-4));
        view.used = true;
        image_points.push_back(corners);
        used_index.push_back(i);
      }
    }
    result.views.push_back(view);
  }
  if (static_cast<int>(image_points.size()) < options.min_views) {
    return fail(CalibrationErrorCode::kTooFewViews,
                pattern_name + " found in " + std::to_string(image_points.size()) + " of " +
                    std::to_string(images.size()) + " images; need at least " +
                    std::to_string(options.min_views));
  }
  std::vector<std::vector<cv::Point3f>> object_points(image_points.size(), pattern.object_points());
  int flags = 0;
  if (options.fix_principal_point) flags |= cv::CALIB_FIX_PRINCIPAL_POINT;
  if (options.zero_tangential) flags |= cv::CALIB_ZERO_TANGENT_DIST;
  if (options.fix_k3) flags |= cv::CALIB_FIX_K3;
  cv::Mat K = cv::Mat::eye(3, 3, CV_64F), dist;
  std::vector<cv::Mat> rvecs, tvecs;
  try {
    result.rms_px = cv::calibrateCamera(object_points, image_points, size, K, dist, rvecs, tvecs,
                                        flags);
  } catch (const cv::Exception& e) {
    return fail(CalibrationErrorCode::kSolverFailed, "cv::calibrateCamera failed: " + e.err);
  }
  if (!std::isfinite(result.rms_px) || !cv::checkRange(K) || !cv::checkRange(dist)) {
    return fail(CalibrationErrorCode::kSolverFailed, "cv::calibrateCamera returned non-finite values");
  }
  try {
    result.camera = CameraModel::from_opencv(cv::Matx33d(K), dist, size);
  } catch (const std::invalid_argument& e) {
    return fail(CalibrationErrorCode::kSolverFailed,
                std::string("calibration result is not a valid camera: ") + e.what());
  }
  for (size_t k = 0; k < used_index.size(); ++k) {
    std::vector<cv::Point2f> proj;
    cv::projectPoints(object_points[k], rvecs[k], tvecs[k], K, dist, proj);
    double sum = 0.0;
    for (size_t j = 0; j < proj.size(); ++j) {
      const cv::Point2f e = proj[j] - image_points[k][j];
      sum += e.dot(e);
    }
    CalibrationView& view = result.views[used_index[k]];
    view.rms_px = std::sqrt(sum / static_cast<double>(proj.size()));
    view.X_CT = to_pose(rvecs[k], tvecs[k]);
  }
  return result;
}

}  // namespace chessarm::vision
