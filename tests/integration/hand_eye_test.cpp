// `chessarm calibrate hand-eye` in simulation: the arm carries the tag through its poses on the
// firmware emulator, the renderer draws what the camera sees (with the default sensor noise),
// the real detector measures it. The result is compared with the simulation's ground truth.
#include <doctest/doctest.h>

#include <cmath>

#include "cli_run.hpp"

namespace fs = std::filesystem;

TEST_SUITE("slow") {
TEST_CASE("HandEye: simulated calibration meets 1 mm / 0.1 deg for X_RC and X_RB") {
  const fs::path d = cli_run::scratch("handeye_accuracy");
  const auto r = cli_run::run(CHESSARM_EXE,
                              {"calibrate", "hand-eye", "--json", "--speed", "3", "--out",
                               (d / "hand_eye.yaml").string()},
                              d, "calibrate");
  INFO(r.out << r.err);
  REQUIRE(r.exit_code == 0);
  const auto j = nlohmann::json::parse(r.out);
  constexpr double kDeg = M_PI / 180;
  CHECK(j.at("best") == "reprojection-lm");
  CHECK(j.at("samples").get<int>() >= 20);
  const double rc_t = j.at("X_RC_error").at("translation_m"), rc_r = j.at("X_RC_error").at("rotation_rad");
  const double rb_t = j.at("X_RB_error").at("translation_m"), rb_r = j.at("X_RB_error").at("rotation_rad");
  CHECK(rc_t <= 1e-3);
  CHECK(rc_r <= 0.1 * kDeg);
  CHECK(rb_t <= 1e-3);
  // The full board rotation, over 10 frames and from the single frame the play loop uses. It
  // was 0.13 deg (a tilt) while the renderer point-sampled the board: docs/play.md.
  CHECK(rb_r <= 0.1 * kDeg);
  CHECK(j.at("X_RB_single_frame_error").at("rotation_rad").get<double>() <= 0.1 * kDeg);
  CHECK(j.at("X_RB_single_frame_error").at("translation_m").get<double>() <= 1e-3);
  CHECK(j.at("X_RB_flat_error").at("rotation_rad").get<double>() <= 0.1 * kDeg);
  CHECK(j.at("X_RB_flat_error").at("translation_m").get<double>() <= 1e-3);
  // The refinement is better than every closed-form method it started from.
  const auto& methods = j.at("methods");
  REQUIRE(methods.size() >= 6);
  CHECK(methods[0].at("method") == "reprojection-lm");
  for (std::size_t i = 1; i < methods.size(); ++i) {
    CAPTURE(methods[i].dump());
    CHECK(methods[i].at("reprojection_rms_px").get<double>() >
          methods[0].at("reprojection_rms_px").get<double>());
  }
  // It explains the corners to the detector's noise level (what the corners report says).
  const auto& corners = j.at("tag_corners_vs_truth");
  CHECK(methods[0].at("reprojection_rms_px").get<double>() < 0.5);
  CHECK(corners.at("rms_px").get<double>() < 1.0);
  // The saved file says which method and how far from the truth.
  const std::string saved = cli_run::slurp(d / "hand_eye.yaml");
  CHECK(saved.find("reprojection-lm") != std::string::npos);
  CHECK(saved.find("truth_translation_error_mm") != std::string::npos);
}
}  // TEST_SUITE("slow")
