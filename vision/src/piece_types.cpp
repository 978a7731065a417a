// The order of the pieces on the home ranks (piece_types.hpp): silhouettes of every candidate
// type ray-cast through the camera model, compared with the pixels that show the piece colour.
#include "chessarm/vision/piece_types.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "chessarm/vision/board_pose.hpp"
#include "chessarm/vision/squares.hpp"
#include "solids.hpp"
#include "square_sampling.hpp"

namespace chessarm::vision {
namespace {

using board::PieceType;
using board::Square;
using squares_detail::bilinear;
using detail::pixel_box;
using detail::solid_at;

constexpr int kTypes = 6;      // board::PieceType values
constexpr int kMaxTermSlots = 3;
// A pixel's cost when the order puts a piece there and the pixel shows none, or none and it
// shows one; a piece pixel explained by a candidate costs its shading residual in sigmas, at
// most this.
constexpr double kMissCost = 3.0;
// How far a home-rank piece is searched for off its square centre [m] (a person's placement;
// the move-accuracy sweep renders pieces up to 4 mm off).
constexpr double kSearch = 0.0045;

int type_index(PieceType t) { return static_cast<int>(t); }

double polygon_area(const std::vector<cv::Point2d>& p) {
  double a = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    const auto& q = p[(i + 1) % p.size()];
    a += p[i].x * q.y - q.x * p[i].y;
  }
  return std::abs(a) / 2;
}

struct Candidate {
  int slot = 0;
  PieceType type = PieceType::kPawn;
  detail::Solid solid;
  cv::Rect box;
};

struct RayHit {
  double t;            // ray parameter of the nearest hit
  Eigen::Vector3d n_B; // unit surface normal there, facing the camera
};

std::optional<RayHit> hit_of(const detail::Solid& s, const Eigen::Vector3d& o_B,
                             const Eigen::Vector3d& d_B) {
  detail::Hit h{};
  if (!s.intersect(s.X_LB * o_B, s.X_LB.linear() * d_B, 1e-7, 1e3, &h)) return std::nullopt;
  Eigen::Vector3d n = s.X_BL.linear() * h.n_L;
  if (n.norm() < 1e-12) return std::nullopt;
  n.normalize();
  if (n.dot(d_B) > 0) n = -n;
  return RayHit{h.t, n};
}

// The brightness of a piece surface with unit normal n: a + b . n (a diffuse light from one
// direction plus ambient, fitted on the pawns of the rank's colour; the clamp at grazing
// light is left out). sigma: the robust spread of the fit's residuals.
struct Shading {
  bool ok = false;
  double a = 0, sigma = 1;
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double predict(const Eigen::Vector3d& n) const { return a + b.dot(n); }
};

Shading fit_shading(const std::vector<std::pair<Eigen::Vector3d, double>>& samples) {
  Shading s;
  if (samples.size() < 40) return s;
  std::vector<bool> use(samples.size(), true);
  for (int round = 0; round < 3; ++round) {
    Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
    Eigen::Vector4d r = Eigen::Vector4d::Zero();
    for (size_t i = 0; i < samples.size(); ++i) {
      if (!use[i]) continue;
      const Eigen::Vector4d x(1, samples[i].first.x(), samples[i].first.y(), samples[i].first.z());
      A += x * x.transpose();
      r += x * samples[i].second;
    }
    const Eigen::Vector4d p = A.ldlt().solve(r);
    s.a = p[0];
    s.b = p.tail<3>();
    std::vector<double> res;
    res.reserve(samples.size());
    for (const auto& [n, y] : samples) res.push_back(std::abs(y - s.predict(n)));
    std::vector<double> sorted = res;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2), sorted.end());
    s.sigma = std::max(2.0, 1.4826 * sorted[sorted.size() / 2]);
    for (size_t i = 0; i < samples.size(); ++i) use[i] = res[i] < 3 * s.sigma;
  }
  s.ok = true;
  return s;
}

}  // namespace

double ArrangementCosts::cost(const std::vector<PieceType>& types) const {
  double c = 0;
  for (const Term& t : terms) {
    int index = 0, scale = 1;
    for (int slot : t.slots) {
      index += type_index(types[static_cast<size_t>(slot)]) * scale;
      scale *= kTypes;
    }
    c += t.table[static_cast<size_t>(index)];
  }
  return c;
}

