#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "chessarm/vision/board_pose.hpp"
#include "chessarm/vision/squares.hpp"
#include "lying_shape.hpp"
#include "square_sampling.hpp"

namespace chessarm::vision {
namespace {

using board::Square;
using squares_detail::bilinear;
using squares_detail::check_image;
using squares_detail::colour_prototypes;
using squares_detail::distance;
using squares_detail::fit_gain;
using squares_detail::Gain;
using squares_detail::inside;
using squares_detail::is_light;
using squares_detail::kBlackHighlight;
using squares_detail::learn_reference;

// lying_scores: a base ring point counts as board when its distance to the square's empty
// colour is this many times smaller than to the piece's colour (measured in
// docs/vision_perception.md, "A piece lying on its own square").
constexpr double kBaseBoardMargin = 2.0;

// lying_scores: a piece is taken to stand off its centre only where its two rings fit this
// well (board fraction of the base ring plus own-colour fraction of the outer ring): every
// upright piece 6-10 mm off scored 0, lying pieces up to 0.35, the ambiguous ones 0 to 0.04.
constexpr double kStandingCost = 0.06;

}  // namespace

void LyingOptions::validate() const {
  if (!(placement_tolerance_m >= 0 && placement_tolerance_m < 0.02)) {
    throw std::invalid_argument("lying.placement_tolerance_m = " +
                                std::to_string(placement_tolerance_m) + ": must be in [0, 0.02)");
  }
  if (!(placement_search_m >= 0 && placement_search_m <= 0.02)) {
    throw std::invalid_argument("lying.placement_search_m = " +
                                std::to_string(placement_search_m) + ": must be in [0, 0.02]");
  }
  if (!(min_hit_fraction > 0 && min_hit_fraction <= 1)) {
    throw std::invalid_argument("lying.min_hit_fraction = " + std::to_string(min_hit_fraction) +
                                ": must be in (0, 1]");
  }
  if (!(min_base_board_fraction > 0 && min_base_board_fraction <= 1)) {
    throw std::invalid_argument("lying.min_base_board_fraction = " +
                                std::to_string(min_base_board_fraction) + ": must be in (0, 1]");
  }
  if (!(min_shape_gain >= 0 && min_shape_gain <= 1)) {
    throw std::invalid_argument("lying.min_shape_gain = " + std::to_string(min_shape_gain) +
                                ": must be in [0, 1]");
  }
  if (min_base_points < 1) {
    throw std::invalid_argument("lying.min_base_points = " + std::to_string(min_base_points) +
                                ": must be >= 1");
  }
  if (min_points < 1) {
    throw std::invalid_argument("lying.min_points = " + std::to_string(min_points) +
                                ": must be >= 1");
  }
}

namespace {

struct Silhouette {
  std::vector<cv::Point2f> hull;
  cv::Rect box;
};

// Image regions a piece standing on its square (within the placement tolerance) can cover: per
// piece two cylinders bounding its solid, base and body (see lying_scores).
std::vector<Silhouette> standing_silhouettes(const SquarePieces& pieces, const CameraModel& camera,
                                             const Eigen::Isometry3d& X_CB,
                                             const board::BoardGeometry& g,
                                             const std::array<Eigen::Vector2d, 64>& offsets,
                                             double tolerance_m) {
  std::vector<Silhouette> out;
  for (int i = 0; i < 64; ++i) {
    const auto& piece = pieces[static_cast<size_t>(i)];
    if (!piece) continue;
    const auto& d = g.piece(piece->type);
    const double R = 0.5 * d.base_diameter_m, H = d.height_m;
    // Body radius bound above the base: 0.85 R covers every Staunton profile's neck, crown and
    // top; a knight's head and snout reach 1.2 R.
    const double body = piece->type == board::PieceType::kKnight ? 1.2 : 0.85;
    const auto nominal = g.p_BS(Square(i));
    const Eigen::Vector2d c =
        Eigen::Vector2d(nominal.x, nominal.y) + offsets[static_cast<size_t>(i)];
    const std::array<std::array<double, 3>, 2> cylinders = {
        {{R + tolerance_m, 0.0, 0.16 * H}, {body * R + tolerance_m, 0.16 * H, H + 0.001}}};
    for (const auto& [r, z0, z1] : cylinders) {
      std::vector<cv::Point3d> ring;
      for (int k = 0; k < 24; ++k) {
        const double a = 2 * M_PI * k / 24;
        for (double z : {z0, z1}) ring.emplace_back(c.x() + r * std::cos(a), c.y() + r * std::sin(a), z);
      }
      const auto px = project_B(ring, X_CB, camera);
      std::vector<cv::Point2f> pf(px.begin(), px.end()), hull;
      cv::convexHull(pf, hull);
      out.push_back({hull, cv::boundingRect(hull)});
    }
  }
  return out;
}

bool in_silhouette(const std::vector<Silhouette>& silhouettes, const cv::Point2d& p) {
  const cv::Point2f pf(static_cast<float>(p.x), static_cast<float>(p.y));
  return std::any_of(silhouettes.begin(), silhouettes.end(), [&](const Silhouette& s) {
    return s.box.contains(cv::Point(cvFloor(p.x), cvFloor(p.y))) &&
           cv::pointPolygonTest(s.hull, pf, false) >= 0;
  });
}

// Points inside a piece of dimensions d lying on its side (resting on its base rim, so its axis
// is R above the board) with its middle at c and its top toward yaw: the axis from the base to
// 0.9 of the height (a rook's top is hollow above that), and a ring inside the base disc.
std::vector<cv::Point3d> lying_body(const board::Point3& c, const board::PieceDimensions& d,
                                    double yaw) {
  const double R = 0.5 * d.base_diameter_m, H = d.height_m;
  const Eigen::Vector2d u(std::cos(yaw), std::sin(yaw)), v(-u.y(), u.x());
  const Eigen::Vector2d base = Eigen::Vector2d(c.x, c.y) - 0.5 * H * u;
  std::vector<cv::Point3d> out;
  for (double t = 0.02 * H; t <= 0.9 * H; t += 0.002) {
    const Eigen::Vector2d p = base + t * u;
    out.emplace_back(p.x(), p.y(), R);
  }
  const Eigen::Vector2d disc = base + 0.05 * H * u;
  for (int k = 0; k < 8; ++k) {
    const double a = 2 * M_PI * k / 8;
    const Eigen::Vector2d p = disc + 0.75 * R * std::cos(a) * v;
    out.emplace_back(p.x(), p.y(), R + 0.75 * R * std::sin(a));
  }
  return out;
}

}  // namespace

bool LyingScore::lying(const LyingOptions& o) const {
  return shape_gain > o.min_shape_gain || (points >= o.min_points && fraction() >= o.min_hit_fraction) ||
         (base_points >= o.min_base_points &&
          base_board >= o.min_base_board_fraction * base_points);
}

std::vector<LyingScore> lying_scores(const cv::Mat& image, const CameraModel& camera,
                                     const Eigen::Isometry3d& X_CB,
                                     const board::BoardGeometry& geometry,
                                     const SquarePieces& pieces, const LyingOptions& options) {
  options.validate();
  check_image(image, camera);
  const SquareOptions square_options;
  const SquareReference ref = learn_reference(image, camera, X_CB, geometry, pieces, square_options);
  const Gain gain = fit_gain(image, camera, X_CB, geometry);
  // Colour prototypes: the dominant colour of the known empty squares of each class, the pieces'.
  const auto colours = colour_prototypes(ref);
  if (!colours) return {};
  const auto shows = [&](const cv::Vec3d& x, board::Color colour) {
    return colours->shows_piece(x, colour);
  };
  // A base ring point shows the board only when it is twice as near its square's empty colour
  // as the piece's: a standing piece's wall in deep self-shadow or a black piece's lit lacquer
  // at the ground came within 1x of the board (7 of 24 ring points, strong side light).
  const auto board_colour = [&](const cv::Vec3d& x, board::Color colour, bool light_square) {
    const double dw = distance(x, colours->white, true);
    const double db = distance(x, colours->black, false, kBlackHighlight);
    const double de = distance(x, light_square ? colours->light : colours->dark, true);
    return kBaseBoardMargin * de < (colour == board::Color::kWhite ? dw : db);
  };
  // Index of each occupied square's two silhouettes in `silhouettes` (in square order).
  std::array<int, 64> silhouette_index{};
  for (int i = 0, n = 0; i < 64; ++i) {
    if (pieces[static_cast<size_t>(i)]) silhouette_index[static_cast<size_t>(i)] = n++;
  }
  // The base ring of square i's piece standing at offset o from the square centre: its points
  // visible past every other piece's silhouette, and those showing the board.
  constexpr int kBaseRingPoints = 24;
  const auto base_ring = [&](int i, const Eigen::Vector2d& o,
                             const std::vector<Silhouette>& silhouettes) {
    const auto& piece = pieces[static_cast<size_t>(i)];
    const auto c = geometry.p_BS(Square(i));
    const double R = 0.5 * geometry.piece(piece->type).base_diameter_m;
    const double rho = std::max(0.3 * R, R - options.placement_tolerance_m - 0.001);
    std::vector<cv::Point3d> ring;
    for (int k = 0; k < kBaseRingPoints; ++k) {
      const double a = 2 * M_PI * k / kBaseRingPoints;
      ring.emplace_back(c.x + o.x() + rho * std::cos(a), c.y + o.y() + rho * std::sin(a), 0.001);
    }
    const auto own = silhouettes.begin() + 2 * static_cast<long>(silhouette_index[static_cast<size_t>(i)]);
    std::pair<int, int> visible_board{0, 0};
    for (const auto& p : project_B(ring, X_CB, camera)) {
      if (!inside(image, p)) continue;
      bool hidden = false;
      for (auto it = silhouettes.begin(); it != silhouettes.end() && !hidden; ++it) {
        if (it == own || it == own + 1) continue;
        hidden = it->box.contains(cv::Point(cvFloor(p.x), cvFloor(p.y))) &&
                 cv::pointPolygonTest(it->hull, cv::Point2f(static_cast<float>(p.x), static_cast<float>(p.y)), false) >= 0;
      }
      if (hidden) continue;
      ++visible_board.first;
      visible_board.second += board_colour(bilinear(image, p.x, p.y) / gain.at(p.x, p.y), piece->color, is_light(i)) ? 1 : 0;
    }
    return visible_board;
  };
  // The outer ring of square i's piece standing at offset o: ground points just outside its
  // grown base, visible past every silhouette (its own moved to o); the number of them, and of
  // those showing the piece's colour.
  const auto outer_ring = [&](int i, const Eigen::Vector2d& o,
                              const std::vector<Silhouette>& others) {
    const auto& piece = pieces[static_cast<size_t>(i)];
    const auto c = geometry.p_BS(Square(i));
    SquarePieces alone{};
    alone[static_cast<size_t>(i)] = piece;
    std::array<Eigen::Vector2d, 64> at;
    at.fill(Eigen::Vector2d::Zero());
    at[static_cast<size_t>(i)] = o;
    const auto own =
        standing_silhouettes(alone, camera, X_CB, geometry, at, options.placement_tolerance_m);
    const double R = 0.5 * geometry.piece(piece->type).base_diameter_m;
    const double rho = R + options.placement_tolerance_m + 0.003;
    std::vector<cv::Point3d> ring;
    for (int k = 0; k < kBaseRingPoints; ++k) {
      const double a = 2 * M_PI * k / kBaseRingPoints;
      ring.emplace_back(c.x + o.x() + rho * std::cos(a), c.y + o.y() + rho * std::sin(a), 0.001);
    }
    const auto skip = others.begin() + 2 * static_cast<long>(silhouette_index[static_cast<size_t>(i)]);
    std::pair<int, int> visible_piece{0, 0};
    for (const cv::Point3d& point : ring) {
      if (!geometry.square_at(point.x, point.y)) continue;
      const cv::Point2d p = project_B({point}, X_CB, camera).front();
      if (!inside(image, p) || in_silhouette(own, p)) continue;
      bool hidden = false;
      for (auto it = others.begin(); it != others.end() && !hidden; ++it) {
        if (it == skip || it == skip + 1) continue;
        hidden = it->box.contains(cv::Point(cvFloor(p.x), cvFloor(p.y))) &&
                 cv::pointPolygonTest(it->hull, cv::Point2f(static_cast<float>(p.x), static_cast<float>(p.y)), false) >= 0;
      }
      if (hidden) continue;
      ++visible_piece.first;
      visible_piece.second += shows(bilinear(image, p.x, p.y) / gain.at(p.x, p.y), piece->color) ? 1 : 0;
    }
    return visible_piece;
  };
  // Where piece i stands: the offset within options.placement_search_m that best explains the
  // image as a standing piece -- least board on its base ring plus least of its colour just
  // outside it (the mean of all offsets that tie); zero when none fits.
  std::array<Eigen::Vector2d, 64> offsets;
  offsets.fill(Eigen::Vector2d::Zero());
  const auto nominal =
      standing_silhouettes(pieces, camera, X_CB, geometry, offsets, options.placement_tolerance_m);
  const auto standing_offset = [&](int i) {
    const double step = 0.002, reach = options.placement_search_m;
    const int steps = static_cast<int>(std::floor(reach / step + 1e-9));
    double best_cost = 3.0;
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    int ties = 0;
    for (int ix = -steps; ix <= steps; ++ix) {
      for (int iy = -steps; iy <= steps; ++iy) {
        const Eigen::Vector2d o(step * ix, step * iy);
        if (o.norm() > reach + 1e-9) continue;
        const auto [visible, board_points] = base_ring(i, o, nominal);
        if (visible < options.min_base_points) continue;
        const auto [outside, own_colour] = outer_ring(i, o, nominal);
        const double cost = static_cast<double>(board_points) / visible +
                            (outside > 0 ? static_cast<double>(own_colour) / outside : 0.0);
        if (cost < best_cost - 1e-12) {
          best_cost = cost, sum = o, ties = 1;
        } else if (cost <= best_cost + 1e-12) {
          sum += o, ++ties;
        }
      }
    }
    return ties > 0 && best_cost <= kStandingCost ? Eigen::Vector2d(sum / ties)
                                                  : Eigen::Vector2d::Zero();
  };
  const auto score_all = [&](const std::vector<Silhouette>& silhouettes) {
  std::vector<LyingScore> out;
  constexpr int kYaws = 24;
  for (int i = 0; i < 64; ++i) {
    const auto& piece = pieces[static_cast<size_t>(i)];
    if (!piece) continue;
    LyingScore best;
    best.square = Square(i);
    for (int y = 0; y < kYaws; ++y) {
      const double yaw = 2 * M_PI * y / kYaws - M_PI;
      const auto body = lying_body(geometry.p_BS(Square(i)), geometry.piece(piece->type), yaw);
      LyingScore s;
      s.square = Square(i);
      s.yaw_rad = yaw;
      const auto px = project_B(body, X_CB, camera);
      for (size_t q = 0; q < px.size(); ++q) {
        const cv::Point2d& p = px[q];
        // Off the squares lie the border and its tags (black and white, like pieces).
        if (!geometry.square_at(body[q].x, body[q].y)) continue;
        if (!inside(image, p) || in_silhouette(silhouettes, p)) continue;
        ++s.points;
        s.hits += shows(bilinear(image, p.x, p.y) / gain.at(p.x, p.y), piece->color) ? 1 : 0;
      }
      const bool scored = s.points >= options.min_points;
      const bool best_scored = best.points >= options.min_points;
      if ((scored && !best_scored) ||
          (scored == best_scored && (s.fraction() > best.fraction() ||
                                     (s.fraction() == best.fraction() && s.points > best.points)))) {
        best = s;
      }
    }
    // The base ring around where the piece stands: every point of it is under a standing
    // piece's solid, so none can show the board, unless the piece lies (the ring points beside
    // its body show the board).
    const auto [visible, board_points] = base_ring(i, offsets[static_cast<size_t>(i)], silhouettes);
    best.base_points = visible;
    best.base_board = board_points;
    out.push_back(best);
  }
  return out;
  };
  // Pieces standing where `pieces` says score as standing; only a square that scores lying is
  // searched for an off-centre standing piece (the search costs ~30x the scoring), and then
  // every square is scored again with that piece's silhouettes moved.
  std::vector<LyingScore> out = score_all(nominal);
  std::array<bool, 64> searched{};
  std::array<double, 64> shape_gain;
  shape_gain.fill(std::numeric_limits<double>::quiet_NaN());
  for (bool moved = true; moved;) {
    moved = false;
    for (const LyingScore& sc : out) {
      const auto k = static_cast<size_t>(sc.square.index());
      if (searched[k] || !sc.lying(options)) continue;
      searched[k] = true;
      const Eigen::Vector2d o = standing_offset(sc.square.index());
      if (o == Eigen::Vector2d::Zero()) continue;
      // The rings fit it standing off centre; its whole shape decides.
      const board::Color colour = pieces[k]->color;
      shape_gain[k] = lying_detail::fit_shape(
                          image, camera, X_CB, geometry, pieces, sc.square,
                          options.placement_search_m,
                          [&](int u, int v) {
                            return shows(bilinear(image, u, v) / gain.at(u, v), colour);
                          })
                          .gain();
      if (shape_gain[k] > options.min_shape_gain) continue;
      offsets[k] = o;
      moved = true;
    }
    if (moved) {
      out = score_all(standing_silhouettes(pieces, camera, X_CB, geometry, offsets,
                                           options.placement_tolerance_m));
    }
  }
  for (LyingScore& sc : out) sc.shape_gain = shape_gain[static_cast<size_t>(sc.square.index())];
  return out;
}

std::vector<LyingScore> find_lying_pieces(const cv::Mat& image, const CameraModel& camera,
                                          const Eigen::Isometry3d& X_CB,
                                          const board::BoardGeometry& geometry,
                                          const SquarePieces& pieces,
                                          const LyingOptions& options) {
  std::vector<LyingScore> out;
  for (const LyingScore& s : lying_scores(image, camera, X_CB, geometry, pieces, options)) {
    if (s.lying(options)) {
      out.push_back(s);
    }
  }
  const Eigen::Vector3d eye_B = X_CB.inverse().translation();
  const auto range = [&](const LyingScore& s) {
    const auto c = geometry.p_BS(s.square);
    return (Eigen::Vector3d(c.x, c.y, 0) - eye_B).norm();
  };
  std::sort(out.begin(), out.end(),
            [&](const LyingScore& a, const LyingScore& b) { return range(a) < range(b); });
  return out;
}

}  // namespace chessarm::vision
