#include "chessarm/vision/camera_calibration.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>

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

struct DictionaryName {
  const char* name;
  cv::aruco::PREDEFINED_DICTIONARY_NAME id;
  int size;  // markers in the dictionary
};

// OpenCV 4.6's predefined dictionaries (opencv2/aruco/dictionary.hpp).
constexpr std::array<DictionaryName, 21> kDictionaries = {{
    {"DICT_4X4_50", cv::aruco::DICT_4X4_50, 50},
    {"DICT_4X4_100", cv::aruco::DICT_4X4_100, 100},
    {"DICT_4X4_250", cv::aruco::DICT_4X4_250, 250},
    {"DICT_4X4_1000", cv::aruco::DICT_4X4_1000, 1000},
    {"DICT_5X5_50", cv::aruco::DICT_5X5_50, 50},
    {"DICT_5X5_100", cv::aruco::DICT_5X5_100, 100},
    {"DICT_5X5_250", cv::aruco::DICT_5X5_250, 250},
    {"DICT_5X5_1000", cv::aruco::DICT_5X5_1000, 1000},
    {"DICT_6X6_50", cv::aruco::DICT_6X6_50, 50},
    {"DICT_6X6_100", cv::aruco::DICT_6X6_100, 100},
    {"DICT_6X6_250", cv::aruco::DICT_6X6_250, 250},
    {"DICT_6X6_1000", cv::aruco::DICT_6X6_1000, 1000},
    {"DICT_7X7_50", cv::aruco::DICT_7X7_50, 50},
    {"DICT_7X7_100", cv::aruco::DICT_7X7_100, 100},
    {"DICT_7X7_250", cv::aruco::DICT_7X7_250, 250},
    {"DICT_7X7_1000", cv::aruco::DICT_7X7_1000, 1000},
    {"DICT_ARUCO_ORIGINAL", cv::aruco::DICT_ARUCO_ORIGINAL, 1024},
    {"DICT_APRILTAG_16h5", cv::aruco::DICT_APRILTAG_16h5, 30},
    {"DICT_APRILTAG_25h9", cv::aruco::DICT_APRILTAG_25h9, 35},
    {"DICT_APRILTAG_36h10", cv::aruco::DICT_APRILTAG_36h10, 2320},
    {"DICT_APRILTAG_36h11", cv::aruco::DICT_APRILTAG_36h11, 587},
}};

const DictionaryName* find_dictionary(std::string_view name) {
  for (const DictionaryName& d : kDictionaries) {
    if (name == d.name) return &d;
  }
  return nullptr;
}

cv::Ptr<cv::aruco::CharucoBoard> make_board(const CalibrationPattern& p) {
  const DictionaryName* d = find_dictionary(p.dictionary);
  if (d == nullptr) {
    throw std::invalid_argument("ChArUco dictionary '" + p.dictionary + "': not a predefined one");
  }
  return cv::aruco::CharucoBoard::create(p.cols, p.rows, static_cast<float>(p.square_m),
                                         static_cast<float>(p.marker_m),
                                         cv::aruco::getPredefinedDictionary(d->id));
}

using ParseResult = Expected<CalibrationPattern, CalibrationError>;

// Larger than any printable target; keeps cols * rows (and the marker count) far from overflow.
constexpr int kMaxPatternSide = 200;

bool parse_int(std::string_view s, int* out) {
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), *out);
  return ec == std::errc() && ptr == s.data() + s.size() && !s.empty();
}

bool parse_metres(std::string_view s, double* out) {
  const std::string t(s);
  try {
    size_t used = 0;
    *out = std::stod(t, &used);
    return used == t.size() && !t.empty() && !std::isspace(static_cast<unsigned char>(t[0]));
  } catch (const std::exception&) {
    return false;
  }
}

