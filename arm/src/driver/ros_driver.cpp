// Driver for the ROS driver firmware 2.1.0 (+ Annin fork PK/JM), ar4.md §3.1/§3.2, and the
// one-round-trip-per-cycle trajectory streamer.
//
// Streaming: the firmware's MV/MT reply is only `ES<0|1>`; positions come from `JP`. The
// firmware reads its serial input byte by byte in its main loop and answers each line in
// order, so each cycle sends "MV...\nJP\n" in ONE write() and then reads the two reply lines
// ("ES0", "JP..."): one round trip carries the command and its feedback (the ROS driver makes
// three exchanges - JP, JV, MV - per 60 Hz cycle). Velocity feedback (JV) is not needed: the
// streamer compares positions.
#include <algorithm>
#include <cmath>
#include <optional>
#include <numbers>
#include <thread>

#include "chessarm/arm/driver/arm_driver.hpp"
#include "driver/drivers.hpp"
#include "driver/wire.hpp"

namespace chessarm::arm::driver {
namespace {

using Clock = std::chrono::steady_clock;
using Code = DriverErrorCode;
using ms = std::chrono::milliseconds;
constexpr double kRadToDeg = 180.0 / std::numbers::pi;

class Ros21Driver final : public SerialArmDriver {
 public:
  Ros21Driver() : SerialArmDriver(115200) {}

  Protocol protocol() const override { return Protocol::kRos21; }

  Status<DriverError> calibrate() override {
    const std::string& seq = options_.calibration_sequence;
    bool ok = seq.size() == 7 && seq[0] >= '0' && seq[0] <= '3';
    for (std::size_t i = 1; ok && i < seq.size(); ++i) ok = seq[i] >= '0' && seq[i] <= '5';
    if (!ok) {
      return fail(Code::kBadArgument, "calibration_sequence = '" + seq +
                                          "': must be a type digit 0-3 and six joint digits 0-5");
    }
    return run_calibration("JC" + seq + "\n", "calibration JC" + seq);
  }

  Status<DriverError> calibrate_joints(const std::array<bool, kAr4Joints>& mask) override {
    std::string m;
    for (bool b : mask) m += b ? '1' : '0';
    if (m == "000000") return fail(Code::kBadArgument, "calibrate_joints: the mask selects no joint");
    return run_calibration("JM" + m + "\n", "calibration JM" + m);
  }

  Status<DriverError> home() override {
    auto r = move_joints(Eigen::VectorXd::Zero(kAr4Joints), 0.5);
    if (!r) return Unexpected<DriverError>(with_context(r.error(), "home"));
    return {};
  }

  Status<DriverError> park() override {
    if (auto s = ready("park"); !s) return s;
    transport_.flush_input();
    if (auto s = transport_.write("PK\n"); !s) return s;
    auto line = read_reply("PK", options_.blocking_timeout, "park (PK)");
    if (!line) {
      if (line.error().code == Code::kTimeout) {
        return fail(Code::kTimeout, line.error().message +
                                        " (PK exists only in the Annin fork of firmware 2.1.0)");
      }
      return Unexpected<DriverError>(line.error());
    }
    return {};
  }

  Expected<JointState, DriverError> read_state() override {
    if (auto s = ready("read_state"); !s) return Unexpected<DriverError>(s.error());
    if (auto s = transport_.write("JP\nJV\n"); !s) return Unexpected<DriverError>(s.error());
    auto jp = read_joints("JP", options_.reply_timeout);
    if (!jp) return Unexpected<DriverError>(jp.error());
    auto jv = read_joints("JV", options_.reply_timeout);
    if (!jv) return Unexpected<DriverError>(jv.error());
    JointState st;
    st.q = actuator_deg_to_joint(options_.model, *jp);
    st.qd = actuator_deg_s_to_joint_vel(options_.model, *jv);
    return st;
  }

  Expected<StreamReport, DriverError> move_joints(const Eigen::VectorXd& q_goal,
                                                  double speed_fraction) override {
    if (auto s = check_move_goal(q_goal, speed_fraction); !s) {
      return Unexpected<DriverError>(s.error());
    }
    auto st = read_state();
    if (!st) return Unexpected<DriverError>(st.error());
    // A start up to 1.5 deg outside the limits (the fork's PK pose has J3 = -90 deg, the
    // limit is -89) starts from the nearest point inside; the streamer's start check accepts it.
    Eigen::VectorXd q0 = st->q;
    for (int j = 0; j < kAr4Joints; ++j) {
      const double margin = 1.5 / kRadToDeg;
      if (q0[j] < limits_.lower[j] && q0[j] > limits_.lower[j] - margin) q0[j] = limits_.lower[j];
      if (q0[j] > limits_.upper[j] && q0[j] < limits_.upper[j] + margin) q0[j] = limits_.upper[j];
    }
    const JointTrajectory traj = make_point_to_point(q0, q_goal, limits_, speed_fraction);
    return stream(traj, limits_, StreamOptions{});
  }

