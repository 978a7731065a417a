// `chessarm calibrate camera --pattern charuco:...` end to end: the printable board from
// --print-pattern, views of it rendered through a known camera (some partly out of view or
// covered) written to a folder, calibrated by the CLI, and the written camera used by
// `chessarm vision locate`.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "../vision/charuco_views.hpp"
#include "cli/args.hpp"
#include "cli_capture.hpp"
#include "commands/commands.hpp"

namespace {

using chessarm::test::Run;
using chessarm::test::run;
namespace vision = chessarm::vision;

std::filesystem::path scratch(const std::string& name) {
  auto p = std::filesystem::temp_directory_path() / ("chessarm_charuco_cli_" + name);
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

const std::string kSimCamera = std::string(CHESSARM_SOURCE_DIR) + "/assets/cameras/sim_1280x720.yaml";

Eigen::Vector3d translation(const nlohmann::json& pose) {
  const auto& m = pose["X_CB"];
  return {m[0][3].get<double>(), m[1][3].get<double>(), m[2][3].get<double>()};
}

}  // namespace

using chessarm::app::run_calibrate;
using chessarm::app::run_render;
using chessarm::app::run_vision;

TEST_SUITE("slow") {
TEST_CASE("calibrate camera CLI: a ChArUco set calibrates and vision locate uses the result") {
  const auto dir = scratch("set");
  // The truth: the sim camera at half resolution, saved for the renders.
  const auto sim = vision::CameraModel::load(kSimCamera);
  REQUIRE(sim.has_value());
  const vision::CameraModel cam = sim->scaled(0.5);
  const std::string truth_yaml = (dir / "truth.yaml").string();
  REQUIRE(cam.save(truth_yaml).has_value());

  // The printable board (what a user prints) is the texture of the rendered target.
  const std::string board_png = (dir / "board.png").string();
  const Run print = run(run_calibrate, {"camera", "--pattern", chessarm::test::kCharuco,
                                        "--print-pattern", board_png, "--dpi", "254"});
  REQUIRE_MESSAGE(print.rc == 0, print.err);
  CHECK(print.out.rfind("wrote " + board_png + ": ChArUco 7x5 board (DICT_5X5_100, 40.0 mm squares, "
                        "30.0 mm markers), 3600x2800 px with a one-square margin", 0) == 0);
  const cv::Mat printed = cv::imread(board_png, cv::IMREAD_GRAYSCALE);
  REQUIRE(printed.size() == cv::Size(3600, 2800));  // 9 x 7 squares of 400 px (0.04 m at 254 dpi)
  const vision::PlanarTarget target{printed, 0.04 / 400.0, 0.0};
  const auto views = chessarm::test::charuco_views();
  const auto images = dir / "images";
  std::filesystem::create_directories(images);
  for (size_t k = 0; k < views.size(); ++k) {
    chessarm::test::CharucoView v = views[k];
    v.X_CT = v.X_CT * Eigen::Translation3d(-0.04, -0.04, 0.0);  // the printed margin
    char name[32];
    std::snprintf(name, sizeof name, "view%02zu.png", k);
    REQUIRE(cv::imwrite((images / name).string(), chessarm::test::render_charuco_view(target, cam, v, k)));
  }
  cv::imwrite((images / "zz_blank.png").string(), cv::Mat(cam.size(), CV_8UC3, cv::Scalar(90, 90, 90)));

  const std::string yaml = (dir / "cam.yaml").string();
  const Run r = run(run_calibrate, {"camera", "--images", images.string(), "--pattern",
                                    chessarm::test::kCharuco, "--out", yaml, "--json"});
  REQUIRE_MESSAGE(r.rc == 0, r.err);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["used_views"] == 12);
  CHECK(std::abs(j["fx"].get<double>() - cam.fx) < cam.fx * 0.005);
  CHECK(std::abs(j["fy"].get<double>() - cam.fy) < cam.fy * 0.005);
  CHECK(std::abs(j["cx"].get<double>() - cam.cx) < 2.0);
  CHECK(std::abs(j["cy"].get<double>() - cam.cy) < 2.0);
  CHECK(j["rms_px"].get<double>() < 0.25);
  CHECK(j["views"][0]["points"] == 24);
  CHECK(j["views"][0]["dropped"] == 0);
  CHECK(j["views"][6]["points"].get<int>() < 24);  // partly out of view, still used
  const auto& last = j["views"].back();
  CHECK(last["image"] == "zz_blank.png");
  CHECK(last["used"] == false);
  CHECK(last["reason"] == "no DICT_5X5_100 markers of the ChArUco 7x5 board found");

  // A board scene through the true camera, located with the calibrated one: the same pose.
  const std::string scene = (dir / "scene.png").string();
  const Run rr = run(run_render, {"--camera", truth_yaml, "--out", scene, "--supersample", "2"});
  REQUIRE_MESSAGE(rr.rc == 0, rr.err);
  const Run with_truth = run(run_vision, {"locate", scene, "--camera", truth_yaml, "--decimate", "1", "--json"});
  REQUIRE_MESSAGE(with_truth.rc == 0, with_truth.err);
  const Run with_calib = run(run_vision, {"locate", scene, "--camera", yaml, "--decimate", "1", "--json"});
  REQUIRE_MESSAGE(with_calib.rc == 0, with_calib.err);
  const auto a = nlohmann::json::parse(with_truth.out), b = nlohmann::json::parse(with_calib.out);
  MESSAGE("locate: truth camera ", translation(a).transpose(), " rms ", a["rms_error_px"].get<double>(),
          " px; calibrated ", translation(b).transpose(), " rms ", b["rms_error_px"].get<double>(), " px");
  CHECK((translation(a) - translation(b)).norm() < 0.005);
  CHECK(b["rms_error_px"].get<double>() < 0.5);
  std::filesystem::remove_all(dir);
}
}  // TEST_SUITE("slow")

