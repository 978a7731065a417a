#include "codegen/prune_inertia.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace chessarm::arm::codegen {
namespace {

std::string fmt(double x, const char* f = "%.5g") {
  char b[40];
  std::snprintf(b, sizeof b, f, x);
  return b;
}

void check_eps(double eps, const std::string& shown) {
  if (!(std::isfinite(eps) && eps > 0.0 && eps <= kMaxPruneEps)) {
    throw std::invalid_argument("--prune-inertia '" + shown +
                                "': the relative threshold must be a number in (0, " +
                                fmt(kMaxPruneEps) + "]");
  }
}

}  // namespace

double parse_prune_eps(const std::string& text) {
  char* end = nullptr;
  const double eps = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size()) {
    throw std::invalid_argument("--prune-inertia '" + text +
                                "': expected a number (the relative threshold, e.g. 1e-6)");
  }
  check_eps(eps, text);
  return eps;
}

std::vector<PrunedTerm> prune_inertia(RobotModel& model, double eps) {
  check_eps(eps, fmt(eps));
  std::vector<PrunedTerm> dropped;
  static constexpr const char* kProducts[3] = {"ixy", "ixz", "iyz"};
  static constexpr int kRow[3] = {0, 0, 1};
  static constexpr int kCol[3] = {1, 2, 2};
  static constexpr const char* kCom[3] = {"com_x", "com_y", "com_z"};
  for (int i = 0; i < model.dof(); ++i) {
    LinkInertia li = model.inertias()[static_cast<std::size_t>(i)];
    const std::string& joint = model.joint_names()[static_cast<std::size_t>(i)];
    const double moment =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(li.I_C, Eigen::EigenvaluesOnly)
            .eigenvalues()
            .maxCoeff();
    for (int k = 0; k < 3; ++k) {
      double& a = li.I_C(kRow[k], kCol[k]);
      if (a != 0.0 && std::abs(a) < eps * moment) {
        dropped.push_back({i, joint, kProducts[k], a, moment});
        a = 0.0;
        li.I_C(kCol[k], kRow[k]) = 0.0;
      }
    }
    const double c = li.p_LC.norm();
    for (int k = 0; k < 3; ++k) {
      if (li.p_LC(k) != 0.0 && std::abs(li.p_LC(k)) < eps * c) {
        dropped.push_back({i, joint, kCom[k], li.p_LC(k), c});
      }
    }
    for (int k = 0; k < 3; ++k) {
      if (std::abs(li.p_LC(k)) < eps * c) li.p_LC(k) = 0.0;
    }
    model.set_inertia(i, li);
  }
  return dropped;
}

std::string describe(const PrunedTerm& t) {
  const bool com = t.element.rfind("com", 0) == 0;
  return "link " + std::to_string(t.link + 1) + " (" + t.joint + "): " + t.element + " = " +
         fmt(t.value) + (com ? " m (|c| " : " kg m^2 (max principal moment ") + fmt(t.scale) +
         (com ? " m" : " kg m^2") + ", ratio " + fmt(std::abs(t.value) / t.scale, "%.2g") + ")";
}

}  // namespace chessarm::arm::codegen
