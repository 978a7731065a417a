// Driver for Annin's official Teensy firmware 6.x (ar4.md §3.4): blocking RJ moves answered by
// the position string after the move, LL calibration, RP. No handshake exists; connect() sends
// RP and checks that a position string comes back.
//
// Streaming: FW6.x has no set-point command; every motion command blocks until the move ends.
// stream() therefore sends the trajectory as consecutive blocking `RJ ... Ss<dt>` segments of
// `kSegment` seconds (one round trip per segment, the reply carries the feedback), compares
// each reply with the plan and stops at the first E-stop/collision/tracking error. The arm
// comes to rest between segments (the firmware ramps every RJ), so the path is followed but not
// the plan's timing - documented in docs/arm_driver.md.
#include <cmath>
#include <numbers>

#include "chessarm/arm/driver/arm_driver.hpp"
#include "driver/drivers.hpp"
#include "driver/wire.hpp"

namespace chessarm::arm::driver {
namespace {

using Clock = std::chrono::steady_clock;
using Code = DriverErrorCode;
using ms = std::chrono::milliseconds;
constexpr double kRadToDeg = 180.0 / std::numbers::pi;
constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kSegment = 0.25;  // [s] trajectory time per RJ segment

class Annin6Driver final : public SerialArmDriver {
 public:
  Annin6Driver() : SerialArmDriver(9600) {}

  Protocol protocol() const override { return Protocol::kAnnin6; }

  Status<DriverError> calibrate() override { return calibrate_joints({true, true, true, true, true, true}); }

  Status<DriverError> calibrate_joints(const std::array<bool, kAr4Joints>& mask) override {
    if (auto s = ready("calibrate"); !s) return s;
    std::string cmd = "LL";
    bool any = false;
    for (int i = 0; i < 9; ++i) {
      const bool on = i < 6 && mask[static_cast<std::size_t>(i)];
      any = any || on;
      cmd += static_cast<char>('A' + i);
      cmd += on ? '1' : '0';
    }
    if (!any) return fail(Code::kBadArgument, "calibrate_joints: the mask selects no joint");
    for (int i = 0; i < 9; ++i) {
      cmd += static_cast<char>('J' + i);
      cmd += '0';
    }
    auto p = exchange(cmd + "\n", options_.blocking_timeout, "calibration (LL)");
    if (!p) {
      if (p.error().code == Code::kTimeout) return fail(Code::kCalibrationFailed, p.error().message);
      return Unexpected<DriverError>(p.error());
    }
    return {};
  }

  Status<DriverError> home() override {
    auto r = move_joints(Eigen::VectorXd::Zero(kAr4Joints), 1.0);
    if (!r) return Unexpected<DriverError>(with_context(r.error(), "home"));
    return {};
  }

  /// FW6.x has no park command: moves to Annin's Rest pose (0, 0, -89, 0, 0, 0) deg (HMI
  /// Rest.ar4), the nearest to the ROS fork's PK pose inside the J3 limit of -89 deg.
  Status<DriverError> park() override {
    Eigen::VectorXd q = Eigen::VectorXd::Zero(kAr4Joints);
    q[2] = -89.0 * kDegToRad;
    auto r = move_joints(q, 1.0);
    if (!r) return Unexpected<DriverError>(with_context(r.error(), "park"));
    return {};
  }

  Expected<JointState, DriverError> read_state() override {
    if (auto s = ready("read_state"); !s) return Unexpected<DriverError>(s.error());
    auto p = exchange("RP\n", options_.reply_timeout, "read position (RP)");
    if (!p) return Unexpected<DriverError>(p.error());
    return state_of(*p);
  }

  Expected<StreamReport, DriverError> move_joints(const Eigen::VectorXd& q_goal,
                                                  double speed_fraction) override {
    if (auto s = check_move_goal(q_goal, speed_fraction); !s) {
      return Unexpected<DriverError>(s.error());
    }
    if (auto s = ready("move_joints"); !s) return Unexpected<DriverError>(s.error());
    const auto t0 = Clock::now();
    const std::string speed = wire::format("Sp%.1f", options_.annin_speed_percent * speed_fraction);
    auto p = exchange(rj(q_goal, speed), options_.blocking_timeout, "move_joints (RJ)");
    if (!p) return Unexpected<DriverError>(p.error());
    StreamReport r;
    r.cycles = 1;
    r.duration_s = std::chrono::duration<double>(Clock::now() - t0).count();
    r.rate_hz = r.duration_s > 0 ? 1.0 / r.duration_s : 0.0;
    r.mean_round_trip_ms = r.max_round_trip_ms = r.duration_s * 1000.0;
    r.q_final = state_of(*p).q;
    r.final_error_rad = (r.q_final - q_goal).cwiseAbs().maxCoeff();
    if (r.final_error_rad > 0.0035) {
      return fail(Code::kTrackingError, wire::format("move_joints: arrived %.3f deg from the goal",
                                                     r.final_error_rad * kRadToDeg));
    }
    return r;
  }

