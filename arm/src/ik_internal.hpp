#pragma once
// Internal helpers shared by the IK solvers.

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "chessarm/arm/ik.hpp"

namespace chessarm::arm::detail {

inline constexpr double kTwoPi = 2.0 * std::numbers::pi;
inline constexpr double kLimitTol = 1e-12;  // [rad] slack when testing a copy against a limit

/// Fills all 8 OPW branches for flange pose X_RE (q wrapped to (-pi, pi]).
void opw_inverse(const OpwParameters& opw, const Eigen::Isometry3d& X_RE, double singular_tol,
                 const Eigen::Matrix<double, 6, 1>* q_seed, IkBranches& out);

/// The atan2 the analytic IK uses (a SIMD polynomial, see ik_analytic.cpp), for tests.
double atan2_fast_for_test(double y, double x);

/// Some q + 2 pi k within [lo, hi] (tolerance kLimitTol).
inline bool has_copy_within(double q, double lo, double hi) {
  if (q >= lo && q <= hi) return true;
  if (!std::isfinite(lo) || !std::isfinite(hi)) return true;
  const double k = std::ceil((lo - kLimitTol - q) / kTwoPi);
  return q + k * kTwoPi <= hi + kLimitTol;
}

/// Every q + 2 pi k within [lo, hi] (at most 3 copies for infinite limits: k = -1, 0, 1).
inline std::vector<double> copies_within(double q, double lo, double hi) {
  std::vector<double> out;
  if (!std::isfinite(lo) || !std::isfinite(hi)) {
    for (int k = -1; k <= 1; ++k) out.push_back(q + k * kTwoPi);
    return out;
  }
  for (double k = std::ceil((lo - kLimitTol - q) / kTwoPi); q + k * kTwoPi <= hi + kLimitTol; k += 1)
    out.push_back(std::clamp(q + k * kTwoPi, lo, hi));
  return out;
}

/// The copy of q within [lo, hi] nearest to `seed`, or NaN if none.
inline double nearest_copy_within(double q, double lo, double hi, double seed) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) return q + kTwoPi * std::round((seed - q) / kTwoPi);
  double best = std::nan(""), best_d = INFINITY;
  for (double k = std::ceil((lo - kLimitTol - q) / kTwoPi); q + k * kTwoPi <= hi + kLimitTol; k += 1) {
    const double c = std::clamp(q + k * kTwoPi, lo, hi);
    if (std::abs(c - seed) < best_d) {
      best_d = std::abs(c - seed);
      best = c;
    }
  }
  return best;
}

}  // namespace chessarm::arm::detail
