#pragma once
// KDL as the independent peer of the dynamics tests and benchmark: chains built (1) straight
// from a URDF with urdfdom, without going through RobotModel, and (2) from a RobotModel's
// screw axes, home poses and inertias (for the built-in AR4, which has no URDF file).

#include <kdl/chain.hpp>
#include <string>

#include "chessarm/arm/robot_model.hpp"

namespace chessarm::arm::testing {

/// The KDL chain from `base` to `tip` of a URDF file (fixed joints become KDL::Joint::None
/// segments). Segment tip frames are the URDF child link frames; inertias are expressed there.
/// @throws std::runtime_error if the file does not parse or the links are not connected.
KDL::Chain kdl_chain_from_urdf(const std::string& path, const std::string& base,
                               const std::string& tip);

/// One KDL segment per joint (root frame L_{i-1}, tip frame L_i, inertia in L_i) plus a fixed
/// segment to the flange E.
KDL::Chain kdl_chain_from_model(const RobotModel& model);

}  // namespace chessarm::arm::testing
