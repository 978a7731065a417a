#include "chessarm/vision/squares.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

#include "chessarm/vision/board_pose.hpp"
#include "square_sampling.hpp"

namespace chessarm::vision {
namespace {

using board::Square;
using squares_detail::bilinear;
using squares_detail::check_image;
using squares_detail::distance;
using squares_detail::fit_gain;
using squares_detail::Gain;
using squares_detail::inside;
using squares_detail::is_light;
using squares_detail::kBlackHighlight;
using squares_detail::mode_colour;

constexpr int kRingPoints = 8;
// Rim check of a square read white (see classify): ring radius as a fraction of the smallest
// base diameter, and the fraction of its visible points that must read black. Measured with
// the play loop's camera (0.80 m high, rank 1 below it): black pieces on rank 1 read white in
// 10 of 168 cases without the check, 3 with fraction 0.5, 0 with 0.4; no regression in the
// replays and the generated sets (docs/vision_perception.md).
constexpr bool kRimCheck = true;
constexpr double kRimRadius = 0.42;
constexpr double kRimFraction = 0.4;
// Second, outer rim ring at half the smallest base diameter: straight below the
// camera a black queen's or king's lit crown (radius 0.74 / 0.66 x its base radius, 10 mm)
// covers the inner ring too; the body just outside the crown's radius still shows black.
// Measured on the two refusals of the generated set (seed 7 game 7, seed 2027 game 17): inner
// ring 10 of 16 and 4 of 16 black, outer ring 10 of 16 black in both.
constexpr double kOuterRimRadius = 0.5;
// A square read black this unsure (InferenceOptions::min_touched_confidence) also gets the rim
// check: the lit crown makes the column's median a black/white tie.
constexpr double kRimUnsure = 0.3;
constexpr int kLayers = 3;
constexpr int kPointsPerSquare = kLayers * (1 + 2 * kRingPoints);

struct Geometry {
  double column_height = 0, column_radius = 0, column_shift = 0, min_base = 0, mask_height = 0, mask_radius = 0, max_height = 0;
};

Geometry sampling_geometry(const board::BoardGeometry& g, const SquareOptions& o) {
  double h_min = 1e9, d_min = 1e9, h_max = 0, d_max = 0;
  for (const auto& p : g.pieces) {
    h_min = std::min(h_min, p.height_m);
    h_max = std::max(h_max, p.height_m);
    d_min = std::min(d_min, p.base_diameter_m);
    d_max = std::max(d_max, p.base_diameter_m);
  }
  Geometry s;
  s.column_height = o.column_height_m > 0 ? o.column_height_m : h_min / 3;
  s.column_radius = o.column_radius_m > 0 ? o.column_radius_m : 0.3 * d_min;
  // Column centre moved toward the camera by 0.15 x the smallest base (3.3 mm): measured
  // best of 0, 0.15, 0.25 over the replays and the generated set (0.25 hides too much of
  // squares behind a nearer piece at 640x360).
  s.column_shift = 0.15 * d_min;
  s.min_base = d_min;
  // Occlusion mask of a found piece: a cylinder of the widest base plus 3 mm for a piece
  // standing off-centre, as tall as the piece's measured height (Sampler::piece_height; at
  // least the shortest piece).
  s.mask_height = h_min;
  s.mask_radius = 0.5 * d_max + 0.003;
  s.max_height = h_max;
  return s;
}

// sampling_geometry, once the options and the image are checked (both passes start so).
Geometry checked_geometry(const cv::Mat& image, const CameraModel& camera,
                          const board::BoardGeometry& g, const SquareOptions& o) {
  o.validate();
  check_image(image, camera);
  return sampling_geometry(g, o);
}

// Median over `xs` of distance(x, p, shadow_ok); 1e9 for no points.
double median_distance(const std::vector<cv::Vec3d>& xs, const cv::Vec3d& p, bool shadow_ok,
                       double highlight_ok = 1.0) {
  if (xs.empty()) return 1e9;
  std::vector<double> d(xs.size());
  for (size_t i = 0; i < xs.size(); ++i) d[i] = distance(xs[i], p, shadow_ok, highlight_ok);
  const auto mid = d.begin() + static_cast<long>(d.size() / 2);
  std::nth_element(d.begin(), mid, d.end());
  return *mid;
}

struct Samples {
  std::array<cv::Vec3d, 64> colour{};
  /// The visible sample points of each square (normalised colours), for robust statistics.
  std::array<std::vector<cv::Vec3d>, 64> points{};
  std::array<double, 64> visible{};
  std::array<double, 64> depth{};
};

// The base column of every square, projected; points hidden behind an occupied nearer square
// (mask polygons from `occupied`) are skipped. Squares are processed in `order`.
class Sampler {
 public:
  Sampler(const cv::Mat& img, const CameraModel& camera, const Eigen::Isometry3d& X_CB,
          const board::BoardGeometry& g, const Geometry& sg)
      : img_(img), camera_(camera), X_CB_(X_CB), g_(g), sg_(sg) {
    std::vector<cv::Point3d> pts, centred;
    pts.reserve(std::size_t{64} * kPointsPerSquare);
    centred.reserve(std::size_t{64} * kPointsPerSquare);
    const Eigen::Vector3d eye_B = X_CB.inverse().translation();
    const auto column = [&](double cx, double cy, std::vector<cv::Point3d>* out) {
      for (int l = 0; l < kLayers; ++l) {
        const double z = 0.001 + (sg.column_height - 0.001) * l / (kLayers - 1);
        out->emplace_back(cx, cy, z);
        for (int k = 0; k < 2 * kRingPoints; ++k) {
          const double r = k < kRingPoints ? sg.column_radius : sg.column_radius / 2;
          const double a = 2 * M_PI * (k % kRingPoints) / kRingPoints + (k < kRingPoints ? 0 : 0.39);
          out->emplace_back(cx + r * std::cos(a), cy + r * std::sin(a), z);
        }
      }
    };
    for (int i = 0; i < 64; ++i) {
      const auto c = g.p_BS(Square(i));
      // The column stands on the camera side of the base centre: a ray to a base point on the
      // far side of the axis enters a piece through its top (lit, and for black lacquer a grey
      // specular disc that reads like a white piece in shadow), a ray to the near side
      // through the wall just above the base. The centred column is the fallback for a
      // square whose near side is hidden behind a nearer piece.
      Eigen::Vector2d toward(eye_B.x() - c.x, eye_B.y() - c.y);
      toward = toward.norm() > 1e-9 ? Eigen::Vector2d(toward / toward.norm()) : Eigen::Vector2d(0, 0);
      column(c.x + sg.column_shift * toward.x(), c.y + sg.column_shift * toward.y(), &pts);
      column(c.x, c.y, &centred);
      const Eigen::Vector3d p_C = X_CB * Eigen::Vector3d(c.x, c.y, 0);
      depth_[static_cast<size_t>(i)] = p_C.norm();
    }
    px_ = project_B(pts, X_CB, camera);
    px_centred_ = project_B(centred, X_CB, camera);
  }