  Expected<StreamReport, DriverError> stream(const JointTrajectory& trajectory,
                                             const JointLimits& limits,
                                             const StreamOptions& options) override;

  Status<DriverError> stop() override {
    if (!transport_.is_open()) return fail(Code::kNotConnected, "stop: not connected");
    transport_.flush_input();
    std::array<double, 6> zero{};
    if (auto s = transport_.write("MV" + wire::lettered(zero, 6) + "\n"); !s) return s;
    auto es = read_reply("ES", options_.reply_timeout, "stop (MV zero)");
    if (!es) return Unexpected<DriverError>(es.error());
    return {};
  }

  Status<DriverError> reset_estop() override {
    if (auto s = ready("reset_estop"); !s) return s;
    transport_.flush_input();
    if (auto s = transport_.write("RE\n"); !s) return s;
    auto es = read_reply("ES", options_.reply_timeout, "reset_estop (RE)");
    if (!es) return Unexpected<DriverError>(es.error());
    if (*es == "ES1") {
      return fail(Code::kEstop, "E-stop still latched after RE: release the button first");
    }
    if (*es != "ES0") return fail(Code::kGarbled, "reset_estop: reply " + wire::quote(*es));
    return {};
  }

 private:
  Status<DriverError> ready(const char* what) const {
    if (!transport_.is_open()) return fail(Code::kNotConnected, std::string(what) + ": not connected");
    if (!handshaken_) {
      return fail(Code::kNotConnected, std::string(what) + ": no successful ST handshake yet");
    }
    return {};
  }

  Status<DriverError> handshake() override {
    handshaken_ = false;
    transport_.flush_input();
    const std::string model = to_string(options_.model);
    const std::string st = "STA2.1.0B" + model + "\n";
    DriverError last{Code::kTimeout, ""};
    // The ROS driver resends ST until the Teensy (which may be booting) answers. Keep trying
    // for >= 1.2 s so a board in its error state (one ER line per 1000 ms) is recognised.
    const int attempts = std::max<int>(3, static_cast<int>(1200 / std::max<long>(1, options_.reply_timeout.count())) + 1);
    for (int attempt = 0; attempt < attempts; ++attempt) {
      if (auto s = transport_.write(st); !s) return s;
      auto line = read_reply("ST", options_.reply_timeout, "handshake (ST)");
      if (!line) {
        last = line.error();
        if (last.code != Code::kTimeout) break;
        continue;
      }
      // STA<version ok>B<version>C<model ok>D<model>
      const std::string& r = *line;
      const auto b = r.find('B'), c = r.find('C', b == std::string::npos ? 0 : b),
                 d = r.find('D', c == std::string::npos ? 0 : c);
      if (r.size() < 4 || r[2] != 'A' || b == std::string::npos || c == std::string::npos ||
          d == std::string::npos) {
        return fail(Code::kGarbled, "handshake: malformed ST reply " + wire::quote(r));
      }
      info_.protocol = Protocol::kRos21;
      info_.version = r.substr(b + 1, c - b - 1);
      info_.model = r.substr(d + 1);
      const bool version_ok = r.substr(3, b - 3) == "1";
      const bool model_ok = r.substr(c + 1, d - c - 1) == "1";
      if (!version_ok) {
        return fail(Code::kHandshakeFailed, "handshake: firmware version " + info_.version +
                                                " does not match the driver's 2.1.0 (the board "
                                                "is now in its error state; reset it)");
      }
      if (!model_ok || info_.model != model) {
        return fail(Code::kHandshakeFailed, "handshake: the firmware refused model '" + model +
                                                "' (reported '" + info_.model + "')");
      }
      handshaken_ = true;
      return {};
    }
    if (last.code == Code::kTimeout) {
      return fail(Code::kTimeout, "the board at " + transport_.device() +
                                      " does not answer the ST handshake (" +
                                      std::to_string(attempts) + " tries, " +
                                      std::to_string(options_.reply_timeout.count()) +
                                      " ms each): is it an AR4 Teensy with firmware 2.1.0?");
    }
    return Unexpected<DriverError>(last);
  }

