#pragma once
/// The firmware emulator's plant: each joint's stepper follows its step train only while it
/// can give the torque the motion needs (the generated inverse dynamics of the arm with its
/// payload, through the gear ratio, against the motor's pull-out torque at its speed); a
/// joint asked for more falls out of step and its encoder shows where the arm really is.
/// docs/arm_driver.md "Plant: lost steps".

#include <array>

#include "chessarm/arm/driver/ar4_params.hpp"
#include "chessarm/arm/payload.hpp"

namespace chessarm::arm::driver {

struct PlantOptions {
  /// false: every joint follows its step train whatever it costs (no dynamics evaluated).
  bool enabled = true;
  /// Always on the flange (flange frame E): the AR4 gripper, 0.10 kg with its centre 23.5 mm
  /// beyond the flange (research/ar4.md §2.1, as the planner's torque check).
  Payload payload = Payload::point(0.10, {0.0, 0.0, 0.0235});
  /// Added while the gripper holds a piece: 0.06 kg at the fingertips, 64.2 mm.
  Payload closed_payload = Payload::point(0.06, {0.0, 0.0, 0.0642});
  /// The gripper holds a piece (closed_payload counts) from a servo command to this angle or
  /// less [deg, 0..180] until the next command to a wider one (pneumatic: while output 8 is
  /// on); at power-on it holds nothing. Default 22: the angle the driver commands for the
  /// widest grasp of the default board (the rook, 18 mm: 9 mm of each jaw's 14 mm at 35 deg
  /// = 22.5 deg, sent as SV0P22: 9/14 x 35 rounds down in doubles). `chessarm play` sets it
  /// from its board and gripper (ArmLink::open, app/src/play/arm_link.cpp), so every grasp
  /// the planner commands counts and every release (at least 2 x planner.finger_clearance_m
  /// wider) does not.
  double holding_servo_deg = 22.0;
  /// Multiplies every motor's pull-out torque, > 0: below 1 a weaker drive (lower supply
  /// voltage or driver current); tests make a motion too heavy with it.
  double torque_scale = 1.0;
  /// Motor speed [rpm] up to which a rotor out of step pulls back into step, and up to which
  /// an unramped change of the step rate (a start or stop at constant speed) is followed,
  /// > 0. Estimated: no start-stop curve of these motors is in the research, but both
  /// firmwares start their calibration moves unramped at 150 rpm (RFW 1000 steps/s at MK1/MK2's
  /// 400 pulses/rev, FW6.3 LL at 40 % = 2000 steps/s at 800) and the real arms follow them.
  double pull_in_rpm = 200.0;
};

/// What the plant saw since the emulator started (FirmwareEmulator::plant_report()).
struct PlantReport {
  /// True joint minus step counter [rad, Annin convention]: whole electrical cycles (4 full
  /// motor steps) once a joint is back in step, anything while it is out of step.
  std::array<double, kAr4Joints> slip_rad{};
  /// slip in whole electrical cycles of the motor (one cycle = 4 full steps).
  std::array<long, kAr4Joints> slip_cycles{};
  /// Times each joint fell out of step.
  std::array<int, kAr4Joints> losses{};
  /// Largest |torque needed| / torque the drive could give, while in step [-].
  std::array<double, kAr4Joints> peak_load{};
  /// The joint is out of step now (its rotor stands while the step train runs on).
  std::array<bool, kAr4Joints> out_of_step{};
};

}  // namespace chessarm::arm::driver
