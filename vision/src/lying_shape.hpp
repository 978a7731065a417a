#pragma once
// Standing or lying, by the piece's whole shape (lying.cpp): the renderer's solid of the piece
// ray-cast through the camera, standing at every offset of the placement search and lying at
// every yaw with its base anywhere from its middle on the square centre to its base's rim, and
// each placement's silhouette compared with the pixels that show the piece's colour.

#include <functional>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "chessarm/board/geometry.hpp"
#include "chessarm/vision/camera_model.hpp"
#include "chessarm/vision/squares.hpp"

namespace chessarm::vision::lying_detail {

struct ShapeFit {
  double standing = 0;  ///< mismatched pixels of the best standing placement
  double lying = 0;     ///< mismatched pixels of the best lying placement
  double yaw_rad = 0;   ///< the best lying placement's top direction
  double area = 0;      ///< sampled pixels of the piece standing on its square centre
  /// (standing - lying) / area: how much better the piece's pixels fit it lying; NaN when the
  /// piece is out of view.
  double gain() const;
};

/// The fit of square `square`'s piece (pieces[square]); every other piece of `pieces` stands
/// on its square centre and hides what is behind it. `shows(u, v)`: pixel (u, v) shows the
/// piece's colour. Pixels are sampled every second row and column.
ShapeFit fit_shape(const cv::Mat& image, const CameraModel& camera, const Eigen::Isometry3d& X_CB,
                   const board::BoardGeometry& geometry, const SquarePieces& pieces,
                   board::Square square, double search_m,
                   const std::function<bool(int u, int v)>& shows);

}  // namespace chessarm::vision::lying_detail
