#include "chessarm/sim/physical_world.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>

#include "chessarm/arm/kinematics.hpp"
#include "world_detail.hpp"
#include "physics.hpp"

namespace chessarm::sim {
namespace {

using board::Piece;
using board::PieceType;
using board::Square;

using detail::fmt_xy;

Eigen::Matrix3d rot_z(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).matrix(); }

// The base-centre frame of a piece standing at (x, y) turned by yaw, or lying on its side with
// its top toward yaw, its base rim on the surface.
Eigen::Isometry3d piece_frame(double x, double y, bool upright, double yaw, double base_r) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  if (upright) {
    X.linear() = rot_z(yaw);
    X.translation() = Eigen::Vector3d(x, y, 0.0);
  } else {
    X.linear() = rot_z(yaw) * Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitY());
    X.translation() = Eigen::Vector3d(x, y, base_r);
  }
  return X;
}

// Interpolated pose between two tool poses (translation linear, rotation slerp).
Eigen::Isometry3d lerp(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double s) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = (1 - s) * a.translation() + s * b.translation();
  X.linear() = Eigen::Quaterniond(a.linear()).slerp(s, Eigen::Quaterniond(b.linear())).matrix();
  return X;
}

// A stationary arm with every body asleep needs no steps; bound the steps of an idle
// stretch to what lets a moving piece come to rest.
constexpr double kMaxIdleStepsS = 2.0;
constexpr double kServoStrokeMaxS = 0.6;  // the longest a gripper action is simulated [s]
constexpr double kSettleS = 0.3;          // after the person's hand or a release [s]
constexpr int kDropSteps = 24;            // steps without a finger on the held piece: dropped
// The fault pushes (knock_over): velocity given at the push point [m/s], and how long the
// pieces then move before the camera looks [s].
constexpr double kTipSpeedMS = 0.3;
constexpr double kKnockSpeedMS = 0.6;
constexpr double kPushSettleS = 1.5;

}  // namespace

PhysicalWorld::PhysicalWorld(board::BoardGeometry geometry, Eigen::Isometry3d X_RB_true,
                             arm::RobotModel model, std::uint64_t seed, PhysicsConfig physics)
    : geometry_(std::move(geometry)),
      X_RB_(std::move(X_RB_true)),
      model_(std::move(model)),
      physics_config_(physics),
      rng_(seed) {
  physics_config_.validate(geometry_);
  rebuild();
}

PhysicalWorld::~PhysicalWorld() = default;

void PhysicalWorld::rebuild() {
  const Eigen::Vector3d g_B = X_RB_.linear().transpose() * Eigen::Vector3d(0, 0, -9.81);
  physics_ = std::make_unique<Physics>(physics_config_, geometry_, g_B);
  physics_->set_grip_scale(grip_scale_);
  if (std::isfinite(opening_m_)) physics_->set_opening(opening_m_);
  if (arm_known_) physics_->set_tool(X_BG_);
}

Eigen::Isometry3d PhysicalWorld::tool_B(const Eigen::VectorXd& q) const {
  return X_RB_.inverse() * arm::fk_tool(model_, q);
}

double PhysicalWorld::time_s() const { return physics_->time(); }
int PhysicalWorld::awake_pieces() const { return physics_->awake_pieces(); }

void PhysicalWorld::add(const board::Piece& piece, double x, double y, bool upright, double yaw) {
  const double r = 0.5 * geometry_.piece(piece.type).base_diameter_m;
  const int id = physics_->add_piece(piece.type, piece_frame(x, y, upright, yaw, r));
  pieces_.push_back({piece, id});
}

void PhysicalWorld::reset(const board::Position& position) {
  pieces_.clear();
  held_ = -1;
  occluder_.reset();
  person_side_slots_used_ = 0;
  carry_ = {};
  carry_open_ = false;
  marked_.clear();
  grasped_.clear();
  rebuild();
  for (int i = 0; i < 64; ++i) {
    const Square s(i);
    if (auto p = position.piece_on(s)) {
      const board::Point3 c = geometry_.p_BS(s);
      add(*p, c.x, c.y, true, p->color == board::Color::kWhite ? 0.0 : std::numbers::pi);
    }
  }
  for (const board::ReserveSlot& slot : geometry_.reserve_slots) {
    add(slot.piece, slot.p_B.x, slot.p_B.y, true, 0.0);
  }
}

