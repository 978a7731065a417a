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
#include "chessarm/common/assert.hpp"
#include "chessarm/vision/board_pose.hpp"
#include "chessarm/vision/tags.hpp"

namespace chessarm::app {
namespace {

using Code = HandEyeErrorCode;

}  // namespace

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

Eigen::Isometry3d tag_mount_X_GT(TagMount mount, double plate_size_m) {
  Eigen::Isometry3d X_GT = Eigen::Isometry3d::Identity();
  switch (mount) {
    case TagMount::kPaddle:
      // Columns x_T, y_T, z_T in G: x_G, z_G, -y_G.
      X_GT.linear() << 1, 0, 0, 0, 0, -1, 0, 1, 0;
      X_GT.translation() = Eigen::Vector3d(0, 0, 0.5 * plate_size_m - 0.01);
      break;
    case TagMount::kFlat:
      X_GT.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
      X_GT.translation() = Eigen::Vector3d(0, 0, 0.01);
      break;
  }
  return X_GT;
}

HandEyeFlowOptions hand_eye_options(const AppConfig& config) {
  const HandEyeSettings& h = config.hand_eye;
  HandEyeFlowOptions o;
  o.X_GT = tag_mount_X_GT(h.tag_mount == "flat" ? TagMount::kFlat : TagMount::kPaddle,
                          o.plate_size_m);
  if (h.tag_mount_xyz_m.size() == 3) {
    o.X_GT.translation() =
        Eigen::Vector3d(h.tag_mount_xyz_m[0], h.tag_mount_xyz_m[1], h.tag_mount_xyz_m[2]);
  }
  if (h.tag_mount_rpy_deg.size() == 3) {
    constexpr double kDeg = M_PI / 180.0;
    o.X_GT.linear() =
        (Eigen::AngleAxisd(h.tag_mount_rpy_deg[2] * kDeg, Eigen::Vector3d::UnitZ()) *
         Eigen::AngleAxisd(h.tag_mount_rpy_deg[1] * kDeg, Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(h.tag_mount_rpy_deg[0] * kDeg, Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
  }
  return o;
}

planner::HeldTool tag_plate_tool(const HandEyeFlowOptions& options) {
  const double side = options.plate_size_m + 0.01;
  return planner::HeldTool::box("tag plate",
                                Eigen::Vector3d(side, side, options.plate_thickness_m + 0.004),
                                options.X_GT);
}

Eigen::Vector3d hand_eye_pose_centre(const planner::PlannerConfig& config) {
  const double L = config.board.outer_size_m();
  const Eigen::Vector3d c = config.X_RB * Eigen::Vector3d(L / 2, L / 2, 0);
  Eigen::Vector3d out(c.x(), c.y(), 0);
  out = out.norm() > 1e-6 ? out.normalized() : Eigen::Vector3d::UnitX();
  return c + 0.05 * out + Eigen::Vector3d(0, 0, 0.25);
}

Eigen::Matrix3d tag_facing(const Eigen::Vector3d& p_RT, const Eigen::Vector3d& p_RC,
                           const Eigen::Isometry3d& X_GT) {
  const Eigen::Vector3d z = (p_RC - p_RT).normalized();
  // The reference in T: the tool axis in the tag plane, or x_G when the tool looks along the
  // tag's normal (less than 30 deg off it).
  const Eigen::Matrix3d R_TG = X_GT.linear().transpose();
  Eigen::Vector3d v_T = R_TG.col(2);
  if (v_T.head<2>().norm() < 0.5) v_T = R_TG.col(0);
  const double phi = std::atan2(v_T.y(), v_T.x());
  // Where it must point: away from the base's z axis turned 45 deg, in the tag plane.
  Eigen::Vector3d out(p_RT.x(), p_RT.y(), 0);
  out = out.norm() > 1e-6 ? out.normalized() : Eigen::Vector3d::UnitX();
  out = Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitZ()) * out;
  Eigen::Vector3d d = out - out.dot(z) * z;
  if (d.norm() < 1e-6) d = z.unitOrthogonal();
  d.normalize();
  Eigen::Matrix3d B;
  B.col(0) = d;
  B.col(1) = z.cross(d);
  B.col(2) = z;
  // B takes x to d; the reference direction (cos phi, sin phi, 0) must go there.
  return B * Eigen::AngleAxisd(-phi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

Expected<RoughCamera, HandEyeError> rough_camera_from_board(
    FrameSource& frames, const vision::CameraModel& camera, const board::BoardGeometry& board,
    const Eigen::Isometry3d& X_RB_nominal, int max_frames) {
  static thread_local vision::TagDetector detector;
  std::string why = "no frame";
  for (int i = 0; i < max_frames; ++i) {
    auto image = frames.grab();
    if (!image) return fail(Code::kNoBoard, "camera: " + image.error().message);
    auto pose = vision::locate_board(*image, camera, board, detector);
    if (!pose) {
      why = pose.error().message;
      continue;
    }
    RoughCamera r;
    r.X_RC = X_RB_nominal * pose->X_CB.inverse();
    r.source = "board";
    r.board_tags = static_cast<int>(pose->tags_used.size());
    return r;
  }
  return fail(Code::kNoBoard, "the board was not found in " + std::to_string(max_frames) +
                                  " frames for the rough camera pose (" + why +
                                  "); give it with --rough-camera");
}

HandEyeConditioning hand_eye_conditioning(const std::vector<HandEyeSample>& samples) {
  HandEyeConditioning c;
  if (samples.empty()) return c;
  const std::size_t n = samples.size();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const Eigen::AngleAxisd d(samples[i].X_RE.linear().transpose() * samples[j].X_RE.linear());
      c.max_pairwise_rotation_rad = std::max(c.max_pairwise_rotation_rad, std::abs(d.angle()));
    }
  }
  // Mean rotation: the rotation vectors about the first pose, averaged (the spread is tens of
  // degrees, well inside the logarithm's range), one re-centring step.
  const Eigen::Matrix3d R0 = samples[0].X_RE.linear();
  Eigen::MatrixXd W(3, static_cast<Eigen::Index>(n));
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_mean = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::AngleAxisd d(R0.transpose() * samples[i].X_RE.linear());
    W.col(static_cast<Eigen::Index>(i)) = d.angle() * d.axis();
    mean += d.angle() * d.axis();
    p_mean += samples[i].X_RE.translation();
  }
  mean /= static_cast<double>(n);
  p_mean /= static_cast<double>(n);
  const Eigen::Matrix3d R_mean =
      R0 * Eigen::AngleAxisd(mean.norm(), mean.norm() > 0 ? mean.normalized()
                                                         : Eigen::Vector3d::UnitX().eval())
               .toRotationMatrix();
  double sq = 0, psq = 0;
  for (const HandEyeSample& s : samples) {
    const double a = Eigen::AngleAxisd(R_mean.transpose() * s.X_RE.linear()).angle();
    sq += a * a;
    psq += (s.X_RE.translation() - p_mean).squaredNorm();
  }
  c.rms_rotation_from_mean_rad = std::sqrt(sq / static_cast<double>(n));
  c.position_spread_m = std::sqrt(psq / static_cast<double>(n));
  c.rotation_axis_rms =
      Eigen::JacobiSVD<Eigen::MatrixXd>(W).singularValues().head<3>() / std::sqrt(static_cast<double>(n));
  return c;
}

HandEyeDrawing draw_arm_and_tag(cv::Mat& image, ArmPainter& painter,
                                const vision::CameraModel& camera, const Eigen::Isometry3d& X_RC,
                                const arm::RobotModel& model, const Eigen::VectorXd& q,
                                const HandEyeFlowOptions& options, bool draw_tag_plate) {
  const Eigen::Isometry3d X_CR = X_RC.inverse();
  const cv::Mat depth = painter.paint(image, camera, X_CR, q, options.plate_thickness_m);
  HandEyeDrawing out;
  const Eigen::Isometry3d X_CT = X_CR * arm::fk_tool(model, q) * options.X_GT;
  if (draw_tag_plate && X_CT.translation().z() > 0) {
    out.visibility =
        draw_tag(image, camera, X_CT, "tag36h11", options.tag_id, options.tag_size_m, depth);
    out.X_CT = X_CT;
  }
  return out;
}

HandEyeSimCamera::HandEyeSimCamera(const sim::World& world, ArmLink& arm,
                                   const arm::RobotModel& model, vision::CameraModel camera,
                                   const Eigen::Isometry3d& X_RC_true,
                                   const Eigen::Isometry3d& X_RB_true,
                                   vision::RenderOptions render, HandEyeFlowOptions options,
                                   const planner::GripperGeometry& gripper)
    : world_(world),
      arm_(arm),
      model_(model),
      camera_(std::move(camera)),
      X_RC_true_(X_RC_true),
      X_CB_true_(X_RC_true.inverse() * X_RB_true),
      render_(std::move(render)),
      options_(std::move(options)),
      painter_(model, gripper) {
  CHESSARM_ASSERT(arm.emulator() != nullptr);
}

Expected<cv::Mat, FrameError> HandEyeSimCamera::grab() {
  vision::RenderOptions ro = render_;
  ro.noise_sigma = 0;
  ro.seed = render_.seed + frame_;
  cv::Mat image = renderer_.render(world_.scene(), camera_, X_CB_true_, ro);
  const bool hidden =
      hide_fraction_ > 0 && std::uniform_real_distribution<double>(0, 1)(hide_rng_) < hide_fraction_;
  // The arm and the tag where the arm really is: the emulator's true joints, not the encoders.
  const HandEyeDrawing drawn = draw_arm_and_tag(image, painter_, camera_, X_RC_true_, model_,
                                                arm_.emulator()->joint_positions(), options_,
                                                !hidden);
  last_X_CT_ = drawn.X_CT;
  last_visibility_ = drawn.visibility;
  if (render_.noise_sigma > 0) {
    cv::Mat noise(image.size(), CV_16SC3);
    cv::RNG cvrng(render_.seed * 7919u + frame_);
    cvrng.fill(noise, cv::RNG::NORMAL, 0, render_.noise_sigma);
    cv::Mat tmp;
    image.convertTo(tmp, CV_16SC3);
    tmp += noise;
    tmp.convertTo(image, CV_8UC3);
  }
  ++frame_;
  return image;
}

Expected<HandEyeFlowResult, HandEyeError> run_hand_eye_flow(
    ArmLink& arm, FrameSource& frames, const planner::PlannerConfig& config,
    const vision::CameraModel& camera, const RoughCamera& rough, const board::Position& position,
    const HandEyeFlowOptions& options, std::ostream& log, const HandEyeTruth* truth) {
  const arm::RobotModel& model = config.model;
  const bool debug = std::getenv("CHESSARM_DEBUG_HANDEYE") != nullptr;
  const Eigen::Isometry3d& X_GT = options.X_GT;
  const planner::HeldTool plate = tag_plate_tool(options);
  // Why candidates were dropped (reported when too few poses were measured).
  int not_facing = 0, out_of_view = 0, no_ik = 0, no_motion = 0;
  std::string first_motion_error;
  // Nominal tag position: hand_eye_pose_centre (from the nominal board pose), facing the rough
  // camera position, in-plane rotation from tag_facing's fixed reference. The poses tolerate a rough camera pose off by centimetres and degrees:
  // the tag is turned 12-28 deg away from facing it while a pose is accepted up to 50 deg
  // off (a 3 cm / 3 deg error of the rough pose turns the direction to the camera by ~5 deg),
  // its corners must project 10 % inside the image (of the rough camera), and a pose where
  // the tag is not detected after the move is skipped and another one chosen.
  const Eigen::Vector3d p0 = hand_eye_pose_centre(config);
  const Eigen::Vector3d p_cam = rough.X_RC.translation();
  const Eigen::Isometry3d X_CR_rough = rough.X_RC.inverse();
  std::mt19937 rng(options.seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<HandEyeSample> samples;
  std::vector<HandEyeCorners> corners;
  Eigen::Matrix3d K;
  K << camera.fx, camera.skew, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1;
  const auto c_T = tag_corners_T(options.tag_size_m);
  const double margin_u = 0.1 * camera.width_px, margin_v = 0.1 * camera.height_px;
  Eigen::Vector2d offset_sum = Eigen::Vector2d::Zero();
  double sq_sum = 0, corner_max = 0;
  int corner_count = 0;
  int unseen = 0;
  auto q = arm.q();
  if (!q) return fail(Code::kSolveFailed, "arm: " + q.error().message);
  int tries = 0;
  while (static_cast<int>(samples.size()) < options.poses && tries < options.poses * 12) {
    ++tries;
    const Eigen::Vector3d p = p0 + Eigen::Vector3d(0.08 * u(rng), 0.08 * u(rng), 0.05 * u(rng));
    const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    const double angle = (12.0 + 16.0 * (0.5 + 0.5 * u(rng))) * M_PI / 180.0;
    Eigen::Isometry3d X_RT = Eigen::Isometry3d::Identity();
    X_RT.linear() = Eigen::AngleAxisd(angle, axis) * tag_facing(p, p_cam, X_GT);
    X_RT.translation() = p;
    // The tag must face the camera well enough to be measured accurately.
    const Eigen::Vector3d to_cam = (p_cam - p).normalized();
    if (X_RT.linear().col(2).dot(to_cam) < std::cos(50.0 * M_PI / 180.0)) {
      ++not_facing;
      continue;
    }
    // ... and lie well inside the image.
    bool in_view = true;
    for (const Eigen::Vector3d& c : c_T) {
      const auto uv = camera.project(X_CR_rough * X_RT * c);
      in_view = in_view && uv && uv->x() > margin_u && uv->x() < camera.width_px - margin_u &&
                uv->y() > margin_v && uv->y() < camera.height_px - margin_v;
    }
    if (!in_view) {
      ++out_of_view;
      if (debug) log << "  out of the rough camera's view\n";
      continue;
    }
    const Eigen::Isometry3d X_RG = X_RT * X_GT.inverse();
    auto goal = arm::ik_nearest(model, X_RG, *q);
    if (!goal) {
      ++no_ik;
      if (debug) log << "  ik: " << goal.error().message << "\n";
      continue;
    }
    // The planner's full check: collision-free in the world of `position`, time-parameterized
    // within the joint position, velocity and acceleration limits, re-checked for limits and
    // collisions along the sampled trajectory (planner/recovery.hpp); the driver checks the
    // limits once more before its first byte.
    auto traj = planner::plan_joint_motion(config, position, *q, *goal, plate);
    if (!traj) {
      if (traj.error().code == planner::PlanErrorCode::kStartInCollision) {
        // No motion can leave a pose in collision: stop before trying more candidates.
        return fail(Code::kSolveFailed, "the arm cannot move: " + traj.error().message);
      }
      ++no_motion;
      if (first_motion_error.empty()) first_motion_error = traj.error().message;
      if (debug) log << "  motion: " << traj.error().message << "\n";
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
    auto image = frames.grab();
    if (!image) return fail(Code::kSolveFailed, "camera: " + image.error().message);
    auto q_after = arm.q();
    if (!q_after) return fail(Code::kSolveFailed, "arm: " + q_after.error().message);
    if ((*q_after - *q_meas).cwiseAbs().maxCoeff() >= 1e-3) {
      log << "hand-eye: pose skipped: the arm moved while the camera looked ("
          << (*q_after - *q_meas).cwiseAbs().maxCoeff() * 180 / M_PI << " deg)\n";
      continue;
    }
    auto seen = measure_tag(*image, camera, options.tag_id, options.tag_size_m);
    if (debug) cv::imwrite("/tmp/handeye_" + std::to_string(tries) + ".png", *image);
    if (!seen) {
      ++unseen;
      log << "hand-eye: tag " << options.tag_id << " not detected at pose " << tries
          << "; choosing another (" << unseen << " unseen, " << samples.size() << " seen)\n";
      if (unseen >= options.max_unseen && unseen > static_cast<int>(samples.size())) {
        return fail(Code::kTagNotSeen,
                    "the camera did not detect the calibration tag (tag36h11 id " +
                        std::to_string(options.tag_id) + ") in " + std::to_string(unseen) +
                        " of " + std::to_string(unseen + static_cast<int>(samples.size())) +
                        " poses the arm reached: check that the tag plate is in the gripper as "
                        "hand_eye.tag_mount says (docs/play.md) and uncovered, and that the rough "
                        "camera pose (" +
                        rough.source + ") is within a few cm / degrees of the camera");
      }
      continue;
    }
    // What the detector measured against the truth (simulation): the true corners projected
    // into the ideal (undistorted) image, the image the detector's corners are undistorted into.
    const std::optional<Eigen::Isometry3d> X_CT_true =
        truth && truth->X_CT_last ? truth->X_CT_last() : std::nullopt;
    if (X_CT_true) {
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector3d p_C = *X_CT_true * c_T[static_cast<std::size_t>(k)];
        const Eigen::Vector3d uvw = K * p_C;
        const Eigen::Vector2d d =
            seen->corners_px[static_cast<std::size_t>(k)] - uvw.head<2>() / uvw.z();
        offset_sum += d;
        sq_sum += d.squaredNorm();
        corner_max = std::max(corner_max, d.norm());
        ++corner_count;
      }
    }
    // The tag sits on the tool; FK of the measured joints gives the flange.
    const Eigen::Isometry3d X_RE = arm::fk(model, 0.5 * (*q_meas + *q_after));
    samples.push_back({X_RE, seen->X_CT});
    corners.push_back({X_RE, seen->corners_px});
  }
  log << "hand-eye: measured the tag in " << samples.size() << " poses (" << tries
      << " candidates, " << unseen << " reached but not seen)\n";
  if (static_cast<int>(samples.size()) < options.min_poses) {
    return fail(Code::kTooFewSamples,
                "measured the calibration tag in only " + std::to_string(samples.size()) +
                    " poses of " + std::to_string(tries) + " candidates (" +
                    std::to_string(unseen) + " reached but not seen), need " +
                    std::to_string(options.min_poses) +
                    ": the poses around the rough camera pose (" + rough.source +
                    ") were out of reach, in collision or not seen (" +
                    std::to_string(not_facing) + " not facing the camera, " +
                    std::to_string(out_of_view) + " out of its view, " + std::to_string(no_ik) +
                    " without an IK solution, " + std::to_string(no_motion) +
                    " without a checked motion" +
                    (first_motion_error.empty() ? std::string()
                                                : ", first: " + first_motion_error) +
                    ")");
  }
  auto sol = solve_hand_eye(samples);
  if (!sol) return Unexpected(sol.error());
  HandEyeFlowResult out;
  out.samples = static_cast<int>(samples.size());
  out.candidates = tries;
  out.unseen = unseen;
  out.rough = rough;
  out.conditioning = hand_eye_conditioning(samples);
  if (corner_count > 0) {
    TagCornerStats cs;
    cs.mean_offset_px = offset_sum / corner_count;
    cs.rms_px = std::sqrt(sq_sum / corner_count);
    cs.max_px = corner_max;
    log << "hand-eye: detected tag corners vs truth: mean offset (" << cs.mean_offset_px.x()
        << ", " << cs.mean_offset_px.y() << ") px, RMS " << cs.rms_px << " px, max "
        << cs.max_px << " px\n";
    out.corners = cs;
  }
  const HandEyeConditioning& hc = out.conditioning;
  log << "hand-eye: conditioning: flange rotations up to " << hc.max_pairwise_rotation_rad * 180 / M_PI
      << " deg apart (RMS " << hc.rms_rotation_from_mean_rad * 180 / M_PI
      << " deg about their mean; RMS about the principal axes " << hc.rotation_axis_rms.x() * 180 / M_PI
      << ", " << hc.rotation_axis_rms.y() * 180 / M_PI << ", "
      << hc.rotation_axis_rms.z() * 180 / M_PI << " deg), positions " << hc.position_spread_m * 1e3 << " mm RMS\n";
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
    for (bool b : best->used) used += b ? 1 : 0;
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
  {
    const auto [dt, dr] = pose_difference(rough.X_RC, out.X_RC);
    log << "hand-eye: rough camera pose (" << rough.source << ") was " << dt * 1e3 << " mm / "
        << dr * 180 / M_PI << " deg from the solution\n";
  }
  for (std::size_t i = 0; i < out.solutions.size(); ++i) {
    const HandEyeSolution& s = out.solutions[i];
    const auto [ds, drs] = pose_difference(s.X_RC, out.X_RC);
    log << "  " << s.method << ": residual " << s.residual_translation_m * 1e3 << " mm / "
        << s.residual_rotation_rad * 180 / M_PI << " deg, reprojection "
        << out.reprojection_rms_px[i] << " px, " << ds * 1e3 << " mm / " << drs * 180 / M_PI
        << " deg from the saved";
    if (truth) {
      const auto [dt, dr] = pose_difference(s.X_RC, truth->X_RC);
      log << "; vs truth " << dt * 1e3 << " mm / " << dr * 180 / M_PI << " deg";
    }
    log << "\n";
  }
  if (!options.out_path.empty()) {
    const HandEyeSolution& s = out.solutions.front();
    HandEyeFile f;
    f.X_RC = out.X_RC;
    f.method = s.method;
    f.residual_translation_m = s.residual_translation_m;
    f.residual_rotation_rad = s.residual_rotation_rad;
    f.samples = out.samples;
    if (truth) {
      const auto [dt, dr] = pose_difference(out.X_RC, truth->X_RC);
      f.truth_translation_error_m = dt;
      f.truth_rotation_error_rad = dr;
    }
    if (auto st = save_hand_eye(options.out_path, f); !st) return Unexpected(st.error());
    log << "hand-eye: saved " << options.out_path << " (" << f.method << ")\n";
  }
  return out;
}

}  // namespace chessarm::app
