#pragma once
// Factories of the concrete drivers (not installed).
#include <memory>

#include "chessarm/arm/driver/arm_driver.hpp"

namespace chessarm::arm::driver {
std::unique_ptr<ArmDriver> make_ros21_driver();
std::unique_ptr<ArmDriver> make_annin6_driver();
}  // namespace chessarm::arm::driver