double PhysicalWorld::max_grasp_diameter() const {
  double d = 0;
  for (const board::PieceDimensions& p : geometry_.pieces) d = std::max(d, p.grasp_diameter_m);
  return d;
}

vision::PhysicalPiece PhysicalWorld::view(const Body& b) const {
  const Eigen::Isometry3d X = physics_->piece_pose(b.id);
  const Eigen::Vector3d axis = X.linear().col(2);
  vision::PhysicalPiece p;
  p.piece = b.piece;
  p.x_m = X.translation().x();
  p.y_m = X.translation().y();
  // Standing within about 37 deg of vertical is drawn standing; else lying, its top toward
  // the axis' direction (the renderer draws the two resting states only).
  p.upright = axis.z() > 0.8;
  if (p.upright) {
    const Eigen::Vector3d x = X.linear().col(0);
    p.yaw_rad = std::atan2(x.y(), x.x());
  } else {
    p.yaw_rad = std::atan2(axis.y(), axis.x());
  }
  return p;
}

bool PhysicalWorld::on_surface(const Body& b) const {
  // Not in the air (held or falling): the lowest point of the base within 3 mm of z = 0.
  const Eigen::Isometry3d X = physics_->piece_pose(b.id);
  const double r = 0.5 * geometry_.piece(b.piece.type).base_diameter_m;
  const Eigen::Vector3d axis = X.linear().col(2);
  const double lowest = X.translation().z() - r * std::sqrt(std::max(0.0, 1 - axis.z() * axis.z()));
  return lowest < 0.003;
}

int PhysicalWorld::find_piece_near(double x, double y, double radius) const {
  int best = -1;
  double best_d = radius;
  for (std::size_t i = 0; i < pieces_.size(); ++i) {
    if (static_cast<int>(i) == held_) continue;
    const vision::PhysicalPiece p = view(pieces_[i]);
    const double d = std::hypot(p.x_m - x, p.y_m - y);
    if (d <= best_d) {
      best_d = d;
      best = static_cast<int>(i);
    }
  }
  return best;
}

void PhysicalWorld::step_once() {
  physics_->step();
  if (held_ < 0) return;
  const Physics::Grip g = physics_->grip();
  const int id = pieces_[static_cast<std::size_t>(held_)].id;
  if (g.piece == id) {
    carry_.peak_contact_force_n = std::max(carry_.peak_contact_force_n, g.normal_force_n);
    steps_without_grip_ = 0;
  } else if (++steps_without_grip_ >= kDropSteps && !releasing_) {
    // Out of the fingers while the arm moves: dropped.
    carry_.dropped = true;
    held_ = -1;
    return;
  }
  // In the jaws: once the release stroke opens them the piece drops onto its surface (the
  // planner's place_drop_m) and settles, which is the placement, not a slip.
  if (releasing_) return;
  const Eigen::Isometry3d X_GP = physics_->finger_tool().inverse() * physics_->piece_pose(id);
  carry_.slip_m = std::max(carry_.slip_m, (X_GP.translation() - X_GP_grasp_.translation()).norm());
}

void PhysicalWorld::settle(double seconds) {
  const int n = static_cast<int>(std::ceil(seconds / physics_config_.step_s));
  for (int i = 0; i < n; ++i) step_once();
}

void PhysicalWorld::move_arm(double t_s, const Eigen::VectorXd& q) { move_tool(t_s, tool_B(q)); }

