#include <doctest/doctest.h>

#include <opencv2/imgproc.hpp>

#include "chessarm/vision/board_pose.hpp"
#include "chessarm/vision/tags.hpp"
#include "pose_fixture.hpp"

using namespace chessarm;
using namespace chessarm::vision;
using namespace chessarm::vision::testing;

TEST_CASE("Tags: tag_pattern draws tag36h11 with a black border inside a white quiet zone") {
  const cv::Mat p = tag_pattern("tag36h11", 0);
  REQUIRE(p.rows == 10);
  REQUIRE(p.cols == 10);
  for (int i = 0; i < 10; ++i) {
    CHECK(p.at<uint8_t>(0, i) == 255);
    CHECK(p.at<uint8_t>(i, 9) == 255);
  }
  for (int i = 1; i < 9; ++i) {
    CHECK(p.at<uint8_t>(1, i) == 0);
    CHECK(p.at<uint8_t>(8, i) == 0);
  }
  CHECK_THROWS_WITH_AS(tag_pattern("tag36h11", 587), doctest::Contains("[0, 586]"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(tag_pattern("tagFoo", 1), doctest::Contains("tagFoo"),
                       std::invalid_argument);
}

TEST_CASE("Tags: options are validated with the field name") {
  TagDetectorOptions o;
  o.quad_decimate = 0.5;
  CHECK_THROWS_WITH_AS(o.validate(), doctest::Contains("tags.quad_decimate"),
                       std::invalid_argument);
  o = {};
  o.family = "tag99h1";
  CHECK_THROWS_WITH_AS(TagDetector{o}, doctest::Contains("tags.family = \"tag99h1\""),
                       std::invalid_argument);
  o = {};
  o.max_hamming = 3;
  CHECK_THROWS_WITH_AS(o.validate(), doctest::Contains("tags.max_hamming = 3"),
                       std::invalid_argument);
}

TEST_CASE("Tags: an empty or float image is a clear error") {
  TagDetector det;
  auto r = det.detect(cv::Mat());
  REQUIRE_FALSE(r);
  CHECK(r.error().code == TagErrorCode::kBadImage);
  auto r2 = det.detect(cv::Mat(10, 10, CV_32F, cv::Scalar(0)));
  REQUIRE_FALSE(r2);
  CHECK(r2.error().message.find("8-bit") != std::string::npos);
}

TEST_CASE("Tags: all 8 board tags of a render are found, corners in the documented order") {
  const board::BoardGeometry g;
  const CameraModel cam = sim_camera();
  const auto X_CB = camera_pose(g, 0.60, 0.30);
  // Kings only, in the middle: no piece stands in front of a tag.
  const cv::Mat img = render_position(fen("8/8/8/3k4/8/8/3K4/8 w - - 0 1"), cam, X_CB);
  TagDetector det;
  auto r = det.detect(img, layout_ids(g), cv::Mat(cam.K()), cam.dist_coeffs());
  REQUIRE(r);
  CHECK(r->accepted.size() == 8);
  CHECK(r->rejected.empty());
  for (const auto& d : r->accepted) {
    const board::TagPlacement* t = nullptr;
    for (const auto& tt : g.tags) {
      if (tt.id == d.id) t = &tt;
    }
    REQUIRE(t != nullptr);
    const auto c = board::BoardGeometry::tag_corners_B(*t);
    for (int k = 0; k < 4; ++k) {
      const auto uv = cam.project(X_CB, Eigen::Vector3d(c[k].x, c[k].y, c[k].z));
      REQUIRE(uv);
      // Raw corners against the distorted projection, undistorted against the ideal one.
      CHECK(std::hypot(d.corners_px[k].x - uv->x(), d.corners_px[k].y - uv->y()) < 1.0);
      const Eigen::Vector3d p_C = X_CB * Eigen::Vector3d(c[k].x, c[k].y, c[k].z);
      const double u = cam.fx * p_C.x() / p_C.z() + cam.cx, v = cam.fy * p_C.y() / p_C.z() + cam.cy;
      CHECK(std::hypot(d.corners_undistorted_px[k].x - u, d.corners_undistorted_px[k].y - v) <
            1.0);
    }
    CHECK(d.decision_margin > 25);
  }
}

TEST_CASE("Tags: ids outside the layout and weak decodes are rejected with the reason") {
  const board::BoardGeometry g;
  const CameraModel cam = sim_camera();
  const cv::Mat img =
      render_position(fen("8/8/8/3k4/8/8/3K4/8 w - - 0 1"), cam, camera_pose(g, 0.6, 0.3));
  {
    TagDetector det;
    auto r = det.detect(img, {0, 1, 2});
    REQUIRE(r);
    CHECK(r->accepted.size() == 3);
    REQUIRE(r->rejected.size() == 5);
    CHECK(r->rejected[0].reason.find("not in the board layout") != std::string::npos);
  }
  {
    TagDetectorOptions o;
    o.min_decision_margin = 1000;
    TagDetector det(o);
    auto r = det.detect(img, layout_ids(g));
    REQUIRE(r);
    CHECK(r->accepted.empty());
    REQUIRE(r->rejected.size() == 8);
    CHECK(r->rejected[0].reason.find("decision margin") != std::string::npos);
    CHECK(r->rejected[0].reason.find("< 1000.0") != std::string::npos);
  }
}

TEST_CASE("Tags: corners follow OpenCV's pixel convention (apriltag's +0.5 px removed)") {
  // The renderer puts pixel centres at integer coordinates (docs/vision_render.md); with
  // 3 x 3 supersampling the tag edges are area-averaged, so the mean corner offset against the
  // projection of the known tag corners measures the convention, not aliasing.
  const board::BoardGeometry g;
  const CameraModel cam = sim_camera();
  const auto X_CB = camera_pose(g, 0.60, 0.30);
  SceneDescription scene = SceneDescription::from_position(fen("8/8/8/3k4/8/8/3K4/8 w - - 0 1"), g);
  RenderOptions ro;
  ro.supersample = 3;
  const cv::Mat img = render(scene, cam, X_CB, ro);
  TagDetector det;
  auto r = det.detect(img, layout_ids(g), cv::Mat(cam.K()), cam.dist_coeffs());
  REQUIRE(r);
  REQUIRE(r->accepted.size() == 8);
  double du = 0, dv = 0;
  int n = 0;
  for (const auto& d : r->accepted) {
    for (const auto& t : g.tags) {
      if (t.id != d.id) continue;
      const auto c = board::BoardGeometry::tag_corners_B(t);
      for (int k = 0; k < 4; ++k) {
        const auto uv = cam.project(X_CB, Eigen::Vector3d(c[k].x, c[k].y, c[k].z));
        REQUIRE(uv);
        du += d.corners_px[k].x - uv->x();
        dv += d.corners_px[k].y - uv->y();
        ++n;
      }
    }
  }
  du /= n;
  dv /= n;
  MESSAGE("mean corner offset after the correction: du " << du << " px, dv " << dv << " px");
  CHECK(std::abs(du) < 0.15);
  CHECK(std::abs(dv) < 0.15);
  // And the board pose from them.
  auto pose = pose_from_tags(*r, cam, g);
  REQUIRE(pose);
  const double dt = (pose->X_CB.translation() - X_CB.translation()).norm();
  const double da = Eigen::AngleAxisd(pose->X_CB.linear().transpose() * X_CB.linear()).angle();
  MESSAGE("pose error: " << dt * 1000 << " mm, " << da * 180 / M_PI << " deg, RMS "
                         << pose->rms_error_px << " px");
  CHECK(dt < 0.002);
}