ArrangementFit fit_arrangement(const ArrangementCosts& costs, const std::vector<PieceType>& expected) {
  if (expected.size() > 10) throw std::invalid_argument("fit_arrangement: more than 10 slots");
  ArrangementFit fit;
  fit.expected = expected;
  fit.best = expected;
  fit.expected_cost = fit.best_cost = costs.cost(expected);
  std::vector<PieceType> order = expected;
  std::sort(order.begin(), order.end());
  do {
    const double c = costs.cost(order);
    if (c < fit.best_cost - 1e-9) {
      fit.best_cost = c;
      fit.best = order;
    }
  } while (std::next_permutation(order.begin(), order.end()));
  return fit;
}

void HomeRankOptions::validate() const {
  if (!(refuse_margin > 0 && refuse_margin < 10)) {
    throw std::invalid_argument("home_ranks.refuse_margin = " + std::to_string(refuse_margin) +
                                ": must be in (0, 10)");
  }
}

bool HomeRankCheck::ok() const {
  return std::all_of(ranks.begin(), ranks.end(), [&](const HomeRankReading& r) {
    return r.relative_margin() <= options.refuse_margin;
  });
}

std::string HomeRankCheck::differences() const {
  std::string out;
  for (const HomeRankReading& r : ranks) {
    if (r.relative_margin() <= options.refuse_margin) continue;
    for (size_t i = 0; i < r.squares.size(); ++i) {
      if (r.fit.best[i] == r.fit.expected[i]) continue;
      if (!out.empty()) out += ", ";
      out += r.squares[i].to_string() + " expected " + board::Piece{r.color, r.fit.expected[i]}.to_char() +
             " seen " + board::Piece{r.color, r.fit.best[i]}.to_char();
    }
  }
  return out;
}

