#include "chessarm/arm/driver/gripper.hpp"

#include <algorithm>
#include <cmath>
#include <thread>

#include "driver/wire.hpp"

namespace chessarm::arm::driver {
namespace {
using Code = DriverErrorCode;
}

Status<DriverError> GripperDriver::connect(const std::string& device, const GripperOptions& options) {
  if (!(options.max_width_m > 0.0) || options.open_angle_deg == options.closed_angle_deg) {
    return fail(Code::kBadArgument, "gripper: max_width_m must be > 0 and open_angle_deg must "
                                    "differ from closed_angle_deg");
  }
  if (options.simulation_clock && !options.simulation_clock->serves(device)) {
    return fail(Code::kBadArgument, "gripper: the simulation clock belongs to the firmware "
                                    "emulator on " + options.simulation_clock->device() +
                                        ", not to " + device);
  }
  if (options.simulation_clock && options.sim_reply_backstop.count() <= 0) {
    return fail(Code::kBadArgument, "gripper: sim_reply_backstop must be > 0 ms");
  }
  options_ = options;
  transport_.set_simulation_clock(options.simulation_clock, options.sim_reply_backstop);
  SerialOptions so;
  so.baud = options.baud > 0 ? options.baud
                             : (options.firmware == NanoFirmware::kRos ? 115200 : 9600);
  if (auto s = transport_.open(device, so); !s) return s;
  if (options.boot_wait.count() > 0) std::this_thread::sleep_for(options.boot_wait);
  transport_.flush_input();
  if (options.firmware == NanoFirmware::kRos) {
    if (auto s = transport_.write("ST\n"); !s) return s;
    auto line = transport_.read_line(options.timeout);
    if (!line) {
      transport_.close();
      return fail(line.error().code, "gripper Nano at " + device + " does not answer ST: " +
                                         line.error().message);
    }
    int a = 0, b = 0, c = 0;
    if (std::sscanf(line->c_str(), "%d.%d.%d", &a, &b, &c) != 3) {
      transport_.close();
      return fail(Code::kHandshakeFailed, "gripper Nano at " + device + ": ST reply " +
                                              wire::quote(*line) + " is not a version");
    }
  }
  return {};
}

double servo_angle_deg(const GripperOptions& options, double width_m) {
  const double u = std::clamp(width_m / options.max_width_m, 0.0, 1.0);
  return options.closed_angle_deg + u * (options.open_angle_deg - options.closed_angle_deg);
}

int servo_command_deg(const GripperOptions& options, double width_m) {
  return static_cast<int>(std::lround(servo_angle_deg(options, width_m)));
}

double GripperDriver::width_to_angle_deg(double width_m) const {
  return servo_angle_deg(options_, width_m);
}

Status<DriverError> GripperDriver::expect_done(const std::string& sent) {
  const bool ros = options_.firmware == NanoFirmware::kRos;
  const bool servo = sent.rfind("SV", 0) == 0;
  if (ros) {
    auto line = transport_.read_line(options_.timeout);
    if (!line) return fail(line.error().code, "gripper " + wire::quote(sent) + ": " + line.error().message);
    if (*line != "Done") {
      return fail(Code::kGarbled, "gripper " + wire::quote(sent) + ": reply " + wire::quote(*line) +
                                      ", expected 'Done'");
    }
    return {};
  }
  auto r = transport_.read_until(servo ? "Servo Done" : "Done", options_.timeout);
  if (!r) return fail(r.error().code, "gripper " + wire::quote(sent) + ": " + r.error().message);
  return {};
}

Status<DriverError> GripperDriver::command(const GripperCommand& cmd) {
  if (!transport_.is_open()) return fail(Code::kNotConnected, "gripper: not connected");
  std::string line;
  if (options_.kind == GripperKind::kPneumatic) {
    if (cmd.action == GripperCommand::Action::kWidth) {
      return fail(Code::kUnsupported, "gripper: a pneumatic gripper is only open or closed, "
                                      "it cannot go to a width");
    }
    // AR4.py _toggle_pneu_gripper: OFX8 opens, ONX8 closes.
    line = cmd.action == GripperCommand::Action::kClose ? "ONX8\n" : "OFX8\n";
  } else {
    double w = 0.0;
    switch (cmd.action) {
      case GripperCommand::Action::kOpen: w = options_.max_width_m; break;
      case GripperCommand::Action::kClose: w = 0.0; break;
      case GripperCommand::Action::kWidth:
        if (!(cmd.width_m >= 0.0 && cmd.width_m <= options_.max_width_m)) {
          return fail(Code::kBadArgument, wire::format("gripper width = %.4f m: must be in [0, %.4f] m",
                                                       cmd.width_m, options_.max_width_m));
        }
        w = cmd.width_m;
        break;
    }
    line = wire::format("SV0P%d\n", servo_command_deg(options_, w));
  }
  transport_.flush_input();
  if (auto s = transport_.write(line); !s) return s;
  return expect_done(line);
}

Expected<int, DriverError> GripperDriver::read_servo_deg() {
  if (!transport_.is_open()) return fail(Code::kNotConnected, "gripper: not connected");
  if (options_.firmware != NanoFirmware::kRos) {
    return fail(Code::kUnsupported, "gripper: the official Nano sketch has no SP read-back");
  }
  transport_.flush_input();
  if (auto s = transport_.write("SP0\n"); !s) return Unexpected<DriverError>(s.error());
  auto line = transport_.read_line(options_.timeout);
  if (!line) return Unexpected<DriverError>(line.error());
  double v = 0;
  if (!wire::parse_number(*line, v)) {
    return fail(Code::kGarbled, "gripper SP0: reply " + wire::quote(*line) + " is not an angle");
  }
  return static_cast<int>(v);
}

}  // namespace chessarm::arm::driver