  // Reads lines until one starts with `header`; DB/WN lines are kept as diagnostics, ER lines
  // are errors (TeensyDriver::exchange semantics, ar4.md §3.1).
  Expected<std::string, DriverError> read_reply(const char* header, ms timeout, const std::string& what) {
    // One deadline for all lines of the reply (DB/WN lines do not extend it), on the
    // transport's time base: wall clock, or the simulation clock with its backstop.
    const SerialTransport::Deadline deadline = transport_.deadline_after(timeout);
    for (;;) {
      auto line = transport_.read_line(deadline);
      if (!line) {
        if (line.error().code == Code::kTimeout) {
          return fail(Code::kTimeout, what + ": no " + header + " reply within " +
                                          std::to_string(timeout.count()) + " ms (" +
                                          line.error().message + ")");
        }
        return Unexpected<DriverError>(with_context(line.error(), what));
      }
      const std::string h = line->substr(0, 2);
      if (h == header) return std::move(*line);
      if (h == "DB") {
        last_debug_ = *line;
        continue;
      }
      if (h == "WN") {
        last_warning_ = *line;
        continue;
      }
      if (h == "ER") return fail(Code::kFirmwareError, what + ": firmware error " + wire::quote(*line));
      if (h == "ST" || h == "ES" || h == "JP" || h == "JV" || h == "JC" || h == "PK") {
        return fail(Code::kUnexpectedReply, what + ": expected a " + header + " reply, got " +
                                                wire::quote(*line) + " (a reply was lost)");
      }
      return fail(Code::kGarbled, what + ": unreadable reply " + wire::quote(*line));
    }
  }

  Expected<std::array<double, 6>, DriverError> read_joints(const char* header, ms timeout) {
    auto line = read_reply(header, timeout, std::string("read ") + header);
    if (!line) return Unexpected<DriverError>(line.error());
    std::array<double, 6> v{};
    if (!wire::parse_lettered(std::string_view(*line).substr(2), v)) {
      return fail(Code::kGarbled, std::string("read ") + header + ": unreadable reply " +
                                      wire::quote(*line));
    }
    return v;
  }

  Status<DriverError> run_calibration(const std::string& command, const std::string& what) {
    if (auto s = ready("calibrate"); !s) return s;
    transport_.flush_input();
    last_warning_.clear();
    if (auto s = transport_.write(command); !s) return s;
    auto line = read_reply("JC", options_.blocking_timeout, what);
    if (!line) {
      if (line.error().code == Code::kFirmwareError) {
        return fail(Code::kCalibrationFailed, line.error().message);
      }
      return Unexpected<DriverError>(line.error());
    }
    std::array<double, 6> counts{};
    if (!wire::parse_lettered(std::string_view(*line).substr(2), counts)) {
      return fail(Code::kGarbled, what + ": unreadable JC reply " + wire::quote(*line));
    }
    return {};
  }

  // Sends one cycle's command plus JP in a single write and reads ES then JP.
  Expected<Eigen::VectorXd, DriverError> cycle(const std::string& command, ms timeout,
                                               const std::string& what, bool& estop) {
    if (auto s = transport_.write(command + "JP\n"); !s) {
      return Unexpected<DriverError>(with_context(s.error(), what));
    }
    auto es = read_reply("ES", timeout, what);
    if (!es) return Unexpected<DriverError>(es.error());
    if (*es != "ES0" && *es != "ES1") return fail(Code::kGarbled, what + ": unreadable reply " + wire::quote(*es));
    estop = *es == "ES1";
    auto jp = read_reply("JP", timeout, what);
    if (!jp) return Unexpected<DriverError>(jp.error());
    std::array<double, 6> act{};
    if (!wire::parse_lettered(std::string_view(*jp).substr(2), act)) {
      return fail(Code::kGarbled, what + ": unreadable reply " + wire::quote(*jp));
    }
    return actuator_deg_to_joint(options_.model, act);
  }

