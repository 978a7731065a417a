#include "chessarm/vision/squares.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

#include "chessarm/vision/board_pose.hpp"

namespace chessarm::vision {
namespace {

using board::Square;

constexpr int kRingPoints = 8;
// A black piece may look up to this much brighter than its prototype at no cost: lacquer
// reflects the light (a neutral specular highlight on a near-zero albedo) and a lit top is
// brighter than the reference's bases. Measured: lit tops and highlights of black pieces
// read 1.5-2.9x the black prototype in the generated set, while ivory in self-shadow stays
// above ~3x it, and the remaining overlap is settled by chromaticity (ivory vs neutral).
constexpr double kBlackHighlight = 2.5;
// Rim check of a square read white (see classify): ring radius as a fraction of the smallest
// base diameter, and the fraction of its visible points that must read black. Measured with
// the play loop's camera (0.80 m high, rank 1 below it): black pieces on rank 1 read white in
// 10 of 168 cases without the check, 3 with fraction 0.5, 0 with 0.4; no regression in the
// replays and the generated sets (docs/vision_perception.md).
constexpr bool kRimCheck = true;
constexpr double kRimRadius = 0.42;
constexpr double kRimFraction = 0.4;
// Second, outer rim ring (session 4) at half the smallest base diameter: straight below the
// camera a black queen's or king's lit crown (radius 0.74 / 0.66 x its base radius, 10 mm)
// covers the inner ring too; the body just outside the crown's radius still shows black.
// Measured on the two refusals of the generated set (seed 7 game 7, seed 2027 game 17): inner
// ring 10 of 16 and 4 of 16 black, outer ring 10 of 16 black in both.
constexpr double kOuterRimRadius = 0.5;
// A square read black this unsure (InferenceOptions::min_touched_confidence) also gets the rim
// check: the lit crown makes the column's median a black/white tie.
constexpr double kRimUnsure = 0.3;
constexpr int kLayers = 3;
// lying_scores: a base ring point counts as board when its distance to the square's empty
// colour is this many times smaller than to the piece's colour (measured in
// docs/vision_perception.md, session 5).
constexpr double kBaseBoardMargin = 2.0;
constexpr int kPointsPerSquare = kLayers * (1 + 2 * kRingPoints);

bool is_light(int index) { return ((index & 7) + (index >> 3)) % 2 == 1; }  // a1 is dark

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

// Feature distance between a sample colour x and a prototype p (both BGR, normalised):
// chromaticity difference (x / sum(x)) scaled to "grey levels", plus the brightness ratio
// in log units. `shadow_ok`: being up to 2.5x darker than the prototype is free (a cast
// shadow keeps chromaticity and lowers brightness -- an empty square in a piece's shadow).
// `highlight_ok` > 1: being up to that factor brighter is free (a black piece's specular
// highlight or lit top).
double distance(const cv::Vec3d& x, const cv::Vec3d& p, bool shadow_ok, double highlight_ok = 1.0) {
  const double sx = std::max(1.0, x[0] + x[1] + x[2]);
  const double sp = std::max(1.0, p[0] + p[1] + p[2]);
  double dc = 0;
  for (int k = 0; k < 3; ++k) dc += std::pow(x[k] / sx - p[k] / sp, 2);
  dc = std::sqrt(dc) * 1000.0;
  double lr = std::log(sx / sp);
  if (shadow_ok && lr < 0) lr = std::min(0.0, lr + std::log(2.5));
  if (highlight_ok > 1 && lr > 0) lr = std::max(0.0, lr - std::log(highlight_ok));
  const double db = std::abs(lr) * 100.0;
  return std::sqrt(dc * dc + db * db);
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

cv::Vec3d bilinear(const cv::Mat& img, double u, double v) {
  const int x0 = static_cast<int>(std::floor(u)), y0 = static_cast<int>(std::floor(v));
  const double fx = u - x0, fy = v - y0;
  const auto at = [&](int x, int y) {
    const auto& p = img.at<cv::Vec3b>(y, x);
    return cv::Vec3d(p[0], p[1], p[2]);
  };
  return (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x0 + 1, y0)) +
         fy * ((1 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1));
}

bool inside(const cv::Mat& img, const cv::Point2d& p) {
  return p.x >= 0 && p.y >= 0 && p.x < img.cols - 1 && p.y < img.rows - 1;
}

// Brightness gain of the light over the image, from the board border (never occupied): an
// affine model a + b u + c v of the border's grey level, fitted with 3 rounds of MAD outlier
// rejection (pieces leaning over the border, tags), returned as model / mean(model).
struct Gain {
  double a = 1, b = 0, c = 0, mean = 1;
  double at(double u, double v) const {
    return std::clamp((a + b * u + c * v) / mean, 0.2, 5.0);
  }
};

Gain fit_gain(const cv::Mat& img, const CameraModel& camera, const Eigen::Isometry3d& X_CB,
              const board::BoardGeometry& g) {
  const double w = g.border_width_m, L = g.outer_size_m(), m = w / 2;
  std::vector<cv::Point3d> pts;
  const double step = 0.008;
  auto near_tag = [&](double x, double y) {
    for (const auto& t : g.tags) {
      if (std::hypot(x - t.p_BM.x, y - t.p_BM.y) < 0.8 * t.size_m) return true;
    }
    return false;
  };
  for (double s = m; s <= L - m + 1e-9; s += step) {
    for (const auto& p : {cv::Point2d(s, m), cv::Point2d(s, L - m), cv::Point2d(m, s),
                          cv::Point2d(L - m, s)}) {
      if (!near_tag(p.x, p.y)) pts.emplace_back(p.x, p.y, 0);
    }
  }
  const auto px = project_B(pts, X_CB, camera);
  std::vector<double> u, v, y;
  for (const auto& p : px) {
    if (!inside(img, p)) continue;
    const cv::Vec3d c = bilinear(img, p.x, p.y);
    u.push_back(p.x);
    v.push_back(p.y);
    y.push_back(c[0] + c[1] + c[2]);
  }
  Gain gain;
  if (y.size() < 12) return gain;
  std::vector<bool> use(y.size(), true);
  for (int round = 0; round < 3; ++round) {
    cv::Mat A(0, 3, CV_64F), rhs(0, 1, CV_64F);
    for (size_t i = 0; i < y.size(); ++i) {
      if (!use[i]) continue;
      A.push_back(cv::Mat((cv::Mat_<double>(1, 3) << 1.0, u[i], v[i])));
      rhs.push_back(y[i]);
    }
    if (A.rows < 6) break;
    cv::Mat sol;
    cv::solve(A, rhs, sol, cv::DECOMP_SVD);
    gain.a = sol.at<double>(0);
    gain.b = sol.at<double>(1);
    gain.c = sol.at<double>(2);
    std::vector<double> res;
    for (size_t i = 0; i < y.size(); ++i) {
      res.push_back(std::abs(y[i] - (gain.a + gain.b * u[i] + gain.c * v[i])));
    }
    std::vector<double> sorted = res;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2),
                     sorted.end());
    const double mad = sorted[sorted.size() / 2];
    for (size_t i = 0; i < y.size(); ++i) use[i] = res[i] <= 3.0 * 1.4826 * mad + 6.0;
  }
  double sum = 0;
  int n = 0;
  for (size_t i = 0; i < y.size(); ++i) {
    sum += gain.a + gain.b * u[i] + gain.c * v[i];
    ++n;
  }
  gain.mean = sum / n;
  if (!(gain.mean > 1.0)) gain = Gain{};
  return gain;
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

// The dominant colour of one square class: the sample with the most others within `radius`.
cv::Vec3d mode_colour(const std::vector<cv::Vec3d>& xs, double radius) {
  size_t best = 0;
  int best_n = -1;
  for (size_t i = 0; i < xs.size(); ++i) {
    int n = 0;
    for (const auto& y : xs) n += distance(xs[i], y, false) < radius ? 1 : 0;
    if (n > best_n) best_n = n, best = i;
  }
  // Average the cluster for a less noisy prototype.
  cv::Vec3d acc(0, 0, 0);
  int n = 0;
  for (const auto& y : xs) {
    if (distance(xs[best], y, false) < radius) acc += y, ++n;
  }
  return n > 0 ? acc / n : xs[best];
}

struct Prototypes {
  std::array<cv::Vec3d, 64> empty{};
  cv::Vec3d white, black;
};

void check_image(const cv::Mat& image, const CameraModel& camera) {
  if (image.empty() || image.type() != CV_8UC3) {
    throw std::invalid_argument("observe_squares: image must be a non-empty 8-bit BGR image");
  }
  if (image.cols != camera.width_px || image.rows != camera.height_px) {
    throw std::invalid_argument("observe_squares: image is " + std::to_string(image.cols) + "x" +
                                std::to_string(image.rows) + " but the camera model is " +
                                std::to_string(camera.width_px) + "x" +
                                std::to_string(camera.height_px));
  }
}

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
  options.validate();
  check_image(image, camera);
  const Geometry sg = sampling_geometry(geometry, options);
  const Gain gain = fit_gain(image, camera, X_CB, geometry);
  Sampler sampler(image, camera, X_CB, geometry, sg);

