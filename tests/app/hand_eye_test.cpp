// Hand-eye solvers on synthetic eye-to-hand data: a camera 0.8 m above the workspace looking
// down, a tag on the flange, flange poses spread and tilted as the calibration flow chooses
// them, the tag corners projected through a pinhole camera with Gaussian pixel noise. The
// closed-form OpenCV methods get per-image tag poses (IPPE + LM from the same noisy corners);
// the refinement gets the corners.
#include <doctest/doctest.h>

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <random>

#include "calib/hand_eye.hpp"
#include "calib/hand_eye_refine.hpp"

namespace {

using chessarm::app::HandEyeCorners;
using chessarm::app::HandEyeSample;
using chessarm::app::pose_difference;

constexpr double kDeg = M_PI / 180.0;
constexpr double kTag = 0.08;

Eigen::Matrix3d camera_K() {
  Eigen::Matrix3d K;
  K << 920, 0, 636.2, 0, 920, 362.8, 0, 0, 1;
  return K;
}

Eigen::Isometry3d make(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R;
  X.translation() = t;
  return X;
}

struct Truth {
  Eigen::Isometry3d X_RC, X_ET;
};

Truth truth() {
  // Camera 0.8 m above (0.4, 0, 0) in the base, looking down (z_C = -z_R), tilted 10 deg.
  const Eigen::Matrix3d R_RC = Eigen::AngleAxisd(10 * kDeg, Eigen::Vector3d::UnitY()) *
                               Eigen::Vector3d(1, -1, -1).asDiagonal().toDenseMatrix();
  // Tag 6 cm beyond the flange, printed face along z_E, slightly rotated.
  const Eigen::Matrix3d R_ET = Eigen::AngleAxisd(5 * kDeg, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  return {make(R_RC, {0.42, 0.02, 0.85}), make(R_ET, {0.003, -0.002, 0.06})};
}

struct Data {
  std::vector<HandEyeSample> samples;
  std::vector<HandEyeCorners> corners;
};

// n poses of the flange: tag 15 cm above the table around (0.4, 0), +-8 cm, facing the camera,
// tilted 12..28 deg about a random axis; corners with N(0, sigma_px) noise.
Data generate(const Truth& t, int n, double sigma_px, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::normal_distribution<double> noise(0, sigma_px);
  const Eigen::Matrix3d K = camera_K();
  const auto c_T = chessarm::app::tag_corners_T(kTag);
  Data d;
  while (static_cast<int>(d.corners.size()) < n) {
    const Eigen::Vector3d p(0.4 + 0.08 * u(rng), 0.08 * u(rng), 0.15 + 0.05 * u(rng));
    const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    const double angle = (20 + 8 * u(rng)) * kDeg;
    // Tag normal toward the camera: z_T = -z_C roughly, i.e. facing up.
    const Eigen::Matrix3d R_RT = (Eigen::AngleAxisd(angle, axis) *
                                  Eigen::AngleAxisd(M_PI * u(rng), Eigen::Vector3d::UnitZ()))
                                     .toRotationMatrix();
    const Eigen::Isometry3d X_RT = make(R_RT, p);
    const Eigen::Isometry3d X_RE = X_RT * t.X_ET.inverse();
    const Eigen::Isometry3d X_CT = t.X_RC.inverse() * X_RT;
    HandEyeCorners c{X_RE, {}};
    std::vector<cv::Point3d> obj;
    std::vector<cv::Point2d> img;
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d uvw = K * (X_CT * c_T[k]);
      c.corners_px[k] = uvw.head<2>() / uvw.z() + Eigen::Vector2d(noise(rng), noise(rng));
    }
    // IPPE_SQUARE order: corners 3, 2, 1, 0.
    for (int k : {3, 2, 1, 0}) {
      obj.emplace_back(c_T[k].x(), c_T[k].y(), 0);
      img.emplace_back(c.corners_px[k].x(), c.corners_px[k].y());
    }
    cv::Mat Kcv, rvec, tvec, R;
    cv::eigen2cv(K, Kcv);
    REQUIRE(cv::solvePnP(obj, img, Kcv, cv::Mat(), rvec, tvec, false, cv::SOLVEPNP_IPPE_SQUARE));
    cv::solvePnPRefineLM(obj, img, Kcv, cv::Mat(), rvec, tvec);
    cv::Rodrigues(rvec, R);
    Eigen::Matrix3d r;
    Eigen::Vector3d tt;
    cv::cv2eigen(R, r);
    cv::cv2eigen(tvec, tt);
    d.samples.push_back({X_RE, make(r, tt)});
    d.corners.push_back(c);
  }
  return d;
}

}  // namespace