  std::string last_debug_, last_warning_;
};

Expected<StreamReport, DriverError> Ros21Driver::stream(const JointTrajectory& trajectory,
                                                        const JointLimits& limits,
                                                        const StreamOptions& o) {
  // 1. Everything that can be checked without the arm, before the first byte.
  if (limits.dof() != kAr4Joints) {
    return fail(Code::kBadArgument, "stream: limits have " + std::to_string(limits.dof()) +
                                        " joints, the AR4 has 6");
  }
  if (auto s = check_limits(trajectory, limits); !s) {
    return fail(Code::kTrajectoryRejected, "trajectory rejected, nothing sent: " + s.error().message);
  }
  if (!(o.rate_hz > 0.0 && o.rate_hz <= 1000.0)) {
    return fail(Code::kBadArgument, "stream: rate_hz = " + std::to_string(o.rate_hz) +
                                        ": must be in (0, 1000]");
  }
  if (!(o.tracking_tolerance_rad > 0.0) || !(o.goal_tolerance_rad > 0.0)) {
    return fail(Code::kBadArgument, "stream: tolerances must be > 0");
  }
  if (auto s = ready("stream"); !s) return Unexpected<DriverError>(s.error());
  const ms timeout = o.reply_timeout.count() > 0 ? o.reply_timeout : options_.reply_timeout;
  const double scale = options_.time_scale;
  const Eigen::VectorXd& q_end = trajectory.points.back().q;

  // 2. The measured start must be the planned start.
  transport_.flush_input();
  if (auto s = transport_.write("JP\n"); !s) return Unexpected<DriverError>(s.error());
  auto jp0 = read_joints("JP", timeout);
  if (!jp0) return Unexpected<DriverError>(with_context(jp0.error(), "stream start"));
  Eigen::VectorXd q_meas = actuator_deg_to_joint(options_.model, *jp0);
  {
    Eigen::Index j = 0;
    const double e = (q_meas - trajectory.points.front().q).cwiseAbs().maxCoeff(&j);
    if (e > o.tracking_tolerance_rad) {
      return fail(Code::kTrackingError,
                  wire::format("stream: the arm is not at the trajectory's start: J%d measured "
                               "%.3f deg, plan starts at %.3f deg",
                               static_cast<int>(j) + 1, q_meas[j] * kRadToDeg,
                               trajectory.points.front().q[j] * kRadToDeg));
    }
  }

  // 3. Stream.
  StreamReport report;
  const double T = trajectory.duration();
  const double period_wall = 1.0 / o.rate_hz / scale;
  const auto period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(period_wall));
  const auto start = Clock::now();
  // Trajectory time: the wall clock x time_scale, or the simulated world's clock.
  const std::optional<SimulationClock>& world = options_.simulation_clock;
  double world0 = world ? world->now_s() : 0.0;
  auto traj_time = [&](Clock::time_point now) {
    return world ? world->now_s() - world0
                 : std::chrono::duration<double>(now - start).count() * scale;
  };
  auto next_wake = start;
  Eigen::VectorXd e_last = Eigen::VectorXd::Zero(kAr4Joints);
  Eigen::VectorXd v_prev = Eigen::VectorXd::Zero(kAr4Joints);  // the arm starts at rest
  double t_prev_cmd = 0.0;
  const double dt = 1.0 / o.rate_hz;
  const double fw_accel =
      ar4_params(options_.model).max_accel_deg_s2 / kRadToDeg * o.firmware_accel_scale;
  double rtt_sum = 0.0;
  bool settling = false;
  double settle_start = 0.0;
  double t_prev_seen = 0.0;
  auto fail_stop = [&](const DriverError& e) -> Expected<StreamReport, DriverError> {
    if (e.code == Code::kDisconnected) return Unexpected<DriverError>(e);
    auto s = stop();
    if (!s) return Unexpected<DriverError>(DriverError{e.code, e.message + "; stopping also failed: " + s.error().message});
    return Unexpected<DriverError>(DriverError{e.code, e.message + "; arm stopped (zero velocity)"});
  };
  for (int k = 0;; ++k) {
    std::this_thread::sleep_until(next_wake);
    const auto t_send = Clock::now();
    // After a late wake-up the next cycle is one period later, not a burst of catch-up cycles.
    next_wake = std::max(next_wake, t_send - period) + period;
    // On the world's clock the trajectory starts at the first cycle: a host stall before it
    // (the world runs at rest) is no jump of trajectory time.
    if (k == 0 && world) world0 = world->now_s();
    const double t = traj_time(t_send);
    // A world clock that is not finite, runs backwards or jumps by more than a few periods
    // would index the trajectory where the arm is not: stop instead of streaming from there.
    if (world && (!std::isfinite(t) || t < t_prev_seen || t - t_prev_seen > 10 * dt)) {
      return fail_stop({Code::kBadArgument,
                        "streaming: the simulation clock went from " + std::to_string(t_prev_seen) +
                            " s to " + std::to_string(t) + " s of trajectory time in one cycle"});
    }
    t_prev_seen = t;
    std::string command;
    TrajectoryPoint p;
    if (!settling && t >= T) {
      settling = true;
      settle_start = t;
    }
    if (!settling) {
      // Feed-forward with one cycle of lead: the firmware ramps toward the commanded speed at
      // its acceleration limit, so commanding qd(t + dt) reproduces the plan's velocity ramp
      // over the cycle. The P correction is limited to what the firmware can follow in one
      // cycle (no wind-up when the plan already uses the full acceleration).
      p = trajectory.at(t);
      // Lead by the expected time to the next command: the nominal period, or the last actual
      // one if the loop runs late (a loaded host).
      const double lead_s = std::max(dt, t - t_prev_cmd);
      const TrajectoryPoint lead = trajectory.at(std::min(t + lead_s, T));
      Eigen::VectorXd v = lead.qd + o.kp * e_last;
      const double dv_max = fw_accel * std::max(t - t_prev_cmd, 0.0);
      t_prev_cmd = t;
      for (int j = 0; j < kAr4Joints; ++j) {
        v[j] = std::clamp(v[j], v_prev[j] - dv_max, v_prev[j] + dv_max);
        v[j] = std::clamp(v[j], -limits.velocity[j], limits.velocity[j]);
      }
      v_prev = v;
      command = "MV" + wire::lettered(joint_vel_to_actuator_deg_s(options_.model, v), 6) + "\n";
    } else {
      p = trajectory.points.back();
      command = "MT" + wire::lettered(joint_to_actuator_deg(options_.model, q_end), 6) + "\n";
    }
    const std::string what = wire::format("stream cycle %d (t = %.3f s)", k, t);
    bool estop = false;
    auto q = cycle(command, timeout, what, estop);
    const double rtt = std::chrono::duration<double, std::milli>(Clock::now() - t_send).count();
    if (!q) return fail_stop(q.error());
    q_meas = *q;
    ++report.cycles;
    rtt_sum += rtt;
    report.max_round_trip_ms = std::max(report.max_round_trip_ms, rtt);
    if (estop) {
      return fail_stop(DriverError{Code::kEstop, what + ": E-stop pressed (ES1)"});
    }
    const Eigen::VectorXd e = p.q - q_meas;
    Eigen::Index jmax = 0;
    const double emax = e.cwiseAbs().maxCoeff(&jmax);
    if (!settling) report.max_tracking_error_rad = std::max(report.max_tracking_error_rad, emax);
    if (o.on_cycle) o.on_cycle(StreamCycle{k, t, p.q, q_meas, rtt});
    if (emax > o.tracking_tolerance_rad) {
      return fail_stop(DriverError{
          Code::kTrackingError,
          wire::format("%s: J%d is %.2f deg off the plan (measured %.3f deg, planned %.3f deg; "
                       "tolerance %.2f deg)",
                       what.c_str(), static_cast<int>(jmax) + 1, emax * kRadToDeg,
                       q_meas[jmax] * kRadToDeg, p.q[jmax] * kRadToDeg,
                       o.tracking_tolerance_rad * kRadToDeg)});
    }
    e_last = e;
    if (settling) {
      if (emax <= o.goal_tolerance_rad) break;
      if (t - settle_start > o.settle_timeout_s) {
        return fail_stop(DriverError{
            Code::kTrackingError,
            wire::format("%s: J%d did not settle within %.2f deg of the goal in %.1f s "
                         "(still %.3f deg off)",
                         what.c_str(), static_cast<int>(jmax) + 1, o.goal_tolerance_rad * kRadToDeg,
                         o.settle_timeout_s, emax * kRadToDeg)});
      }
    }
  }
  report.duration_s = std::chrono::duration<double>(Clock::now() - start).count();
  report.rate_hz = report.duration_s > 0 ? report.cycles / report.duration_s : 0.0;
  report.mean_round_trip_ms = report.cycles > 0 ? rtt_sum / report.cycles : 0.0;
  report.q_final = q_meas;
  report.final_error_rad = (q_meas - q_end).cwiseAbs().maxCoeff();
  return report;
}

}  // namespace

std::unique_ptr<ArmDriver> make_ros21_driver() { return std::make_unique<Ros21Driver>(); }

}  // namespace chessarm::arm::driver
