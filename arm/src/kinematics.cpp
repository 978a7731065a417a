// GCC 12 reports a false -Wmaybe-uninitialized inside Eigen 3.4's self-adjoint eigensolver
// (a compiler false positive in Eigen code); silenced for this file only.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include "chessarm/arm/kinematics.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "chessarm/common/assert.hpp"
#include "se3.hpp"

namespace chessarm::arm {

Eigen::Isometry3d exp_screw(const Vector6d& S, double theta) {
  return detail::exp6(S.head<3>(), S.tail<3>(), theta);
}

Vector6d log_se3(const Eigen::Isometry3d& X) {
  Eigen::Vector3d w, v;
  detail::log_se3(X, w, v);
  Vector6d out;
  out << w, v;
  return out;
}

Eigen::Matrix<double, 6, 6> adjoint(const Eigen::Isometry3d& X) {
  Eigen::Matrix<double, 6, 6> Ad = Eigen::Matrix<double, 6, 6>::Zero();
  Ad.topLeftCorner<3, 3>() = X.linear();
  Ad.bottomRightCorner<3, 3>() = X.linear();
  Ad.bottomLeftCorner<3, 3>() = detail::skew(X.translation()) * X.linear();
  return Ad;
}

namespace {

void check_q(const RobotModel& model, const Eigen::VectorXd& q) {
  CHESSARM_ASSERT_MSG(q.size() == model.dof(), "joint vector size != model.dof()");
}

}  // namespace

Eigen::Isometry3d fk(const RobotModel& model, const Eigen::VectorXd& q) {
  check_q(model, q);
  const auto& T = model.link_parent_offsets();
  const auto& A = model.screw_axes_link();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int i = 0; i < model.dof(); ++i)
    X = X * T[i] * detail::exp6(A.col(i).head<3>(), A.col(i).tail<3>(), q[i]);
  return X * model.flange_in_last_link();
}

Eigen::Isometry3d fk_tool(const RobotModel& model, const Eigen::VectorXd& q) {
  return fk(model, q) * model.X_EG();
}

Eigen::Isometry3d fk_space(const RobotModel& model, const Eigen::VectorXd& q) {
  check_q(model, q);
  const auto& S = model.screw_axes_space();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int i = 0; i < model.dof(); ++i) X = X * detail::exp6(S.col(i).head<3>(), S.col(i).tail<3>(), q[i]);
  return X * model.flange_home_pose();
}

Eigen::Isometry3d fk_body(const RobotModel& model, const Eigen::VectorXd& q) {
  check_q(model, q);
  const auto& B = model.screw_axes_body();
  Eigen::Isometry3d X = model.flange_home_pose();
  for (int i = 0; i < model.dof(); ++i) X = X * detail::exp6(B.col(i).head<3>(), B.col(i).tail<3>(), q[i]);
  return X;
}

Eigen::Isometry3d fk_dh(const DhTable& table, const Eigen::VectorXd& q) {
  CHESSARM_ASSERT_MSG(q.size() == static_cast<Eigen::Index>(table.rows.size()),
                      "joint vector size != number of DH rows");
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (size_t i = 0; i < table.rows.size(); ++i) {
    const DhRow& r = table.rows[i];
    const bool rev = r.type == JointType::kRevolute;
    const double theta = r.theta_rad + (rev ? q[static_cast<Eigen::Index>(i)] : 0.0);
    const double d = r.d_m + (rev ? 0.0 : q[static_cast<Eigen::Index>(i)]);
    const double ct = std::cos(theta), st = std::sin(theta);
    const double ca = std::cos(r.alpha_rad), sa = std::sin(r.alpha_rad);
    Eigen::Isometry3d A = Eigen::Isometry3d::Identity();
    if (table.convention == DhConvention::kStandard) {
      // Rz(theta) Tz(d) Tx(a) Rx(alpha)
      A.linear() << ct, -st * ca, st * sa, st, ct * ca, -ct * sa, 0, sa, ca;
      A.translation() << r.a_m * ct, r.a_m * st, d;
    } else {
      // Rx(alpha) Tx(a) Rz(theta) Tz(d)
      A.linear() << ct, -st, 0, st * ca, ct * ca, -sa, st * sa, ct * sa, ca;
      A.translation() << r.a_m, -sa * d, ca * d;
    }
    X = X * A;
  }
  return X * table.X_NE;
}