// "charuco:SQUARESXxSQUARESY:SQUARE_M:MARKER_M[:DICT]" after the kind.
ParseResult parse_charuco(std::string_view text, std::string_view rest) {
  const auto bad = [&](const std::string& why) {
    return fail(CalibrationErrorCode::kBadPattern,
                "pattern '" + std::string(text) + "': " + why +
                    " (expected charuco:SQUARESXxSQUARESY:SQUARE_M:MARKER_M[:DICT], e.g. "
                    "charuco:7x5:0.04:0.03:DICT_5X5_100)");
  };
  std::vector<std::string_view> f;
  for (size_t start = 0;;) {
    const size_t c = rest.find(':', start);
    f.push_back(rest.substr(start, c == std::string_view::npos ? std::string_view::npos : c - start));
    if (c == std::string_view::npos) break;
    start = c + 1;
  }
  if (f.size() < 3) return bad("missing the square and marker sizes");
  if (f.size() > 4) return bad("too many fields");
  CalibrationPattern p;
  p.kind = PatternKind::kCharuco;
  const size_t x = f[0].find('x');
  if (x == std::string_view::npos || !parse_int(f[0].substr(0, x), &p.cols) ||
      !parse_int(f[0].substr(x + 1), &p.rows)) {
    return bad("size '" + std::string(f[0]) + "' is not SQUARESXxSQUARESY with integers");
  }
  if (p.cols < 3 || p.rows < 3) return bad("needs at least 3x3 squares");
  if (p.cols > kMaxPatternSide || p.rows > kMaxPatternSide) {
    return bad("at most " + std::to_string(kMaxPatternSide) + " squares a side");
  }
  if (!parse_metres(f[1], &p.square_m)) return bad("square size '" + std::string(f[1]) + "' is not a number");
  if (!parse_metres(f[2], &p.marker_m)) return bad("marker size '" + std::string(f[2]) + "' is not a number");
  if (!(std::isfinite(p.square_m) && p.square_m > 0.0 && p.square_m < 1.0)) {
    return bad("square size " + std::string(f[1]) + " m must be in (0, 1) m");
  }
  if (!(std::isfinite(p.marker_m) && p.marker_m > 0.0 && p.marker_m < p.square_m)) {
    return bad("marker size " + std::string(f[2]) + " m must be > 0 and smaller than the square (" +
               std::string(f[1]) + " m)");
  }
  if (f.size() == 4) p.dictionary = std::string(f[3]);
  const DictionaryName* d = find_dictionary(p.dictionary);
  if (d == nullptr) {
    return bad("unknown dictionary '" + p.dictionary +
               "' (OpenCV predefined: DICT_{4X4,5X5,6X6,7X7}_{50,100,250,1000}, "
               "DICT_ARUCO_ORIGINAL, DICT_APRILTAG_{16h5,25h9,36h10,36h11})");
  }
  const int markers = p.cols * p.rows / 2;  // markers sit on the white squares
  if (markers > d->size) {
    return bad("a " + std::to_string(p.cols) + "x" + std::to_string(p.rows) + " board needs " +
               std::to_string(markers) + " markers but " + p.dictionary + " has " +
               std::to_string(d->size));
  }
  return p;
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
  if (kind == "charuco") return parse_charuco(text, text.substr(c1 + 1));
  if (kind != "chessboard") {
    return bad("unknown pattern kind '" + std::string(kind) + "' (supported: chessboard, charuco)");
  }
  const size_t c2 = text.find(':', c1 + 1);
  if (c2 == std::string_view::npos) return bad("missing the square size");
  const std::string_view dims = text.substr(c1 + 1, c2 - c1 - 1);
  const size_t x = dims.find('x');
  if (x == std::string_view::npos) return bad("size '" + std::string(dims) + "' is not COLSxROWS");
  CalibrationPattern p;
  if (!parse_int(dims.substr(0, x), &p.cols) || !parse_int(dims.substr(x + 1), &p.rows)) {
    return bad("size '" + std::string(dims) + "' is not COLSxROWS with integers");
  }
  if (p.cols < 3 || p.rows < 3) return bad("needs at least 3x3 inner corners");
  if (p.cols > kMaxPatternSide || p.rows > kMaxPatternSide) {
    return bad("at most " + std::to_string(kMaxPatternSide) + " inner corners a side");
  }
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
  if (kind == PatternKind::kCharuco) return make_board(*this)->chessboardCorners;
  std::vector<cv::Point3f> pts;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      pts.emplace_back(static_cast<float>(c * square_m), static_cast<float>(r * square_m), 0.0f);
    }
  }
  return pts;
}