  double depth(int i) const { return depth_[static_cast<size_t>(i)]; }
  /// The squares, nearest the camera first.
  std::array<int, 64> front_to_back() const {
    std::array<int, 64> order{};
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return depth(a) < depth(b); });
    return order;
  }

  /// Marks square i occupied by a piece `height_m` tall: its slim silhouette hides what lies
  /// behind it.
  /// The visible colours of a ring of `n` points at radius r_m around the centre of square
  /// i, 1 mm above the surface.
  std::vector<cv::Vec3d> base_ring(int i, double r_m, int n, const Gain& gain) const {
    const auto c = g_.p_BS(Square(i));
    std::vector<cv::Point3d> ring;
    for (int k = 0; k < n; ++k) {
      const double a = 2 * M_PI * k / n;
      ring.emplace_back(c.x + r_m * std::cos(a), c.y + r_m * std::sin(a), 0.001);
    }
    std::vector<cv::Vec3d> out;
    for (const auto& p : project_B(ring, X_CB_, camera_)) {
      if (!inside(img_, p) || hidden(p, depth(i))) continue;
      out.push_back(bilinear(img_, p.x, p.y) / gain.at(p.x, p.y));
    }
    return out;
  }

  void add_mask(int i, double height_m) {
    const auto c = g_.p_BS(Square(i));
    std::vector<cv::Point3d> ring;
    for (int k = 0; k < 12; ++k) {
      const double a = 2 * M_PI * k / 12;
      for (double z : {0.0, height_m}) {
        ring.emplace_back(c.x + sg_.mask_radius * std::cos(a), c.y + sg_.mask_radius * std::sin(a), z);
      }
    }
    const auto px = project_B(ring, X_CB_, camera_);
    std::vector<cv::Point2f> pf(px.begin(), px.end()), hull;
    cv::convexHull(pf, hull);
    masks_.push_back({hull, cv::boundingRect(hull), depth(i)});
  }

