// CameraModel: projection with distortion against OpenCV, undistortion, FileStorage YAML I/O.
#include <doctest/doctest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <opencv2/calib3d.hpp>
#include <random>
#include <string>

#include "chessarm/vision/camera_model.hpp"

using chessarm::vision::CameraErrorCode;
using chessarm::vision::CameraModel;

namespace {

CameraModel sim_camera() {
  CameraModel c;
  c.width_px = 1280;
  c.height_px = 720;
  c.fx = 920;
  c.fy = 915;
  c.cx = 636.2;
  c.cy = 362.8;
  c.distortion = {-0.08, 0.12, 0.0005, -0.0003, -0.05};
  return c;
}

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("chessarm_camera_test_" + name)).string();
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
}

}  // namespace

TEST_CASE("CameraModel: projection with 5 and 8 distortion coefficients equals cv::projectPoints") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> xy(-0.5, 0.5), z(0.4, 2.0);
  for (const std::vector<double>& dist :
       {std::vector<double>{-0.08, 0.12, 0.0005, -0.0003, -0.05},
        std::vector<double>{0.1, -0.2, 0.001, 0.002, 0.05, 0.02, -0.01, 0.03},
        std::vector<double>{}}) {
    CameraModel cam = sim_camera();
    cam.distortion = dist;
    cam.validate();
    std::vector<cv::Point3d> pts;
    pts.reserve(200);
    for (int i = 0; i < 200; ++i) pts.emplace_back(xy(rng), xy(rng), z(rng));
    std::vector<cv::Point2d> ref;
    cv::projectPoints(pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), cam.K(), cam.dist_coeffs(), ref);
    for (size_t i = 0; i < pts.size(); ++i) {
      const auto uv = cam.project(Eigen::Vector3d(pts[i].x, pts[i].y, pts[i].z));
      REQUIRE(uv.has_value());
      CHECK(uv->x() == doctest::Approx(ref[i].x).epsilon(1e-9));
      CHECK(uv->y() == doctest::Approx(ref[i].y).epsilon(1e-9));
    }
  }
}

TEST_CASE("CameraModel: ray() inverts project() over the whole image") {
  const CameraModel cam = sim_camera();
  for (int v = 0; v <= 720; v += 40) {
    for (int u = 0; u <= 1280; u += 40) {
      const Eigen::Vector3d r = cam.ray({double(u), double(v)});
      const auto uv = cam.project(r * 0.8);
      REQUIRE(uv.has_value());
      CHECK(std::abs(uv->x() - u) < 1e-6);
      CHECK(std::abs(uv->y() - v) < 1e-6);
    }
  }
}

TEST_CASE("CameraModel: a point behind the camera does not project") {
  const CameraModel cam = sim_camera();
  CHECK_FALSE(cam.project(Eigen::Vector3d(0.1, 0.0, -1.0)).has_value());
  CHECK_FALSE(cam.project(Eigen::Vector3d(0.1, 0.0, 0.0)).has_value());
}

TEST_CASE("CameraModel: board points project through the pose X_CB") {
  const CameraModel cam = sim_camera();
  Eigen::Isometry3d X_CB = Eigen::Isometry3d::Identity();
  X_CB.translation() = Eigen::Vector3d(0.05, -0.02, 0.7);
  X_CB.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 0.2, 0).normalized()).matrix();
  const Eigen::Vector3d p_B(0.1, 0.2, 0.0);
  const auto a = cam.project(X_CB, p_B);
  const auto b = cam.project(X_CB * p_B);
  REQUIRE(a);
  CHECK((*a - *b).norm() < 1e-12);
}

TEST_CASE("CameraModel: validate names the field, the value and the rule") {
  CameraModel cam = sim_camera();
  cam.fx = -5;
  CHECK_THROWS_WITH(cam.validate(), "camera.fx = -5: must be finite and > 0");
  cam = sim_camera();
  cam.cx = 2000;
  CHECK_THROWS_WITH(cam.validate(), "camera.cx = 2000: must lie inside the image [0, image_width]");
  cam = sim_camera();
  cam.distortion = {0.1, 0.2, 0.3};
  CHECK_THROWS_WITH(cam.validate(),
                    "camera.distortion_coefficients has 3 values: must have 0, 4, 5 or 8 "
                    "(k1 k2 p1 p2 [k3 [k4 k5 k6]])");
  cam = sim_camera();
  cam.width_px = 0;
  CHECK_THROWS_WITH(cam.validate(), "camera.image_width = 0: must be > 0");
}

TEST_CASE("CameraModel: YAML save then load round-trips every field") {
  CameraModel cam = sim_camera();
  cam.name = "roundtrip";
  cam.skew = 0.25;
  const std::string path = temp_path("roundtrip.yaml");
  REQUIRE(cam.save(path).has_value());
  const auto loaded = CameraModel::load(path);
  REQUIRE(loaded.has_value());
  CHECK(loaded->name == "roundtrip");
  CHECK(loaded->width_px == 1280);
  CHECK(loaded->height_px == 720);
  CHECK(loaded->fx == cam.fx);
  CHECK(loaded->fy == cam.fy);
  CHECK(loaded->cx == cam.cx);
  CHECK(loaded->cy == cam.cy);
  CHECK(loaded->skew == cam.skew);
  CHECK(loaded->distortion == cam.distortion);
  std::filesystem::remove(path);
}