void PhysicalWorld::move_tool(double t_s, const Eigen::Isometry3d& X_new) {
  if (!arm_known_) {
    arm_known_ = true;
    arm_t_s_ = t_s;
    X_BG_ = X_new;
    physics_->set_tool(X_BG_);
    return;
  }
  const double dt = physics_config_.step_s;
  const double span = t_s - arm_t_s_;
  if (span <= 0.0) {
    // A sample the world already passed (it ran a servo stroke or a settle on its own): the
    // arm was at rest there.
    X_BG_ = X_new;
    physics_->set_tool(X_BG_);
    return;
  }
  const Eigen::Isometry3d X_from = X_BG_;
  const bool still = (X_new.translation() - X_from.translation()).norm() < 1e-7 &&
                     Eigen::AngleAxisd(X_from.linear().transpose() * X_new.linear()).angle() < 1e-7;
  // The world stands at arm_t_s_ - debt: step i ends at arm_t_s_ + i dt - debt, in
  // (arm_t_s_, t_s], and the palm is where the arm was then. (Placing it by i dt / span alone
  // put it up to one step's travel ahead by an amount that varied with the samples' timing: a
  // velocity jitter of about travel per step / step, tens of m/s^2 at carry speed.)
  const double debt = arm_time_debt_s_;
  arm_time_debt_s_ += span;
  const int n = static_cast<int>(std::floor(arm_time_debt_s_ / dt));
  arm_time_debt_s_ -= n * dt;
  for (int i = 1; i <= n; ++i) {
    if (still && (i * dt > kMaxIdleStepsS || physics_->at_rest())) break;
    physics_->set_tool(lerp(X_from, X_new, std::clamp((i * dt - debt) / span, 0.0, 1.0)));
    step_once();
  }
  X_BG_ = X_new;
  physics_->set_tool(X_BG_);
  arm_t_s_ = t_s;
}

std::optional<CarryTruth> PhysicalWorld::take_carry() {
  if (!carry_open_ || held_ >= 0) return std::nullopt;
  carry_open_ = false;
  return carry_;
}

void PhysicalWorld::mark_displacements() {
  marked_.clear();
  grasped_.clear();
  for (const Body& b : pieces_) marked_[b.id] = physics_->piece_pose(b.id).translation();
}

std::vector<Displacement> PhysicalWorld::displaced(double threshold_m) const {
  std::vector<Displacement> out;
  for (const Body& b : pieces_) {
    const auto then = marked_.find(b.id);
    if (then == marked_.end() || grasped_.count(b.id) > 0) continue;
    const Eigen::Vector3d now = physics_->piece_pose(b.id).translation();
    if ((now - then->second).norm() <= threshold_m) continue;
    out.push_back({b.piece, then->second, now, view(b).upright});
  }
  return out;
}

void PhysicalWorld::set_grip_scale(double scale) {
  grip_scale_ = scale;
  physics_->set_grip_scale(scale);
}

PhysicalGripperOutcome PhysicalWorld::gripper(double opening_m, const Eigen::VectorXd& q) {
  return gripper_at(opening_m, tool_B(q));
}

PhysicalGripperOutcome PhysicalWorld::gripper_at(double opening_m, const Eigen::Isometry3d& X_BG) {
  PhysicalGripperOutcome out;
  if (!arm_known_) move_tool(0.0, X_BG);
  X_BG_ = X_BG;
  physics_->set_tool(X_BG_);
  out.p_BG = X_BG_.translation();
  constexpr double kSqueeze = 0.0005;
  const bool narrowing = opening_m < opening_m_ - kSqueeze;
  const bool widening = opening_m > opening_m_ + kSqueeze;
  opening_m_ = opening_m;
  physics_->set_opening(opening_m);
  // The servo's stroke: until the fingers stop (at their target or on a piece).
  const double dt = physics_config_.step_s;
  releasing_ = true;
  for (double t = 0; t < kServoStrokeMaxS; t += dt) {
    step_once();
    if (t > 0.05 && physics_->finger_speed() < 1e-4) break;
  }
  releasing_ = false;
  const Physics::Grip g = physics_->grip();
  if (held_ < 0) {
    if (g.both) {
      const auto it = std::find_if(pieces_.begin(), pieces_.end(),
                                   [&](const Body& b) { return b.id == g.piece; });
      held_ = static_cast<int>(it - pieces_.begin());
      out.closed = true;
      out.piece = it->piece;
      out.grip_force_n = g.normal_force_n;
      carry_ = {};
      carry_.piece = it->piece;
      carry_.peak_contact_force_n = g.normal_force_n;
      carry_open_ = true;
      grasped_.insert(g.piece);
      X_GP_grasp_ = physics_->finger_tool().inverse() * physics_->piece_pose(g.piece);
      if (!view(*it).upright) out.note = "closed on a lying piece at " + fmt_xy(out.p_BG);
    } else if (g.piece >= 0 && narrowing) {
      out.note = "closed beside the piece at " + fmt_xy(out.p_BG) + " (one finger touches it)";
    } else if (narrowing && opening_m <= max_grasp_diameter() + kSqueeze) {
      out.closed = true;
      out.note = "closed on nothing at " + fmt_xy(out.p_BG);
    }
    return out;
  }
  const Body held = pieces_[static_cast<std::size_t>(held_)];
  // Still holding, unless the jaws were opened: a piece still touching both open fingers
  // (one that slipped and tipped leans across them) is released there, and physics decides
  // where it lands as the arm moves away.
  if (!widening && g.both && g.piece == held.id) {
    out.closed = true;
    out.grip_force_n = g.normal_force_n;
    return out;
  }
  // Released: the piece lands where physics puts it.
  held_ = -1;
  out.piece = held.piece;
  settle(kSettleS);
  const vision::PhysicalPiece p = view(held);
  if (!p.upright) {
    out.knocked_over = true;
    out.note = "released piece fell over (" + fmt_xy(Eigen::Vector3d(p.x_m, p.y_m, 0)) +
               (carry_.dropped ? ", dropped before the release)" : ")");
  }
  return out;
}