  static constexpr double kAxisStep = 0.004;  // [m] between the axis points below

  /// Points of square i's vertical axis from half the mask height to 1.15 x the tallest piece,
  /// kAxisStep apart (in B), and their pixels.
  std::vector<cv::Point2d> axis_pixels(int i, std::vector<cv::Point3d>* axis) const {
    const auto c = g_.p_BS(Square(i));
    for (double z = sg_.mask_height * 0.5; z <= sg_.max_height * 1.15; z += kAxisStep) {
      axis->emplace_back(c.x, c.y, z);
    }
    return project_B(*axis, X_CB_, camera_);
  }

  /// Height of the piece on square i [m]: the highest point of its axis that still shows the
  /// piece's colour. Every axis point below the top of a solid of revolution lies inside it,
  /// so it projects onto the piece itself unless a nearer piece hides it.
  template <class IsPiece>
  double piece_height(int i, const Gain& gain, IsPiece is_piece) const {
    std::vector<cv::Point3d> axis;
    const auto px = axis_pixels(i, &axis);
    double top = sg_.mask_height;
    int misses = 0;
    for (size_t k = 0; k < px.size(); ++k) {
      if (!inside(img_, px[k]) || hidden(px[k], depth(i))) break;
      if (is_piece(bilinear(img_, px[k].x, px[k].y) / gain.at(px[k].x, px[k].y))) {
        top = std::max(top, axis[k].z);
        misses = 0;
      } else if (++misses >= 2) {
        break;
      }
    }
    return top + kAxisStep;
  }

  /// For a square whose base is hidden behind a nearer piece: the highest axis point above the
  /// hidden part that shows a piece colour (a tall piece standing behind a short one) [m], or
  /// nullopt when one of the two lowest visible axis points shows no piece.
  template <class IsPiece>
  std::optional<double> hidden_piece_height(int i, const Gain& gain, IsPiece is_piece) const {
    std::vector<cv::Point3d> axis;
    const auto px = axis_pixels(i, &axis);
    std::optional<double> top;
    int misses = 0, seen = 0;
    for (size_t k = 0; k < px.size(); ++k) {
      if (!inside(img_, px[k])) break;
      if (hidden(px[k], depth(i))) continue;
      ++seen;
      if (is_piece(bilinear(img_, px[k].x, px[k].y) / gain.at(px[k].x, px[k].y))) {
        top = axis[k].z + kAxisStep;
        misses = 0;
      } else if (seen <= 2 || ++misses >= 3) {
        // A piece standing here is continuous along its axis: the first visible points just
        // above the occluder must show it (else it is a piece further back, seen past i).
        break;
      }
    }
    return top;
  }

