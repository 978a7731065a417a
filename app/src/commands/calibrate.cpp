// chessarm calibrate camera|...: calibration flows. Each verb is one function in the table
// below; `calibrate hand-eye` is added by the play loop next to `camera`.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "chessarm/vision/camera_calibration.hpp"
#include "cli/args.hpp"
#include "commands/commands.hpp"

namespace chessarm::app {
namespace {

struct Verb {
  const char* name;
  const char* summary;
  int (*run)(const Args& args);
};

// `calibrate camera --print-pattern FILE.png`: the ChArUco board as OpenCV draws it (the
// markers' real bits) at --dpi, with a one-square white margin, so that it prints to scale.
int print_pattern(const vision::CalibrationPattern& pattern, const std::string& path,
                  const cli::ArgParser& p) {
  if (pattern.kind != vision::PatternKind::kCharuco) {
    throw cli::UsageError("--print-pattern needs a charuco:... --pattern (got " + pattern.name() + ")");
  }
  const long long dpi = *p.get_int("dpi");
  if (dpi < 72 || dpi > 1200) throw cli::UsageError("--dpi " + std::to_string(dpi) + ": must be in 72..1200");
  const int px = static_cast<int>(std::lround(pattern.square_m / 0.0254 * static_cast<double>(dpi)));
  if (px < 10) {
    throw cli::UsageError("--dpi " + std::to_string(dpi) + ": a " + std::to_string(pattern.square_m) +
                          " m square would be " + std::to_string(px) + " px (need >= 10)");
  }
  // A1 paper at 1200 dpi is ~28,000 x 40,000 px; refuse anything larger than 20,000 px a side
  // before OpenCV allocates it (a 0.9 m square at 1200 dpi would ask for gigapixels).
  constexpr long long kMaxSidePx = 20000;
  const long long side = static_cast<long long>(px) * (std::max(pattern.cols, pattern.rows) + 2);
  if (side > kMaxSidePx) {
    throw cli::UsageError("--print-pattern: the board would be " + std::to_string(side) +
                          " px a side at " + std::to_string(dpi) + " dpi (at most " +
                          std::to_string(kMaxSidePx) + "); lower --dpi or the square size");
  }
  cv::Mat board = vision::charuco_board_image(pattern, px);
  cv::copyMakeBorder(board, board, px, px, px, px, cv::BORDER_CONSTANT, cv::Scalar(255));
  bool ok = false;
  try {
    ok = cv::imwrite(path, board, {cv::IMWRITE_PNG_COMPRESSION, 9});
  } catch (const cv::Exception& e) {
    std::fprintf(stderr, "error: calibrate camera: cannot write %s: %s\n", path.c_str(), e.err.c_str());
    return 1;
  }
  if (!ok) {
    std::fprintf(stderr, "error: calibrate camera: cannot write %s\n", path.c_str());
    return 1;
  }
  std::printf("wrote %s: %s board (%s, %.1f mm squares, %.1f mm markers), %dx%d px with a one-square "
              "margin; print it at %lld dpi without scaling and check that a square measures "
              "%.1f mm\n",
              path.c_str(), pattern.name().c_str(), pattern.dictionary.c_str(),
              pattern.square_m * 1000.0, pattern.marker_m * 1000.0, board.cols, board.rows, dpi,
              pattern.square_m * 1000.0);
  return 0;
}

int run_calibrate_camera(const Args& args) {
  cli::ArgParser p("calibrate camera",
                   "camera intrinsics and lens distortion from images of a printed chessboard "
                   "(cv::findChessboardCorners + cornerSubPix) or ChArUco board (cv::aruco "
                   "markers + interpolateCornersCharuco; works with the board partly out of view "
                   "or covered), then cv::calibrateCamera; images without the pattern are "
                   "reported and skipped");
  p.option("images", "DIR", "folder of .png/.jpg/.jpeg/.bmp/.tif images (sorted by name)")
      .option("pattern", "PATTERN",
              "chessboard:COLSxROWS:SQUARE_M (inner corners, metres) or "
              "charuco:SQUARESXxSQUARESY:SQUARE_M:MARKER_M[:DICT] (squares, metres; DICT "
              "default DICT_5X5_100)",
              "chessboard:9x6:0.025")
      .option("out", "CAM.yaml", "write the camera (OpenCV FileStorage YAML)")
      .option("name", "NAME", "camera_name written to --out", "calibrated")
      .option("min-views", "N", "fail with fewer usable images", "3")
      .option("min-corners", "N", "ChArUco: use an image with at least N corners (>= 4)", "6")
      .option("print-pattern", "FILE.png",
              "instead of calibrating, write the ChArUco --pattern as an image to print")
      .option("dpi", "N", "resolution of --print-pattern [dots per inch]", "300")
      .flag("fix-k3", "estimate k1, k2, p1, p2 only (k3 = 0); for few or central views")
      .flag("zero-tangent", "fix p1 = p2 = 0")
      .flag("json", "print the result as JSON");
  p.parse(args);
  auto pattern = vision::CalibrationPattern::parse(p.get_or("pattern", "chessboard:9x6:0.025"));
  if (!pattern) {
    std::fprintf(stderr, "error: calibrate camera: %s\n", pattern.error().message.c_str());
    return 2;
  }
  if (p.has("print-pattern")) return print_pattern(*pattern, *p.get("print-pattern"), p);
  if (!p.has("images")) throw cli::UsageError("--images DIR is required");
  vision::CalibrationOptions opt;
  const long long min_views = *p.get_int("min-views");
  if (min_views < 1 || min_views > 100000) throw cli::UsageError("--min-views must be in 1..100000");
  opt.min_views = static_cast<int>(min_views);
  const long long min_corners = *p.get_int("min-corners");
  if (min_corners < 4 || min_corners > 100000) {
    throw cli::UsageError("--min-corners " + std::to_string(min_corners) +
                          ": must be in 4..100000 (a view's homography needs 4 points)");
  }
  opt.min_charuco_corners = static_cast<int>(min_corners);
  const std::filesystem::path dir = *p.get("images");
  if (!std::filesystem::is_directory(dir)) {
    std::fprintf(stderr, "error: calibrate camera: --images %s: not a directory\n", dir.c_str());
    return 2;
  }
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (e.is_regular_file() &&
        (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".tif" || ext == ".tiff")) {
      files.push_back(e.path());
    }
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) {
    std::fprintf(stderr, "error: calibrate camera: no images (.png .jpg .jpeg .bmp .tif) in %s\n",
                 dir.c_str());
    return 2;
  }
  std::vector<vision::CalibrationImage> images;
  images.reserve(files.size());
  for (const auto& f : files) images.push_back({f.filename().string(), cv::imread(f.string())});
  opt.fix_k3 = p.has("fix-k3");
  opt.zero_tangential = p.has("zero-tangent");
  auto result = vision::calibrate_camera(images, *pattern, opt);
  if (!result) {
    std::fprintf(stderr, "error: calibrate camera: %s\n", result.error().message.c_str());
    return 1;
  }
  result->camera.name = p.get_or("name", "calibrated");
  if (p.has("out")) {
    if (auto s = result->camera.save(*p.get("out")); !s) {
      std::fprintf(stderr, "error: calibrate camera: %s\n", s.error().message.c_str());
      return 1;
    }
  }
  const vision::CameraModel& c = result->camera;
  int dropped = 0;
  for (const auto& v : result->views) dropped += v.dropped;
  if (p.has("json")) {
    nlohmann::json views = nlohmann::json::array();
    for (const auto& v : result->views) {
      nlohmann::json j{{"image", v.name}, {"used", v.used}};
      if (pattern->kind == vision::PatternKind::kCharuco) j["markers"] = v.markers;
      j["dropped"] = v.dropped;  // corners dropped as outliers (covered or mislocated)
      if (v.used) {
        j["rms_px"] = v.rms_px;
        j["points"] = v.points;
      } else {
        j["reason"] = v.reason;
      }
      views.push_back(j);
    }
    nlohmann::json j{{"width", c.width_px}, {"height", c.height_px}, {"fx", c.fx}, {"fy", c.fy},
                     {"cx", c.cx}, {"cy", c.cy}, {"distortion", c.distortion},
                     {"rms_px", result->rms_px}, {"rms_all_px", result->rms_all_px},
                     {"dropped", dropped}, {"drops_capped", result->drops_capped},
                     {"used_views", result->used_views()},
                     {"views", views}};
    if (p.has("out")) j["out"] = *p.get("out");
    std::printf("%s\n", j.dump().c_str());
    return 0;
  }
  std::printf("camera %dx%d from %d of %zu images\n", c.width_px, c.height_px, result->used_views(),
              result->views.size());
  std::printf("  fx %.3f  fy %.3f  cx %.3f  cy %.3f  [px]\n", c.fx, c.fy, c.cx, c.cy);
  std::printf("  distortion (k1 k2 p1 p2 k3):");
  for (double d : c.distortion) std::printf(" %.6g", d);
  std::printf("\n  RMS reprojection error %.4f px", result->rms_px);
  if (dropped > 0) {
    std::printf(" (%.4f px over all corners, before dropping %d as outliers)", result->rms_all_px,
                dropped);
  }
  std::printf("\n");
  if (result->drops_capped) {
    std::printf("  warning: the outlier pass stopped at its cap (a fifth of all corners): more "
                "corners are off than covered corners explain; check the pattern size and images\n");
  }
  for (const auto& v : result->views) {
    if (v.used) {
      std::printf("  %-24s %.4f px  (%d corners", v.name.c_str(), v.rms_px, v.points);
      if (v.dropped > 0) std::printf(", %d dropped as outliers", v.dropped);
      std::printf(")\n");
    } else {
      std::printf("  %-24s rejected: %s\n", v.name.c_str(), v.reason.c_str());
    }
  }
  if (p.has("out")) std::printf("wrote %s\n", p.get("out")->c_str());
  return 0;
}

// The verbs of `chessarm calibrate`, in help order.
const Verb kVerbs[] = {
    {"camera", "intrinsics + distortion from chessboard or ChArUco images", run_calibrate_camera},
    {"hand-eye", "camera pose in the robot base (eye-to-hand) and the board pose", run_calibrate_hand_eye},
};

}  // namespace

int run_calibrate(const Args& args) {
  std::string names, usage = "usage: chessarm calibrate VERB [options]   (chessarm calibrate VERB --help)\n\n";
  for (const Verb& v : kVerbs) {
    names += (names.empty() ? "" : ", ") + std::string(v.name);
    char line[160];
    std::snprintf(line, sizeof line, "  %-12s %s\n", v.name, v.summary);
    usage += line;
  }
  if (args.empty()) throw cli::UsageError("calibrate: missing VERB (one of: " + names + ")");
  if (args[0] == "--help" || args[0] == "-h") throw cli::HelpRequested(usage);
  for (const Verb& v : kVerbs) {
    if (args[0] == v.name) return v.run(Args(args.begin() + 1, args.end()));
  }
  throw cli::UsageError("calibrate: unknown verb '" + args[0] + "' (one of: " + names + ")");
}

}  // namespace chessarm::app