void PhysicalWorld::person_move(const board::Position& before, const board::Move& move,
                                double placement_noise_m) {
  const board::MoveInfo info = before.classify(move);
  std::uniform_real_distribution<double> u(-placement_noise_m, placement_noise_m);
  const double half = geometry_.square_size_m / 2;
  auto take = [&](Square s) -> int {
    const board::Point3 c = geometry_.p_BS(s);
    return find_piece_near(c.x, c.y, half);
  };
  auto put = [&](int i, Square s) {
    const board::Point3 c = geometry_.p_BS(s);
    const Body& b = pieces_[static_cast<std::size_t>(i)];
    const double yaw = view(b).upright ? view(b).yaw_rad : 0.0;
    const double r = 0.5 * geometry_.piece(b.piece.type).base_diameter_m;
    const double x = c.x + u(rng_), y = c.y + u(rng_);
    physics_->set_piece_pose(b.id, piece_frame(x, y, true, yaw, r));
  };
  // Pieces the person takes off the board go in a row in front of rank 1 (y < 0).
  auto set_aside = [&](int i) {
    const int k = person_side_slots_used_++;
    const int column = k % 12, row = k / 12;  // 12 slots per row
    const Body& b = pieces_[static_cast<std::size_t>(i)];
    const double r = 0.5 * geometry_.piece(b.piece.type).base_diameter_m;
    physics_->set_piece_pose(b.id,
                             piece_frame(0.02 + 0.03 * column, -0.04 - 0.03 * row, true, 0.0, r));
  };
  const int victim = info.captured_square ? take(*info.captured_square) : -1;
  if (victim >= 0) set_aside(victim);
  const int mover = take(move.from);
  if (mover < 0) return;  // nothing there: the caller asked for an impossible move
  // Castling (Chess960 too): both are found before either is set down, as they may swap.
  const int rook = info.castling && info.rook_from && info.rook_to ? take(*info.rook_from) : -1;
  if (info.promotion) {
    set_aside(mover);
    Piece promoted = pieces_[static_cast<std::size_t>(mover)].piece;
    promoted.type = *info.promotion;
    const board::Point3 c = geometry_.p_BS(move.to);
    add(promoted, c.x + u(rng_), c.y + u(rng_), true, 0.0);
  } else {
    put(mover, info.king_to.value_or(move.to));
  }
  if (rook >= 0) put(rook, *info.rook_to);
  settle(kSettleS);
}

