// Annin's official Teensy firmware 6.x (ar4-hmi FW6.3) as seen from the serial port: blocking
// RJ joint moves, LL calibration, RP, the position string with its E-stop and collision flags
// (ar4.md §3.4, §3.5).
#include <Eigen/Geometry>
#include <cmath>
#include <cstdlib>
#include <numbers>

#include "driver/emulator_impl.hpp"
#include "driver/wire.hpp"

namespace chessarm::arm::driver {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kRadToDeg = 180.0 / std::numbers::pi;
// Joint speeds at 100 % (ar4.md §1.4, derived for v6.1 steps/deg: 5000 steps/s on the dominant
// joint) [deg/s].
constexpr double kSpeed100[] = {56.3, 45.0, 45.0, 50.2, 114.0, 112.5};
// FW6.3 `encOffset`: collision when |encoder - commanded| >= 50 motor steps (ar4.md §2.3).
constexpr double kCollisionSteps = 50.0;
// LL drives toward the switches at 40 % speed (FW6.3 driveLimit()).
constexpr double kCalSpeedFraction = 0.40;
// Switch side in Annin's convention: J1CalDir = 1 -> +170; others as the ROS firmware finds them
// (ar4.md §1.2 "Joint-1 sense", §3.1 switch positions): upper for J1, J3, J6.
constexpr bool kSwitchAtUpper[] = {true, false, true, false, false, true};

double to_float(const std::string& s) { return std::strtod(s.c_str(), nullptr); }

// Trapezoidal progress s(u) in [0, 1] for u in [0, 1], 25 % ramps (peak speed 4/3 of mean).
double trapezoid(double u) {
  u = std::clamp(u, 0.0, 1.0);
  constexpr double kRamp = 0.25;
  const double vpk = 1.0 / (1.0 - kRamp);
  if (u < kRamp) return 0.5 * vpk / kRamp * u * u;
  if (u > 1.0 - kRamp) return 1.0 - 0.5 * vpk / kRamp * (1.0 - u) * (1.0 - u);
  return 0.5 * vpk * kRamp + vpk * (u - kRamp);
}

// Forward kinematics with Annin's standard DH table (ar4.md §1.1) -> X, Y, Z [mm] and
// Rz, Ry, Rx [deg] (ZYX Euler angles of the flange; the HMI's exact Euler convention is not
// documented in the stored sources, this is our assumption).
std::array<double, 6> annin_fk(const std::array<double, 6>& q_deg, Ar4Model model) {
  const double d6 = model == Ar4Model::kMk3 ? 41.0 : 36.25;
  const double th[] = {0, -90, 180, 0, 0, 0};
  const double al[] = {-90, 0, 90, -90, 90, 0};
  const double d[] = {169.77, 0, 0, 222.63, 0, d6};
  const double a[] = {64.2, 305, 0, 0, 0, 0};
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 6; ++i) {
    const auto k = static_cast<std::size_t>(i);
    Eigen::Isometry3d A = Eigen::Isometry3d::Identity();
    A.rotate(Eigen::AngleAxisd((th[i] + q_deg[k]) * kDegToRad, Eigen::Vector3d::UnitZ()));
    A.translate(Eigen::Vector3d(a[i], 0, d[i]));
    A.rotate(Eigen::AngleAxisd(al[i] * kDegToRad, Eigen::Vector3d::UnitX()));
    T = T * A;
  }
  const Eigen::Matrix3d R = T.linear();
  const double ry = std::atan2(-R(2, 0), std::hypot(R(0, 0), R(1, 0)));
  const double rz = std::atan2(R(1, 0), R(0, 0));
  const double rx = std::atan2(R(2, 1), R(2, 2));
  const Eigen::Vector3d p = T.translation();
  return {p.x(), p.y(), p.z(), rz * kRadToDeg, ry * kRadToDeg, rx * kRadToDeg};
}

}  // namespace

double FirmwareEmulator::Impl::annin_switch_deg(int i) const {
  const auto k = static_cast<std::size_t>(i);
  return kSwitchAtUpper[k] ? params.upper_deg[k] : params.lower_deg[k];
}

