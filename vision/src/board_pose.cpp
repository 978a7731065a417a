#include "chessarm/vision/board_pose.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

namespace chessarm::vision {
namespace {

std::string fmt(double v, int digits = 2) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

Eigen::Isometry3d to_isometry(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Eigen::Matrix3d R_e;
  cv::cv2eigen(R, R_e);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R_e;
  X.translation() = Eigen::Vector3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
  return X;
}

void to_rvec_tvec(const Eigen::Isometry3d& X, cv::Mat& rvec, cv::Mat& tvec) {
  cv::Mat R;
  Eigen::Matrix3d R_e = X.linear();
  cv::eigen2cv(R_e, R);
  cv::Rodrigues(R, rvec);
  tvec = (cv::Mat_<double>(3, 1) << X.translation().x(), X.translation().y(),
          X.translation().z());
}

struct Fit {
  Eigen::Isometry3d X_CB;
  std::vector<double> errors;  // per point [px]
  bool ok = false;
};

// PnP on undistorted pixels with K only: IPPE (Collins & Bartoli 2014, "Infinitesimal Plane-based
// Pose Estimation", IJCV) for the planar initial guess, then Levenberg-Marquardt refinement of
// the reprojection error (cv::solvePnPRefineLM).
Fit fit_planar(const std::vector<cv::Point3d>& obj, const std::vector<cv::Point2d>& img,
               const cv::Mat& K) {
  Fit fit;
  cv::Mat rvec, tvec;
  bool ok = false;
  try {
    ok = cv::solvePnP(obj, img, K, cv::noArray(), rvec, tvec, false, cv::SOLVEPNP_IPPE);
    if (ok) cv::solvePnPRefineLM(obj, img, K, cv::noArray(), rvec, tvec);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) return fit;
  fit.X_CB = to_isometry(rvec, tvec);
  std::vector<cv::Point2d> proj;
  cv::projectPoints(obj, rvec, tvec, K, cv::noArray(), proj);
  fit.errors.resize(obj.size());
  for (size_t i = 0; i < obj.size(); ++i) fit.errors[i] = cv::norm(proj[i] - img[i]);
  // Board must be in front of the camera.
  fit.ok = fit.X_CB.translation().z() > 0;
  return fit;
}

double rms(const std::vector<double>& e) {
  double s = 0;
  for (double v : e) s += v * v;
  return e.empty() ? 0 : std::sqrt(s / static_cast<double>(e.size()));
}

}  // namespace

std::set<int> layout_ids(const board::BoardGeometry& geometry) {
  std::set<int> out;
  for (const auto& t : geometry.tags) out.insert(t.id);
  return out;
}

std::array<cv::Point3d, 4> playing_area_corners_B(const board::BoardGeometry& geometry) {
  const double b = geometry.border_width_m, e = b + 8 * geometry.square_size_m;
  return {cv::Point3d(b, b, 0), cv::Point3d(e, b, 0), cv::Point3d(e, e, 0), cv::Point3d(b, e, 0)};
}

void PoseOptions::validate() const {
  if (min_tags < 1) {
    throw std::invalid_argument("pose.min_tags = " + std::to_string(min_tags) + ": must be >= 1");
  }
  if (!(max_rms_error_px > 0)) {
    throw std::invalid_argument("pose.max_rms_error_px = " + fmt(max_rms_error_px) +
                                ": must be > 0");
  }
}

Expected<BoardPose, PoseError> pose_from_tags(const TagDetections& detections,
                                              const CameraModel& camera,
                                              const board::BoardGeometry& geometry,
                                              const PoseOptions& options) {
  options.validate();
  std::map<int, const board::TagPlacement*> by_id;
  for (const auto& t : geometry.tags) by_id[t.id] = &t;
  const cv::Mat K(camera.K());

  BoardPose pose;
  pose.rejected = detections.rejected;
  std::vector<const TagDetection*> use;
  for (const auto& d : detections.accepted) {
    if (by_id.count(d.id) != 0) {
      use.push_back(&d);
    } else {
      pose.rejected.push_back({d.id, "id " + std::to_string(d.id) + " is not in the board layout"});
    }
  }
  std::string seen;
  for (const auto* d : use) seen += (seen.empty() ? "" : ",") + std::to_string(d->id);
  if (static_cast<int>(use.size()) < options.min_tags) {
    return fail(PoseErrorCode::kTooFewTags,
                "board pose: " + std::to_string(use.size()) + " board tag(s) accepted (" +
                    (seen.empty() ? std::string("none") : "ids " + seen) + "), need at least " +
                    std::to_string(options.min_tags) + " (" +
                    std::to_string(detections.rejected.size()) + " rejected)");
  }

  while (true) {
    std::vector<cv::Point3d> obj;
    std::vector<cv::Point2d> img;
    for (const auto* d : use) {
      const auto c3 = board::BoardGeometry::tag_corners_B(*by_id[d->id]);
      for (int k = 0; k < 4; ++k) {
        obj.emplace_back(c3[k].x, c3[k].y, c3[k].z);
        img.push_back(d->corners_undistorted_px[k]);
      }
    }
    Fit fit = fit_planar(obj, img, K);
    if (!fit.ok) {
      return fail(PoseErrorCode::kSolveFailed,
                  "board pose: PnP failed for tags " + seen + " (board behind the camera?)");
    }
    const double e = rms(fit.errors);
    if (e <= options.max_rms_error_px) {
      pose.X_CB = fit.X_CB;
      pose.rms_error_px = e;
      pose.max_error_px = *std::max_element(fit.errors.begin(), fit.errors.end());
      for (const auto* d : use) pose.tags_used.push_back(d->id);
      return pose;
    }
    if (static_cast<int>(use.size()) <= options.min_tags) {
      return fail(PoseErrorCode::kHighError,
                  "board pose: reprojection error " + fmt(e) + " px > " +
                      fmt(options.max_rms_error_px) + " px with tags " + seen +
                      " (a tag moved, or the layout does not match the board?)");
    }
    // Drop the tag with the largest mean corner residual and fit again.
    size_t worst = 0;
    double worst_e = -1;
    for (size_t i = 0; i < use.size(); ++i) {
      double m = 0;
      for (int k = 0; k < 4; ++k) m += fit.errors[4 * i + k];
      if (m > worst_e) worst_e = m, worst = i;
    }
    pose.rejected.push_back({use[worst]->id, "id " + std::to_string(use[worst]->id) +
                                                 ": mean residual " + fmt(worst_e / 4) +
                                                 " px, inconsistent with the other tags"});
    use.erase(use.begin() + static_cast<long>(worst));
  }
}

Expected<BoardPose, PoseError> locate_board(const cv::Mat& image, const CameraModel& camera,
                                            const board::BoardGeometry& geometry,
                                            const TagDetector& detector,
                                            const PoseOptions& options) {
  auto det = detector.detect(image, layout_ids(geometry), cv::Mat(camera.K()),
                             camera.dist_coeffs());
  if (!det) return fail(PoseErrorCode::kBadImage, det.error().message);
  return pose_from_tags(*det, camera, geometry, options);
}

Expected<BoardPose, PoseError> pose_from_corners(const std::array<cv::Point2d, 4>& corners_px,
                                                 const std::array<cv::Point3d, 4>& corners_B,
                                                 const CameraModel& camera) {
  for (int i = 0; i < 4; ++i) {
    for (int j = i + 1; j < 4; ++j) {
      if (cv::norm(corners_px[i] - corners_px[j]) < 10) {
        return fail(PoseErrorCode::kBadCorners,
                    "manual corners: corners " + std::to_string(i + 1) + " and " +
                        std::to_string(j + 1) + " are less than 10 px apart");
      }
    }
  }
  // Convex quadrilateral with consistent winding (cross products of consecutive edges agree).
  int sign = 0;
  for (int i = 0; i < 4; ++i) {
    const cv::Point2d a = corners_px[(i + 1) % 4] - corners_px[i];
    const cv::Point2d b = corners_px[(i + 2) % 4] - corners_px[(i + 1) % 4];
    const double cr = a.x * b.y - a.y * b.x;
    const int s = cr > 0 ? 1 : -1;
    if (std::abs(cr) < 1e-6 * cv::norm(a) * cv::norm(b) + 1e-9) {
      return fail(PoseErrorCode::kBadCorners,
                  "manual corners: corners around corner " + std::to_string((i + 1) % 4 + 1) +
                      " are collinear");
    }
    if (sign == 0) sign = s;
    if (s != sign) {
      return fail(PoseErrorCode::kBadCorners,
                  "manual corners: not a convex quadrilateral in the order a1, h1, h8, a8");
    }
  }
  const cv::Mat K(camera.K()), dist = camera.dist_coeffs();
  std::vector<cv::Point2d> raw(corners_px.begin(), corners_px.end()), und = raw;
  if (!dist.empty()) cv::undistortPoints(raw, und, K, dist, cv::noArray(), K);
  std::vector<cv::Point3d> obj(corners_B.begin(), corners_B.end());
  Fit fit = fit_planar(obj, und, K);
  if (!fit.ok) {
    return fail(PoseErrorCode::kSolveFailed,
                "manual corners: no pose puts the board in front of the camera (wrong order?)");
  }
  BoardPose pose;
  pose.X_CB = fit.X_CB;
  pose.manual = true;
  pose.rms_error_px = rms(fit.errors);
  pose.max_error_px = *std::max_element(fit.errors.begin(), fit.errors.end());
  return pose;
}

std::vector<cv::Point2d> project_B(const std::vector<cv::Point3d>& p_B,
                                   const Eigen::Isometry3d& X_CB, const CameraModel& camera) {
  std::vector<cv::Point2d> out;
  if (p_B.empty()) return out;
  cv::Mat rvec, tvec;
  to_rvec_tvec(X_CB, rvec, tvec);
  cv::projectPoints(p_B, rvec, tvec, cv::Mat(camera.K()), camera.dist_coeffs(), out);
  return out;
}

cv::Mat rectify_plane(const cv::Mat& image, const CameraModel& camera,
                      const Eigen::Isometry3d& X_CB, double x0_m, double y0_m, double x1_m,
                      double y1_m, double z_m, double px_per_m) {
  const int w = std::max(1, static_cast<int>(std::lround((x1_m - x0_m) * px_per_m)));
  const int h = std::max(1, static_cast<int>(std::lround((y1_m - y0_m) * px_per_m)));
  // Per-pixel map through the full camera model (distortion included), computed on a coarse
  // grid and interpolated: the plane-to-image map is smooth.
  const int step = 8;
  const int gw = w / step + 2, gh = h / step + 2;
  std::vector<cv::Point3d> pts;
  pts.reserve(static_cast<size_t>(gw) * static_cast<size_t>(gh));
  for (int gy = 0; gy < gh; ++gy) {
    for (int gx = 0; gx < gw; ++gx) {
      const double u = gx * step + 0.5, v = gy * step + 0.5;
      pts.emplace_back(x0_m + u / px_per_m, y1_m - v / px_per_m, z_m);
    }
  }
  const auto proj = project_B(pts, X_CB, camera);
  cv::Mat gx_map(gh, gw, CV_32FC2);
  size_t node = 0;  // row-major, the order pts was filled in
  for (int gy = 0; gy < gh; ++gy) {
    for (int gx = 0; gx < gw; ++gx) {
      const auto& p = proj[node++];
      gx_map.at<cv::Vec2f>(gy, gx) = {static_cast<float>(p.x), static_cast<float>(p.y)};
    }
  }
  cv::Mat map;
  cv::resize(gx_map, map, cv::Size(gw * step, gh * step), 0, 0, cv::INTER_LINEAR);
  // resize aligns pixel centres: grid node i sits at output (i + 0.5) * step - 0.5 ~ i*step+0.5
  // after the shift below; accept the sub-pixel offset of the coarse grid.
  map = map(cv::Rect(0, 0, w, h)).clone();
  cv::Mat out;
  cv::remap(image, out, map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  return out;
}

void draw_pose_overlay(cv::Mat& image, const CameraModel& camera, const BoardPose& pose,
                       const TagDetections& detections, const std::vector<cv::Point3d>& grid_B,
                       int grid_n, double axis_length_m) {
  const std::set<int> used(pose.tags_used.begin(), pose.tags_used.end());
  for (const auto& d : detections.accepted) {
    const cv::Scalar colour = used.count(d.id) ? cv::Scalar(0, 220, 0) : cv::Scalar(0, 0, 255);
    for (int k = 0; k < 4; ++k) {
      cv::line(image, d.corners_px[k], d.corners_px[(k + 1) % 4], colour, 2, cv::LINE_AA);
    }
    cv::putText(image, std::to_string(d.id), d.center_px, cv::FONT_HERSHEY_SIMPLEX, 0.5, colour,
                1, cv::LINE_AA);
  }
  // grid_B holds (grid_n+1)^2 lattice points, row-major; draw its rows and columns.
  const auto g = project_B(grid_B, pose.X_CB, camera);
  const int n1 = grid_n + 1;
  if (grid_n >= 0 && static_cast<int>(g.size()) == n1 * n1) {
    const auto n = static_cast<size_t>(grid_n);
    for (size_t i = 0; i <= n; ++i) {
      cv::line(image, g[i * (n + 1)], g[i * (n + 1) + n], {255, 200, 0}, 1, cv::LINE_AA);
      cv::line(image, g[i], g[n * (n + 1) + i], {255, 200, 0}, 1, cv::LINE_AA);
    }
  }
  const auto ax = project_B({{0, 0, 0}, {axis_length_m, 0, 0}, {0, axis_length_m, 0},
                             {0, 0, axis_length_m}},
                            pose.X_CB, camera);
  cv::arrowedLine(image, ax[0], ax[1], {0, 0, 255}, 2, cv::LINE_AA);
  cv::arrowedLine(image, ax[0], ax[2], {0, 255, 0}, 2, cv::LINE_AA);
  cv::arrowedLine(image, ax[0], ax[3], {255, 0, 0}, 2, cv::LINE_AA);
}

}  // namespace chessarm::vision
