#include "chessarm/arm/driver/ar4_params.hpp"

#include <numbers>
#include <stdexcept>

#include "chessarm/arm/driver/errors.hpp"

namespace chessarm::arm::driver {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kRadToDeg = 180.0 / std::numbers::pi;

// research/ar4.md §1.3 (limits), §3.1 (joint_offsets/*.yaml, ENC_DIR), §2.3 (steps/deg of RFW,
// ENC_MULT), §1.5 (REST_MOTOR_STEPS). MK1/MK2 differ only in J4's steps/deg.
const Ar4Params kMk1{
    {-170, -42, -89, -165, -105, -155},
    {170, 90, 52, 165, 105, 155},
    {170, -42, -89, -165, -105, -155},
    {-1, 1, 1, 1, 1, 1},
    {44.44444444, 55.55555556, 55.55555556, 42.72664356, 21.86024888, 22.22222222},
    {10, 10, 10, 10, 5, 10},
    {-1, 1, 1, 1, 1, 1},
    {7555, 2333, 4944, 7049, 2295, 3431},
};
const Ar4Params kMk2{
    {-170, -42, -89, -165, -105, -155},
    {170, 90, 52, 165, 105, 155},
    {170, -42, -89, -165, -105, -155},
    {-1, 1, 1, 1, 1, 1},
    {44.44444444, 55.55555556, 55.55555556, 49.77777777, 21.86024888, 22.22222222},
    {10, 10, 10, 10, 5, 10},
    {-1, 1, 1, 1, 1, 1},
    {7555, 2333, 4944, 7049, 2295, 3431},
};
const Ar4Params kMk3{
    {-170, -42, -89, -180, -105, -180},
    {170, 90, 52, 180, 105, 180},
    {170, -42, -89, -180, -105, -180},
    {-1, 1, 1, 1, 1, 1},
    {88.88888888, 111.11111112, 111.11111112, 99.55555554, 43.72049776, 44.44444444},
    {5, 5, 5, 5, 2.5, 5},
    {-1, 1, 1, 1, 1, 1},
    {15110, 4666, 9888, 17920, 4590, 8000},
};

}  // namespace

const char* to_string(DriverErrorCode code) {
  switch (code) {
    case DriverErrorCode::kNotConnected: return "not-connected";
    case DriverErrorCode::kOpenFailed: return "open-failed";
    case DriverErrorCode::kDeviceBusy: return "device-busy";
    case DriverErrorCode::kIo: return "io";
    case DriverErrorCode::kTimeout: return "timeout";
    case DriverErrorCode::kDisconnected: return "disconnected";
    case DriverErrorCode::kLineTooLong: return "line-too-long";
    case DriverErrorCode::kGarbled: return "garbled";
    case DriverErrorCode::kUnexpectedReply: return "unexpected-reply";
    case DriverErrorCode::kHandshakeFailed: return "handshake-failed";
    case DriverErrorCode::kFirmwareError: return "firmware-error";
    case DriverErrorCode::kEstop: return "estop";
    case DriverErrorCode::kTrackingError: return "tracking-error";
    case DriverErrorCode::kTrajectoryRejected: return "trajectory-rejected";
    case DriverErrorCode::kCalibrationFailed: return "calibration-failed";
    case DriverErrorCode::kCollision: return "collision";
    case DriverErrorCode::kUnsupported: return "unsupported";
    case DriverErrorCode::kBadArgument: return "bad-argument";
    case DriverErrorCode::kNoGripper: return "no-gripper";
  }
  return "unknown";
}

const char* to_string(Ar4Model model) {
  switch (model) {
    case Ar4Model::kMk1: return "mk1";
    case Ar4Model::kMk2: return "mk2";
    case Ar4Model::kMk3: return "mk3";
  }
  return "mk3";
}

Ar4Model parse_ar4_model(const std::string& text) {
  if (text == "mk1") return Ar4Model::kMk1;
  if (text == "mk2") return Ar4Model::kMk2;
  if (text == "mk3") return Ar4Model::kMk3;
  throw std::invalid_argument("arm.model = '" + text + "': must be one of mk1, mk2, mk3");
}

const Ar4Params& ar4_params(Ar4Model model) {
  switch (model) {
    case Ar4Model::kMk1: return kMk1;
    case Ar4Model::kMk2: return kMk2;
    case Ar4Model::kMk3: return kMk3;
  }
  return kMk3;
}

JointLimits ar4_joint_limits(Ar4Model model) {
  const Ar4Params& p = ar4_params(model);
  JointLimits l;
  l.lower.resize(kAr4Joints);
  l.upper.resize(kAr4Joints);
  l.velocity.resize(kAr4Joints);
  l.acceleration.resize(kAr4Joints);
  for (int i = 0; i < kAr4Joints; ++i) {
    l.lower[i] = p.lower_deg[i] * kDegToRad;
    l.upper[i] = p.upper_deg[i] * kDegToRad;
    l.velocity[i] = p.max_speed_deg_s * kDegToRad;
    l.acceleration[i] = p.max_accel_deg_s2 * kDegToRad;
  }
  return l;
}

std::array<double, kAr4Joints> joint_to_actuator_deg(Ar4Model model, const Eigen::VectorXd& q) {
  const Ar4Params& p = ar4_params(model);
  std::array<double, kAr4Joints> a{};
  for (int i = 0; i < kAr4Joints; ++i) a[i] = p.ros_sign[i] * q[i] * kRadToDeg - p.ros_offset_deg[i];
  return a;
}

Eigen::VectorXd actuator_deg_to_joint(Ar4Model model, const std::array<double, kAr4Joints>& act) {
  const Ar4Params& p = ar4_params(model);
  Eigen::VectorXd q(kAr4Joints);
  for (int i = 0; i < kAr4Joints; ++i) q[i] = p.ros_sign[i] * (act[i] + p.ros_offset_deg[i]) * kDegToRad;
  return q;
}

std::array<double, kAr4Joints> joint_vel_to_actuator_deg_s(Ar4Model model,
                                                            const Eigen::VectorXd& qd) {
  const Ar4Params& p = ar4_params(model);
  std::array<double, kAr4Joints> a{};
  for (int i = 0; i < kAr4Joints; ++i) a[i] = p.ros_sign[i] * qd[i] * kRadToDeg;
  return a;
}

Eigen::VectorXd actuator_deg_s_to_joint_vel(Ar4Model model,
                                            const std::array<double, kAr4Joints>& act_vel) {
  const Ar4Params& p = ar4_params(model);
  Eigen::VectorXd qd(kAr4Joints);
  for (int i = 0; i < kAr4Joints; ++i) qd[i] = p.ros_sign[i] * act_vel[i] * kDegToRad;
  return qd;
}

}  // namespace chessarm::arm::driver