  Expected<StreamReport, DriverError> stream(const JointTrajectory& trajectory,
                                             const JointLimits& limits,
                                             const StreamOptions& o) override {
    if (limits.dof() != kAr4Joints) {
      return fail(Code::kBadArgument, "stream: limits have " + std::to_string(limits.dof()) +
                                          " joints, the AR4 has 6");
    }
    if (auto s = check_limits(trajectory, limits); !s) {
      return fail(Code::kTrajectoryRejected, "trajectory rejected, nothing sent: " + s.error().message);
    }
    if (auto s = ready("stream"); !s) return Unexpected<DriverError>(s.error());
    auto st = read_state();
    if (!st) return Unexpected<DriverError>(st.error());
    Eigen::Index j = 0;
    if ((st->q - trajectory.points.front().q).cwiseAbs().maxCoeff(&j) > o.tracking_tolerance_rad) {
      return fail(Code::kTrackingError,
                  wire::format("stream: the arm is not at the trajectory's start: J%d measured "
                               "%.3f deg, plan starts at %.3f deg",
                               static_cast<int>(j) + 1, st->q[j] * kRadToDeg,
                               trajectory.points.front().q[j] * kRadToDeg));
    }
    StreamReport report;
    const auto start = Clock::now();
    const double T = trajectory.duration();
    const int segments = std::max(1, static_cast<int>(std::ceil(T / kSegment - 1e-9)));
    double rtt_sum = 0.0;
    Eigen::VectorXd q_meas = st->q;
    for (int k = 1; k <= segments; ++k) {
      const double t = std::min(T, k * kSegment);
      const double dt = t - std::min(T, (k - 1) * kSegment);
      const TrajectoryPoint p = trajectory.at(t);
      const std::string what = wire::format("stream segment %d/%d (t = %.3f s)", k, segments, t);
      const auto t_send = Clock::now();
      // Ss: move duration in (simulated) seconds.
      auto reply = exchange(rj(p.q, wire::format("Ss%.3f", std::max(dt, 0.02))),
                            options_.blocking_timeout, what);
      const double rtt = std::chrono::duration<double, std::milli>(Clock::now() - t_send).count();
      if (!reply) return Unexpected<DriverError>(reply.error());
      ++report.cycles;
      rtt_sum += rtt;
      report.max_round_trip_ms = std::max(report.max_round_trip_ms, rtt);
      q_meas = state_of(*reply).q;
      const double e = (p.q - q_meas).cwiseAbs().maxCoeff(&j);
      report.max_tracking_error_rad = std::max(report.max_tracking_error_rad, e);
      if (o.on_cycle) o.on_cycle(StreamCycle{k, t, p.q, q_meas, rtt});
      if (e > o.tracking_tolerance_rad) {
        return fail(Code::kTrackingError,
                    wire::format("%s: J%d is %.2f deg off the plan (tolerance %.2f deg); no "
                                 "further segment sent",
                                 what.c_str(), static_cast<int>(j) + 1, e * kRadToDeg,
                                 o.tracking_tolerance_rad * kRadToDeg));
      }
    }
    report.duration_s = std::chrono::duration<double>(Clock::now() - start).count();
    report.rate_hz = report.duration_s > 0 ? report.cycles / report.duration_s : 0.0;
    report.mean_round_trip_ms = report.cycles ? rtt_sum / report.cycles : 0.0;
    report.q_final = q_meas;
    report.final_error_rad = (q_meas - trajectory.points.back().q).cwiseAbs().maxCoeff();
    return report;
  }