  bool hidden(const cv::Point2d& p, double depth_limit) const {
    const cv::Point2f pf(static_cast<float>(p.x), static_cast<float>(p.y));
    for (const auto& m : masks_) {
      if (m.depth < depth_limit && m.box.contains(cv::Point(cvFloor(p.x), cvFloor(p.y))) &&
          cv::pointPolygonTest(m.hull, pf, false) >= 0) {
        return true;
      }
    }
    return false;
  }

  void sample(int i, const Gain& gain, Samples* out) const {
    sample_column(i, px_, gain, out);
    if (out->visible[static_cast<size_t>(i)] >= 0.6) return;
    Samples alt;
    sample_column(i, px_centred_, gain, &alt);
    const auto k = static_cast<size_t>(i);
    if (alt.visible[k] > out->visible[k]) {
      out->visible[k] = alt.visible[k];
      out->colour[k] = alt.colour[k];
      out->points[k] = std::move(alt.points[k]);
    }
  }

  void sample_column(int i, const std::vector<cv::Point2d>& px, const Gain& gain,
                     Samples* out) const {
    cv::Vec3d acc(0, 0, 0);
    int n = 0;
    const size_t base = static_cast<size_t>(i) * kPointsPerSquare;
    auto& pts = out->points[static_cast<size_t>(i)];
    pts.clear();
    for (size_t k = 0; k < kPointsPerSquare; ++k) {
      const cv::Point2d& p = px[base + k];
      if (!inside(img_, p)) continue;
      if (hidden(p, depth(i))) continue;
      const cv::Vec3d c = bilinear(img_, p.x, p.y) / gain.at(p.x, p.y);
      pts.push_back(c);
      acc += c;
      ++n;
    }
    out->visible[static_cast<size_t>(i)] = static_cast<double>(n) / kPointsPerSquare;
    out->colour[static_cast<size_t>(i)] = n > 0 ? acc / n : cv::Vec3d(0, 0, 0);
  }

 private:
  struct Mask {
    std::vector<cv::Point2f> hull;
    cv::Rect box;
    double depth;
  };
  const cv::Mat& img_;
  const CameraModel& camera_;
  const Eigen::Isometry3d& X_CB_;
  const board::BoardGeometry& g_;
  Geometry sg_;
  std::vector<cv::Point2d> px_, px_centred_;
  std::array<double, 64> depth_{};
  std::vector<Mask> masks_;
};

struct Prototypes {
  std::array<cv::Vec3d, 64> empty{};
  cv::Vec3d white, black;
};

}  // namespace

char to_char(SquareState s) {
  switch (s) {
    case SquareState::kEmpty: return '.';
    case SquareState::kWhite: return 'w';
    case SquareState::kBlack: return 'b';
  }
  return '?';
}

void SquareOptions::validate() const {
  if (!(column_height_m >= 0 && column_height_m < 0.2)) {
    throw std::invalid_argument("squares.column_height_m = " + std::to_string(column_height_m) +
                                ": must be in [0, 0.2) (0 = automatic)");
  }
  if (!(column_radius_m >= 0 && column_radius_m < 0.1)) {
    throw std::invalid_argument("squares.column_radius_m = " + std::to_string(column_radius_m) +
                                ": must be in [0, 0.1) (0 = automatic)");
  }
  if (!(confidence_scale > 0)) {
    throw std::invalid_argument("squares.confidence_scale = " + std::to_string(confidence_scale) +
                                ": must be > 0");
  }
}

std::string SquareObservations::to_string() const {
  std::string out;
  for (int rank = 7; rank >= 0; --rank) {
    for (int file = 0; file < 8; ++file) {
      const auto& o = (*this)[Square::at(file, rank)];
      out += o.visible_fraction > 0 ? to_char(o.state) : '?';
    }
  }
  return out;
}

