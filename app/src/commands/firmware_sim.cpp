// chessarm firmware-sim: the AR4 Teensy (ROS firmware 2.1.0 or Annin 6.x) and the gripper
// Nano emulated on pseudo-terminals; prints the device paths and serves until killed.
#include <csignal>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "chessarm/arm/driver/firmware_emulator.hpp"
#include "cli/args.hpp"
#include "commands/commands.hpp"

namespace chessarm::app {
namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

}  // namespace

int run_firmware_sim(const Args& args) {
  namespace drv = arm::driver;
  cli::ArgParser p("firmware-sim",
                   "emulate the AR4 Teensy and the gripper Nano on pseudo-terminals; prints the "
                   "device paths, then serves until SIGINT/SIGTERM");
  p.option("protocol", "NAME", "ros-2.1 (ROS driver firmware) or annin-6 (official firmware)",
           "ros-2.1")
      .option("model", "MK", "mk1, mk2 or mk3", "mk3")
      .repeated("fault", "SPEC",
                "inject a fault: drop@N, garble@N, delay:MS@N, disconnect@N, estop@N, stall:J@N "
                "(N = the Teensy's N-th received line)")
      .option("time-scale", "K", "simulated seconds per wall second (> 0)", "1")
      .flag("uncalibrated", "power-on state: encoders read 0 until calibration")
      .option("nano", "SKETCH", "gripper Nano sketch: ros or official", "ros")
      .flag("no-gripper", "do not emulate the Nano")
      .option("exit-after-s", "S", "stop serving after S wall seconds (default: never)")
      .flag("json", R"(print {"device", "gripper_device", "protocol", "model"} as JSON)");
  p.parse(args);

  drv::EmulatorOptions eo;
  eo.protocol = drv::parse_protocol(*p.get("protocol"));
  eo.model = drv::parse_ar4_model(*p.get("model"));
  eo.time_scale = *p.get_double("time-scale");
  if (!(eo.time_scale > 0.0)) {
    std::fprintf(stderr, "error: firmware-sim: --time-scale %g must be > 0\n", eo.time_scale);
    return 2;
  }
  eo.start_calibrated = !p.has("uncalibrated");
  eo.with_gripper = !p.has("no-gripper");
  const std::string nano = *p.get("nano");
  if (nano != "ros" && nano != "official") {
    std::fprintf(stderr, "error: firmware-sim: --nano '%s' must be ros or official\n", nano.c_str());
    return 2;
  }
  eo.nano_firmware = nano == "ros" ? drv::NanoFirmware::kRos : drv::NanoFirmware::kOfficial;
  for (const auto& f : p.get_all("fault")) eo.faults.push_back(drv::parse_fault(f));
  const double exit_after = p.get_double("exit-after-s").value_or(-1.0);

  drv::FirmwareEmulator emu(eo);
  if (p.has("json")) {
    nlohmann::json j = {{"device", emu.device_path()},
                        {"gripper_device", emu.gripper_device_path()},
                        {"protocol", drv::to_string(eo.protocol)},
                        {"model", drv::to_string(eo.model)}};
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("teensy: %s  (%s, %s, time scale %g)\n", emu.device_path().c_str(),
                drv::to_string(eo.protocol), drv::to_string(eo.model), eo.time_scale);
    if (eo.with_gripper) std::printf("nano:   %s  (%s sketch)\n", emu.gripper_device_path().c_str(), nano.c_str());
    for (const auto& f : eo.faults) std::printf("fault:  %s\n", drv::to_string(f).c_str());
  }
  std::fflush(stdout);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const auto t0 = std::chrono::steady_clock::now();
  while (!g_stop) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (exit_after >= 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > exit_after) {
      break;
    }
  }
  if (!p.has("json")) {
    std::fprintf(stderr, "firmware-sim: received %llu bytes in %llu lines; stopping\n",
                 static_cast<unsigned long long>(emu.received_bytes()),
                 static_cast<unsigned long long>(emu.received_lines()));
  }
  return 0;
}

}  // namespace chessarm::app
