#include "calib/hand_eye_refine.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <string>

namespace chessarm::app {
namespace {

using Code = HandEyeErrorCode;
using Vec12 = Eigen::Matrix<double, 12, 1>;
using Mat12 = Eigen::Matrix<double, 12, 12>;

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

/// X Exp(xi), xi = (omega [rad], v [m]): rotation by the angle-axis omega after X's, translation
/// by v in X's axes. A valid local chart of SE(3) around X (first order equal to the exponential).
Eigen::Isometry3d perturbed(const Eigen::Isometry3d& X, const Eigen::Vector3d& omega,
                            const Eigen::Vector3d& v) {
  Eigen::Isometry3d Y = X;
  const double a = omega.norm();
  const Eigen::Matrix3d dR =
      a > 0 ? Eigen::AngleAxisd(a, omega / a).toRotationMatrix() : Eigen::Matrix3d::Identity();
  Y.linear() = X.linear() * dR;
  Y.translation() = X.translation() + X.linear() * v;
  return Y;
}

struct Linearisation {
  Mat12 A = Mat12::Zero();  // J^T J
  Vec12 g = Vec12::Zero();  // J^T r
  double cost = 0;          // r^T r
  bool valid = true;        // every corner in front of the camera
};

// Residuals r = predicted - measured of the poses with used[i], their Jacobian with respect to
// (omega_a, v_a, omega_b, v_b) at X_RC Exp(a), X_ET Exp(b) with a = b = 0, accumulated into the
// normal equations.
Linearisation linearise(const std::vector<HandEyeCorners>& poses, const std::vector<bool>& used,
                        const Eigen::Matrix3d& K, const std::array<Eigen::Vector3d, 4>& c_T,
                        const Eigen::Isometry3d& X_RC, const Eigen::Isometry3d& X_ET,
                        bool jacobian) {
  Linearisation L;
  const Eigen::Isometry3d X_CR = X_RC.inverse();
  const Eigen::Matrix3d& R_CR = X_CR.linear();
  const Eigen::Matrix2d K2 = K.topLeftCorner<2, 2>();
  for (std::size_t i = 0; i < poses.size(); ++i) {
    if (!used[i]) continue;
    const Eigen::Isometry3d& X_RE = poses[i].X_RE;
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d p_E = X_ET * c_T[k];
      const Eigen::Vector3d p_R = X_RE * p_E;
      const Eigen::Vector3d q = X_CR * p_R;
      if (q.z() <= 1e-6) {
        L.valid = false;
        return L;
      }
      const Eigen::Vector3d uvw = K * q;
      const Eigen::Vector2d r = uvw.head<2>() / uvw.z() - poses[i].corners_px[k];
      L.cost += r.squaredNorm();
      if (!jacobian) continue;
      // d(u,v)/dq: K applied to the normalised coordinates (x/z, y/z).
      Eigen::Matrix<double, 2, 3> dm;
      dm << 1 / q.z(), 0, -q.x() / (q.z() * q.z()), 0, 1 / q.z(), -q.y() / (q.z() * q.z());
      const Eigen::Matrix<double, 2, 3> duv = K2 * dm;
      Eigen::Matrix<double, 3, 12> dq;
      // X_RC Exp(a): q = Exp(a)^-1 X_RC^-1 p_R = q - omega_a x q - v_a to first order.
      dq.block<3, 3>(0, 0) = skew(q);
      dq.block<3, 3>(0, 3) = -Eigen::Matrix3d::Identity();
      // X_ET Exp(b): p_E = X_ET (c + omega_b x c + v_b).
      const Eigen::Matrix3d M = R_CR * X_RE.linear() * X_ET.linear();
      dq.block<3, 3>(0, 6) = -M * skew(c_T[k]);
      dq.block<3, 3>(0, 9) = M;
      const Eigen::Matrix<double, 2, 12> J = duv * dq;
      L.A.noalias() += J.transpose() * J;
      L.g.noalias() += J.transpose() * r;
    }
  }
  return L;
}

struct Fit {
  Eigen::Isometry3d X_RC, X_ET;
  Mat12 A;
  double cost = 0;
  int residuals = 0;
  int iterations = 0;
};

Expected<Fit, HandEyeError> levenberg_marquardt(const std::vector<HandEyeCorners>& poses,
                                                const std::vector<bool>& used,
                                                const Eigen::Matrix3d& K,
                                                const std::array<Eigen::Vector3d, 4>& c_T,
                                                Eigen::Isometry3d X_RC, Eigen::Isometry3d X_ET,
                                                int max_iterations) {
  Linearisation L = linearise(poses, used, K, c_T, X_RC, X_ET, true);
  if (!L.valid) return fail(Code::kSolveFailed, "hand-eye refinement: a tag corner of the initial guess lies behind the camera");
  // Marquardt's scaling: damping mu * diag(A), the units of rotation and translation differ.
  double mu = 1e-3;
  double nu = 2;
  int it = 0;
  for (; it < max_iterations; ++it) {
    Mat12 D = Mat12::Zero();
    D.diagonal() = L.A.diagonal().cwiseMax(1e-12);
    const Eigen::LDLT<Mat12> ldlt(L.A + mu * D);
    if (ldlt.info() != Eigen::Success) {
      return fail(Code::kSolveFailed, "hand-eye refinement: singular normal equations");
    }
    const Vec12 h = ldlt.solve(-L.g);
    if (!h.allFinite()) {
      return fail(Code::kSolveFailed, "hand-eye refinement: singular normal equations (are all "
                                      "rotations about one axis?)");
    }
    const Eigen::Isometry3d X_RC1 = perturbed(X_RC, h.segment<3>(0), h.segment<3>(3));
    const Eigen::Isometry3d X_ET1 = perturbed(X_ET, h.segment<3>(6), h.segment<3>(9));
    const Linearisation L1 = linearise(poses, used, K, c_T, X_RC1, X_ET1, false);
    // Gain ratio: actual over predicted decrease of 0.5 r^T r (Madsen et al., eq. 2.18).
    const double predicted = 0.5 * h.dot(mu * (D * h) - L.g);
    const double rho = L1.valid && predicted > 0 ? 0.5 * (L.cost - L1.cost) / predicted : -1;
    if (rho > 0) {
      X_RC = X_RC1;
      X_ET = X_ET1;
      const double before = L.cost;
      L = linearise(poses, used, K, c_T, X_RC, X_ET, true);
      mu *= std::max(1.0 / 3.0, 1.0 - std::pow(2 * rho - 1, 3));
      nu = 2;
      // Converged: the step no longer changes the cost (relative 1e-12) or the pose (1e-10).
      if (before - L.cost <= 1e-12 * before || h.norm() < 1e-10) {
        ++it;
        break;
      }
    } else {
      mu *= nu;
      nu *= 2;
      if (mu > 1e12) break;  // no descent direction left: at the minimum within precision
    }
  }
  Fit f{X_RC, X_ET, L.A, L.cost, 0, it};
  for (bool u : used) f.residuals += u ? 8 : 0;
  return f;
}

std::vector<double> pose_rms(const std::vector<HandEyeCorners>& poses, const Eigen::Matrix3d& K,
                             const std::array<Eigen::Vector3d, 4>& c_T,
                             const Eigen::Isometry3d& X_RC, const Eigen::Isometry3d& X_ET) {
  std::vector<double> out;
  const Eigen::Isometry3d X_CR = X_RC.inverse();
  for (const HandEyeCorners& p : poses) {
    double s = 0;
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d q = X_CR * (p.X_RE * (X_ET * c_T[k]));
      if (q.z() <= 1e-6) {
        s = 1e12;
        break;
      }
      const Eigen::Vector3d uvw = K * q;
      s += (uvw.head<2>() / uvw.z() - p.corners_px[k]).squaredNorm();
    }
    out.push_back(std::sqrt(s / 4));
  }
  return out;
}

}  // namespace