  /// FW6.x reads no serial input during a move and has no stop command: between blocking
  /// commands the arm is already at rest, so there is nothing to send.
  Status<DriverError> stop() override {
    if (!transport_.is_open()) return fail(Code::kNotConnected, "stop: not connected");
    return {};
  }

  Status<DriverError> reset_estop() override {
    if (auto s = ready("reset_estop"); !s) return s;
    auto p = exchange("RP\n", options_.reply_timeout, "reset_estop (RP)");
    if (!p) return Unexpected<DriverError>(p.error());
    return {};
  }

 private:
  Status<DriverError> ready(const char* what) const {
    if (!transport_.is_open()) return fail(Code::kNotConnected, std::string(what) + ": not connected");
    if (!handshaken_) return fail(Code::kNotConnected, std::string(what) + ": no position reply yet (RP)");
    return {};
  }

  Status<DriverError> handshake() override {
    handshaken_ = true;  // exchange() needs it; reset on failure
    auto p = exchange("RP\n", options_.reply_timeout, "handshake (RP)");
    if (!p) {
      handshaken_ = false;
      if (p.error().code == Code::kTimeout) {
        return fail(Code::kTimeout, "the board at " + transport_.device() +
                                        " does not answer RP within " +
                                        std::to_string(options_.reply_timeout.count()) +
                                        " ms: is it an AR4 Teensy with Annin's firmware 6.x?");
      }
      return Unexpected<DriverError>(p.error());
    }
    info_ = FirmwareInfo{Protocol::kAnnin6, "6.x", to_string(options_.model)};
    return {};
  }

  static std::string rj(const Eigen::VectorXd& q, const std::string& speed) {
    std::string s = "RJ";
    for (int i = 0; i < 6; ++i) s += wire::format("%c%.3f", 'A' + i, q[i] * kRadToDeg);
    // AR4.py: J7..J9, speed, Ac/Dc/Rm, wrist config (F if J5 > 0), open-loop flags.
    s += "J70.000J80.000J90.000" + speed + "Ac10Dc10Rm80W" + (q[4] > 0 ? "F" : "N") + "Lm000000\n";
    return s;
  }

  static JointState state_of(const wire::AnninPosition& p) {
    JointState st;
    st.q.resize(kAr4Joints);
    st.qd = Eigen::VectorXd::Zero(kAr4Joints);
    for (int i = 0; i < 6; ++i) st.q[i] = p.joints_deg[static_cast<std::size_t>(i)] * kDegToRad;
    return st;
  }

  // One command, one position-string reply; interprets EL/EB/EC replies and flags.
  Expected<wire::AnninPosition, DriverError> exchange(const std::string& command, ms timeout,
                                                      const std::string& what) {
    if (auto s = ready(what.c_str()); !s) return Unexpected<DriverError>(s.error());
    transport_.flush_input();  // drop unsolicited E-stop position strings
    if (auto s = transport_.write(command); !s) return Unexpected<DriverError>(with_context(s.error(), what));
    auto line = transport_.read_line(timeout);
    if (!line) return Unexpected<DriverError>(with_context(line.error(), what));
    if (line->rfind("EL", 0) == 0) {
      return fail(Code::kTrajectoryRejected, what + ": the firmware refused an axis limit (" +
                                                 wire::quote(*line) + ")");
    }
    if (*line == "ER" || line->rfind("ER", 0) == 0) {
      return fail(Code::kFirmwareError, what + ": firmware error " + wire::quote(*line));
    }
    wire::AnninPosition p;
    if (!wire::parse_annin_position(*line, p)) {
      return fail(Code::kGarbled, what + ": unreadable position reply " + wire::quote(*line));
    }
    if (p.flag == "EB") return fail(Code::kEstop, what + ": E-stop pressed (flag EB)");
    if (p.flag.rfind("EC", 0) == 0) {
      std::string joints;
      for (std::size_t i = 2; i < p.flag.size(); ++i) {
        if (p.flag[i] == '1') joints += (joints.empty() ? "J" : ", J") + std::to_string(i - 1);
      }
      return fail(Code::kCollision, what + ": collision flagged (encoder deviation) on " +
                                        (joints.empty() ? std::string("?") : joints) + " (" +
                                        wire::quote(p.flag) + ")");
    }
    return p;
  }
};

}  // namespace

std::unique_ptr<ArmDriver> make_annin6_driver() { return std::make_unique<Annin6Driver>(); }

}  // namespace chessarm::arm::driver
