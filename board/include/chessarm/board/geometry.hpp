#pragma once
/// Physical board geometry in the board frame B: squares, border, AprilTags, piece
/// dimensions, capture-tray and reserve-piece slots. Used by vision (rendering, square
/// classification, board pose from tags) and the planner (pick/place poses).
///
/// Board frame B (DESIGN.md): origin at the outer corner of the board next to a1 -- the
/// corner of the *border*, not of the a1 square -- on the playing surface; x toward the
/// h-file, y toward rank 8, z up. All lengths in metres.
///
///                         arm (behind rank 8)
///      y_B ^
///          |  +---------------------------------+
///          |  | [3]           [6]           [2] |   <- tags in the border (ids 0..7)
///          |  |   +-------------------------+   |
///          |  |   | a8                   h8 |   |  reserve    capture
///          |  |   |                         |   |  slots      tray
///          |  |[7]|        8 x 8 squares    |[5]|  (x < 0)    (x > L)
///          |  |   |                         |   |
///          |  |   | a1                   h1 |   |
///          |  |   +-------------------------+   |
///          |  | [0]           [4]           [1] |
///          |  +---------------------------------+
///          O---------------------------------------> x_B
///                         person (in front of rank 1)
///
///   L = 8 * square_size_m + 2 * border_width_m (outer side length);
///   centre of square (file f, rank r): x = border + (f + 0.5) * square, y likewise with r.
///   The board occupies z in [-thickness_m, 0]; pieces stand on z = 0.
///
/// Tag frame M<id>: origin at the tag centre on the surface (z = 0), z_M = z_B (out of the
/// printed face), x_M = x_B and y_M = y_B rotated by `yaw_rad` about z_B. With yaw 0 the tag
/// reads upright when viewed from above with x_B to the right and y_B up (its top edge
/// toward +y_B). tag_corners_B() lists the corners counter-clockwise seen from above,
/// starting at the tag's bottom-left: M-frame (-s/2,-s/2), (s/2,-s/2), (s/2,s/2), (-s/2,s/2).

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "chessarm/board/types.hpp"

namespace chessarm::board {

/// A point in metres (frame given by the name of the variable holding it, e.g. p_BS).
struct Point3 {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
};

/// One AprilTag printed in the border.
struct TagPlacement {
  int id = 0;
  double size_m = 0.025;  ///< side length of the black outer square (the detector's "tag size")
  Point3 p_BM;            ///< tag centre in B (z = 0 for a printed tag)
  double yaw_rad = 0.0;   ///< rotation of M about z_B relative to B
};

/// Physical size of one piece type (a solid of revolution for rendering and collision).
struct PieceDimensions {
  double height_m = 0.05;           ///< overall height above the surface
  double grasp_height_m = 0.03;     ///< height above the surface where the gripper closes
  double base_diameter_m = 0.025;   ///< diameter of the base disc
  double grasp_diameter_m = 0.015;  ///< diameter at the grasp height (gripper closing width)
};

/// A slot for a spare piece used for promotions.
struct ReserveSlot {
  Piece piece;
  Point3 p_B;  ///< slot centre on the surface plane (z = 0), frame B
};

/// The physical board and its surroundings. Defaults describe a 40 mm-square tournament-style
/// board; every field can be set from config, then validate() checks it.
struct BoardGeometry {
  double square_size_m = 0.040;   ///< side of one square
  double border_width_m = 0.035;  ///< width of the frame around the 8x8 squares (tags live here)
  double thickness_m = 0.012;     ///< board thickness (board occupies z in [-thickness, 0])
  /// Indexed by PieceType (pawn, knight, bishop, rook, queen, king). Defaults scaled from the
  /// FIDE Handbook C.02 "Standards of Chess Equipment" proportions (king height about 2 square
  /// sides for 40 mm squares would be too tall for the gripper; we use 75 mm, base diameter
  /// 40-50 % of the height) -- measure a real set and set these from config.
  std::array<PieceDimensions, 6> pieces = default_pieces();
  std::string tag_family = "tag36h11";
  std::vector<TagPlacement> tags = default_tags(0.040, 0.035, 0.025);
  /// Capture-tray slots (centres on z = 0 in B), used in order.
  std::vector<Point3> tray_slots_B = default_tray_slots(0.040, 0.035);
  /// Reserve pieces for promotion (centres on z = 0 in B).
  std::vector<ReserveSlot> reserve_slots = default_reserve_slots(0.040, 0.035);

  /// Checks every field; throws std::invalid_argument naming the field, the value and the
  /// rule, e.g. "board.square_size_m = -0.04: must be > 0". Checks: positive finite lengths,
  /// grasp height below piece height, base diameter < square size, tags inside the border
  /// strip without overlapping the squares or each other, unique tag ids >= 0, slots outside
  /// the board outline and at least one base diameter apart.
  void validate() const;

  /// Outer side length L of the board (squares + both borders) [m].
  double outer_size_m() const { return 8.0 * square_size_m + 2.0 * border_width_m; }
  /// Centre of square `s` on the playing surface, in B [m] (z = 0).
  Point3 p_BS(Square s) const;
  /// The square containing (x, y) in B [m], or nullopt when outside the 8x8 squares.
  std::optional<Square> square_at(double x_B, double y_B) const;
  const PieceDimensions& piece(PieceType t) const { return pieces[static_cast<int>(t)]; }
  /// The tag's 4 corners in B [m], order as in the file comment (counter-clockwise from
  /// bottom-left seen from above).
  static std::array<Point3, 4> tag_corners_B(const TagPlacement& tag);

  static std::array<PieceDimensions, 6> default_pieces();
  /// 8 tags, ids 0..7: the 4 border corners (0 at a1, 1 at h1, 2 at h8, 3 at a8) and the 4
  /// mid-edges (4 rank-1 side, 5 h-file side, 6 rank-8 side, 7 a-file side), centred in the
  /// border strip, yaw 0.
  static std::vector<TagPlacement> default_tags(double square_size_m, double border_width_m,
                                                double tag_size_m);
  /// 32 slots in 4 columns x 8 rows beside the h-file edge (x > L), 45 mm pitch, rows
  /// starting at the rank-8 end (closest to the arm).
  static std::vector<Point3> default_tray_slots(double square_size_m, double border_width_m);
  /// Beside the a-file edge (x < 0), near rank 8: per colour one queen, rook, bishop and
  /// knight plus a second queen (10 slots), 45 mm pitch.
  static std::vector<ReserveSlot> default_reserve_slots(double square_size_m,
                                                        double border_width_m);
};

}  // namespace chessarm::board
