#pragma once
/// Board pose X_CB from all visible AprilTag corners at once (one PnP over every corner of every
/// accepted tag, then Levenberg-Marquardt refinement), the manual four-corner fallback, and the
/// rectified top-down board image.
///
/// Why one PnP over all corners: a per-tag pose from 4 corners 25 mm apart is ambiguous when the
/// tag is nearly parallel to the image plane (apriltag#71, #114; research/chess_robots.md §4.1);
/// two or more tags spread over the border fix both the flip and the scale lever arm.
///
/// Board frame B (DESIGN.md): origin at the outer corner of a1, x toward the h-file, y toward
/// rank 8, z up out of the board surface. Camera frame C is OpenCV's: x right, y down, z forward.
///
///      y (rank 8)
///      ^   M3 ----- M6 ----- M2        M<id>: tags in the border (default ids)
///      |   |  a8        h8  |
///      |   M7      board    M5
///      |   |  a1        h1  |
///      |   M0 ----- M4 ----- M1
///      B------------------------> x (h-file)
///
/// (the drawing shows the default layout of board/geometry.hpp; ids and positions come from
/// BoardGeometry::tags, corners from BoardGeometry::tag_corners_B, which use the same corner
/// order as the detector, see tags.hpp.)

#include <array>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "chessarm/board/geometry.hpp"
#include "chessarm/common/expected.hpp"
#include "chessarm/vision/camera_model.hpp"
#include "chessarm/vision/tags.hpp"

namespace chessarm::vision {

/// Ids of the geometry's tags.
std::set<int> layout_ids(const board::BoardGeometry& geometry);

/// The outer corners of the 8x8 playing area in B [m] (z = 0), in the order a1, h1, h8, a8:
/// the outer corner of each of those squares.
std::array<cv::Point3d, 4> playing_area_corners_B(const board::BoardGeometry& geometry);

/// Result of locating the board.
struct BoardPose {
  Eigen::Isometry3d X_CB = Eigen::Isometry3d::Identity();  ///< board B in camera C [m]
  std::vector<int> tags_used;          ///< ids whose corners went into the final fit
  std::vector<TagRejection> rejected;  ///< detections not used, with the reason
  double rms_error_px = 0;             ///< RMS reprojection error over the fitted corners [px]
  double max_error_px = 0;             ///< worst single corner [px]
  bool manual = false;                 ///< from four user-given corners, not tags
};

enum class PoseErrorCode {
  kBadImage,     ///< empty or wrong pixel type
  kTooFewTags,   ///< fewer layout tags accepted than PoseOptions::min_tags
  kHighError,    ///< best fit still above PoseOptions::max_rms_error_px
  kBadCorners,   ///< manual corners degenerate (collinear, not convex, repeated)
  kSolveFailed,  ///< OpenCV's solver reported failure
};
using PoseError = Error<PoseErrorCode>;

struct PoseOptions {
  /// Minimum number of accepted tags. 2 by default: one tag's 4 corners span only its 25 mm
  /// edge, so its orientation is ambiguous near fronto-parallel views (apriltag#71) and an
  /// angular error is multiplied by ~10 at the far side of the board; two separated tags give
  /// 8 points with a long baseline. 1 is allowed (IPPE chooses the lower-error solution).
  int min_tags = 2;
  /// A fit above this RMS error [px] is rejected; before giving up, the tag with the largest
  /// residual is dropped and the fit repeated while at least min_tags remain (a misdetected or
  /// moved tag must not bend the pose).
  double max_rms_error_px = 2.0;
  /// @throws std::invalid_argument
  void validate() const;
};

/// Fits X_CB to already-detected tags (undistorted corners).
Expected<BoardPose, PoseError> pose_from_tags(const TagDetections& detections,
                                              const CameraModel& camera,
                                              const board::BoardGeometry& geometry,
                                              const PoseOptions& options = {});

/// Detects the geometry's tags (ids from geometry.tags) in the raw image and fits X_CB (detection + pose_from_tags).
Expected<BoardPose, PoseError> locate_board(const cv::Mat& image, const CameraModel& camera,
                                            const board::BoardGeometry& geometry,
                                            const TagDetector& detector,
                                            const PoseOptions& options = {});

/// Manual fallback: the outer corners of the 8x8 playing area (a1's outer corner, h1's, h8's,
/// a8's, in that order) as raw image pixels, with their positions in B.
/// @param corners_px   raw (distorted) image pixels [px]
/// @param corners_B    the same 4 points in B [m] (playing_area_corners_B)
Expected<BoardPose, PoseError> pose_from_corners(const std::array<cv::Point2d, 4>& corners_px,
                                                 const std::array<cv::Point3d, 4>& corners_B,
                                                 const CameraModel& camera);

/// Projects points of B into the raw image (with distortion) [px].
std::vector<cv::Point2d> project_B(const std::vector<cv::Point3d>& p_B,
                                   const Eigen::Isometry3d& X_CB, const CameraModel& camera);

/// Top-down image of the rectangle [x0, x1] x [y0, y1] of the plane z = z_m in B, `px_per_m`
/// pixels per metre, row 0 at y1 (rank 8 at the top, a-file on the left, as a diagram).
cv::Mat rectify_plane(const cv::Mat& image, const CameraModel& camera,
                      const Eigen::Isometry3d& X_CB, double x0_m, double y0_m, double x1_m,
                      double y1_m, double z_m, double px_per_m);

/// Draws tags used (green outline + id), a grid through the given points and B's axes.
void draw_pose_overlay(cv::Mat& image, const CameraModel& camera, const BoardPose& pose,
                       const TagDetections& detections, const std::vector<cv::Point3d>& grid_B,
                       int grid_n, double axis_length_m);

}  // namespace chessarm::vision