Eigen::Isometry3d fk_dh(const RobotModel& model, const Eigen::VectorXd& q) {
  CHESSARM_ASSERT_MSG(model.dh().has_value(), "fk_dh on a model without a DH table");
  return fk_dh(*model.dh(), q);
}

std::vector<Eigen::Isometry3d> link_poses(const RobotModel& model, const Eigen::VectorXd& q) {
  check_q(model, q);
  const auto& T = model.link_parent_offsets();
  const auto& A = model.screw_axes_link();
  std::vector<Eigen::Isometry3d> out;
  out.reserve(static_cast<size_t>(model.dof()));
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int i = 0; i < model.dof(); ++i) {
    X = X * T[i] * detail::exp6(A.col(i).head<3>(), A.col(i).tail<3>(), q[i]);
    out.push_back(X);
  }
  return out;
}

Matrix6Xd jacobian_space(const RobotModel& model, const Eigen::VectorXd& q) {
  check_q(model, q);
  const auto& T = model.link_parent_offsets();
  const auto& A = model.screw_axes_link();
  Matrix6Xd J(6, model.dof());
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int i = 0; i < model.dof(); ++i) {
    X = X * T[i] * detail::exp6(A.col(i).head<3>(), A.col(i).tail<3>(), q[i]);
    // S_i(q) = Ad(X_RL_i(q)) A_i (the axis moves with link i; exp([A_i]q_i) leaves it fixed).
    Eigen::Vector3d w, v;
    detail::adjoint_apply(X, A.col(i).head<3>(), A.col(i).tail<3>(), w, v);
    J.col(i) << w, v;
  }
  return J;
}

Matrix6Xd jacobian_body(const RobotModel& model, const Eigen::VectorXd& q) {
  const Matrix6Xd Js = jacobian_space(model, q);
  const Eigen::Isometry3d Xinv = fk(model, q).inverse();
  Matrix6Xd J(6, model.dof());
  for (int i = 0; i < model.dof(); ++i) {
    Eigen::Vector3d w, v;
    detail::adjoint_apply(Xinv, Js.col(i).head<3>(), Js.col(i).tail<3>(), w, v);
    J.col(i) << w, v;
  }
  return J;
}

Matrix6Xd jacobian_tool_hybrid(const RobotModel& model, const Eigen::VectorXd& q) {
  const Matrix6Xd Js = jacobian_space(model, q);
  const Eigen::Vector3d p = fk_tool(model, q).translation();
  Matrix6Xd J(6, model.dof());
  for (int i = 0; i < model.dof(); ++i) {
    const Eigen::Vector3d w = Js.col(i).head<3>();
    J.col(i) << w, Js.col(i).tail<3>() + w.cross(p);
  }
  return J;
}

double manipulability(const Matrix6Xd& J) {
  // sqrt(det(J J^T)) = product of the singular values of J.
  const Eigen::Matrix<double, 6, 6> JJt = J * J.transpose();
  const Eigen::Matrix<double, 6, 1> ev =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>>(JJt, Eigen::EigenvaluesOnly).eigenvalues();
  double p = 1.0;
  for (int i = 0; i < 6; ++i) p *= std::max(ev[i], 0.0);
  return std::sqrt(p);
}

double inverse_condition(const Matrix6Xd& J) {
  // Singular values of J are the square roots of the eigenvalues of J J^T (6 x 6).
  const Eigen::Matrix<double, 6, 6> JJt = J * J.transpose();
  const Eigen::Matrix<double, 6, 1> ev =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>>(JJt, Eigen::EigenvaluesOnly).eigenvalues();
  const double smax = std::sqrt(std::max(ev[5], 0.0));
  if (smax <= 0) return 0.0;
  return std::sqrt(std::max(ev[0], 0.0)) / smax;
}

}  // namespace chessarm::arm