std::string SquareObservations::diagram() const {
  std::string out;
  for (int rank = 7; rank >= 0; --rank) {
    out += std::to_string(rank + 1);
    for (int file = 0; file < 8; ++file) {
      const auto& o = (*this)[Square::at(file, rank)];
      out += ' ';
      out += o.visible_fraction > 0 ? to_char(o.state) : '?';
    }
    out += '\n';
  }
  out += "  a b c d e f g h\n";
  return out;
}

std::optional<SquareObservations> SquareObservations::parse(const std::string& text) {
  if (text.size() != 64) return std::nullopt;
  SquareObservations out;
  for (int i = 0; i < 64; ++i) {
    const int rank = 7 - i / 8, file = i % 8;
    auto& o = out[Square::at(file, rank)];
    switch (text[static_cast<size_t>(i)]) {
      case '.': o.state = SquareState::kEmpty; break;
      case 'w': o.state = SquareState::kWhite; break;
      case 'b': o.state = SquareState::kBlack; break;
      case '?': o.state = SquareState::kEmpty; break;
      default: return std::nullopt;
    }
    const bool seen = text[static_cast<size_t>(i)] != '?';
    o.confidence = seen ? 1.0 : 0.0;
    o.visible_fraction = seen ? 1.0 : 0.0;
  }
  return out;
}

SquareObservations SquareObservations::from_position(const board::Position& position) {
  SquareObservations out;
  for (int i = 0; i < 64; ++i) {
    const auto p = position.piece_on(Square(i));
    auto& o = out.squares[static_cast<size_t>(i)];
    o.state = !p ? SquareState::kEmpty
                 : (p->color == board::Color::kWhite ? SquareState::kWhite : SquareState::kBlack);
    o.confidence = 1.0;
    o.visible_fraction = 1.0;
  }
  return out;
}