void FirmwareEmulator::Impl::annin_send_position(const std::string& flag) {
  wire::AnninPosition p;
  std::array<double, 6> q{};
  for (int i = 0; i < 6; ++i) {
    const auto k = static_cast<std::size_t>(i);
    // updatePos(): (StepM - zeroStep) / StepDeg, i.e. the open-loop step counter.
    const double spd = params.steps_per_deg[k];
    q[k] = std::round((joints[k].cmd - joints[k].bias) * spd) / spd;
  }
  p.joints_deg = q;
  p.pose = annin_fk(q, options.model);
  p.speed_violation = "0";
  p.flag = flag;
  if (flag == "EB") annin_eb_pending = false;  // this reply already reports the E-stop
  teensy_write(wire::format_annin_position(p) + "\r\n");
}

void FirmwareEmulator::Impl::annin_start_move(const std::array<double, 6>& goal, double duration) {
  op = BlockingOp{};
  op.kind = BlockingOp::Kind::kAnninMove;
  for (int i = 0; i < 6; ++i) op.start[static_cast<std::size_t>(i)] = joints[static_cast<std::size_t>(i)].cmd;
  op.goal = goal;
  op.t0 = sim_t;
  op.duration = std::max(duration, 0.02);
}

void FirmwareEmulator::Impl::annin_line(const std::string& raw) {
  std::string line = raw;
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r' || line.back() == ' ')) {
    line.pop_back();
  }
  while (!line.empty() && line.front() == ' ') line.erase(0, 1);  // inData.trim()
  const std::string f = line.substr(0, 2);
  if (f == "RP") {
    annin_send_position(estop_latched ? "EB" : "");
    return;
  }
  if (f == "RJ") {
    const auto s = line.find('S');
    const auto ac = line.find("Ac");
    const auto j7 = line.find("J7");
    const auto end = std::min(s, j7);
    if (s == std::string::npos || ac == std::string::npos || ac < s + 2) return;
    std::array<double, 6> target{};
    const std::string joints_text = line.substr(2, end - 2);
    for (int i = 0; i < 6; ++i) {
      const auto a = joints_text.find(static_cast<char>('A' + i));
      if (a == std::string::npos) return;
      const auto b = i == 5 ? std::string::npos : joints_text.find(static_cast<char>('A' + i + 1));
      target[static_cast<std::size_t>(i)] =
          to_float(b == std::string::npos ? joints_text.substr(a + 1) : joints_text.substr(a + 1, b - a - 1));
    }
    std::string el = "EL";
    bool violates = false;
    for (int i = 0; i < 9; ++i) {
      bool bad = false;
      if (i < 6) {
        const auto k = static_cast<std::size_t>(i);
        bad = target[k] < params.lower_deg[k] || target[k] > params.upper_deg[k];
      }
      el += bad ? '1' : '0';
      violates = violates || bad;
    }
    if (violates) {
      teensy_write(el + "\r\n");
      return;
    }
    if (estop_latched) {
      annin_send_position("EB");
      return;
    }
    const char type = line[s + 1];
    const double value = to_float(line.substr(s + 2, ac - s - 2));
    double duration = 0.0;
    std::array<double, 6> goal{};
    double pct = 25.0;
    if (type == 's') {
      duration = value;
    } else if (type == 'm') {
      pct = std::clamp(value / 192.0 * 100.0, 1.0, 100.0);  // maxMMperSec = 192
    } else {
      pct = std::clamp(value, 1.0, 100.0);
    }
    for (int i = 0; i < 6; ++i) {
      const auto k = static_cast<std::size_t>(i);
      const double reported = joints[k].cmd - joints[k].bias;
      goal[k] = joints[k].cmd + (target[k] - reported);
      if (type != 's') {
        duration = std::max(duration, std::abs(target[k] - reported) / (kSpeed100[k] * pct / 100.0) *
                                          4.0 / 3.0);
      }
    }
    annin_start_move(goal, duration);
    return;
  }
  if (f == "LL") {
    // LLA<f1>B<f2>...I<f9>J<off1>...R<off9>
    std::array<std::string, 18> fld;
    std::size_t pos = 2;
    for (int i = 0; i < 18; ++i) {
      const char letter = static_cast<char>('A' + i);
      if (pos >= line.size() || line[pos] != letter) return;
      const auto next = i == 17 ? line.size() : line.find(static_cast<char>('A' + i + 1), pos + 1);
      if (next == std::string::npos) return;
      fld[static_cast<std::size_t>(i)] = line.substr(pos + 1, next - pos - 1);
      pos = next;
    }
    op = BlockingOp{};
    op.kind = BlockingOp::Kind::kAnninCalibration;
    op.annin_stage = 0;
    double duration = 0.0;
    for (int i = 0; i < 6; ++i) {
      const auto k = static_cast<std::size_t>(i);
      op.cal_mask[k] = fld[k] == "1";
      op.cal_offset[k] = to_float(fld[k + 9]);
      op.start[k] = joints[k].cmd;
      op.goal[k] = joints[k].cmd;
      if (op.cal_mask[k]) {
        // The stepper drives until the switch: physical distance, whatever the counter says.
        const double dist = annin_switch_deg(i) - joints[k].phys;
        op.goal[k] = joints[k].cmd + dist;
        duration = std::max(duration, std::abs(dist) / (kSpeed100[k] * kCalSpeedFraction));
      }
    }
    op.t0 = sim_t;
    op.duration = std::max(duration, 0.02);
    return;
  }
  // Other FW6.x commands are not emulated: no reply (the driver's timeout reports it).
}