  std::array<int, 64> order{};
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return sampler.depth(a) < sampler.depth(b); });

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

namespace {

// make_reference for a known occupancy (also used by lying_scores).
SquareReference learn_reference(const cv::Mat& image, const CameraModel& camera,
                                const Eigen::Isometry3d& X_CB,
                                const board::BoardGeometry& geometry, const SquarePieces& pieces,
                                const SquareOptions& options) {
  options.validate();
  check_image(image, camera);
  const Geometry sg = sampling_geometry(geometry, options);
  const Gain gain = fit_gain(image, camera, X_CB, geometry);
  Sampler sampler(image, camera, X_CB, geometry, sg);
  std::array<int, 64> order{};
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return sampler.depth(a) < sampler.depth(b); });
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

}  // namespace

SquareReference make_reference(const cv::Mat& image, const CameraModel& camera,
                               const Eigen::Isometry3d& X_CB,
                               const board::BoardGeometry& geometry,
                               const board::Position& position, const SquareOptions& options) {
  return learn_reference(image, camera, X_CB, geometry, square_pieces(position), options);
}

SquarePieces square_pieces(const board::Position& position) {
  SquarePieces out{};
  for (int i = 0; i < 64; ++i) out[static_cast<size_t>(i)] = position.piece_on(Square(i));
  return out;
}