namespace {

// Shared core: samples every square front to back and classifies against the prototypes
// (`protos` null: derive them from the image).
SquareObservations classify(const cv::Mat& image, const CameraModel& camera,
                            const Eigen::Isometry3d& X_CB, const board::BoardGeometry& geometry,
                            const SquareReference* reference, const SquareOptions& options) {
  const Geometry sg = checked_geometry(image, camera, geometry, options);
  const Gain gain = fit_gain(image, camera, X_CB, geometry);
  Sampler sampler(image, camera, X_CB, geometry, sg);

  const std::array<int, 64> order = sampler.front_to_back();

  // First pass without masks: prototypes of the empty classes from the image.
  Samples first;
  for (int i = 0; i < 64; ++i) sampler.sample(i, gain, &first);
  Prototypes protos;
  // The empty colour of each square class is the most common colour of that class in this
  // frame -- over the squares the reference knew empty when there is one: with more pieces
  // than empty squares of a class (12 white pieces on the 32 dark squares, 10 black, 10 empty)
  // the class's most common colour is a piece's base, and every white piece on a dark square
  // then reads as an empty/white tie (generated set, seed 7 game 3).
  std::vector<cv::Vec3d> light, dark, light_all, dark_all;
  for (int i = 0; i < 64; ++i) {
    const auto k = static_cast<size_t>(i);
    (is_light(i) ? light_all : dark_all).push_back(first.colour[k]);
    if (reference != nullptr && reference->known_empty[k]) {
      (is_light(i) ? light : dark).push_back(first.colour[k]);
    }
  }
  constexpr size_t kMinKnownEmpty = 4;  // fewer: the mode of a handful is no better
  if (light.size() < kMinKnownEmpty) light = light_all;
  if (dark.size() < kMinKnownEmpty) dark = dark_all;
  const cv::Vec3d light_mode = mode_colour(light, 25.0), dark_mode = mode_colour(dark, 25.0);
  for (int i = 0; i < 64; ++i) {
    const auto k = static_cast<size_t>(i);
    protos.empty[k] = (reference != nullptr && reference->known_empty[k])
                          ? reference->empty_colour[k]
                          : (is_light(i) ? light_mode : dark_mode);
  }
  // Piece prototypes: from the reference, else near-neutral ivory brighter than the light
  // squares and near-neutral black much darker than the dark squares (the sim set; a real
  // set needs a reference frame).
  const double light_sum = light_mode[0] + light_mode[1] + light_mode[2];
  const double dark_sum = dark_mode[0] + dark_mode[1] + dark_mode[2];
  protos.white = (reference != nullptr && reference->white_colour)
                     ? *reference->white_colour
                     : cv::Vec3d(0.30, 0.335, 0.365) * (1.15 * light_sum);
  protos.black = (reference != nullptr && reference->black_colour)
                     ? *reference->black_colour
                     : cv::Vec3d(1, 1, 1) * (0.25 * dark_sum / 3);

  SquareObservations out;
  Samples s;
  for (int i : order) {
    sampler.sample(i, gain, &s);
    const auto k = static_cast<size_t>(i);
    // Per class the median over the visible points of each point's distance, not the
    // distance of the mean colour: a black piece's lit, specular top seen beside its dark
    // body averages to a grey that is nearer "white piece in shadow" than black (the failure
    // of the a8 rook in the generated set); the median follows the majority of the points.
    std::array<double, 3> d = {median_distance(s.points[k], protos.empty[k], true),
                               median_distance(s.points[k], protos.white, true),
                               median_distance(s.points[k], protos.black, false, kBlackHighlight)};
    std::array<int, 3> idx = {0, 1, 2};
    std::sort(idx.begin(), idx.end(), [&](int a, int b) { return d[a] < d[b]; });
    auto& o = out.squares[k];
    o.visible_fraction = s.visible[k];
    o.state = static_cast<SquareState>(idx[0]);
    const double margin = d[idx[1]] - d[idx[0]];
    o.fit_distance = s.visible[k] > 0 ? d[idx[0]] : 0.0;
    o.confidence = (1.0 - std::exp(-margin / options.confidence_scale)) *
                   std::min(1.0, s.visible[k] / 0.3);
    if (s.visible[k] == 0) {
      o.state = SquareState::kEmpty;
      o.confidence = 0;
    }
    if (s.visible[k] < 0.3) {
      // Base hidden behind a nearer piece: a tall piece standing here still leans over the
      // squares behind it. If its axis shows a piece above the occluder, mask it like a found
      // piece, so those squares are read as hidden instead of as this piece (g8 behind a king
      // on g7 behind a pawn on g6).
      const auto h = sampler.hidden_piece_height(i, gain, [&](const cv::Vec3d& c) {
        const double dw = distance(c, protos.white, true);
        const double db = distance(c, protos.black, false, kBlackHighlight);
        const double de = std::min(distance(c, light_mode, true), distance(c, dark_mode, true));
        return std::min(dw, db) < de;
      });
      if (h) sampler.add_mask(i, *h);
    }
    if (kRimCheck && (o.state == SquareState::kWhite ||
                      (o.state == SquareState::kBlack && o.confidence < kRimUnsure))) {
      // Seen from nearly above, a black piece's flat top with the light's mirror reflection
      // covers the whole base column and is a neutral grey like ivory in shadow. The rim of
      // the base (tops are narrower than bases) still shows the black wall: if most of a
      // ring at 0.42 x the smallest base diameter reads black (40 %), the piece is black;
      // else the same on a ring at 0.5 x (right below the camera a queen's crown covers the
      // inner ring). Also run on an unsure black reading (a black/white tie of the column).
      const bool was_black = o.state == SquareState::kBlack;
      for (const double radius : {kRimRadius, kOuterRimRadius}) {
        const auto rim = sampler.base_ring(i, radius * sg.min_base, 16, gain);
        int black = 0;
        for (const auto& c : rim) {
          const double db = distance(c, protos.black, false, kBlackHighlight);
          black += db < distance(c, protos.white, true) && db < distance(c, protos.empty[k], true) ? 1 : 0;
        }
        if (rim.size() >= 8 && black >= static_cast<int>(kRimFraction * static_cast<double>(rim.size()))) {
          o.state = SquareState::kBlack;
          const double frac = static_cast<double>(black) / static_cast<double>(rim.size());
          // The rim's vote is the evidence now (the column was the lit top): its black
          // fraction, scaled by visibility like the column's confidence.
          o.confidence = std::max(was_black ? o.confidence : 0.0,
                                  frac * std::min(1.0, s.visible[k] / 0.3));
          break;
        }
      }
    }
    if (o.state != SquareState::kEmpty) {
      const cv::Vec3d& own = o.state == SquareState::kWhite ? protos.white : protos.black;
      const cv::Vec3d& other = o.state == SquareState::kWhite ? protos.black : protos.white;
      const double h = sampler.piece_height(i, gain, [&](const cv::Vec3d& c) {
        const double d_own = distance(c, own, true);
        return d_own < distance(c, other, false) && d_own < distance(c, light_mode, true) &&
               d_own < distance(c, dark_mode, true);
      });
      sampler.add_mask(i, h);
    }
  }
  return out;
}

}  // namespace