void FirmwareEmulator::Impl::annin_step_op(double /*h*/) {
  if (estop_latched) {
    for (auto& j : joints) j.vel = 0.0;
    op = BlockingOp{};
    annin_send_position("EB");
    return;
  }
  const double u = (sim_t - op.t0) / op.duration;
  const double sprog = op.kind == BlockingOp::Kind::kAnninCalibration && op.annin_stage == 0
                           ? std::clamp(u, 0.0, 1.0)
                           : trapezoid(u);
  for (int i = 0; i < 6; ++i) {
    const auto k = static_cast<std::size_t>(i);
    SimJoint& j = joints[k];
    const double next = op.start[k] + (op.goal[k] - op.start[k]) * sprog;
    if (!j.stalled) j.phys += next - j.cmd;
    j.vel = (next - j.cmd) / 0.0005;
    j.cmd = next;
    j.mode = SimJoint::Mode::kIdle;
  }
  if (u < 1.0) return;
  for (auto& j : joints) j.vel = 0.0;
  if (op.kind == BlockingOp::Kind::kAnninCalibration && op.annin_stage == 0) {
    // At the switches: set the counters to limit + base offset + user offset, then go home
    // (0 on every calibrated joint, J5 at 90 deg).
    std::array<double, 6> goal{};
    double duration = 0.0;
    for (int i = 0; i < 6; ++i) {
      const auto k = static_cast<std::size_t>(i);
      SimJoint& j = joints[k];
      goal[k] = j.cmd;
      if (!op.cal_mask[k]) continue;
      j.cmd = j.phys;
      j.bias = j.phys - (annin_switch_deg(i) + options.annin_cal_base_offset_deg[k] + op.cal_offset[k]);
      const double home = i == 4 ? 90.0 : 0.0;
      const double reported = j.cmd - j.bias;
      goal[k] = j.cmd + (home - reported);
      duration = std::max(duration, std::abs(home - reported) / (kSpeed100[k] * 0.25) * 4.0 / 3.0);
    }
    const auto mask = op.cal_mask;
    annin_start_move(goal, duration);
    op.kind = BlockingOp::Kind::kAnninCalibration;
    op.annin_stage = 1;
    op.cal_mask = mask;
    return;
  }
  std::string flag;
  std::string ec = "EC";
  bool collision = false;
  for (int i = 0; i < 6; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const bool c = std::abs(joints[k].cmd - joints[k].phys) * params.steps_per_deg[k] >= kCollisionSteps;
    ec += c ? '1' : '0';
    collision = collision || c;
  }
  if (collision) flag = ec;
  op = BlockingOp{};
  annin_send_position(flag);
}

}  // namespace chessarm::arm::driver
