#include "calib/hand_eye.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/core/persistence.hpp>

#include "chessarm/vision/opencv_yaml.hpp"

namespace chessarm::app {
namespace {

using Code = HandEyeErrorCode;

cv::Mat rot(const Eigen::Isometry3d& X) {
  cv::Mat R;
  const Eigen::Matrix3d m = X.linear();
  cv::eigen2cv(m, R);
  return R;
}
cv::Mat trans(const Eigen::Isometry3d& X) {
  cv::Mat t;
  const Eigen::Vector3d v = X.translation();
  cv::eigen2cv(v, t);
  return t;
}
Eigen::Isometry3d iso(const cv::Mat& R, const cv::Mat& t) {
  Eigen::Matrix3d r;
  Eigen::Vector3d v;
  cv::cv2eigen(R, r);
  cv::cv2eigen(t, v);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  // Re-orthonormalise (the solvers return nearly orthonormal matrices).
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(r, Eigen::ComputeFullU | Eigen::ComputeFullV);
  X.linear() = svd.matrixU() * svd.matrixV().transpose();
  X.translation() = v;
  return X;
}

// X_ET estimated from each sample given X_RC; its mean and the RMS spread are the residual.
void fill_residuals(const std::vector<HandEyeSample>& samples, HandEyeSolution& s) {
  std::vector<Eigen::Isometry3d> X_ETs;
  Eigen::Vector3d t_sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_sum = Eigen::Matrix3d::Zero();
  for (const HandEyeSample& h : samples) {
    const Eigen::Isometry3d X = h.X_RE.inverse() * s.X_RC * h.X_CT;
    X_ETs.push_back(X);
    t_sum += X.translation();
    R_sum += X.linear();
  }
  const auto n = static_cast<double>(samples.size());
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(R_sum / n, Eigen::ComputeFullU | Eigen::ComputeFullV);
  s.X_ET.linear() = svd.matrixU() * svd.matrixV().transpose();
  s.X_ET.translation() = t_sum / n;
  double et = 0, er = 0;
  for (const HandEyeSample& h : samples) {
    const Eigen::Isometry3d predicted = h.X_RE * s.X_ET;
    const Eigen::Isometry3d measured = s.X_RC * h.X_CT;
    const auto [dt, dr] = pose_difference(predicted, measured);
    et += dt * dt;
    er += dr * dr;
  }
  s.residual_translation_m = std::sqrt(et / n);
  s.residual_rotation_rad = std::sqrt(er / n);
}

}  // namespace

std::pair<double, double> pose_difference(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  const double dt = (a.translation() - b.translation()).norm();
  const Eigen::AngleAxisd aa(Eigen::Matrix3d(a.linear().transpose() * b.linear()));
  return {dt, std::abs(aa.angle())};
}

Expected<std::vector<HandEyeSolution>, HandEyeError> solve_hand_eye(
    const std::vector<HandEyeSample>& samples) {
  if (samples.size() < 3) {
    return fail(Code::kTooFewSamples, "hand-eye calibration needs at least 3 poses, got " +
                                          std::to_string(samples.size()));
  }
  std::vector<cv::Mat> R_ER, t_ER, R_CT, t_CT, R_TC, t_TC;
  for (const HandEyeSample& s : samples) {
    const Eigen::Isometry3d X_ER = s.X_RE.inverse();
    const Eigen::Isometry3d X_TC = s.X_CT.inverse();
    R_ER.push_back(rot(X_ER));
    t_ER.push_back(trans(X_ER));
    R_CT.push_back(rot(s.X_CT));
    t_CT.push_back(trans(s.X_CT));
    R_TC.push_back(rot(X_TC));
    t_TC.push_back(trans(X_TC));
  }
  std::vector<HandEyeSolution> out;
  const std::pair<const char*, cv::HandEyeCalibrationMethod> he[] = {
      {"tsai", cv::CALIB_HAND_EYE_TSAI},         {"park", cv::CALIB_HAND_EYE_PARK},
      {"horaud", cv::CALIB_HAND_EYE_HORAUD},     {"andreff", cv::CALIB_HAND_EYE_ANDREFF},
      {"daniilidis", cv::CALIB_HAND_EYE_DANIILIDIS}};
  for (const auto& [name, method] : he) {
    try {
      cv::Mat R, t;
      cv::calibrateHandEye(R_ER, t_ER, R_CT, t_CT, R, t, method);
      if (R.empty() || !cv::checkRange(R) || !cv::checkRange(t)) continue;
      HandEyeSolution s;
      s.method = name;
      s.X_RC = iso(R, t);
      fill_residuals(samples, s);
      out.push_back(s);
    } catch (const cv::Exception&) {
      // A method that cannot handle these samples is simply not among the results.
    }
  }
  const std::pair<const char*, cv::RobotWorldHandEyeCalibrationMethod> rw[] = {
      {"shah", cv::CALIB_ROBOT_WORLD_HAND_EYE_SHAH}, {"li", cv::CALIB_ROBOT_WORLD_HAND_EYE_LI}};
  for (const auto& [name, method] : rw) {
    try {
      // OpenCV's camera = our tag (rides on the gripper), OpenCV's world = our camera.
      cv::Mat R_CR, t_CR, R_TE, t_TE;
      cv::calibrateRobotWorldHandEye(R_TC, t_TC, R_ER, t_ER, R_CR, t_CR, R_TE, t_TE, method);
      if (R_CR.empty() || !cv::checkRange(R_CR) || !cv::checkRange(t_CR)) continue;
      HandEyeSolution s;
      s.method = name;
      s.X_RC = iso(R_CR, t_CR).inverse();
      fill_residuals(samples, s);
      out.push_back(s);
    } catch (const cv::Exception&) {
    }
  }
  if (out.empty()) return fail(Code::kSolveFailed, "every hand-eye method failed on these poses");
  std::sort(out.begin(), out.end(), [](const HandEyeSolution& a, const HandEyeSolution& b) {
    return a.residual_translation_m < b.residual_translation_m;
  });
  return out;
}

Status<HandEyeError> save_hand_eye(const std::string& path, const HandEyeFile& file) {
  std::error_code ec;
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  try {
    cv::FileStorage fs(path, cv::FileStorage::WRITE);
    if (!fs.isOpened()) return fail(Code::kIo, "cannot write " + path);
    cv::Mat X;
    const Eigen::Matrix4d m = file.X_RC.matrix();
    cv::eigen2cv(m, X);
    fs << "X_RC" << X;
    fs << "method" << file.method;
    fs << "residual_translation_mm" << file.residual_translation_m * 1e3;
    fs << "residual_rotation_deg" << file.residual_rotation_rad * 180.0 / M_PI;
    fs << "samples" << file.samples;
    if (file.truth_translation_error_m) {
      fs << "truth_translation_error_mm" << *file.truth_translation_error_m * 1e3;
    }
    if (file.truth_rotation_error_rad) {
      fs << "truth_rotation_error_deg" << *file.truth_rotation_error_rad * 180.0 / M_PI;
    }
  } catch (const cv::Exception& e) {
    return fail(Code::kIo, "cannot write " + path + ": " + e.what());
  }
  return {};
}

Expected<HandEyeFile, HandEyeError> load_hand_eye(const std::string& path) {
  if (!std::filesystem::exists(path)) {
    return fail(Code::kIo, "no hand-eye calibration at " + path +
                               " (run `chessarm calibrate hand-eye`)");
  }
  auto doc = vision::OpenCvYaml::load(path);
  if (!doc) return fail(Code::kIo, path + ": " + doc.error());
  const auto bad = [&](const std::string& message) { return fail(Code::kIo, path + ": " + message); };
  auto X = doc->matrix("X_RC", 16);
  if (!X) return bad(X.error());
  if (X->rows != 4 || X->cols != 4) return bad("X_RC must be a 4x4 matrix");
  Eigen::Matrix4d m;
  cv::cv2eigen(*X, m);
  const Eigen::Matrix3d R = m.topLeftCorner<3, 3>();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0 ||
      std::abs(m(3, 3) - 1) > 1e-12 || m.row(3).head<3>().norm() > 1e-12) {
    return bad("X_RC is not a rigid transform");
  }
  HandEyeFile f;
  f.X_RC.matrix() = m;
  if (doc->has("method")) {
    auto method = doc->text("method");
    if (!method) return bad(method.error());
    f.method = *method;
  }
  double mm = 0, deg = 0;
  for (auto [key, target] : {std::pair{"residual_translation_mm", &mm},
                             std::pair{"residual_rotation_deg", &deg}}) {
    if (!doc->has(key)) continue;
    auto v = doc->real(key);
    if (!v) return bad(v.error());
    *target = *v;
  }
  f.residual_translation_m = mm * 1e-3;
  f.residual_rotation_rad = deg * M_PI / 180.0;
  if (doc->has("samples")) {
    auto n = doc->integer("samples");
    if (!n) return bad(n.error());
    f.samples = *n;
  }
  return f;
}

}  // namespace chessarm::app