std::string CalibrationPattern::name() const {
  return std::string(kind == PatternKind::kCharuco ? "ChArUco " : "chessboard ") +
         std::to_string(cols) + "x" + std::to_string(rows);
}

cv::Mat charuco_board_image(const CalibrationPattern& pattern, int px_per_square) {
  if (pattern.kind != PatternKind::kCharuco) {
    throw std::invalid_argument("charuco_board_image: pattern " + pattern.name() + " is not ChArUco");
  }
  if (px_per_square < 10) {
    throw std::invalid_argument("charuco_board_image: px_per_square = " +
                                std::to_string(px_per_square) + ": must be >= 10");
  }
  cv::Mat img;
  make_board(pattern)->draw(cv::Size(pattern.cols * px_per_square, pattern.rows * px_per_square),
                            img, 0, 1);
  return img;
}

int CalibrationResult::used_views() const {
  int n = 0;
  for (const auto& v : views) n += v.used ? 1 : 0;
  return n;
}

namespace {

// The target's corners found in one image: image points [px] with their object points in T
// [m], or the reason the image cannot be used.
struct Correspondences {
  std::vector<cv::Point2f> image;
  std::vector<cv::Point3f> object;
  int markers = 0;
  std::string reason;  // empty when usable
};

Correspondences find_chessboard(const cv::Mat& grey, const CalibrationPattern& pattern) {
  Correspondences c;
  const bool found = cv::findChessboardCorners(
      grey, cv::Size(pattern.cols, pattern.rows), c.image,
      cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK);
  if (!found) {
    c.reason = pattern.name() + " not found";
    return c;
  }
  cv::cornerSubPix(grey, c.image, cv::Size(5, 5), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-4));
  c.object = pattern.object_points();
  return c;
}

// Markers on the raw (distorted) image, markers the board layout predicts recovered from the
// rejected candidates, then the chessboard corners between pairs of detected markers by local
// homographies + cornerSubPix (interpolateCornersCharuco without camera parameters, minMarkers
// 2: a corner needs both of its neighbouring markers, so a corner whose markers are hidden is
// never guessed).
Correspondences find_charuco(const cv::Mat& grey, const CalibrationPattern& pattern,
                             const cv::Ptr<cv::aruco::CharucoBoard>& board, int min_corners) {
  Correspondences c;
  std::vector<std::vector<cv::Point2f>> corners, rejected;
  std::vector<int> ids;
  const cv::Ptr<cv::aruco::DetectorParameters> params = cv::aruco::DetectorParameters::create();
  cv::aruco::detectMarkers(grey, board->dictionary, corners, ids, params, rejected);
  // Markers of the dictionary that are not on this board (another target in view) are dropped.
  const int max_id = *std::max_element(board->ids.begin(), board->ids.end());
  for (size_t k = ids.size(); k-- > 0;) {
    if (ids[k] > max_id) {
      ids.erase(ids.begin() + static_cast<long>(k));
      corners.erase(corners.begin() + static_cast<long>(k));
    }
  }
  if (ids.empty()) {
    c.reason = "no " + pattern.dictionary + " markers of the " + pattern.name() + " board found";
    return c;
  }
  cv::aruco::refineDetectedMarkers(grey, board, corners, ids, rejected);
  c.markers = static_cast<int>(ids.size());
  std::vector<cv::Point2f> charuco_corners;
  std::vector<int> charuco_ids;
  const int n = cv::aruco::interpolateCornersCharuco(corners, ids, grey, board, charuco_corners,
                                                     charuco_ids);
  if (n < min_corners) {
    c.reason = std::to_string(c.markers) + " markers but only " + std::to_string(n) +
               " ChArUco corners (need at least " + std::to_string(min_corners) + ")";
    return c;
  }
  if (cv::aruco::testCharucoCornersCollinear(board, charuco_ids)) {
    c.reason = "the " + std::to_string(n) + " ChArUco corners found lie on one line";
    return c;
  }
  c.image = charuco_corners;
  for (int id : charuco_ids) c.object.push_back(board->chessboardCorners[static_cast<size_t>(id)]);
  return c;
}

}  // namespace

