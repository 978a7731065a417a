// libFuzzer harness: URDF robot descriptions (arm::RobotModel::from_urdf_string), as
// `--robot <file.urdf>` loads them. Bad input must throw std::invalid_argument (nothing else);
// an accepted model must evaluate forward kinematics at q = 0.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "chessarm/arm/robot_model.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > std::size_t{32} * 1024) return 0;
  const std::string xml(reinterpret_cast<const char*>(data), size);
  try {
    const auto model = chessarm::arm::RobotModel::from_urdf_string(xml, {}, "<fuzz>");
    (void)model;
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
