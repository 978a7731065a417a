#pragma once
/// Forward kinematics, link poses and Jacobians of a `RobotModel` (Lynch & Park, "Modern
/// Robotics", 2017, ch. 4–5). Includes the inverse kinematics solvers (`ik.hpp`).
///
/// Frames: R robot base, E flange, G tool (TCP), L_i link frames. Joint vectors q are in the
/// model's convention (for the AR4: Annin's), radians / metres, size model.dof().
/// Every function here asserts (CHESSARM_ASSERT) that q has size dof(); none allocates except
/// those returning std::vector / dynamic matrices.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "chessarm/arm/ik.hpp"
#include "chessarm/arm/robot_model.hpp"

namespace chessarm::arm {

/// Flange pose X_RE(q): frame E in R [m]. Fastest path (recursive local product).
Eigen::Isometry3d fk(const RobotModel& model, const Eigen::VectorXd& q);
/// Tool pose X_RG(q) = X_RE(q) X_EG [m].
Eigen::Isometry3d fk_tool(const RobotModel& model, const Eigen::VectorXd& q);
/// X_RE by the space-form product of exponentials: exp([S_1]q_1)...exp([S_n]q_n) M.
Eigen::Isometry3d fk_space(const RobotModel& model, const Eigen::VectorXd& q);
/// X_RE by the body-form product of exponentials: M exp([B_1]q_1)...exp([B_n]q_n).
Eigen::Isometry3d fk_body(const RobotModel& model, const Eigen::VectorXd& q);
/// X_RE by the DH table the model carries (`model.dh()`), followed by DhTable::X_NE.
/// @pre model.dh().has_value()
Eigen::Isometry3d fk_dh(const RobotModel& model, const Eigen::VectorXd& q);
/// X_RE by a given DH table (no model needed).
Eigen::Isometry3d fk_dh(const DhTable& table, const Eigen::VectorXd& q);

/// Pose of every link frame L_1..L_n in R at q (size n; the base link is R itself). For the
/// planner's collision model: attach link geometry in L_i.
std::vector<Eigen::Isometry3d> link_poses(const RobotModel& model, const Eigen::VectorXd& q);

/// Space Jacobian J_s(q) (6 x n): column i is the screw of joint i in R at q; the spatial twist
/// V_s = (omega_s, v_s) = J_s qd, expressed in R (v_s = velocity of the point of the body at R's
/// origin). Units: rad/s and m/s per joint unit.
Matrix6Xd jacobian_space(const RobotModel& model, const Eigen::VectorXd& q);
/// Body Jacobian J_b(q) = Ad(X_RE^-1) J_s (6 x n), twist of frame E expressed in E.
Matrix6Xd jacobian_body(const RobotModel& model, const Eigen::VectorXd& q);
/// Geometric Jacobian of the tool point G expressed in R (6 x n): rows 0-2 angular velocity,
/// rows 3-5 the velocity of the TCP origin, both in R (the "hybrid" Jacobian used by
/// Cartesian controllers and the CLI).
Matrix6Xd jacobian_tool_hybrid(const RobotModel& model, const Eigen::VectorXd& q);

/// Yoshikawa's manipulability sqrt(det(J J^T)) of a 6 x n Jacobian (Yoshikawa 1985); 0 at a
/// singularity. Mixed units (depends on the Jacobian's frame only through its reference point).
double manipulability(const Matrix6Xd& J);
/// Smallest singular value of J divided by the largest (inverse condition number, in [0, 1]);
/// a unit-consistent singularity measure when J's angular and linear rows are comparable.
double inverse_condition(const Matrix6Xd& J);

/// 4x4-free SE(3) helpers (Lynch & Park §3.3): exponential of a unit screw times theta, its
/// logarithm as a twist (omega, v) * theta, and the 6x6 adjoint Ad(X).
Eigen::Isometry3d exp_screw(const Vector6d& S, double theta);
Vector6d log_se3(const Eigen::Isometry3d& X);
Eigen::Matrix<double, 6, 6> adjoint(const Eigen::Isometry3d& X);

}  // namespace chessarm::arm