TEST_CASE("calibrate camera CLI: ChArUco pattern errors and --print-pattern misuse are named") {
  const Run bad = run(run_calibrate, {"camera", "--images", "/nonexistent", "--pattern", "charuco:7x5:0.04"});
  CHECK(bad.rc == 2);
  CHECK(bad.err.rfind("error: calibrate camera: pattern 'charuco:7x5:0.04': missing the square and "
                      "marker sizes", 0) == 0);
  CHECK_THROWS_WITH(run(run_calibrate, {"camera", "--print-pattern", "/tmp/x.png"}),
                    "--print-pattern needs a charuco:... --pattern (got chessboard 9x6)");
  CHECK_THROWS_WITH(run(run_calibrate, {"camera", "--images", "/nonexistent", "--pattern",
                                        chessarm::test::kCharuco, "--min-corners", "3"}),
                    "--min-corners 3: must be in 4..100000 (a view's homography needs 4 points)");
  CHECK_THROWS_WITH(run(run_render, {"--target", chessarm::test::kCharuco, "--views", "0", "--out-dir", "/tmp/x"}),
                    "--views 0: must be in 1..200");
  const auto dir = scratch("empty");
  cv::imwrite((dir / "grey.png").string(), cv::Mat(120, 160, CV_8UC3, cv::Scalar(90, 90, 90)));
  const Run none = run(run_calibrate, {"camera", "--images", dir.string(), "--pattern", chessarm::test::kCharuco});
  CHECK(none.rc == 1);
  CHECK(none.err == "error: calibrate camera: ChArUco 7x5 found in 0 of 1 images; need at least 3 "
                    "(grey.png: no DICT_5X5_100 markers of the ChArUco 7x5 board found)\n");
  std::filesystem::remove_all(dir);
}

TEST_CASE("render --target charuco: the rendered set calibrates with calibrate camera --pattern charuco") {
  const auto dir = scratch("render_set");
  const auto sim = vision::CameraModel::load(kSimCamera);
  REQUIRE(sim.has_value());
  const vision::CameraModel cam = sim->scaled(0.5);  // 640 x 360: a cheap render
  const std::string truth_yaml = (dir / "truth.yaml").string();
  REQUIRE(cam.save(truth_yaml).has_value());
  const auto views = dir / "views";
  const Run r = run(run_render, {"--target", chessarm::test::kCharuco, "--camera", truth_yaml,
                                 "--views", "10", "--out-dir", views.string(), "--noise", "1",
                                 "--supersample", "2", "--json"});
  REQUIRE_MESSAGE(r.rc == 0, r.err);
  CHECK(nlohmann::json::parse(r.out)["views"].size() == 10);
  REQUIRE(std::filesystem::exists(views / "view09.png"));
  const std::string yaml = (dir / "cam.yaml").string();
  const Run c = run(run_calibrate, {"camera", "--images", views.string(), "--pattern",
                                    chessarm::test::kCharuco, "--out", yaml, "--json"});
  REQUIRE_MESSAGE(c.rc == 0, c.err);
  const auto j = nlohmann::json::parse(c.out);
  MESSAGE("render --target charuco: 10 views, fx ", j["fx"].get<double>(), " (truth ", cam.fx,
          "), cx ", j["cx"].get<double>(), " (", cam.cx, "), cy ", j["cy"].get<double>(), " (", cam.cy,
          "), rms ", j["rms_px"].get<double>(), " px");
  CHECK(j["used_views"] == 10);
  // The whole board is in view: (nearly) all 6 x 4 corners found in every view.
  for (const auto& v : j["views"]) CHECK(v["points"].get<int>() >= 20);
  CHECK(std::abs(j["fx"].get<double>() - cam.fx) < cam.fx * 0.01);
  CHECK(std::abs(j["fy"].get<double>() - cam.fy) < cam.fy * 0.01);
  CHECK(std::abs(j["cx"].get<double>() - cam.cx) < 3.0);
  CHECK(std::abs(j["cy"].get<double>() - cam.cy) < 3.0);
  CHECK(j["rms_px"].get<double>() < 0.3);
  std::filesystem::remove_all(dir);
}
