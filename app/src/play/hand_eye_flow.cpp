#include "play/hand_eye_flow.hpp"

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>
#include <chrono>
#include <cstdlib>
#include <random>
#include <thread>
#include <opencv2/imgcodecs.hpp>

#include "chessarm/arm/ik.hpp"
#include "chessarm/arm/kinematics.hpp"
#include "chessarm/planner/recovery.hpp"
#include "chessarm/vision/tags.hpp"

namespace chessarm::app {
namespace {

using Code = HandEyeErrorCode;

Eigen::Matrix3d frame_facing(const Eigen::Vector3d& z) {
  const Eigen::Vector3d zz = z.normalized();
  Eigen::Vector3d x = Eigen::Vector3d::UnitZ().cross(zz);
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitX();
  x.normalize();
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = zz.cross(x);
  R.col(2) = zz;
  return R;
}

}  // namespace

void draw_tag(cv::Mat& image, const vision::CameraModel& camera, const Eigen::Isometry3d& X_CT,
              const std::string& family, int id, double size_m) {
  const cv::Mat pattern = vision::tag_pattern(family, id);  // 10x10 incl. quiet zone
  const int cells = pattern.rows;
  const double cell = size_m / (cells - 2);
  const double half_plate = cell * (cells / 2.0 + 1.0);
  // Bounding box of the plate in the image.
  double u0 = 1e9, v0 = 1e9, u1 = -1e9, v1 = -1e9;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d p_T((i & 1 ? 1 : -1) * half_plate, (i & 2 ? 1 : -1) * half_plate, 0);
    auto uv = camera.project(X_CT * p_T);
    if (!uv) return;
    u0 = std::min(u0, uv->x());
    u1 = std::max(u1, uv->x());
    v0 = std::min(v0, uv->y());
    v1 = std::max(v1, uv->y());
  }
  const int iu0 = std::max(0, static_cast<int>(u0) - 2), iu1 = std::min(image.cols - 1, static_cast<int>(u1) + 2);
  const int iv0 = std::max(0, static_cast<int>(v0) - 2), iv1 = std::min(image.rows - 1, static_cast<int>(v1) + 2);
  const Eigen::Vector3d n = X_CT.linear().col(2);
  const Eigen::Vector3d o = X_CT.translation();
  const Eigen::Matrix3d Rt = X_CT.linear().transpose();
  const double shade = 0.55 + 0.4 * std::abs(n.z());
  for (int v = iv0; v <= iv1; ++v) {
    for (int u = iu0; u <= iu1; ++u) {
      double acc = 0;
      int hits = 0;
      for (int s = 0; s < 4; ++s) {
        const Eigen::Vector3d r = camera.ray({u - 0.25 + 0.5 * (s & 1), v - 0.25 + 0.5 * (s >> 1)});
        const double den = n.dot(r);
        if (std::abs(den) < 1e-9) continue;
        const double t = n.dot(o) / den;
        if (t <= 0) continue;
        const Eigen::Vector3d p = Rt * (t * r - o);
        if (std::abs(p.x()) > half_plate || std::abs(p.y()) > half_plate) continue;
        const int col = static_cast<int>(std::floor(p.x() / cell + cells / 2.0));
        const int row = static_cast<int>(std::floor(cells / 2.0 - p.y() / cell));
        const double value = (col >= 0 && col < cells && row >= 0 && row < cells)
                                 ? pattern.at<uchar>(row, col)
                                 : 255.0;
        acc += value;
        ++hits;
      }
      if (hits == 0) continue;
      const double g = acc / 4.0 * shade + (4 - hits) / 4.0 * image.at<cv::Vec3b>(v, u)[1];
      const auto c = cv::saturate_cast<uchar>(g);
      image.at<cv::Vec3b>(v, u) = {c, c, c};
    }
  }
}