std::array<Eigen::Vector3d, 4> tag_corners_T(double tag_size_m) {
  const double h = tag_size_m / 2;
  return {Eigen::Vector3d(-h, -h, 0), Eigen::Vector3d(h, -h, 0), Eigen::Vector3d(h, h, 0),
          Eigen::Vector3d(-h, h, 0)};
}

Expected<Eigen::Isometry3d, HandEyeError> fit_board_pose(
    const std::vector<vision::TagDetections>& frames, const board::BoardGeometry& geometry,
    const Eigen::Matrix3d& K, const Eigen::Isometry3d& X_CB0, double* rms_px) {
  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> img;
  for (const vision::TagDetections& f : frames) {
    for (const vision::TagDetection& d : f.accepted) {
      const auto tag = std::find_if(geometry.tags.begin(), geometry.tags.end(),
                                    [&](const board::TagPlacement& t) { return t.id == d.id; });
      if (tag == geometry.tags.end()) continue;
      const auto c_B = board::BoardGeometry::tag_corners_B(*tag);
      for (std::size_t k = 0; k < 4; ++k) {
        obj.emplace_back(c_B[k].x, c_B[k].y, c_B[k].z);
        img.push_back(d.corners_undistorted_px[k]);
      }
    }
  }
  if (obj.size() < 8) {
    return fail(Code::kSolveFailed, "board pose: " + std::to_string(obj.size()) +
                                        " board-tag corners seen, need at least 8 (2 tags)");
  }
  cv::Mat Kcv, R, rvec, tvec;
  cv::eigen2cv(K, Kcv);
  const Eigen::Matrix3d R0 = X_CB0.linear();
  const Eigen::Vector3d t0 = X_CB0.translation();
  cv::eigen2cv(R0, R);
  cv::eigen2cv(t0, tvec);
  cv::Rodrigues(R, rvec);
  try {
    cv::solvePnPRefineLM(obj, img, Kcv, cv::Mat(), rvec, tvec,
                         cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-12));
  } catch (const cv::Exception& e) {
    return fail(Code::kSolveFailed, std::string("board pose: ") + e.what());
  }
  cv::Rodrigues(rvec, R);
  Eigen::Matrix3d r;
  Eigen::Vector3d t;
  cv::cv2eigen(R, r);
  cv::cv2eigen(tvec, t);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = r;
  X.translation() = t;
  if (rms_px) {
    double s = 0;
    for (std::size_t i = 0; i < obj.size(); ++i) {
      const Eigen::Vector3d uvw = K * (X * Eigen::Vector3d(obj[i].x, obj[i].y, obj[i].z));
      s += (uvw.head<2>() / uvw.z() - Eigen::Vector2d(img[i].x, img[i].y)).squaredNorm();
    }
    *rms_px = std::sqrt(s / static_cast<double>(obj.size()));
  }
  return X;
}

