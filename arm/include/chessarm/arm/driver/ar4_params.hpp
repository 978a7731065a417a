#pragma once
/// AR4 firmware-side constants per model and the joint-radian <-> actuator-degree mapping of
/// the ROS driver firmware 2.1.0. Source: shared/research/ar4.md §1.3 (limits), §1.4 (speed),
/// §1.5 (rest steps), §2.3 (steps/deg, ENC_MULT), §3.1 (offsets, ENC_DIR, switch sides).
///
/// Joint convention of the whole driver API = RobotModel's = Annin's DH convention: joint
/// radians, J1 positive counter-clockwise about the base +z. The ROS stack mirrors J1
/// (ar4.md §1.2 "Joint-1 sense") and its firmware works in *actuator degrees*:
///
///     q_ros[i]   = sign[i] * q[i]                sign = {-1, +1, +1, +1, +1, +1}
///     act_deg[i] = rad2deg(q_ros[i]) - offset[i]   offset (MK1/2) = {170,-42,-89,-165,-105,-155}
///                                                  offset (MK3)   = {170,-42,-89,-180,-105,-180}
///     act_vel[i] = rad2deg(sign[i] * qd[i])        (velocities carry no offset)

#include <Eigen/Core>
#include <array>
#include <string>

#include "chessarm/arm/trajectory.hpp"

namespace chessarm::arm::driver {

inline constexpr int kAr4Joints = 6;

enum class Ar4Model { kMk1, kMk2, kMk3 };

/// "mk1" | "mk2" | "mk3" (the ST handshake's model text).
const char* to_string(Ar4Model model);
/// Parses "mk1"/"mk2"/"mk3"; throws std::invalid_argument naming the value otherwise.
Ar4Model parse_ar4_model(const std::string& text);

/// Per-model constants (all arrays indexed J1..J6).
struct Ar4Params {
  std::array<double, kAr4Joints> lower_deg;       ///< joint limit, Annin convention [deg]
  std::array<double, kAr4Joints> upper_deg;       ///< joint limit, Annin convention [deg]
  std::array<double, kAr4Joints> ros_offset_deg;  ///< joint_offsets/*.yaml of the ROS driver
  std::array<int, kAr4Joints> ros_sign;           ///< ROS joint = sign * Annin joint
  std::array<double, kAr4Joints> steps_per_deg;   ///< MOTOR_STEPS_PER_DEG (RFW)
  std::array<double, kAr4Joints> enc_mult;        ///< encoder counts per motor step (RFW)
  std::array<int, kAr4Joints> enc_dir;            ///< ENC_DIR (RFW)
  std::array<int, kAr4Joints> rest_motor_steps;   ///< REST_MOTOR_STEPS (RFW), ~ joint 0
  double max_speed_deg_s = 60.0;                  ///< JOINT_MAX_SPEED (RFW), every joint
  double max_accel_deg_s2 = 30.0;                 ///< JOINT_MAX_ACCEL (RFW), every joint
};

/// Constants of a model (ar4.md tables; MK3 uses the ARCS >= 6.1 DIP setting, RFW after #67).
const Ar4Params& ar4_params(Ar4Model model);

/// The model's joint limits in radians (ar4.md §1.3 positions, §1.4 60 deg/s and 30 deg/s^2).
/// Callers normally pass RobotModel::limits(); this table is the driver's own default.
JointLimits ar4_joint_limits(Ar4Model model);

/// Annin joint radians -> ROS firmware actuator degrees (6 entries).
std::array<double, kAr4Joints> joint_to_actuator_deg(Ar4Model model, const Eigen::VectorXd& q);
/// ROS firmware actuator degrees -> Annin joint radians.
Eigen::VectorXd actuator_deg_to_joint(Ar4Model model, const std::array<double, kAr4Joints>& act);
/// Annin joint velocities [rad/s] -> actuator velocities [deg/s].
std::array<double, kAr4Joints> joint_vel_to_actuator_deg_s(Ar4Model model,
                                                            const Eigen::VectorXd& qd);
/// Actuator velocities [deg/s] -> Annin joint velocities [rad/s].
Eigen::VectorXd actuator_deg_s_to_joint_vel(Ar4Model model,
                                            const std::array<double, kAr4Joints>& act_vel);

}  // namespace chessarm::arm::driver
