// chessarm calibrate camera|...: calibration flows. Each verb is one function in the table
// below; `calibrate hand-eye` is added by the play loop next to `camera`.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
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

int run_calibrate_camera(const Args& args) {
  cli::ArgParser p("calibrate camera",
                   "camera intrinsics and lens distortion from images of a printed chessboard "
                   "(cv::findChessboardCorners + cornerSubPix + cv::calibrateCamera); images "
                   "without the pattern are reported and skipped");
  p.option("images", "DIR", "folder of .png/.jpg/.jpeg/.bmp/.tif images (sorted by name)")
      .option("pattern", "PATTERN", "chessboard:COLSxROWS:SQUARE_M (inner corners, metres)",
              "chessboard:9x6:0.025")
      .option("out", "CAM.yaml", "write the camera (OpenCV FileStorage YAML)")
      .option("name", "NAME", "camera_name written to --out", "calibrated")
      .option("min-views", "N", "fail with fewer usable images", "3")
      .flag("fix-k3", "estimate k1, k2, p1, p2 only (k3 = 0); for few or central views")
      .flag("zero-tangent", "fix p1 = p2 = 0")
      .flag("json", "print the result as JSON");
  p.parse(args);
  if (!p.has("images")) throw cli::UsageError("--images DIR is required");
  auto pattern = vision::CalibrationPattern::parse(p.get_or("pattern", "chessboard:9x6:0.025"));
  if (!pattern) {
    std::fprintf(stderr, "error: calibrate camera: %s\n", pattern.error().message.c_str());
    return 2;
  }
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
  for (const auto& f : files) images.push_back({f.filename().string(), cv::imread(f.string())});
  vision::CalibrationOptions opt;
  const long long min_views = *p.get_int("min-views");
  if (min_views < 1) throw cli::UsageError("--min-views must be >= 1");
  opt.min_views = static_cast<int>(min_views);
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
  if (p.has("json")) {
    nlohmann::json views = nlohmann::json::array();
    for (const auto& v : result->views) {
      nlohmann::json j{{"image", v.name}, {"used", v.used}};
      if (v.used) {
        j["rms_px"] = v.rms_px;
      } else {
        j["reason"] = v.reason;
      }
      views.push_back(j);
    }
    nlohmann::json j{{"width", c.width_px}, {"height", c.height_px}, {"fx", c.fx}, {"fy", c.fy},
                     {"cx", c.cx}, {"cy", c.cy}, {"distortion", c.distortion},
                     {"rms_px", result->rms_px}, {"used_views", result->used_views()},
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
  std::printf("\n  RMS reprojection error %.4f px\n", result->rms_px);
  for (const auto& v : result->views) {
    if (v.used) {
      std::printf("  %-24s %.4f px\n", v.name.c_str(), v.rms_px);
    } else {
      std::printf("  %-24s rejected: %s\n", v.name.c_str(), v.reason.c_str());
    }
  }
  if (p.has("out")) std::printf("wrote %s\n", p.get("out")->c_str());
  return 0;
}

// The verbs of `chessarm calibrate`, in help order.
const Verb kVerbs[] = {
    {"camera", "intrinsics + distortion from chessboard images", run_calibrate_camera},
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