SquareObservations observe_squares(const cv::Mat& image, const CameraModel& camera,
                                   const Eigen::Isometry3d& X_CB,
                                   const board::BoardGeometry& geometry,
                                   const SquareReference* reference,
                                   const SquareOptions& options) {
  return classify(image, camera, X_CB, geometry, reference, options);
}

namespace squares_detail {

SquareReference learn_reference(const cv::Mat& image, const CameraModel& camera,
                                const Eigen::Isometry3d& X_CB,
                                const board::BoardGeometry& geometry, const SquarePieces& pieces,
                                const SquareOptions& options) {
  const Geometry sg = checked_geometry(image, camera, geometry, options);
  const Gain gain = fit_gain(image, camera, X_CB, geometry);
  Sampler sampler(image, camera, X_CB, geometry, sg);
  const std::array<int, 64> order = sampler.front_to_back();
  SquareReference ref;
  Samples s;
  cv::Vec3d white(0, 0, 0), black(0, 0, 0);
  int nw = 0, nb = 0;
  for (int i : order) {
    sampler.sample(i, gain, &s);
    const auto k = static_cast<size_t>(i);
    const auto& piece = pieces[k];
    if (!piece) {
      if (s.visible[k] > 0.3) {
        ref.known_empty[k] = true;
        ref.empty_colour[k] = s.colour[k];
      }
      continue;
    }
    sampler.add_mask(i, geometry.piece(piece->type).height_m);
    if (s.visible[k] < 0.3) continue;
    if (piece->color == board::Color::kWhite) {
      white += s.colour[k], ++nw;
    } else {
      black += s.colour[k], ++nb;
    }
  }
  if (nw > 0) ref.white_colour = white / nw;
  if (nb > 0) ref.black_colour = black / nb;
  return ref;
}

}  // namespace squares_detail

SquareReference make_reference(const cv::Mat& image, const CameraModel& camera,
                               const Eigen::Isometry3d& X_CB,
                               const board::BoardGeometry& geometry,
                               const board::Position& position, const SquareOptions& options) {
  return squares_detail::learn_reference(image, camera, X_CB, geometry, square_pieces(position), options);
}

SquarePieces square_pieces(const board::Position& position) {
  SquarePieces out{};
  for (int i = 0; i < 64; ++i) out[static_cast<size_t>(i)] = position.piece_on(Square(i));
  return out;
}

cv::Mat rectified_board(const cv::Mat& image, const CameraModel& camera,
                        const Eigen::Isometry3d& X_CB, const board::BoardGeometry& geometry,
                        int px_per_square) {
  const double L = geometry.outer_size_m();
  return rectify_plane(image, camera, X_CB, 0, 0, L, L, 0, px_per_square / geometry.square_size_m);
}

}  // namespace chessarm::vision
