// Uses the installed generated AR4 MK3 dynamics (chessarm::arm_generated, header
// chessarm/arm/generated/ar4_mk3.hpp): checks that the generated functions agree with each
// other (ID at rest = gravity torques, ID with a unit acceleration = gravity + a mass-matrix
// column, M symmetric with a positive diagonal, FK a rigid transform). Returns 0 when they do.
#include <chessarm/arm/generated/ar4_mk3.hpp>
#include <cmath>
#include <cstdio>

int check_arm_generated() {
  namespace G = chessarm::arm::generated::ar4_mk3;
  const double q[G::kDof] = {0.3, -0.5, 0.8, 1.1, -0.7, 0.4};
  const double zero[G::kDof] = {};
  double g[G::kDof], tau[G::kDof], M[G::kDof * G::kDof], X[16];
  G::gravity_torques(q, g);
  G::inverse_dynamics(q, zero, zero, tau);
  G::mass_matrix(q, M);
  G::fk(q, X);
  double worst = 0;
  for (int i = 0; i < G::kDof; ++i) worst = std::fmax(worst, std::fabs(tau[i] - g[i]));
  for (int j = 0; j < G::kDof; ++j) {
    double e[G::kDof] = {};
    e[j] = 1.0;
    G::inverse_dynamics(q, zero, e, tau);
    for (int i = 0; i < G::kDof; ++i) {
      worst = std::fmax(worst, std::fabs(tau[i] - g[i] - M[j * G::kDof + i]));
      worst = std::fmax(worst, std::fabs(M[j * G::kDof + i] - M[i * G::kDof + j]));
    }
    if (!(M[j * G::kDof + j] > 0)) worst = 1e9;
  }
  // Columns of the rotation part of X_RE are unit vectors.
  for (int c = 0; c < 3; ++c) {
    const double n2 = X[4 * c] * X[4 * c] + X[4 * c + 1] * X[4 * c + 1] + X[4 * c + 2] * X[4 * c + 2];
    worst = std::fmax(worst, std::fabs(n2 - 1.0));
  }
  std::printf("chessarm::arm_generated from the install tree: AR4 MK3 g(q) = (%.4f, %.4f, %.4f, "
              "%.4f, %.4f, %.4f) N m, flange at (%.4f, %.4f, %.4f) m, consistency %.1e\n",
              g[0], g[1], g[2], g[3], g[4], g[5], X[12], X[13], X[14], worst);
  return worst < 1e-12 ? 0 : 1;
}
