#pragma once
/// Per-square observation: empty / white piece / black piece with a confidence, from one image
/// and the board pose.
///
/// Sampling (where to look): for each square a short column of points around the centre of a
/// piece's base, moved 0.15 x the smallest base diameter toward the camera (so the rays enter a
/// piece through its wall, not its top), from the surface up to `column_height_m`, projected
/// into the raw image with the full camera model; the centred column is the fallback where the
/// shifted one is mostly hidden. Each class is scored by the median over the points of the
/// point's colour distance (robust to a highlight or a piece top covering part of the column). Looking at the base, not at the square's outline, is what keeps tall
/// pieces in an oblique view from spilling into the squares behind them
/// (research/chess_robots.md §3.2: "systems that look at an angle sample square regions offset
/// towards the piece base"). Points hidden behind a taller piece standing nearer the camera
/// are dropped where that piece was already found (front-to-back scan, see squares.cpp).
///
/// Normalisation (robust to lighting): every sample is divided by the brightness of the board
/// border next to its square relative to the mean border brightness (removes smooth lighting
/// gradients and exposure changes), then compared with the empty appearance of its own square
/// class (light or dark), estimated from the image itself (the dominant cluster of that class)
/// or, when a reference is given, per square from a frame whose position is known.

#include <array>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "chessarm/board/geometry.hpp"
#include "chessarm/board/position.hpp"
#include "chessarm/vision/camera_model.hpp"

namespace chessarm::vision {

enum class SquareState : uint8_t { kEmpty, kWhite, kBlack };

/// '.', 'w', 'b'.
char to_char(SquareState s);

/// One square's reading.
struct SquareObservation {
  SquareState state = SquareState::kEmpty;
  /// Confidence in `state`, in [0, 1]: the margin of the best class over the second, mapped
  /// through 1 - exp(-margin / scale). Below ~0.3 the square is effectively unreadable.
  double confidence = 0.0;
  /// Fraction of the sample points that were visible (not hidden by nearer pieces, inside the
  /// image) [0, 1].
  double visible_fraction = 0.0;
  /// Colour distance of the sample points to the best-fitting class (median over the points,
  /// squares.cpp): how well the square looks like an empty square or a piece at all. Large for
  /// something that is neither (a hand). 0 when not measured (parse, from_position).
  double fit_distance = 0.0;
};

/// All 64 squares, indexed by board::Square::index() (a1 = 0 ... h8 = 63).
struct SquareObservations {
  std::array<SquareObservation, 64> squares{};