bool PhysicalWorld::knock_over(Square square, bool in_place) {
  const board::Point3 c = geometry_.p_BS(square);
  const int i = find_piece_near(c.x, c.y, geometry_.square_size_m / 2);
  if (i < 0) return false;
  const Body& b = pieces_[static_cast<std::size_t>(i)];
  const board::PieceDimensions& dim = geometry_.piece(b.piece.type);
  double yaw = std::uniform_real_distribution<double>(-std::numbers::pi, std::numbers::pi)(rng_);
  // Toward the board: the direction is reversed when the piece would fall off it.
  const double reach = in_place ? dim.height_m : 2.0 * geometry_.square_size_m;
  if (!geometry_.square_at(c.x + reach * std::cos(yaw), c.y + reach * std::sin(yaw))) {
    yaw += std::numbers::pi;
  }
  const Eigen::Vector3d dir(std::cos(yaw), std::sin(yaw), 0.0);
  const Eigen::Vector3d base = physics_->piece_pose(b.id).translation();
  if (in_place) {
    // A nudge at the top: the piece pivots on its base's rim and falls over where it stood.
    physics_->push_piece(b.id, kTipSpeedMS * dir, base + Eigen::Vector3d(0, 0, dim.height_m));
  } else {
    // A blow above mid-height: it falls and slides off its square.
    physics_->push_piece(b.id, kKnockSpeedMS * dir,
                         base + Eigen::Vector3d(0, 0, 0.7 * dim.height_m));
  }
  settle(kPushSettleS);
  return true;
}

void PhysicalWorld::fix_board(const board::Position& position) {
  // Keep whatever lies outside the 8x8 squares (tray, reserve, the person's side); put the
  // board itself right.
  std::vector<Body> kept;
  for (std::size_t i = 0; i < pieces_.size(); ++i) {
    const vision::PhysicalPiece p = view(pieces_[i]);
    if (!geometry_.square_at(p.x_m, p.y_m) && static_cast<int>(i) != held_) {
      kept.push_back(pieces_[i]);
    } else {
      physics_->remove_piece(pieces_[i].id);
    }
  }
  pieces_ = std::move(kept);
  held_ = -1;
  for (int i = 0; i < 64; ++i) {
    const Square s(i);
    if (auto p = position.piece_on(s)) {
      const board::Point3 c = geometry_.p_BS(s);
      add(*p, c.x, c.y, true, p->color == board::Color::kWhite ? 0.0 : std::numbers::pi);
    }
  }
  settle(kSettleS);
}

void PhysicalWorld::place(const board::Piece& piece, double x_B, double y_B) {
  add(piece, x_B, y_B, true, 0.0);
}

bool PhysicalWorld::remove_near(double x_B, double y_B, double radius_m) {
  const int i = find_piece_near(x_B, y_B, radius_m);
  if (i < 0) return false;
  physics_->remove_piece(pieces_[static_cast<std::size_t>(i)].id);
  pieces_.erase(pieces_.begin() + i);
  return true;
}

vision::Occluder PhysicalWorld::hand_over(Square square) const {
  return detail::hand_over(geometry_, square);
}

std::optional<vision::PhysicalPiece> PhysicalWorld::held() const {
  if (held_ < 0) return std::nullopt;
  return view(pieces_[static_cast<std::size_t>(held_)]);
}

std::vector<vision::PhysicalPiece> PhysicalWorld::pieces() const {
  std::vector<vision::PhysicalPiece> out;
  out.reserve(pieces_.size());
  for (const Body& b : pieces_) out.push_back(view(b));
  return out;
}

vision::SceneDescription PhysicalWorld::scene() const {
  vision::SceneDescription s;
  s.geometry = geometry_;
  // The renderer draws pieces resting on the surface; a held or falling one is not drawn.
  for (std::size_t i = 0; i < pieces_.size(); ++i) {
    if (static_cast<int>(i) == held_ || !on_surface(pieces_[i])) continue;
    s.pieces.push_back(view(pieces_[i]));
  }
  s.occluder = occluder_;
  return s;
}

std::array<std::optional<Piece>, 64> PhysicalWorld::occupancy() const {
  std::array<std::optional<Piece>, 64> occ{};
  for (std::size_t i = 0; i < pieces_.size(); ++i) {
    if (static_cast<int>(i) == held_ || !on_surface(pieces_[i])) continue;
    detail::occupy(occ, geometry_, view(pieces_[i]));
  }
  return occ;
}

int PhysicalWorld::pieces_in_tray() const {
  int n = 0;
  for (std::size_t i = 0; i < pieces_.size(); ++i) {
    if (static_cast<int>(i) == held_) continue;
    if (view(pieces_[i]).x_m > geometry_.outer_size_m()) ++n;
  }
  return n;
}

}  // namespace chessarm::sim
