#pragma once
// What both worlds (world.cpp, physical_world.cpp) share: the occupancy they report, the
// person's hand over a square, and the positions in their messages.

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "chessarm/board/geometry.hpp"
#include "chessarm/vision/scene.hpp"

namespace chessarm::sim::detail {

/// Marks `p`'s square in `occ` when it stands upright within a quarter square of that square's
/// centre (a piece lying, off the board or between squares occupies none).
inline void occupy(std::array<std::optional<board::Piece>, 64>& occ,
                   const board::BoardGeometry& geometry, const vision::PhysicalPiece& p) {
  if (!p.upright) return;
  const auto s = geometry.square_at(p.x_m, p.y_m);
  if (!s) return;
  const board::Point3 c = geometry.p_BS(*s);
  if (std::hypot(p.x_m - c.x, p.y_m - c.y) <= geometry.square_size_m / 4) {
    occ[static_cast<std::size_t>(s->index())] = p.piece;
  }
}

/// The simulated person's hand over `square`: the palm 9 cm above the board, 2 cm off the
/// square centre along -y_B (toward rank 1).
inline vision::Occluder hand_over(const board::BoardGeometry& geometry, board::Square square) {
  const board::Point3 c = geometry.p_BS(square);
  vision::Occluder o;
  o.p_B_palm = Eigen::Vector3d(c.x, c.y - 0.02, 0.09);
  o.yaw_rad = 0.0;
  return o;
}

/// "(x, y, z) m" with millimetre decimals, for messages.
inline std::string fmt_xy(const Eigen::Vector3d& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.3f, %.3f, %.3f) m", p.x(), p.y(), p.z());
  return buf;
}

}  // namespace chessarm::sim::detail
