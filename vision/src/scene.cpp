#include "chessarm/vision/scene.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "chessarm/board/position.hpp"
#include "solids.hpp"

namespace chessarm::vision {

SceneDescription SceneDescription::from_position(const board::Position& position,
                                                 const board::BoardGeometry& geometry) {
  SceneDescription scene;
  scene.geometry = geometry;
  for (int i = 0; i < 64; ++i) {
    const board::Square sq(i);
    const std::optional<board::Piece> piece = position.piece_on(sq);
    if (!piece) continue;
    const board::Point3 c = geometry.p_BS(sq);
    PhysicalPiece p;
    p.piece = *piece;
    p.x_m = c.x;
    p.y_m = c.y;
    p.yaw_rad = detail::home_yaw(piece->color);
    scene.pieces.push_back(p);
  }
  return scene;
}

Eigen::Isometry3d look_at(const Eigen::Vector3d& p_B_eye, const Eigen::Vector3d& p_B_target) {
  const Eigen::Vector3d f = p_B_target - p_B_eye;
  if (f.norm() < 1e-9) throw std::invalid_argument("look_at: eye and target coincide");
  const Eigen::Vector3d z_C = f.normalized();
  const Eigen::Vector3d x_raw = z_C.cross(Eigen::Vector3d::UnitZ());
  if (x_raw.norm() < 1e-6) {
    throw std::invalid_argument("look_at: view direction is vertical, image up is undefined");
  }
  const Eigen::Vector3d x_C = x_raw.normalized();
  const Eigen::Vector3d y_C = z_C.cross(x_C);
  Eigen::Isometry3d X_BC = Eigen::Isometry3d::Identity();
  X_BC.linear().col(0) = x_C;
  X_BC.linear().col(1) = y_C;
  X_BC.linear().col(2) = z_C;
  X_BC.translation() = p_B_eye;
  return X_BC.inverse();
}

Eigen::Isometry3d default_camera_pose(const board::BoardGeometry& geometry) {
  const double h = 0.5 * geometry.outer_size_m();
  return look_at({h, h - 0.42, 0.55}, {h, h, 0.0});
}

}  // namespace chessarm::vision