ArrangementCosts home_rank_costs(const cv::Mat& image, const CameraModel& camera,
                                 const Eigen::Isometry3d& X_CB,
                                 const board::BoardGeometry& geometry,
                                 const board::Position& position, board::Color color,
                                 std::vector<Square>* squares, double* square_area_px) {
  squares_detail::check_image(image, camera);
  const int rank = color == board::Color::kWhite ? 0 : 7;
  std::vector<Square> slots;
  std::vector<PieceType> types;
  for (int f = 0; f < 8; ++f) {
    const Square s = Square::at(f, rank);
    const auto p = position.piece_on(s);
    if (p && p->color == color && p->type != PieceType::kPawn) {
      slots.push_back(s);
      types.push_back(p->type);
    }
  }
  if (squares) *squares = slots;
  ArrangementCosts costs;
  std::vector<PieceType> distinct = types;
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  if (slots.size() < 2 || distinct.size() < 2) return costs;

  // Colour prototypes of this frame at the known occupancy (as the lying-piece test).
  const SquarePieces pieces = square_pieces(position);
  const SquareReference ref =
      squares_detail::learn_reference(image, camera, X_CB, geometry, pieces, SquareOptions{});
  const squares_detail::Gain gain = squares_detail::fit_gain(image, camera, X_CB, geometry);
  const auto colours = squares_detail::colour_prototypes(ref);
  if (!colours) return costs;
  const auto shows = [&](const cv::Vec3d& x) { return colours->shows_piece(x, color); };

  // Fixed solids: every piece of the position off the slots (their pixels say nothing about
  // the slots' order).
  struct Fixed {
    detail::Solid solid;
    cv::Rect box;
    board::Piece piece;
  };
  std::vector<Fixed> fixed;
  for (int i = 0; i < 64; ++i) {
    const auto& p = pieces[static_cast<size_t>(i)];
    if (!p || std::find(slots.begin(), slots.end(), Square(i)) != slots.end()) continue;
    detail::Solid s = solid_at(*p, geometry.p_BS(Square(i)), geometry);
    const cv::Rect box = pixel_box(s, camera, X_CB);
    if (box.area() > 0) fixed.push_back({std::move(s), box, *p});
  }
  const Eigen::Isometry3d X_BC = X_CB.inverse();
  const Eigen::Vector3d o_B = X_BC.translation();
  const auto ray_B = [&](int u, int v) {
    return Eigen::Vector3d(X_BC.linear() * camera.ray(Eigen::Vector2d(u, v)));
  };
  // The nearest fixed piece along a ray [ray parameter], infinity when none.
  const auto fixed_depth = [&](const cv::Point& pt, const Eigen::Vector3d& d_B, const detail::Solid* skip) {
    double t = std::numeric_limits<double>::infinity();
    for (const Fixed& f : fixed) {
      if (&f.solid == skip || !f.box.contains(pt)) continue;
      const detail::Solid& solid = f.solid;
      if (const auto h = hit_of(solid, o_B, d_B)) t = std::min(t, h->t);
    }
    return t;
  };
  const auto brightness = [&](int u, int v) {
    const cv::Vec3d x = bilinear(image, u, v) / gain.at(u, v);
    return x[0] + x[1] + x[2];
  };

  // The light on this colour's pieces, from its pawns (known types).
  std::vector<std::pair<Eigen::Vector3d, double>> lit;
  for (const Fixed& f : fixed) {
    if (f.piece.color != color || f.piece.type != PieceType::kPawn) continue;
    const detail::Solid& solid = f.solid;
    const cv::Rect& box = f.box;
    for (int v = box.y; v < box.y + box.height && v < image.rows - 1; ++v) {
      for (int u = box.x; u < box.x + box.width && u < image.cols - 1; ++u) {
        const Eigen::Vector3d d_B = ray_B(u, v);
        const auto h = hit_of(solid, o_B, d_B);
        if (!h || fixed_depth(cv::Point(u, v), d_B, &solid) < h->t) continue;
        if (!shows(bilinear(image, u, v) / gain.at(u, v))) continue;
        lit.emplace_back(h->n_B, brightness(u, v));
      }
    }
  }
  const Shading shading = fit_shading(lit);

  // Where a piece stands: the offset (within kSearch of the square centre) at which a type's
  // silhouette and shading fit the frame best, on every other pixel of the region the offsets
  // can reach.
  const auto fit_cost = [&](const detail::Solid& solid, const cv::Rect& box) {
    double cost = 0;
    for (int v = box.y; v < box.y + box.height && v < image.rows - 1; v += 2) {
      for (int u = box.x; u < box.x + box.width && u < image.cols - 1; u += 2) {
        const Eigen::Vector3d d_B = ray_B(u, v);
        const bool seen = shows(bilinear(image, u, v) / gain.at(u, v));
        const auto h = hit_of(solid, o_B, d_B);
        if (fixed_depth(cv::Point(u, v), d_B, nullptr) < (h ? h->t : 1e3)) continue;
        if (!h) {
          cost += seen ? kMissCost : 0.0;
        } else if (!seen) {
          cost += kMissCost;
        } else if (shading.ok) {
          cost += std::min(kMissCost, std::abs(brightness(u, v) - shading.predict(h->n_B)) / shading.sigma);
        }
      }
    }
    return cost;
  };
  // The offset of candidate `piece` on slot square `c` that fits best.
  const auto place = [&](const board::Piece& piece, const board::Point3& c) {
    cv::Rect box;
    for (const double dx : {-kSearch, kSearch}) {
      for (const double dy : {-kSearch, kSearch}) {
        const cv::Rect r = pixel_box(solid_at(piece, {c.x + dx, c.y + dy, 0}, geometry), camera, X_CB);
        box = box.area() == 0 ? r : (box | r);
      }
    }
    Eigen::Vector2d best = Eigen::Vector2d::Zero();
    if (box.area() == 0) return best;
    double best_cost = fit_cost(solid_at(piece, c, geometry), box);
    for (const double step : {kSearch / 1.5, kSearch / 4}) {
      const Eigen::Vector2d around = best;
      for (int i = -1; i <= 1; ++i) {
        for (int j = -1; j <= 1; ++j) {
          const Eigen::Vector2d o = around + step * Eigen::Vector2d(i, j);
          if ((i == 0 && j == 0) || o.cwiseAbs().maxCoeff() > kSearch + 1e-9) continue;
          const double cost = fit_cost(solid_at(piece, {c.x + o.x(), c.y + o.y(), 0}, geometry), box);
          if (cost < best_cost) best_cost = cost, best = o;
        }
      }
    }
    return best;
  };

  // Candidate solids: every type of the multiset on every slot, where the expected type fits
  // best (each type at its own best offset moved the wrong type along the lean to mimic the
  // right one's height: more false alarms, docs/vision_perception.md).
  std::vector<Candidate> candidates;
  cv::Rect roi;
  double area = 0;
  for (size_t k = 0; k < slots.size(); ++k) {
    const board::Point3 nominal = geometry.p_BS(slots[k]);
    const Eigen::Vector2d o = place({color, types[k]}, nominal);
    const board::Point3 c{nominal.x + o.x(), nominal.y + o.y(), 0};
    for (PieceType t : distinct) {
      Candidate cand{static_cast<int>(k), t, solid_at({color, t}, c, geometry), {}};
      cand.box = pixel_box(cand.solid, camera, X_CB);
      if (cand.box.area() == 0) continue;
      roi = roi.area() == 0 ? cand.box : (roi | cand.box);
      candidates.push_back(std::move(cand));
    }
    const double h = geometry.square_size_m / 2;
    const auto corners = project_B({{nominal.x - h, nominal.y - h, 0}, {nominal.x + h, nominal.y - h, 0},
                                    {nominal.x + h, nominal.y + h, 0}, {nominal.x - h, nominal.y + h, 0}},
                                   X_CB, camera);
    if (corners.size() == 4) area += polygon_area(corners);
  }
  if (square_area_px) *square_area_px = area / static_cast<double>(slots.size());

  std::map<std::vector<int>, size_t> term_of;  // slots -> index in costs.terms
  struct Cover {
    int slot;
    int type;
    double t, cost;  // ray parameter; the pixel's cost when this candidate is the nearest
  };
  std::vector<Cover> cover;
  for (int v = roi.y; v < roi.y + roi.height && v < image.rows - 1; ++v) {
    for (int u = roi.x; u < roi.x + roi.width && u < image.cols - 1; ++u) {
      const cv::Point pt(u, v);
      cover.clear();
      Eigen::Vector3d d_B = Eigen::Vector3d::Zero();
      bool ray_ready = false;
      bool seen = false;
      double value = 0;
      for (const Candidate& cand : candidates) {
        if (!cand.box.contains(pt)) continue;
        if (!ray_ready) {
          d_B = ray_B(u, v);
          ray_ready = true;
          seen = shows(bilinear(image, u, v) / gain.at(u, v));
          value = brightness(u, v);
        }
        if (const auto h = hit_of(cand.solid, o_B, d_B)) {
          double c = kMissCost;
          if (seen) c = shading.ok ? std::min(kMissCost, std::abs(value - shading.predict(h->n_B)) / shading.sigma) : 0.0;
          cover.push_back({cand.slot, type_index(cand.type), h->t, c});
        }
      }
      if (cover.empty()) continue;
      // What a fixed piece in front hides tells nothing.
      const double t_fixed = fixed_depth(pt, d_B, nullptr);
      std::erase_if(cover, [&](const Cover& c) { return c.t > t_fixed; });
      std::vector<int> key;
      for (const Cover& c : cover) {
        if (std::find(key.begin(), key.end(), c.slot) == key.end()) key.push_back(c.slot);
      }
      if (key.empty() || key.size() > kMaxTermSlots) continue;
      std::sort(key.begin(), key.end());
      auto [it, fresh] = term_of.try_emplace(key, costs.terms.size());
      if (fresh) {
        size_t n = 1;
        for (size_t k = 0; k < key.size(); ++k) n *= kTypes;
        costs.terms.push_back({key, std::vector<double>(n, 0.0)});
      }
      ArrangementCosts::Term& term = costs.terms[it->second];
      // Every combination of the candidate types on the term's slots: the nearest chosen
      // candidate that covers the pixel explains it; none: the pixel must show no piece.
      const size_t m = key.size();
      std::array<size_t, kMaxTermSlots> at{};
      for (;;) {
        int index = 0, scale = 1;
        double t_near = std::numeric_limits<double>::infinity(), c = seen ? kMissCost : 0.0;
        for (size_t k = 0; k < m; ++k) {
          const int t = type_index(distinct[at[k]]);
          index += t * scale;
          scale *= kTypes;
          for (const Cover& cv : cover) {
            if (cv.slot == key[k] && cv.type == t && cv.t < t_near) t_near = cv.t, c = cv.cost;
          }
        }
        term.table[static_cast<size_t>(index)] += c;
        size_t k = 0;
        while (k < m && ++at[k] == distinct.size()) at[k++] = 0;
        if (k == m) break;
      }
    }
  }
  return costs;
}

HomeRankCheck check_home_ranks(const cv::Mat& image, const CameraModel& camera,
                               const Eigen::Isometry3d& X_CB, const board::BoardGeometry& geometry,
                               const board::Position& position, const HomeRankOptions& options) {
  options.validate();
  HomeRankCheck check;
  check.options = options;
  for (board::Color colour : {board::Color::kWhite, board::Color::kBlack}) {
    HomeRankReading r;
    r.color = colour;
    const ArrangementCosts costs = home_rank_costs(image, camera, X_CB, geometry, position, colour,
                                                   &r.squares, &r.square_area_px);
    if (costs.terms.empty()) continue;
    std::vector<PieceType> expected;
    for (Square s : r.squares) expected.push_back(position.piece_on(s)->type);
    r.fit = fit_arrangement(costs, expected);
    check.ranks.push_back(std::move(r));
  }
  return check;
}

}  // namespace chessarm::vision
