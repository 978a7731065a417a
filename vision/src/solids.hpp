#pragma once
// Ray-traceable solids for the renderer: solids of revolution (frusta and annuli about the
// local z axis) plus ellipsoids, each group in its own local frame L.

#include <Eigen/Geometry>
#include <array>
#include <numbers>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "chessarm/board/geometry.hpp"
#include "chessarm/vision/camera_model.hpp"
#include "chessarm/vision/scene.hpp"

namespace chessarm::vision::detail {

/// Surface of revolution piece between (z0, r0) and (z1, r1), local frame, z0 <= z1;
/// z0 == z1 is a flat annulus between radii r0 and r1.
struct Segment {
  double z0, r0, z1, r1;
};

struct Ellipsoid {
  Eigen::Vector3d c_L;   // centre in L
  Eigen::Matrix3d M;     // maps p_L - c_L to the unit sphere: M = S^-1 R^T
};

struct Hit {
  double t;              // ray parameter (o + t d)
  Eigen::Vector3d n_L;   // unnormalized outward normal in L
};

struct Solid {
  Eigen::Isometry3d X_BL = Eigen::Isometry3d::Identity();  // local frame in B
  Eigen::Isometry3d X_LB = Eigen::Isometry3d::Identity();
  std::vector<Segment> segments;
  std::vector<Ellipsoid> ellipsoids;
  std::vector<Eigen::AlignedBox3d> boxes;  // axis-aligned in L
  Eigen::AlignedBox3d box_L;           // bounds in L
  std::array<float, 3> albedo{};       // BGR, 0..1
  float specular = 0.0f;
  float shininess = 20.0f;

  /// Nearest hit with t in (t_min, t_max), ray given in L (d not necessarily unit).
  bool intersect(const Eigen::Vector3d& o_L, const Eigen::Vector3d& d_L, double t_min,
                 double t_max, Hit* hit) const;
  /// Sets X_LB and box_L from X_BL, segments and ellipsoids.
  void finish();
  /// Corners of box_L expressed in B.
  std::array<Eigen::Vector3d, 8> box_corners_B() const;
};

/// Adds an ellipsoid centred at c_L with semi-axes `radii` along the columns of R_L.
void add_ellipsoid(Solid* s, const Eigen::Vector3d& c_L, const Eigen::Vector3d& radii,
                   const Eigen::Matrix3d& R_L = Eigen::Matrix3d::Identity());

/// The solid of one piece placed as `p` says, sized by `dims`. Local frame: z up the piece's
/// axis from the centre of its base, +y the knight's facing direction.
Solid make_piece(const PhysicalPiece& p, const board::PieceDimensions& dims);

/// The yaw a piece of `colour` is set up with (SceneDescription::from_position,
/// sim::World::reset): knights face the opponent.
inline double home_yaw(board::Color colour) {
  return colour == board::Color::kWhite ? 0.0 : std::numbers::pi;
}

/// The solid of `piece` standing upright at c (its base centre) with its home yaw.
inline Solid solid_at(const board::Piece& piece, const board::Point3& c,
                      const board::BoardGeometry& g) {
  return make_piece(PhysicalPiece{piece, c.x, c.y, true, home_yaw(piece.color)}, g.piece(piece.type));
}

/// The pixel box of a solid's bounds as `camera` sees it from X_CB (2 px of margin, clipped to
/// the image); empty when any corner is behind the camera.
cv::Rect pixel_box(const Solid& s, const CameraModel& camera, const Eigen::Isometry3d& X_CB);

/// The hand-like occluder.
Solid make_hand(const Occluder& o);

/// A plain body (box, capsule, cylinder, sphere) as a solid. @throws std::invalid_argument
/// naming `what` for non-finite or non-positive dimensions or a non-finite pose.
Solid make_body(const SceneBody& b, const std::string& what);

}  // namespace chessarm::vision::detail
