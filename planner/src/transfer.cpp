// One pick-and-place transfer of a move plan: key poses, legs, checked motions.
#include "transfer.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>

#include "chessarm/arm/kinematics.hpp"

namespace chessarm::planner::detail {

namespace {

constexpr double kPi = std::numbers::pi;
using Code = PlanErrorCode;

Eigen::Isometry3d raised(Eigen::Isometry3d X, double z) {
  X.translation().z() = z;
  return X;
}

// Appends b to a, skipping b's first point when it repeats a's last; returns the junction index.
std::size_t append(std::vector<Eigen::VectorXd>& a, const std::vector<Eigen::VectorXd>& b) {
  const std::size_t junction = a.empty() ? 0 : a.size() - 1;
  for (std::size_t i = 0; i < b.size(); ++i) {
    if (i == 0 && !a.empty() && (a.back() - b[0]).norm() < 1e-12) continue;
    a.push_back(b[i]);
  }
  return junction;
}

PlanError from_motion(const MotionError& e, const std::string& what) {
  switch (e.code) {
    case MotionErrorCode::kStartInCollision:
      return {Code::kStartInCollision, what + ": " + e.message};
    case MotionErrorCode::kUnreachable:
    case MotionErrorCode::kBranchFlip:
      return {Code::kUnreachable, what + ": " + e.message};
    case MotionErrorCode::kGoalInCollision:
    case MotionErrorCode::kNoPath:
      return {Code::kNoPath, what + ": " + e.message};
  }
  return {Code::kInternal, what + ": " + e.message};
}

// Time-parameterizes a path (blending the given junctions; smaller radii, then none, if the
// blended trajectory collides) and checks it. Appends the motion step.
Status<PlanError> add_motion(Ctx& ctx, const std::vector<Eigen::VectorXd>& path,
                             const std::vector<std::size_t>& junctions, std::string description,
                             bool used_rrt) {
  const arm::JointLimits& limits = ctx.cfg.model.limits();
  const double r0 = ctx.cfg.blend_radius_rad;
  std::optional<CollisionHit> hit;
  const TorqueConstraint tc{
      &ctx.torque, &ctx.cfg.torque.steppers,
      motion_payload(ctx.cfg.torque, ctx.cfg.gripper.tool_length_m(), ctx.holding)};
  TorqueMargin margin;
  for (double r : {r0, r0 / 3, 0.0}) {
    const auto blended = blend_junctions(path, junctions, r);
    auto traj = time_parameterize(blended, limits, ctx.cfg.timing, &tc);
    if (!traj) {
      return Unexpected(PlanError{
          traj.error().code == TimingErrorCode::kTooHeavy ? Code::kTooHeavy : Code::kInternal,
          description + ": " + traj.error().message});
    }
    if (auto s = arm::check_limits(*traj, limits); !s) {
      if (r > 0.0) continue;
      return Unexpected(PlanError{Code::kInternal, description + ": " + s.error().message});
    }
    if (auto s = check_torque(ctx.torque, ctx.cfg.torque.steppers, tc.payload, *traj, kTorqueRelTol,
                              4, &margin);
        !s) {
      if (r > 0.0) continue;
      return Unexpected(PlanError{Code::kTooHeavy, description + ": " + s.error().message});
    }
    hit = first_collision_on_trajectory(ctx.scene, *traj, ctx.cfg.motion.check_resolution_m);
    if (std::getenv("CHESSARM_PLANNER_DEBUG")) {
      std::fprintf(stderr, "[planner] %s: blend %.3f -> %zu points, %.2f s%s%s\n",
                   description.c_str(), r, blended.size(), traj->duration(),
                   hit ? ", collides: " : "",
                   hit ? (hit->contact.a + " / " + hit->contact.b).c_str() : "");
    }
    if (hit) continue;
    PlanStep step;
    step.kind = PlanStep::Kind::kMotion;
    step.description = std::move(description);
    step.used_rrt = used_rrt;
    auto [d, pair] = min_clearance_on_trajectory(ctx.scene, *traj, 16);
    step.min_clearance_m = d;
    if (d < ctx.plan.min_clearance_m) {
      ctx.plan.min_clearance_m = d;
      ctx.plan.min_clearance_pair = pair.a + " / " + pair.b;
    }
    ctx.plan.torque_margin.merge(margin, ctx.plan.total_arm_time_s);
    step.trajectory = std::move(*traj);
    ctx.plan.total_arm_time_s += step.trajectory.duration();
    ctx.q = step.trajectory.points.back().q;
    ctx.plan.steps.push_back(std::move(step));
    return {};
  }
  char buf[64];
  std::snprintf(buf, sizeof buf, " at t = %.2f s", hit ? hit->at : 0.0);
  return Unexpected(PlanError{
      Code::kNoPath, description + ": " + hit->contact.a + " would touch " + hit->contact.b + buf});
}

}  // namespace

void add_gripper(Ctx& ctx, double width, bool grasp, std::string description) {
  PlanStep step;
  step.kind = PlanStep::Kind::kGripper;
  step.gripper_width_m = width;
  step.grasp = grasp;
  step.description = std::move(description);
  ctx.plan.steps.push_back(std::move(step));
  ctx.width = width;
  ctx.scene.set_finger_opening(width);
}

// One motion: `pre` (ends where the transit starts) -> transit to q_goal -> `post` (starts at
// q_goal). The transit is first the direct joint segment; only if that trajectory collides is
// plan_transit asked (RRTConnect + simplification when the direct segment is blocked).
Status<PlanError> add_leg(Ctx& ctx, const std::vector<Eigen::VectorXd>& pre,
                          const Eigen::VectorXd& q_goal, const std::vector<Eigen::VectorXd>& post,
                          const std::string& description) {
  std::vector<std::size_t> junctions;
  auto build = [&](const std::vector<Eigen::VectorXd>& transit) {
    std::vector<Eigen::VectorXd> path = pre;
    junctions.clear();
    junctions.push_back(append(path, transit));
    for (std::size_t k = 1; k + 1 < transit.size(); ++k) {
      junctions.push_back(junctions.front() + k);
    }
    if (!post.empty()) junctions.push_back(append(path, post));
    return path;
  };
  auto direct = add_motion(ctx, build({pre.back(), q_goal}), junctions, description, false);
  if (direct || direct.error().code != Code::kNoPath) return direct;
  auto transit =
      plan_transit(ctx.scene, pre.back(), q_goal, ctx.cfg.model.limits(), ctx.cfg.motion);
  if (!transit) return Unexpected(from_motion(transit.error(), description));
  if (!transit->used_rrt) return direct;  // the transit is free: the collision is elsewhere
  return add_motion(ctx, build(transit->path), junctions, description, true);
}

// Dense joint path of the retreat from the last place up to height z (or just [q]).
Expected<std::vector<Eigen::VectorXd>, PlanError> retreat(Ctx& ctx, double z) {
  if (!ctx.last_place) return std::vector<Eigen::VectorXd>{ctx.q};
  z = std::max(z, ctx.last_place->translation().z() + 0.01);
  auto line = cartesian_line(ctx.cfg.model, *ctx.last_place, raised(*ctx.last_place, z), ctx.q);
  if (!line) return Unexpected(from_motion(line.error(), "retreat after the last place"));
  return *line;
}

namespace {

// Candidate jaw yaws: the two board diagonals, each both ways (J6 differs by pi).
std::vector<double> yaw_candidates(double psi0) {
  return {psi0, psi0 + kPi / 2, psi0 - kPi / 2, psi0 + kPi};
}

struct Poses {
  double psi = 0.0;
  Eigen::Isometry3d grasp, above_grasp, place, above_place;
  Eigen::VectorXd q_above_grasp, q_above_place;
  double cost = 0.0;
};

// IK feasibility of the four key poses of a transfer with jaw yaw psi.
// With `local`, transit heights clear only the pieces near the path (corridor from the TCP to
// the piece, and from the piece to its destination); else the tallest piece anywhere.
Expected<Poses, PlanError> key_poses(Ctx& ctx, int piece_index, const Eigen::Vector3d& to_R,
                                     const std::string& to_text, double psi, bool local) {
  const PhysicalPiece& piece = ctx.pieces[piece_index];
  const auto& d = ctx.cfg.board.piece(piece.piece.type);
  const Eigen::Vector3d tcp = arm::fk_tool(ctx.cfg.model, ctx.q).translation();
  const double z_top_pick =
      local ? ctx.z_top_near(tcp, piece.p_R, -1, ctx.corridor_open()) : ctx.z_top();
  const double z_top_carry =
      local ? ctx.z_top_near(piece.p_R, to_R, piece_index, ctx.corridor_carry(piece.piece.type))
            : ctx.z_top();
  const double z_empty = z_top_pick + ctx.cfg.transit_margin_m;
  const double z_carry = z_top_carry + ctx.cfg.transit_margin_m + d.grasp_height_m;
  Poses p;
  p.psi = psi;
  p.grasp = top_down_tool_pose(piece.p_R + Eigen::Vector3d(0, 0, d.grasp_height_m), psi);
  p.above_grasp = raised(p.grasp, std::max(z_empty, p.grasp.translation().z()));
  p.place =
      top_down_tool_pose(to_R + Eigen::Vector3d(0, 0, d.grasp_height_m + ctx.cfg.place_drop_m), psi);
  p.above_place = raised(p.place, z_carry);
  const std::string who = piece.piece.name();
  auto check = [&](const Eigen::Isometry3d& X, const Eigen::VectorXd& seed,
                   const std::string& what) -> Expected<Eigen::VectorXd, PlanError> {
    auto q = arm::ik_nearest(ctx.cfg.model, X, seed);
    if (!q) {
      return Unexpected(
          PlanError{Code::kUnreachable, what + " (TCP at " + mm(X.translation().z()) +
                                            " height) is unreachable: " + q.error().message});
    }
    return *q;
  };
  auto qa = check(p.above_grasp, ctx.q, "above the " + detail::describe(piece));
  if (!qa) return Unexpected(qa.error());
  auto qg = check(p.grasp, *qa, "grasping the " + detail::describe(piece));
  if (!qg) return Unexpected(qg.error());
  auto qap = check(raised(p.grasp, z_carry), *qg, "lifting the " + detail::describe(piece));
  if (!qap) return Unexpected(qap.error());
  auto qb = check(p.above_place, *qap, "above " + to_text + " carrying the " + who);
  if (!qb) return Unexpected(qb.error());
  auto qp = check(p.place, *qb, "placing the " + who + " at " + to_text);
  if (!qp) return Unexpected(qp.error());
  p.q_above_grasp = *qa;
  p.q_above_place = *qb;
  p.cost = (*qa - ctx.q).cwiseAbs().sum() + (*qb - *qap).cwiseAbs().sum();
  return p;
}
}  // namespace

// Plans one pick-and-place: approach (retreat + transit + descend), close, carry (lift +
// transit + descend), open. `next_open` is the opening the next pick needs (0 if none).
Status<PlanError> plan_transfer(Ctx& ctx, const Transfer& tr, double next_open) {
  PhysicalPiece& piece = ctx.pieces[tr.piece];
  const std::string from_text = detail::describe(piece);
  // Choose the jaw yaw: every feasible candidate, cheapest first.
  std::vector<Poses> options;
  std::optional<PlanError> first_error;
  // Low (local) transit heights first, cheapest yaw first; then the global heights.
  for (bool local : {true, false}) {
    std::vector<Poses> group;
    for (double psi : yaw_candidates(ctx.psi0)) {
      auto p = key_poses(ctx, tr.piece, tr.to_R, tr.to_text, psi, local);
      if (p) {
        group.push_back(*p);
      } else if (!first_error) {
        first_error = p.error();
      }
    }
    std::sort(group.begin(), group.end(),
              [](const Poses& a, const Poses& b) { return a.cost < b.cost; });
    for (const Poses& p : group) {
      const bool same_as_local =
          !local && std::any_of(options.begin(), options.end(), [&](const Poses& o) {
            return o.psi == p.psi &&
                   std::abs(o.above_grasp.translation().z() - p.above_grasp.translation().z()) <
                       1e-9 &&
                   std::abs(o.above_place.translation().z() - p.above_place.translation().z()) <
                       1e-9;
          });
      if (!same_as_local) options.push_back(p);
    }
  }
  if (options.empty()) return Unexpected(*first_error);

  const auto& d = ctx.cfg.board.piece(piece.piece.type);
  const double open = ctx.open_width(piece.piece.type);
  std::optional<PlanError> last_error;
  for (const Poses& p : options) {
    const std::size_t steps_before = ctx.plan.steps.size();
    const double time_before = ctx.plan.total_arm_time_s;
    const Eigen::VectorXd q_before = ctx.q;
    const auto saved_last_place = ctx.last_place;
    const double width_before = ctx.width;
    const double clearance_before = ctx.plan.min_clearance_m;
    const std::string pair_before = ctx.plan.min_clearance_pair;
    auto undo = [&]() {
      ctx.plan.steps.resize(steps_before);
      ctx.plan.total_arm_time_s = time_before;
      ctx.plan.min_clearance_m = clearance_before;
      ctx.plan.min_clearance_pair = pair_before;
      ctx.q = q_before;
      ctx.last_place = saved_last_place;
      ctx.width = width_before;
      ctx.scene.set_finger_opening(width_before);
    };
    // --- Approach with the empty gripper.
    ctx.scene.clear_allowed();
    ctx.scene.set_finger_opening(ctx.width);
    if (ctx.released >= 0) ctx.scene.allow_gripper_contact(ctx.pieces[ctx.released].object_id);
    ctx.scene.allow_gripper_contact(piece.object_id);
    auto path = retreat(ctx, p.above_grasp.translation().z());
    if (!path) return Unexpected(path.error());
    auto down = cartesian_line(ctx.cfg.model, p.above_grasp, p.grasp, p.q_above_grasp);
    if (!down) {
      last_error = from_motion(down.error(), "descending to the " + from_text);
      undo();
      continue;
    }
    if (auto s = add_leg(ctx, *path, p.q_above_grasp, *down, "approach the " + from_text); !s) {
      last_error = s.error();
      undo();
      continue;
    }
    // --- Grasp.
    const int object_id = piece.object_id;
    const Eigen::VectorXd q_grasp = ctx.q;
    add_gripper(ctx, d.grasp_diameter_m, true, "close on the " + from_text);
    ctx.plan.steps.back().held = from_text;
    ctx.scene.clear_allowed();
    ctx.scene.remove_object(object_id);
    piece.object_id = -1;
    ctx.scene.attach(piece.piece.name() + " (held)", 0.5 * d.base_diameter_m,
                     -(d.height_m - d.grasp_height_m), d.grasp_height_m);
    ctx.holding = true;
    const int released_before = ctx.released;
    ctx.released = -1;
    auto restore_piece = [&]() {
      ctx.scene.detach();
      ctx.holding = false;
      detail::add_piece(ctx.cfg, ctx.scene, piece);
      ctx.released = released_before;
      // add_piece gave the piece a new object id; the caller's allowed set is rebuilt anyway.
    };
    // --- Carry: lift, transit, descend.
    const double z_carry = p.above_place.translation().z();
    auto lift = cartesian_line(ctx.cfg.model, p.grasp, raised(p.grasp, z_carry), q_grasp);
    if (!lift) {
      last_error = from_motion(lift.error(), "lifting the " + from_text);
      restore_piece();
      undo();
      continue;
    }
    auto down2 = cartesian_line(ctx.cfg.model, p.above_place, p.place, p.q_above_place);
    if (!down2) {
      last_error = from_motion(down2.error(), "descending to " + tr.to_text);
      restore_piece();
      undo();
      continue;
    }
    if (auto s = add_leg(ctx, *lift, p.q_above_place, *down2,
                         "carry the " + from_text + " to " + tr.to_text);
        !s) {
      last_error = s.error();
      restore_piece();
      undo();
      continue;
    }
    // --- Release.
    ctx.scene.detach();
    ctx.holding = false;
    piece.p_R = tr.to_R;
    piece.place = tr.to_place;
    piece.index = tr.to_index;
    detail::add_piece(ctx.cfg, ctx.scene, piece);
    add_gripper(ctx, std::max(open, next_open), false,
                "release the " + piece.piece.name() + " at " + tr.to_text);
    ctx.released = tr.piece;
    ctx.last_place = p.place;
    return {};
  }
  return Unexpected(*last_error);
}

int find_piece(const Ctx& ctx, Place place, int index) {
  for (std::size_t i = 0; i < ctx.pieces.size(); ++i) {
    if (ctx.pieces[i].place == place && ctx.pieces[i].index == index &&
        ctx.pieces[i].object_id >= 0) {
      return static_cast<int>(i);
    }
  }
  return -1;
}
}  // namespace chessarm::planner::detail