void LyingOptions::validate() const {
  if (!(placement_tolerance_m >= 0 && placement_tolerance_m < 0.02)) {
    throw std::invalid_argument("lying.placement_tolerance_m = " +
                                std::to_string(placement_tolerance_m) + ": must be in [0, 0.02)");
  }
  if (!(min_hit_fraction > 0 && min_hit_fraction <= 1)) {
    throw std::invalid_argument("lying.min_hit_fraction = " + std::to_string(min_hit_fraction) +
                                ": must be in (0, 1]");
  }
  if (!(min_base_board_fraction > 0 && min_base_board_fraction <= 1)) {
    throw std::invalid_argument("lying.min_base_board_fraction = " +
                                std::to_string(min_base_board_fraction) + ": must be in (0, 1]");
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
                                             const board::BoardGeometry& g, double tolerance_m) {
  std::vector<Silhouette> out;
  for (int i = 0; i < 64; ++i) {
    const auto& piece = pieces[static_cast<size_t>(i)];
    if (!piece) continue;
    const auto& d = g.piece(piece->type);
    const double R = 0.5 * d.base_diameter_m, H = d.height_m;
    // Body radius bound above the base: 0.85 R covers every Staunton profile's neck, crown and
    // top; a knight's head and snout reach 1.2 R.
    const double body = piece->type == board::PieceType::kKnight ? 1.2 : 0.85;
    const auto c = g.p_BS(Square(i));
    const std::array<std::array<double, 3>, 2> cylinders = {
        {{R + tolerance_m, 0.0, 0.16 * H}, {body * R + tolerance_m, 0.16 * H, H + 0.001}}};
    for (const auto& [r, z0, z1] : cylinders) {
      std::vector<cv::Point3d> ring;
      for (int k = 0; k < 24; ++k) {
        const double a = 2 * M_PI * k / 24;
        for (double z : {z0, z1}) ring.emplace_back(c.x + r * std::cos(a), c.y + r * std::sin(a), z);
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
  return (points >= o.min_points && fraction() >= o.min_hit_fraction) ||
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
  // Empty prototypes: the dominant colour of the known empty squares of each class.
  std::vector<cv::Vec3d> light, dark;
  for (int i = 0; i < 64; ++i) {
    const auto k = static_cast<size_t>(i);
    if (ref.known_empty[k]) (is_light(i) ? light : dark).push_back(ref.empty_colour[k]);
  }
  std::vector<LyingScore> out;
  if (light.empty() || dark.empty()) return out;
  const cv::Vec3d light_mode = mode_colour(light, 25.0), dark_mode = mode_colour(dark, 25.0);
  const double light_sum = light_mode[0] + light_mode[1] + light_mode[2];
  const double dark_sum = dark_mode[0] + dark_mode[1] + dark_mode[2];
  const cv::Vec3d white = ref.white_colour ? *ref.white_colour
                                           : cv::Vec3d(0.30, 0.335, 0.365) * (1.15 * light_sum);
  const cv::Vec3d black =
      ref.black_colour ? *ref.black_colour : cv::Vec3d(1, 1, 1) * (0.25 * dark_sum / 3);
  const auto shows = [&](const cv::Vec3d& x, board::Color colour) {
    const double dw = distance(x, white, true), db = distance(x, black, false, kBlackHighlight);
    const double de = std::min(distance(x, light_mode, true), distance(x, dark_mode, true));
    const double own = colour == board::Color::kWhite ? dw : db;
    const double other = colour == board::Color::kWhite ? db : dw;
    return own < other && own < de;
  };
  // A base ring point shows the board only when it is twice as near its square's empty colour
  // as the piece's: a standing piece's wall in deep self-shadow or a black piece's lit lacquer
  // at the ground came within 1x of the board (7 of 24 ring points, strong side light).
  const auto board_colour = [&](const cv::Vec3d& x, board::Color colour, bool light_square) {
    const double dw = distance(x, white, true), db = distance(x, black, false, kBlackHighlight);
    const double de = distance(x, light_square ? light_mode : dark_mode, true);
    return kBaseBoardMargin * de < (colour == board::Color::kWhite ? dw : db);
  };
  // Index of each occupied square's two silhouettes in `silhouettes` (in square order).
  std::array<int, 64> silhouette_index{};
  for (int i = 0, n = 0; i < 64; ++i) {
    if (pieces[static_cast<size_t>(i)]) silhouette_index[static_cast<size_t>(i)] = n++;
  }
  constexpr int kBaseRingPoints = 24;
  const auto silhouettes =
      standing_silhouettes(pieces, camera, X_CB, geometry, options.placement_tolerance_m);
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
    // The base ring: ground points inside the base of a piece standing anywhere within the
    // placement tolerance; every one of them is under the solid, so none can show the board,
    // unless the piece lies (the ring points beside its body show the board).
    const auto c = geometry.p_BS(Square(i));
    const double R = 0.5 * geometry.piece(piece->type).base_diameter_m;
    const double rho = std::max(0.3 * R, R - options.placement_tolerance_m - 0.001);
    std::vector<cv::Point3d> ring;
    for (int k = 0; k < kBaseRingPoints; ++k) {
      const double a = 2 * M_PI * k / kBaseRingPoints;
      ring.emplace_back(c.x + rho * std::cos(a), c.y + rho * std::sin(a), 0.001);
    }
    const auto own_begin = silhouettes.begin() + 2 * static_cast<long>(silhouette_index[static_cast<size_t>(i)]);
    for (const auto& p : project_B(ring, X_CB, camera)) {
      if (!inside(image, p)) continue;
      bool hidden = false;
      for (auto it = silhouettes.begin(); it != silhouettes.end() && !hidden; ++it) {
        if (it == own_begin || it == own_begin + 1) continue;
        hidden = it->box.contains(cv::Point(cvFloor(p.x), cvFloor(p.y))) &&
                 cv::pointPolygonTest(it->hull, cv::Point2f(static_cast<float>(p.x), static_cast<float>(p.y)), false) >= 0;
      }
      if (hidden) continue;
      ++best.base_points;
      best.base_board += board_colour(bilinear(image, p.x, p.y) / gain.at(p.x, p.y), piece->color, is_light(i)) ? 1 : 0;
    }
    out.push_back(best);
  }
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

cv::Mat rectified_board(const cv::Mat& image, const CameraModel& camera,
                        const Eigen::Isometry3d& X_CB, const board::BoardGeometry& geometry,
                        int px_per_square) {
  const double L = geometry.outer_size_m();
  return rectify_plane(image, camera, X_CB, 0, 0, L, L, 0, px_per_square / geometry.square_size_m);
}

}  // namespace chessarm::vision