TEST_CASE("CameraModel: the shipped sim camera loads") {
  const auto cam = CameraModel::load(CHESSARM_SOURCE_DIR "/assets/cameras/sim_1280x720.yaml");
  REQUIRE(cam.has_value());
  CHECK(cam->width_px == 1280);
  CHECK(cam->height_px == 720);
  CHECK(cam->fx == 920.0);
  CHECK(cam->distortion.size() == 5);
}

TEST_CASE("CameraModel: load reports the file and the problem") {
  SUBCASE("missing file") {
    const auto r = CameraModel::load("/nonexistent/cam.yaml");
    REQUIRE_FALSE(r.has_value());
    CHECK(r.error().code == CameraErrorCode::kFileNotFound);
    CHECK(r.error().message == "camera file /nonexistent/cam.yaml: no such file");
  }
  SUBCASE("missing key") {
    const std::string path = temp_path("nokey.yaml");
    write_file(path, "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n");
    const auto r = CameraModel::load(path);
    REQUIRE_FALSE(r.has_value());
    CHECK(r.error().code == CameraErrorCode::kMissingField);
    CHECK(r.error().message == "camera file " + path + ": missing key 'camera_matrix'");
    std::filesystem::remove(path);
  }
  SUBCASE("camera matrix of the wrong shape") {
    const std::string path = temp_path("shape.yaml");
    write_file(path,
               "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"
               "camera_matrix: !!opencv-matrix\n   rows: 2\n   cols: 2\n   dt: d\n"
               "   data: [ 1., 0., 0., 1. ]\n"
               "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 4\n   dt: d\n"
               "   data: [ 0., 0., 0., 0. ]\n");
    const auto r = CameraModel::load(path);
    REQUIRE_FALSE(r.has_value());
    CHECK(r.error().code == CameraErrorCode::kInvalidValue);
    CHECK(r.error().message == "camera file " + path + ": camera_matrix is 2x2: must be 3x3");
    std::filesystem::remove(path);
  }
  SUBCASE("invalid focal length") {
    const std::string path = temp_path("fx.yaml");
    write_file(path,
               "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"
               "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
               "   data: [ 0., 0., 320., 0., 500., 240., 0., 0., 1. ]\n"
               "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n"
               "   data: [ 0., 0., 0., 0., 0. ]\n");
    const auto r = CameraModel::load(path);
    REQUIRE_FALSE(r.has_value());
    CHECK(r.error().code == CameraErrorCode::kInvalidValue);
    CHECK(r.error().message == "camera file " + path + ": camera.fx = 0: must be finite and > 0");
    std::filesystem::remove(path);
  }
  SUBCASE("input on which OpenCV 4.6's own YAML parser never returns") {
    // Found by fuzz/fuzz_camera.cpp (a CI timeout); the loader must answer with what is wrong.
    const std::string path = temp_path("hang.yaml");
    for (const char* text : {"%YAML:1.0\n---\n   rows: 1\n----a: !e 3]\n",
                             "%YAML:1.0\n rows: 1\n- --\n"}) {
      write_file(path, text);
      const auto r = CameraModel::load(path);
      REQUIRE_FALSE(r.has_value());
      CHECK(r.error().code == CameraErrorCode::kMissingField);
      CHECK(r.error().message == "camera file " + path + ": missing key 'image_width'");
    }
    std::filesystem::remove(path);
  }
  SUBCASE("a declared size that does not match the data") {
    const std::string path = temp_path("count.yaml");
    write_file(path,
               "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n"
               "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
               "   data: [ 500., 0., 320., 0., 500., 240., 0., 0. ]\n"
               "distortion_coefficients: [ 0., 0., 0., 0., 0. ]\n");
    const auto r = CameraModel::load(path);
    REQUIRE_FALSE(r.has_value());
    CHECK(r.error().code == CameraErrorCode::kInvalidValue);
    CHECK(r.error().message ==
          "camera file " + path + ": 'camera_matrix' declares 3x3 but holds 8 numbers");
    std::filesystem::remove(path);
  }
  SUBCASE("not a FileStorage document") {
    const std::string path = temp_path("garbage.yaml");
    write_file(path, "this is : not [ yaml\n");
    const auto r = CameraModel::load(path);
    REQUIRE_FALSE(r.has_value());
    CHECK(r.error().message.find("camera file " + path) == 0);
    std::filesystem::remove(path);
  }
}

TEST_CASE("CameraModel: scaled() keeps the same rays at the pixel-centre convention") {
  const CameraModel cam = sim_camera();
  const CameraModel big = cam.scaled(2.0);
  CHECK(big.width_px == 2560);
  CHECK(big.height_px == 1440);
  // Pixel (u, v) of the small image covers big pixels 2u, 2u+1; its centre is big 2u + 0.5.
  const Eigen::Vector3d a = cam.ray({100.0, 50.0});
  const Eigen::Vector3d b = big.ray({200.5, 100.5});
  CHECK((a - b).norm() < 1e-9);
}