std::pair<double, double> hand_eye_pose_residuals(const std::vector<HandEyeSample>& samples,
                                                  const Eigen::Isometry3d& X_RC,
                                                  const Eigen::Isometry3d& X_ET) {
  if (samples.empty()) return {0.0, 0.0};
  double et = 0, er = 0;
  for (const HandEyeSample& h : samples) {
    const auto [dt, dr] = pose_difference(h.X_RE * X_ET, X_RC * h.X_CT);
    et += dt * dt;
    er += dr * dr;
  }
  const auto n = static_cast<double>(samples.size());
  return {std::sqrt(et / n), std::sqrt(er / n)};
}

double hand_eye_reprojection_rms_px(const std::vector<HandEyeCorners>& poses,
                                    const Eigen::Matrix3d& K, double tag_size_m,
                                    const Eigen::Isometry3d& X_RC, const Eigen::Isometry3d& X_ET) {
  if (poses.empty()) return 0;
  double s = 0;
  for (double r : pose_rms(poses, K, tag_corners_T(tag_size_m), X_RC, X_ET)) s += r * r;
  return std::sqrt(s / static_cast<double>(poses.size()));
}

Expected<HandEyeRefinement, HandEyeError> refine_hand_eye(
    const std::vector<HandEyeCorners>& poses, const Eigen::Matrix3d& K, double tag_size_m,
    const Eigen::Isometry3d& X_RC0, const Eigen::Isometry3d& X_ET0,
    const HandEyeRefineOptions& options) {
  if (poses.size() < 3) {
    return fail(Code::kTooFewSamples, "hand-eye refinement needs at least 3 poses, got " +
                                          std::to_string(poses.size()));
  }
  if (!(tag_size_m > 0)) {
    return fail(Code::kSolveFailed, "hand-eye refinement: tag size " + std::to_string(tag_size_m) +
                                        " m must be > 0");
  }
  const auto c_T = tag_corners_T(tag_size_m);
  HandEyeRefinement out;
  out.initial_rms_px = hand_eye_reprojection_rms_px(poses, K, tag_size_m, X_RC0, X_ET0);
  std::vector<bool> used(poses.size(), true);
  auto fit = levenberg_marquardt(poses, used, K, c_T, X_RC0, X_ET0, options.max_iterations);
  if (!fit) return Unexpected(fit.error());
  out.iterations = fit->iterations;
  // One round of outlier rejection, then a refit from the first result.
  std::vector<double> rms = pose_rms(poses, K, c_T, fit->X_RC, fit->X_ET);
  std::vector<double> sorted = rms;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2), sorted.end());
  const double limit = std::max(options.outlier_factor * sorted[sorted.size() / 2], options.outlier_floor_px);
  int kept = 0;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    used[i] = rms[i] <= limit;
    kept += used[i] ? 1 : 0;
  }
  if (kept < static_cast<int>(poses.size()) && kept >= 3) {
    auto refit = levenberg_marquardt(poses, used, K, c_T, fit->X_RC, fit->X_ET, options.max_iterations);
    if (!refit) return Unexpected(refit.error());
    out.iterations += refit->iterations;
    fit = std::move(refit);
    rms = pose_rms(poses, K, c_T, fit->X_RC, fit->X_ET);
  } else {
    used.assign(poses.size(), true);
  }
  out.X_RC = fit->X_RC;
  out.X_ET = fit->X_ET;
  out.pose_rms_px = rms;
  out.used = used;
  out.rms_px = std::sqrt(fit->cost / std::max(1, fit->residuals / 2));
  // Gauss-Newton covariance of (omega_a, v_a, ...): sigma^2 (J^T J)^-1.
  const int dof = fit->residuals - 12;
  if (dof > 0) {
    const double sigma2 = fit->cost / dof;
    const Eigen::LDLT<Mat12> ldlt(fit->A);
    if (ldlt.info() == Eigen::Success) {
      const Mat12 C = ldlt.solve(Mat12::Identity()) * sigma2;
      out.sigma_rotation_rad = std::sqrt(std::max(0.0, C.block<3, 3>(0, 0).trace()));
      out.sigma_translation_m = std::sqrt(std::max(0.0, C.block<3, 3>(3, 3).trace()));
    }
  }
  return out;
}

}  // namespace chessarm::app
