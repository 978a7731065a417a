#include "chessarm/sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>

#include "chessarm/arm/kinematics.hpp"
#include "chessarm/sim/physical_world.hpp"
#include "world_detail.hpp"

namespace chessarm::sim {
namespace {

using board::Piece;
using board::PieceType;
using board::Square;

using detail::fmt_xy;

// Adds every piece of `position` upright on its square centre (white at yaw 0, black at pi).
void stand_pieces(const board::BoardGeometry& geometry, const board::Position& position,
                  std::vector<vision::PhysicalPiece>* pieces) {
  for (int i = 0; i < 64; ++i) {
    const Square s(i);
    if (auto p = position.piece_on(s)) {
      const board::Point3 c = geometry.p_BS(s);
      const double yaw = p->color == board::Color::kWhite ? 0.0 : std::numbers::pi;
      pieces->push_back({*p, c.x, c.y, true, yaw});
    }
  }
}

}  // namespace

World::World(board::BoardGeometry geometry, Eigen::Isometry3d X_RB_true, arm::RobotModel model,
             std::uint64_t seed, std::optional<PhysicsConfig> physics)
    : geometry_(std::move(geometry)),
      X_RB_(std::move(X_RB_true)),
      model_(std::move(model)),
      rng_(seed) {
  if (physics) {
    physical_ = std::make_unique<PhysicalWorld>(geometry_, X_RB_, model_, seed, *physics);
  }
}

World::~World() = default;

void World::move_arm(double t_s, const Eigen::VectorXd& q) {
  if (physical_) physical_->move_arm(t_s, q);
}

void World::set_grip_scale(double scale) {
  if (physical_) physical_->set_grip_scale(scale);
}

CarryTruth World::carry() const { return physical_ ? physical_->carry() : CarryTruth{}; }

std::optional<CarryTruth> World::take_carry() {
  return physical_ ? physical_->take_carry() : std::nullopt;
}

void World::mark_displacements() {
  if (physical_) physical_->mark_displacements();
}

std::vector<Displacement> World::displaced(double threshold_m) const {
  return physical_ ? physical_->displaced(threshold_m) : std::vector<Displacement>{};
}

std::optional<vision::PhysicalPiece> World::held() const {
  return physical_ ? physical_->held() : held_;
}

void World::set_occluder(std::optional<vision::Occluder> occluder) {
  if (physical_) {
    physical_->set_occluder(occluder);
    return;
  }
  occluder_ = std::move(occluder);
}

bool World::hand_in_view() const {
  return physical_ ? physical_->hand_in_view() : occluder_.has_value();
}

void World::reset(const board::Position& position) {
  if (physical_) {
    physical_->reset(position);
    return;
  }
  pieces_.clear();
  held_.reset();
  occluder_.reset();
  person_side_slots_used_ = 0;
  stand_pieces(geometry_, position, &pieces_);
  for (const board::ReserveSlot& slot : geometry_.reserve_slots) {
    pieces_.push_back({slot.piece, slot.p_B.x, slot.p_B.y, true, 0.0});
  }
}

double World::max_grasp_diameter() const {
  double d = 0;
  for (const board::PieceDimensions& p : geometry_.pieces) d = std::max(d, p.grasp_diameter_m);
  return d;
}

int World::find_piece_near(double x, double y, double radius) const {
  int best = -1;
  double best_d = radius;
  for (std::size_t i = 0; i < pieces_.size(); ++i) {
    const double d = std::hypot(pieces_[i].x_m - x, pieces_[i].y_m - y);
    if (d <= best_d) {
      best_d = d;
      best = static_cast<int>(i);
    }
  }
  return best;
}

GripperOutcome World::gripper(double opening_m, const Eigen::VectorXd& q) {
  if (physical_) return physical_->gripper(opening_m, q);
  GripperOutcome out;
  const Eigen::Isometry3d X_RG = arm::fk_tool(model_, q);
  out.p_BG = X_RB_.inverse() * X_RG.translation();
  const double x = out.p_BG.x(), y = out.p_BG.y(), z = out.p_BG.z();
  constexpr double kSqueeze = 0.0005;  // jaws this close to the grasp diameter hold the piece
  const bool narrowing = opening_m < opening_m_ - kSqueeze;
  opening_m_ = opening_m;
  bool closing = false;
  // The fingers close around a piece whose axis is within the finger clearance of the tool
  // axis (and, below, whose body spans the tool height).
  const int i = held_ ? -1 : find_piece_near(x, y, 0.006);
  if (held_) {
    closing = opening_m <= geometry_.piece(held_->piece.type).grasp_diameter_m + kSqueeze;
  } else if (i >= 0) {
    closing = opening_m <=
              geometry_.piece(pieces_[static_cast<std::size_t>(i)].piece.type).grasp_diameter_m +
                  kSqueeze;
  } else if (narrowing && opening_m <= max_grasp_diameter() + kSqueeze) {
    // Closed to a grasp (not merely opened less wide than before) with nothing between the
    // jaws.
    out.closed = true;
    out.note = "closed on nothing at " + fmt_xy(out.p_BG);
    return out;
  }
  out.closed = closing;
  if (closing) {
    if (held_) return out;  // still holding
    const vision::PhysicalPiece& p = pieces_[static_cast<std::size_t>(i)];
    const board::PieceDimensions& dim = geometry_.piece(p.piece.type);
    if (!p.upright || z < 0.0 || z > dim.height_m) {
      out.note = "closed beside the piece at " + fmt_xy(out.p_BG) +
                 (p.upright ? " (tool height outside the piece)" : " (piece lies on its side)");
      return out;
    }
    held_ = p;
    out.piece = p.piece;
    pieces_.erase(pieces_.begin() + i);
    return out;
  }
  if (!held_) return out;  // opening an empty gripper
  vision::PhysicalPiece p = *held_;
  held_.reset();
  out.piece = p.piece;
  const board::PieceDimensions& dim = geometry_.piece(p.piece.type);
  p.x_m = x;
  p.y_m = y;
  // Released higher than a centimetre above its resting height, or onto another piece: it
  // falls over.
  const bool dropped = z - dim.grasp_height_m > 0.010;
  const bool onto_piece = find_piece_near(x, y, dim.base_diameter_m * 0.6) >= 0;
  if (dropped || onto_piece) {
    p.upright = false;
    p.yaw_rad = std::uniform_real_distribution<double>(-std::numbers::pi, std::numbers::pi)(rng_);
    out.knocked_over = true;
    out.note = dropped ? "released " + std::to_string(z - dim.grasp_height_m) +
                             " m above its grasp height: it fell over"
                       : "released onto another piece: it fell over";
  }
  pieces_.push_back(p);
  return out;
}

void World::person_move(const board::Position& before, const board::Move& move,
                        double placement_noise_m) {
  if (physical_) {
    physical_->person_move(before, move, placement_noise_m);
    return;
  }
  const board::MoveInfo info = before.classify(move);
  std::uniform_real_distribution<double> u(-placement_noise_m, placement_noise_m);
  const double half = geometry_.square_size_m / 2;
  auto take = [&](Square s) -> std::optional<vision::PhysicalPiece> {
    const board::Point3 c = geometry_.p_BS(s);
    const int i = find_piece_near(c.x, c.y, half);
    if (i < 0) return std::nullopt;
    vision::PhysicalPiece p = pieces_[static_cast<std::size_t>(i)];
    pieces_.erase(pieces_.begin() + i);
    return p;
  };
  auto put = [&](vision::PhysicalPiece p, Square s) {
    const board::Point3 c = geometry_.p_BS(s);
    p.x_m = c.x + u(rng_);
    p.y_m = c.y + u(rng_);
    p.upright = true;
    pieces_.push_back(p);
  };
  // Pieces the person takes off the board go in a row in front of rank 1 (y < 0).
  auto set_aside = [&](vision::PhysicalPiece p) {
    const int k = person_side_slots_used_++;
    const int column = k % 12, row = k / 12;  // 12 slots per row
    p.x_m = 0.02 + 0.03 * column;
    p.y_m = -0.04 - 0.03 * row;
    p.upright = true;
    pieces_.push_back(p);
  };
  if (info.captured_square) {
    if (auto victim = take(*info.captured_square)) set_aside(*victim);
  }
  auto mover = take(move.from);
  if (!mover) return;  // nothing there: the caller asked for an impossible move
  // Castling (Chess960 too): both are lifted before either is set down, as they may swap.
  std::optional<vision::PhysicalPiece> rook;
  if (info.castling && info.rook_from && info.rook_to) rook = take(*info.rook_from);
  if (info.promotion) {
    set_aside(*mover);
    vision::PhysicalPiece promoted = *mover;
    promoted.piece.type = *info.promotion;
    put(promoted, move.to);
  } else {
    put(*mover, info.king_to.value_or(move.to));
  }
  if (rook) put(*rook, *info.rook_to);
}

bool World::knock_over(Square square, bool in_place) {
  if (physical_) return physical_->knock_over(square, in_place);
  const board::Point3 c = geometry_.p_BS(square);
  const int i = find_piece_near(c.x, c.y, geometry_.square_size_m / 2);
  if (i < 0) return false;
  vision::PhysicalPiece& p = pieces_[static_cast<std::size_t>(i)];
  p.upright = false;
  p.yaw_rad = std::uniform_real_distribution<double>(-std::numbers::pi, std::numbers::pi)(rng_);
  if (in_place) {
    // Tipped over where it stood: its middle over the square centre, its base half a height
    // behind: the occupancy reading still sees a piece on the square, vision::find_lying_pieces
    // sees that it lies.
    const double h = 0.5 * geometry_.piece(p.piece.type).height_m;
    p.x_m = c.x - h * std::cos(p.yaw_rad);
    p.y_m = c.y - h * std::sin(p.yaw_rad);
    return true;
  }
  // Knocked off its square: the base slides about one square in the direction it falls
  // (reversed when that leaves the board).
  const double d = geometry_.square_size_m;
  for (double sign : {1.0, -1.0}) {
    const double x = c.x + sign * d * std::cos(p.yaw_rad), y = c.y + sign * d * std::sin(p.yaw_rad);
    if (geometry_.square_at(x, y)) {
      p.x_m = x;
      p.y_m = y;
      if (sign < 0) p.yaw_rad += std::numbers::pi;
      break;
    }
  }
  return true;
}

void World::fix_board(const board::Position& position) {
  if (physical_) {
    physical_->fix_board(position);
    return;
  }
  // Keep whatever lies outside the 8x8 squares (tray, reserve, the person's side); put the
  // board itself right.
  std::vector<vision::PhysicalPiece> off_board;
  for (const vision::PhysicalPiece& p : pieces_) {
    if (!geometry_.square_at(p.x_m, p.y_m)) off_board.push_back(p);
  }
  pieces_ = std::move(off_board);
  held_.reset();
  stand_pieces(geometry_, position, &pieces_);
}

void World::place(const board::Piece& piece, double x_B, double y_B) {
  if (physical_) {
    physical_->place(piece, x_B, y_B);
    return;
  }
  pieces_.push_back({piece, x_B, y_B, true, 0.0});
}

bool World::remove_near(double x_B, double y_B, double radius_m) {
  if (physical_) return physical_->remove_near(x_B, y_B, radius_m);
  const int i = find_piece_near(x_B, y_B, radius_m);
  if (i < 0) return false;
  pieces_.erase(pieces_.begin() + i);
  return true;
}

vision::Occluder World::hand_over(Square square) const {
  return detail::hand_over(geometry_, square);
}

vision::SceneDescription World::scene() const {
  if (physical_) return physical_->scene();
  vision::SceneDescription s;
  s.geometry = geometry_;
  s.pieces = pieces_;
  s.occluder = occluder_;
  return s;
}

std::array<std::optional<Piece>, 64> World::occupancy() const {
  if (physical_) return physical_->occupancy();
  std::array<std::optional<Piece>, 64> occ{};
  for (const vision::PhysicalPiece& p : pieces_) detail::occupy(occ, geometry_, p);
  return occ;
}

int World::pieces_in_tray() const {
  if (physical_) return physical_->pieces_in_tray();
  int n = 0;
  for (const vision::PhysicalPiece& p : pieces_) {
    if (p.x_m > geometry_.outer_size_m()) ++n;
  }
  return n;
}

}  // namespace chessarm::sim