  const SquareObservation& operator[](board::Square s) const { return squares[s.index()]; }
  SquareObservation& operator[](board::Square s) { return squares[s.index()]; }
  /// 64 characters a8, b8, ..., h8, a7, ..., h1 (diagram order) of '.', 'w', 'b', and '?' for
  /// a square of which no sample point was visible (hidden behind a nearer tall piece).
  std::string to_string() const;
  /// 8 lines "8 . b . ..." from rank 8 down, then "  a b c d e f g h".
  std::string diagram() const;
  /// Parses the 64-character form of to_string(); confidence 1 ('?': 0). nullopt on bad input.
  static std::optional<SquareObservations> parse(const std::string& text);
  /// The occupancy of a position (confidence 1).
  static SquareObservations from_position(const board::Position& position);
};

/// Appearance of the board learned from one frame whose position is known (a reference frame,
/// e.g. after the arm's last move or at the start of the game).
struct SquareReference {
  /// Normalised mean colour (BGR) of each empty square; valid where `known_empty` is set.
  std::array<cv::Vec3d, 64> empty_colour{};
  std::array<bool, 64> known_empty{};
  /// Normalised mean colours of white and black pieces at their bases.
  std::optional<cv::Vec3d> white_colour, black_colour;
};

struct SquareOptions {
  /// Height of the sampled column above the surface [m]; defaults to 1/3 of the shortest
  /// piece when <= 0.
  double column_height_m = 0.0;
  /// Radius of the sampled column [m]; defaults to 0.3 x the smallest base diameter when <= 0.
  double column_radius_m = 0.0;
  /// Colour distance [grey levels] at which the confidence reaches 1 - 1/e.
  double confidence_scale = 12.0;
  /// @throws std::invalid_argument
  void validate() const;
};

/// Reads the 64 squares from a raw image.
/// @param image   BGR (CV_8UC3) image of `camera`
/// @param X_CB    board pose: board frame B in camera frame C [m]
/// @param reference  optional appearance learned from a frame with known position
/// @throws std::invalid_argument for a bad image type or options.
SquareObservations observe_squares(const cv::Mat& image, const CameraModel& camera,
                                   const Eigen::Isometry3d& X_CB,
                                   const board::BoardGeometry& geometry,
                                   const SquareReference* reference = nullptr,
                                   const SquareOptions& options = {});

/// Learns a reference from an image whose position is known.
SquareReference make_reference(const cv::Mat& image, const CameraModel& camera,
                               const Eigen::Isometry3d& X_CB,
                               const board::BoardGeometry& geometry,
                               const board::Position& position, const SquareOptions& options = {});

/// Which piece stands on each square, indexed by board::Square::index() (a position's
/// occupancy, or the simulated world's ground truth).
using SquarePieces = std::array<std::optional<board::Piece>, 64>;

/// The occupancy of `position` as SquarePieces.
SquarePieces square_pieces(const board::Position& position);

struct LyingOptions {
  /// How far a standing piece may stand off its square centre [m]: its predicted silhouette
  /// grows by this much.
  double placement_tolerance_m = 0.003;
  /// How far off its square centre a standing piece is looked for [m] (occupancy accepts a
  /// quarter square): the standing silhouettes and the base ring move to the offset whose base
  /// ring shows the least board.
  double placement_search_m = 0.010;
  /// Fraction of the tested body points of the best lying hypothesis that must show the
  /// piece's colour for the piece to be reported lying.
  double min_hit_fraction = 0.8;
  /// Fewest body points outside every standing silhouette for a hypothesis to be scored.
  int min_points = 4;
  /// Base ring (see lying_scores): the fraction of its visible points that must show the
  /// board, and the fewest visible points for it to count.
  double min_base_board_fraction = 0.2;
  int min_base_points = 8;
  /// Whole-shape fit (see lying_scores): how much better, as a fraction of the piece's pixels,
  /// the best lying placement must fit than the best standing one.
  double min_shape_gain = 0.1;
  /// @throws std::invalid_argument naming the field.
  void validate() const;
};

/// The best "lying on its side" hypothesis for one occupied square.
struct LyingScore {
  board::Square square;
  /// Direction in which the top of the lying piece points, from +x_B toward +y_B [rad].
  double yaw_rad = 0.0;
  int hits = 0;    ///< body points showing the piece's colour
  int points = 0;  ///< body points tested (outside every standing piece's silhouette)
  double fraction() const { return points > 0 ? static_cast<double>(hits) / points : 0.0; }
  int base_points = 0;  ///< visible points of the base ring
  int base_board = 0;   ///< base ring points showing the board
  /// The whole-shape fit, where it ran (see lying_scores): (mismatched pixels of the best
  /// standing placement - of the best lying one) / the piece's pixels; NaN where it did not.
  double shape_gain = std::numeric_limits<double>::quiet_NaN();
  /// Whether these scores say the piece lies (either test, thresholds from `options`).
  bool lying(const LyingOptions& options) const;
};

/// For every occupied square of `pieces`, the yaw at which a piece of that type and colour
/// lying on its side with its middle on the square centre best explains the image. Each
/// hypothesis is tested at points inside the lying body (its axis, at the height of the base
/// radius, and its base disc) whose pixels lie outside the predicted silhouette of every
/// standing piece of `pieces` (a cylinder of the base radius up to 0.16 x the height, then
/// 0.85 x the base radius -- 1.2 x for a knight's head -- up to the height, both grown by
/// `placement_tolerance_m`): a piece standing where `pieces` says can never cover those
/// pixels, a lying one must. Squares without any testable point have points == 0.
/// Second test, the base ring: 24 ground points at (base radius - tolerance - 1 mm) around
/// the square centre, not inside another piece's silhouette. All of them are under a standing
/// piece's base; beside a lying piece's body some show the board (it catches a short piece
/// lying toward an oblique camera, whose body hides inside the standing silhouette).
/// A square either test flags is searched for the piece standing up to `placement_search_m`
/// off centre (the rings' fit); where one is found, the piece's whole shape decides: its solid
/// ray-cast standing at every offset of the search and lying at 24 yaws with its base from its
/// middle on the centre to tipped over its base's rim, each silhouette compared with the
/// pixels that show its colour (other pieces standing on their centres hide what is behind
/// them). It lies when lying fits better by `min_shape_gain` of its pixels; else it stands off
/// centre and every square is scored again with its silhouettes moved.
/// @param X_CB  board pose: board frame B in camera frame C [m]
/// @throws std::invalid_argument for a bad image or options.
std::vector<LyingScore> lying_scores(const cv::Mat& image, const CameraModel& camera,
                                     const Eigen::Isometry3d& X_CB,
                                     const board::BoardGeometry& geometry,
                                     const SquarePieces& pieces, const LyingOptions& options = {});

/// The squares of `pieces` whose piece lies on its side instead of standing (the scores of
/// lying_scores for which LyingScore::lying holds), nearest to the camera first.
std::vector<LyingScore> find_lying_pieces(const cv::Mat& image, const CameraModel& camera,
                                          const Eigen::Isometry3d& X_CB,
                                          const board::BoardGeometry& geometry,
                                          const SquarePieces& pieces,
                                          const LyingOptions& options = {});

/// The top-down rectified image of the playing area plus its border, `px_per_square` pixels per
/// square, rank 8 at the top and the a-file on the left (a diagram view).
cv::Mat rectified_board(const cv::Mat& image, const CameraModel& camera,
                        const Eigen::Isometry3d& X_CB, const board::BoardGeometry& geometry,
                        int px_per_square = 48);

}  // namespace chessarm::vision
