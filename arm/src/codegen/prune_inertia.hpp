#pragma once
/// The generator's opt-in pruning of negligible inertial terms (chessarm_codegen
/// --prune-inertia EPS, chessarm_generate_dynamics(... PRUNE_INERTIA EPS);
/// docs/arm_dynamics.md "Pruning negligible inertial terms"): a product of inertia or a centre
/// of mass coordinate far below its own link's scale is treated as exact zero, so the traced
/// code has no multiply by it. Off by default: the generated code then uses every term of the
/// description as given.

#include <string>
#include <vector>

#include "chessarm/arm/robot_model.hpp"

namespace chessarm::arm::codegen {

/// One term set to zero, in the axes of the model's link frame L_i (the frame the generated
/// code works in; for a URDF arm the joint frame, not the <inertial> origin's frame).
struct PrunedTerm {
  int link = 0;           ///< 0-based link index (link i + 1 is moved by joint i + 1)
  std::string joint;      ///< name of the joint that moves the link
  std::string element;    ///< "ixy", "ixz", "iyz" (inertia about the COM) or "com_x/y/z"
  double value = 0.0;     ///< the value dropped [kg m^2] or [m]
  double scale = 0.0;     ///< the link's scale it was compared with: max principal moment or |c|
};

/// Largest relative threshold accepted: beyond it a dropped term is no longer rounding or CAD
/// noise but part of the body's shape.
inline constexpr double kMaxPruneEps = 1e-3;

/// Parses the option's text: a finite number in (0, kMaxPruneEps].
/// @throws std::invalid_argument naming the option and the value.
double parse_prune_eps(const std::string& text);

/// Sets to zero, in every link of `model`, each product of inertia with |I_C(r, c)| <
/// eps * (largest principal moment of I_C) and each COM coordinate with |c_k| < eps * |c|, and
/// returns what it dropped (in link order, inertia products first). The model's inertias stay
/// valid (set_inertia checks them).
/// @throws std::invalid_argument if eps is not in (0, kMaxPruneEps].
std::vector<PrunedTerm> prune_inertia(RobotModel& model, double eps);

/// One line per term, e.g. "link 6 (J6): ixy = 3.0585e-13 kg m^2 (max principal moment
/// 2.4332e-06 kg m^2, ratio 1.3e-07)".
std::string describe(const PrunedTerm& t);

}  // namespace chessarm::arm::codegen
