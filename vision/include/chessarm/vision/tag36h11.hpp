#pragma once
/// The tag36h11 AprilTag family's printed patterns, taken from the real codes shipped with
/// libapriltag 3.3 (`tag36h11_create()`), for rendering.
///
/// Layout of one tag (10 x 10 cells; AprilTag 3 paper, Krogius et al. IROS 2019, and
/// apriltag_to_image() in apriltag.c): a 1-cell white outer ring, a 1-cell black ring, and the
/// 6 x 6 data bits inside. The detector's "tag size" is the side of the black square (8 cells).
///
///      col 0 1 2 ......... 9
///   row 0  W W W W W W W W W W
///       1  W B B B B B B B B W
///       2  W B d d d d d d B W      d = data bit (white = 1), bit i of the 36-bit code
///       .  W B d . . . . d B W          (most significant first) at cell
///       7  W B d d d d d d B W          (bit_x[i] + 1, bit_y[i] + 1)
///       8  W B B B B B B B B W
///       9  W W W W W W W W W W
///
/// Row 0 is the top of the tag as printed (the tag frame's -y side, board/geometry.hpp's +y_M).

#include <array>

namespace chessarm::vision {

/// Cells of one tag: white[row][col], row 0 at the top, col 0 at the left.
struct TagPattern {
  std::array<std::array<bool, 10>, 10> white{};
};

/// Number of ids in tag36h11 (587).
int tag36h11_size();

/// The pattern of tag `id`. @throws std::invalid_argument when id is outside [0, 587).
TagPattern tag36h11_pattern(int id);

}  // namespace chessarm::vision