Expected<CalibrationResult, CalibrationError> calibrate_camera(
    const std::vector<CalibrationImage>& images, const CalibrationPattern& pattern,
    const CalibrationOptions& options) {
  if (images.empty()) return fail(CalibrationErrorCode::kNoImages, "no calibration images given");
  if (options.min_charuco_corners < 4) {
    throw std::invalid_argument("calibration.min_charuco_corners = " +
                                std::to_string(options.min_charuco_corners) +
                                ": must be >= 4 (a homography needs 4 points)");
  }
  const cv::Size size = images.front().image.size();
  CalibrationResult result;
  std::vector<std::vector<cv::Point2f>> image_points;
  std::vector<std::vector<cv::Point3f>> object_points;
  std::vector<size_t> used_index;
  const std::string pattern_name = pattern.name();
  cv::Ptr<cv::aruco::CharucoBoard> board;
  if (pattern.kind == PatternKind::kCharuco) board = make_board(pattern);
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
      Correspondences c;
      try {
        c = board ? find_charuco(grey, pattern, board, options.min_charuco_corners)
                  : find_chessboard(grey, pattern);
      } catch (const cv::Exception& e) {
        c = Correspondences{};
        c.reason = "OpenCV error while looking for the " + pattern_name + ": " + e.err;
      }
      view.markers = c.markers;
      if (!c.reason.empty()) {
        view.reason = c.reason;
      } else {
        view.used = true;
        view.points = static_cast<int>(c.image.size());
        image_points.push_back(std::move(c.image));
        object_points.push_back(std::move(c.object));
        used_index.push_back(i);
      }
    }
    result.views.push_back(view);
  }
  if (static_cast<int>(image_points.size()) < options.min_views) {
    // Name why the first few images were rejected, so the user can fix the set.
    std::string why;
    int listed = 0, unlisted = 0;
    for (const CalibrationView& v : result.views) {
      if (v.used) continue;
      if (listed < 3) {
        why += (listed++ ? "; " : " (") + v.name + ": " + v.reason;
      } else {
        ++unlisted;
      }
    }
    if (unlisted > 0) why += "; " + std::to_string(unlisted) + " more rejected";
    if (listed > 0) why += ")";
    return fail(CalibrationErrorCode::kTooFewViews,
                pattern_name + " found in " + std::to_string(image_points.size()) + " of " +
                    std::to_string(images.size()) + " images; need at least " +
                    std::to_string(options.min_views) + why);
  }
  int flags = 0;
  if (options.fix_principal_point) flags |= cv::CALIB_FIX_PRINCIPAL_POINT;
  if (options.zero_tangential) flags |= cv::CALIB_ZERO_TANGENT_DIST;
  if (options.fix_k3) flags |= cv::CALIB_FIX_K3;
  cv::Mat K = cv::Mat::eye(3, 3, CV_64F), dist;
  std::vector<cv::Mat> rvecs, tvecs;
  // The outlier pass, the same for both patterns: a ChArUco corner whose two markers are
  // readable but which is itself hidden (a pen or a finger across the board), or a chessboard
  // corner cornerSubPix pulled onto a glare or a shadow edge, lands off the grid. Corners whose
  // reprojection error exceeds max(1 px, 5 x the median over all corners) are dropped and the
  // calibration repeated (at most kPasses calibrations); a view left with too few corners or
  // with all of them on one line is rejected. At most kMaxDropFraction of all corners are
  // dropped: the rule trusts the median, i.e. a fit carried by the good corners; a pen line
  // across every other view of the ChArUco test set drops 26 of 230 corners (11 %), so a fifth
  // leaves room for that, and a set that needs more is not "a few covered corners" but a wrong
  // model or pattern, which dropping would only hide: the pass stops at the cap (the worst
  // corners go first) and CalibrationResult::drops_capped says so.
  constexpr int kPasses = 3;
  constexpr double kMaxDropFraction = 0.2;
  size_t corners = 0;
  for (const auto& v : image_points) corners += v.size();
  const auto max_drops = static_cast<size_t>(kMaxDropFraction * static_cast<double>(corners));
  const auto collinear = [](const std::vector<cv::Point3f>& ob) {
    // All object points (z = 0) on one line: none off the line through the first point and the
    // point farthest from it by more than 1e-6 of that distance.
    if (ob.size() < 3) return true;
    size_t far = 0;
    for (size_t i = 1; i < ob.size(); ++i) {
      if (cv::norm(ob[i] - ob[0]) > cv::norm(ob[far] - ob[0])) far = i;
    }
    const cv::Point2d d(ob[far].x - ob[0].x, ob[far].y - ob[0].y);
    const double len = std::hypot(d.x, d.y);
    if (len == 0.0) return true;
    for (const cv::Point3f& o : ob) {
      if (std::abs(d.x * (o.y - ob[0].y) - d.y * (o.x - ob[0].x)) > 1e-6 * len * len) return false;
    }
    return true;
  };
  size_t drops = 0;
  for (int pass = 0; pass < kPasses; ++pass) {
    try {
      result.rms_px = cv::calibrateCamera(object_points, image_points, size, K, dist, rvecs, tvecs,
                                          flags);
    } catch (const cv::Exception& e) {
      return fail(CalibrationErrorCode::kSolverFailed, "cv::calibrateCamera failed: " + e.err);
    }
    if (pass == 0) result.rms_all_px = result.rms_px;
    if (pass + 1 == kPasses || !std::isfinite(result.rms_px)) break;
    std::vector<std::vector<double>> err(image_points.size());
    std::vector<double> all;
    for (size_t k = 0; k < image_points.size(); ++k) {
      std::vector<cv::Point2f> proj;
      cv::projectPoints(object_points[k], rvecs[k], tvecs[k], K, dist, proj);
      for (size_t j = 0; j < proj.size(); ++j) {
        err[k].push_back(cv::norm(proj[j] - image_points[k][j]));
        all.push_back(err[k].back());
      }
    }
    std::nth_element(all.begin(), all.begin() + static_cast<long>(all.size() / 2), all.end());
    const double limit = std::max(1.0, 5.0 * all[all.size() / 2]);
    struct Candidate {
      double err;
      size_t view, corner;
    };
    std::vector<Candidate> candidates;
    for (size_t k = 0; k < err.size(); ++k) {
      for (size_t j = 0; j < err[k].size(); ++j) {
        if (err[k][j] > limit) candidates.push_back({err[k][j], k, j});
      }
    }
    std::sort(candidates.begin(), candidates.end(),
              [](const Candidate& a, const Candidate& b) { return a.err > b.err; });
    if (drops + candidates.size() > max_drops) {
      result.drops_capped = true;
      candidates.resize(max_drops - drops);
    }
    if (candidates.empty()) break;
    drops += candidates.size();
    std::vector<std::vector<bool>> drop(err.size());
    for (size_t k = 0; k < err.size(); ++k) drop[k].assign(err[k].size(), false);
    for (const Candidate& c : candidates) drop[c.view][c.corner] = true;
    for (size_t k = image_points.size(); k-- > 0;) {
      std::vector<cv::Point2f> im;
      std::vector<cv::Point3f> ob;
      for (size_t j = 0; j < err[k].size(); ++j) {
        if (!drop[k][j]) {
          im.push_back(image_points[k][j]);
          ob.push_back(object_points[k][j]);
        }
      }
      const int removed = static_cast<int>(image_points[k].size() - im.size());
      if (removed == 0) continue;
      CalibrationView& view = result.views[used_index[k]];
      view.dropped += removed;
      if (static_cast<int>(im.size()) < options.min_charuco_corners || collinear(ob)) {
        view.used = false;
        view.points = 0;
        view.reason = std::to_string(view.dropped) + " corners off by more than " +
                      std::to_string(limit).substr(0, 4) + " px (covered?), " +
                      std::to_string(im.size()) + " left (need at least " +
                      std::to_string(options.min_charuco_corners) + ", not on one line)";
        image_points.erase(image_points.begin() + static_cast<long>(k));
        object_points.erase(object_points.begin() + static_cast<long>(k));
        used_index.erase(used_index.begin() + static_cast<long>(k));
      } else {
        view.points = static_cast<int>(im.size());
        image_points[k] = std::move(im);
        object_points[k] = std::move(ob);
      }
    }
    if (static_cast<int>(image_points.size()) < options.min_views) {
      return fail(CalibrationErrorCode::kTooFewViews,
                  pattern_name + ": " + std::to_string(image_points.size()) +
                      " usable images after dropping outlier corners; need at least " +
                      std::to_string(options.min_views));
    }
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