TEST_CASE("HandEye: noise-free corners refine to the truth from a 5 mm / 1 deg start") {
  const Truth t = truth();
  const Data d = generate(t, 12, 0.0, 1);
  const Eigen::Isometry3d X_RC0 =
      t.X_RC * make(Eigen::AngleAxisd(1 * kDeg, Eigen::Vector3d(1, -1, 0.5).normalized()).toRotationMatrix(),
                    {0.004, -0.003, 0.001});
  const Eigen::Isometry3d X_ET0 = t.X_ET * make(Eigen::Matrix3d::Identity(), {0.002, 0.002, -0.003});
  auto r = chessarm::app::refine_hand_eye(d.corners, camera_K(), kTag, X_RC0, X_ET0);
  REQUIRE(r);
  CHECK(r->initial_rms_px > 5);
  CHECK(r->rms_px < 1e-6);
  const auto [dt, dr] = pose_difference(r->X_RC, t.X_RC);
  CHECK(dt < 1e-7);
  CHECK(dr < 1e-7);
  const auto [et, er] = pose_difference(r->X_ET, t.X_ET);
  CHECK(et < 1e-7);
  CHECK(er < 1e-7);
}

TEST_CASE("HandEye: with 0.2 px corner noise the refinement beats every closed-form method") {
  const Truth t = truth();
  // Several seeds: the claim must hold for each draw, not on average.
  for (unsigned seed : {11u, 12u, 13u}) {
    CAPTURE(seed);
    const Data d = generate(t, 20, 0.2, seed);
    auto sol = chessarm::app::solve_hand_eye(d.samples);
    REQUIRE(sol);
    REQUIRE(sol->size() >= 5);
    double best_closed_t = 1e9, best_closed_r = 1e9;
    for (const auto& s : *sol) {
      const auto [dt, dr] = pose_difference(s.X_RC, t.X_RC);
      best_closed_t = std::min(best_closed_t, dt);
      best_closed_r = std::min(best_closed_r, dr);
    }
    auto r = chessarm::app::refine_hand_eye(d.corners, camera_K(), kTag, sol->front().X_RC,
                                            sol->front().X_ET);
    REQUIRE(r);
    const auto [dt_b, dr_b] = pose_difference(r->X_RC, t.X_RC);
    const double dt = dt_b, dr = dr_b;  // INFO's lambda cannot capture a binding in clang 14
    INFO("closed form best " << best_closed_t * 1e3 << " mm " << best_closed_r / kDeg
                             << " deg; refined " << dt * 1e3 << " mm " << dr / kDeg << " deg");
    CHECK(dt < best_closed_t);
    CHECK(dr < best_closed_r);
    // Within 3 sigma of its own predicted uncertainty (a sub-millimetre one at this noise).
    CHECK(dt < 3 * r->sigma_translation_m);
    CHECK(dr < 3 * r->sigma_rotation_rad);
    CHECK(r->sigma_translation_m < 1e-3);
    CHECK(r->sigma_rotation_rad < 0.1 * kDeg);
    // The fit explains the corners to the noise level.
    CHECK(r->rms_px == doctest::Approx(0.2).epsilon(0.25));
    CHECK(std::count(r->used.begin(), r->used.end(), true) == 20);
  }
}

TEST_CASE("HandEye: a pose with a misdetected corner is dropped from the refinement") {
  const Truth t = truth();
  Data d = generate(t, 15, 0.2, 5);
  d.corners[7].corners_px[2] += Eigen::Vector2d(6.0, -4.0);
  auto r = chessarm::app::refine_hand_eye(d.corners, camera_K(), kTag, t.X_RC, t.X_ET);
  REQUIRE(r);
  CHECK_FALSE(r->used[7]);
  CHECK(std::count(r->used.begin(), r->used.end(), true) == 14);
  CHECK(r->pose_rms_px[7] > 2.0);
  const auto [dt, dr] = pose_difference(r->X_RC, t.X_RC);
  CHECK(dt < 1e-3);
  CHECK(dr < 0.1 * kDeg);
}

TEST_CASE("HandEye: refinement errors name the problem") {
  const Truth t = truth();
  const Data d = generate(t, 5, 0.0, 3);
  SUBCASE("too few poses") {
    const std::vector<HandEyeCorners> two(d.corners.begin(), d.corners.begin() + 2);
    auto r = chessarm::app::refine_hand_eye(two, camera_K(), kTag, t.X_RC, t.X_ET);
    REQUIRE_FALSE(r);
    CHECK(r.error().code == chessarm::app::HandEyeErrorCode::kTooFewSamples);
    CHECK(r.error().message == "hand-eye refinement needs at least 3 poses, got 2");
  }
  SUBCASE("a start that puts the tag behind the camera") {
    const Eigen::Isometry3d flipped = t.X_RC * make(Eigen::Vector3d(1, -1, -1).asDiagonal().toDenseMatrix(), {0, 0, 0});
    auto r = chessarm::app::refine_hand_eye(d.corners, camera_K(), kTag, flipped, t.X_ET);
    REQUIRE_FALSE(r);
    CHECK(r.error().code == chessarm::app::HandEyeErrorCode::kSolveFailed);
    CHECK(r.error().message.find("behind the camera") != std::string::npos);
  }
  SUBCASE("a tag size that is not positive") {
    auto r = chessarm::app::refine_hand_eye(d.corners, camera_K(), 0.0, t.X_RC, t.X_ET);
    REQUIRE_FALSE(r);
    CHECK(r.error().message.find("must be > 0") != std::string::npos);
  }
}