std::optional<TagMeasurement> measure_tag(const cv::Mat& image, const vision::CameraModel& camera,
                                          int id, double size_m) {
  static thread_local vision::TagDetector detector;
  const cv::Mat K(camera.K());
  auto det = detector.detect(image, {id}, K, camera.dist_coeffs());
  if (!det || det->accepted.empty()) return std::nullopt;
  const vision::TagDetection& d = det->accepted.front();
  const double h = size_m / 2;
  // IPPE_SQUARE's required order: (-h, h), (h, h), (h, -h), (-h, -h) = corners 3, 2, 1, 0.
  const std::vector<cv::Point3d> obj = {{-h, h, 0}, {h, h, 0}, {h, -h, 0}, {-h, -h, 0}};
  const std::vector<cv::Point2d> img = {d.corners_undistorted_px[3], d.corners_undistorted_px[2],
                                        d.corners_undistorted_px[1], d.corners_undistorted_px[0]};
  cv::Mat rvec, tvec;
  if (!cv::solvePnP(obj, img, K, cv::Mat(), rvec, tvec, false, cv::SOLVEPNP_IPPE_SQUARE)) {
    return std::nullopt;
  }
  cv::solvePnPRefineLM(obj, img, K, cv::Mat(), rvec, tvec);
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Eigen::Matrix3d r;
  Eigen::Vector3d t;
  cv::cv2eigen(R, r);
  cv::cv2eigen(tvec, t);
  TagMeasurement m;
  m.X_CT.linear() = r;
  m.X_CT.translation() = t;
  for (int k = 0; k < 4; ++k) {
    m.corners_px[static_cast<std::size_t>(k)] = {d.corners_undistorted_px[static_cast<std::size_t>(k)].x,
                                                 d.corners_undistorted_px[static_cast<std::size_t>(k)].y};
  }
  return m;
}

Expected<HandEyeFlowResult, HandEyeError> run_hand_eye_flow(
    ArmLink& arm, sim::World& world, const planner::PlannerConfig& config,
    const vision::CameraModel& camera, const Eigen::Isometry3d& X_RC_true,
    const vision::RenderOptions& render, const board::Position& position,
    const HandEyeFlowOptions& options, std::ostream& log) {
  const arm::RobotModel& model = config.model;
  // The tag plate is held flat between the fingers, printed face away from the flange: its
  // centre `tag_offset_m` beyond the TCP along z_G, its normal z_T = -z_G (x_T = x_G).
  Eigen::Isometry3d X_GT = Eigen::Isometry3d::Identity();
  X_GT.translation() = Eigen::Vector3d(0, 0, options.tag_offset_m);
  X_GT.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
  // Nominal tag position: 15 cm above the board centre, facing the camera.
  const double L = config.board.outer_size_m();
  const Eigen::Vector3d p0 = config.X_RB * Eigen::Vector3d(L / 2, L / 2, 0.15);
  const Eigen::Vector3d p_cam = X_RC_true.translation();
  std::mt19937 rng(options.seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  vision::Renderer renderer;
  const Eigen::Isometry3d X_CB_true = X_RC_true.inverse() * config.X_RB;
  std::vector<HandEyeSample> samples;
  std::vector<HandEyeCorners> corners;
  Eigen::Matrix3d K;
  K << camera.fx, camera.skew, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1;
  const auto c_T = tag_corners_T(options.tag_size_m);
  Eigen::Vector2d offset_sum = Eigen::Vector2d::Zero();
  double sq_sum = 0, corner_max = 0;
  int corner_count = 0;
  auto q = arm.q();
  if (!q) return fail(Code::kSolveFailed, "arm: " + q.error().message);
  int tries = 0;
  while (static_cast<int>(samples.size()) < options.poses && tries++ < options.poses * 12) {
    const Eigen::Vector3d p = p0 + Eigen::Vector3d(0.08 * u(rng), 0.08 * u(rng), 0.05 * u(rng));
    const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    const double angle = (12.0 + 16.0 * (0.5 + 0.5 * u(rng))) * M_PI / 180.0;
    Eigen::Isometry3d X_RT = Eigen::Isometry3d::Identity();
    X_RT.linear() = Eigen::AngleAxisd(angle, axis) * frame_facing(p_cam - p);
    X_RT.translation() = p;
    // The tag must face the camera well enough to be measured accurately.
    const Eigen::Vector3d to_cam = (p_cam - p).normalized();
    if (X_RT.linear().col(2).dot(to_cam) < std::cos(50.0 * M_PI / 180.0)) continue;
    const Eigen::Isometry3d X_RG = X_RT * X_GT.inverse();
    auto goal = arm::ik_nearest(model, X_RG, *q);
    if (!goal) {
      if (std::getenv("CHESSARM_DEBUG_HANDEYE")) log << "  ik: " << goal.error().message << "\n";
      continue;
    }
    auto traj = planner::plan_joint_motion(config, position, *q, *goal);
    if (!traj) {
      if (std::getenv("CHESSARM_DEBUG_HANDEYE")) log << "  motion: " << traj.error().message << "\n";
      continue;
    }
    if (traj->points.size() > 1) {
      auto r = arm.stream(*traj);
      if (!r) {
        // The arm stopped (tracking error, link fault): skip this pose, go on from where it
        // stands -- a calibration pose is not worth ending the procedure for.
        log << "hand-eye: pose skipped: " << r.error().message << "\n";
        if (auto rec = arm.recover(r.error(), log); !rec) {
          return fail(Code::kSolveFailed, "arm link: " + rec.error().message);
        }
        auto q_now = arm.settle();  // never plan the next pose from a decelerating arm
        if (!q_now) return fail(Code::kSolveFailed, "arm: " + q_now.error().message);
        q = *q_now;
        continue;
      }
    }
    // The arm must stand still while the camera looks: the joints that go into X_RE are read
    // before and after the image and must agree (a lagging or creeping arm would pair an
    // image with the wrong flange pose). Settled = two reads 50 ms apart within 1e-3 rad (the
    // emulated encoders read to ~0.01 deg).
    auto q_meas = arm.q();
    if (!q_meas) return fail(Code::kSolveFailed, "arm: " + q_meas.error().message);
    for (int i = 0; i < 40; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      auto q_next = arm.q();
      if (!q_next) return fail(Code::kSolveFailed, "arm: " + q_next.error().message);
      const bool still = (*q_next - *q_meas).cwiseAbs().maxCoeff() < 1e-3;
      q_meas = std::move(q_next);
      if (still) break;
    }
    q = *q_meas;
    // The camera's view: the world, plus the tag where the arm really holds it.
    vision::RenderOptions ro = render;
    ro.noise_sigma = 0;
    ro.seed = render.seed + samples.size();
    cv::Mat image = renderer.render(world.scene(), camera, X_CB_true, ro);
    const Eigen::VectorXd q_true = arm.emulator() ? arm.emulator()->joint_positions() : *q_meas;
    const Eigen::Isometry3d X_CT_true = X_RC_true.inverse() * arm::fk_tool(model, q_true) * X_GT;
    draw_tag(image, camera, X_CT_true, "tag36h11", options.tag_id, options.tag_size_m);
    if (render.noise_sigma > 0) {
      cv::Mat noise(image.size(), CV_16SC3);
      cv::RNG cvrng(render.seed * 7919u + samples.size());
      cvrng.fill(noise, cv::RNG::NORMAL, 0, render.noise_sigma);
      cv::Mat tmp;
      image.convertTo(tmp, CV_16SC3);
      tmp += noise;
      tmp.convertTo(image, CV_8UC3);
    }
    auto q_after = arm.q();
    if (!q_after) return fail(Code::kSolveFailed, "arm: " + q_after.error().message);
    if ((*q_after - *q_meas).cwiseAbs().maxCoeff() >= 1e-3) {
      log << "hand-eye: pose skipped: the arm moved while the camera looked ("
          << (*q_after - *q_meas).cwiseAbs().maxCoeff() * 180 / M_PI << " deg)\n";
      continue;
    }
    auto seen = measure_tag(image, camera, options.tag_id, options.tag_size_m);
    if (std::getenv("CHESSARM_DEBUG_HANDEYE")) {
      cv::imwrite("/tmp/handeye_" + std::to_string(tries) + ".png", image);
    }
    if (!seen) continue;
    // What the detector measured against the truth: the true corners projected into the ideal
    // (undistorted) image, the image the detector's corners are undistorted into.
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d p_C = X_CT_true * c_T[static_cast<std::size_t>(k)];
      const Eigen::Vector3d uvw = K * p_C;
      const Eigen::Vector2d d = seen->corners_px[static_cast<std::size_t>(k)] - uvw.head<2>() / uvw.z();
      offset_sum += d;
      sq_sum += d.squaredNorm();
      corner_max = std::max(corner_max, d.norm());
      ++corner_count;
    }
    // The tag sits on the tool; FK of the measured joints gives the flange.
    const Eigen::Isometry3d X_RE = arm::fk(model, 0.5 * (*q_meas + *q_after));
    samples.push_back({X_RE, seen->X_CT});
    corners.push_back({X_RE, seen->corners_px});
  }
  log << "hand-eye: measured the tag in " << samples.size() << " poses (" << tries
      << " candidates)\n";
  auto sol = solve_hand_eye(samples);
  if (!sol) return Unexpected(sol.error());
  HandEyeFlowResult out;
  out.samples = static_cast<int>(samples.size());
  if (corner_count > 0) {
    out.corners.mean_offset_px = offset_sum / corner_count;
    out.corners.rms_px = std::sqrt(sq_sum / corner_count);
    out.corners.max_px = corner_max;
  }
  log << "hand-eye: detected tag corners vs truth: mean offset (" << out.corners.mean_offset_px.x()
      << ", " << out.corners.mean_offset_px.y() << ") px, RMS " << out.corners.rms_px
      << " px, max " << out.corners.max_px << " px\n";
  // Refine from every closed-form solution; keep the lowest reprojection error (they normally
  // all converge to the same minimum; a poor start may not).
  std::optional<HandEyeRefinement> best;
  std::string best_from;
  if (options.refine) {
    for (const HandEyeSolution& s : *sol) {
      auto r = refine_hand_eye(corners, K, options.tag_size_m, s.X_RC, s.X_ET);
      if (r && (!best || r->rms_px < best->rms_px)) {
        best = *r;
        best_from = s.method;
      }
    }
  }
  for (const HandEyeSolution& s : *sol) {
    out.solutions.push_back(s);
    out.reprojection_rms_px.push_back(
        hand_eye_reprojection_rms_px(corners, K, options.tag_size_m, s.X_RC, s.X_ET));
  }
  if (best) {
    HandEyeSolution s;
    s.method = "reprojection-lm";
    s.X_RC = best->X_RC;
    s.X_ET = best->X_ET;
    const auto [rt, rr] = hand_eye_pose_residuals(samples, s.X_RC, s.X_ET);
    s.residual_translation_m = rt;
    s.residual_rotation_rad = rr;
    out.solutions.insert(out.solutions.begin(), s);
    out.reprojection_rms_px.insert(out.reprojection_rms_px.begin(), best->rms_px);
    int used = 0;
    for (bool u : best->used) used += u ? 1 : 0;
    log << "hand-eye: reprojection refinement from " << best_from << ": " << best->initial_rms_px
        << " -> " << best->rms_px << " px RMS over " << used << " of " << corners.size()
        << " poses, " << best->iterations << " iterations, 1-sigma " << best->sigma_translation_m * 1e3
        << " mm / " << best->sigma_rotation_rad * 180 / M_PI << " deg\n";
    out.refinement = std::move(best);
  } else if (options.refine) {
    log << "hand-eye: the reprojection refinement failed from every start; keeping "
        << sol->front().method << "\n";
  }
  out.X_RC = out.solutions.front().X_RC;
  for (std::size_t i = 0; i < out.solutions.size(); ++i) {
    const HandEyeSolution& s = out.solutions[i];
    const auto [dt, dr] = pose_difference(s.X_RC, X_RC_true);
    log << "  " << s.method << ": residual " << s.residual_translation_m * 1e3 << " mm / "
        << s.residual_rotation_rad * 180 / M_PI << " deg, reprojection "
        << out.reprojection_rms_px[i] << " px; vs truth " << dt * 1e3 << " mm / "
        << dr * 180 / M_PI << " deg\n";
  }
  if (!options.out_path.empty()) {
    const HandEyeSolution& s = out.solutions.front();
    HandEyeFile f;
    f.X_RC = out.X_RC;
    f.method = s.method;
    f.residual_translation_m = s.residual_translation_m;
    f.residual_rotation_rad = s.residual_rotation_rad;
    f.samples = out.samples;
    const auto [dt, dr] = pose_difference(out.X_RC, X_RC_true);
    f.truth_translation_error_m = dt;
    f.truth_rotation_error_rad = dr;
    if (auto st = save_hand_eye(options.out_path, f); !st) return Unexpected(st.error());
    log << "hand-eye: saved " << options.out_path << " (" << f.method << ")\n";
  }
  return out;
}

}  // namespace chessarm::app
