// The arm's ply (play/steps.hpp): engine, resignation, plan and check, serial faults, stream,
// tray bookkeeping, the post-move check with the camera, the record.
#include <chrono>

#include "play/show.hpp"
#include "play/steps.hpp"

namespace chessarm::app {
namespace {

using board::Color;
using board::Move;
using board::Piece;
using board::Position;
using Clock = std::chrono::steady_clock;

/// --inject garble/drop/disconnect/estop: the emulator misbehaves 60 lines into this move.
void inject_serial_faults(PlayContext& c, int ply) {
  if (!c.arm->emulator()) return;
  using FK = arm::driver::Fault::Kind;
  const std::pair<const char*, FK> kinds[] = {{"garble", FK::kGarble},
                                             {"drop", FK::kDropReply},
                                             {"disconnect", FK::kDisconnect},
                                             {"estop", FK::kEstop}};
  for (const auto& [name, kind] : kinds) {
    if (!c.fault_at(name, ply)) continue;
    arm::driver::Fault f;
    f.kind = kind;
    f.after_command = c.arm->emulator()->received_lines() + 60;
    c.arm->emulator()->inject(f);
    c.diagnostics["fault"] = name;
    c.bus.emit(Fault{ply, "injected", name, "the firmware emulator's serial link misbehaves"});
  }
}

/// --inject knock/tip: the arm's piece falls over (off its square / in place) after release;
/// on the physical world pushed, the rest is physics (sim::World::knock_over).
void inject_knock(PlayContext& c, int ply, board::Square to) {
  if (c.fault_at("knock", ply) && c.world && c.world->knock_over(to)) {
    c.diagnostics["fault"] = "knock";
    c.bus.emit(Fault{ply, "injected", "knock", "the arm's piece is knocked off its square"});
  }
  if (c.fault_at("tip", ply) && c.world && c.world->knock_over(to, /*in_place=*/true)) {
    c.diagnostics["fault"] = "tip";
    c.bus.emit(Fault{ply, "injected", "tip", "the arm's piece tips over on its square"});
  }
}

/// --inject loose (physical world): the servo holds with half its force limit for this move.
bool inject_loose(PlayContext& c, int ply) {
  if (!c.fault_at("loose", ply) || !c.world || !c.world->physical()) return false;
  c.world->set_grip_scale(0.5);
  c.diagnostics["fault"] = "loose";
  c.bus.emit(Fault{ply, "injected", "loose", "the gripper holds with half its force"});
  return true;
}

/// --inject fling (physical world): one move planned, checked and streamed at 4x the joints'
/// acceleration limits, the emulated firmware ramping 4x harder for it; the planner's stepper
/// torque constraint and the torque check before streaming still hold.
bool inject_fling(PlayContext& c, int ply) {
  if (!c.fault_at("fling", ply) || !c.world || !c.world->physical()) return false;
  if (!c.arm->set_accel_scale(kFlingAccelScale)) return false;
  c.diagnostics["fault"] = "fling";
  c.bus.emit(Fault{ply, "injected", "fling", "the arm's move at 4x its acceleration limits"});
  return true;
}

/// The move's faults `loose` and `fling` (grip scale, acceleration scale) back to 1 once the
/// move is streamed (end()), or on any other way out of the arm's ply, an exception included.
class MoveFaults {
 public:
  explicit MoveFaults(PlayContext& c) : c_(c) {}
  MoveFaults(const MoveFaults&) = delete;
  MoveFaults& operator=(const MoveFaults&) = delete;
  ~MoveFaults() { end(); }
  void end() {
    if (loose && c_.world) c_.world->set_grip_scale(1.0);
    if (fling) c_.arm->set_accel_scale(1.0);
    loose = fling = false;
  }
  bool loose = false;
  bool fling = false;

 private:
  PlayContext& c_;
};

}  // namespace

planner::MovePlan plan_checked(PlayContext& c, const Position& before,
                               const engine::SearchResult& r, const Eigen::VectorXd& q) {
  const double accel_scale = c.arm->accel_scale();
  planner::PlannerConfig scaled;
  if (accel_scale != 1.0) {
    scaled = c.pcfg;
    scaled.model.set_limits(scaled_limits(scaled.model.limits(), accel_scale));
  }
  const planner::PlannerConfig& pcfg = accel_scale != 1.0 ? scaled : c.pcfg;
  auto plan = planner::plan_move(pcfg, before, r.move, q);
  if (!plan) {
    throw PlayAbort{kPlayFailed, "cannot play " + r.san + ": " + plan.error().message +
                                     " (no motion was sent; the arm is at rest)"};
  }
  if (auto v = planner::verify(pcfg, before, r.move, *plan, q); !v) {
    throw PlayAbort{kPlayFailed,
                    "the plan for " + r.san + " failed its re-check: " + v.error().message};
  }
  return std::move(*plan);
}

std::optional<std::string> arm_turn(PlayContext& c, int ply) {
  const Position before = c.game.position();
  const engine::SearchResult r = engine_turn(c, ply);
  if (resign_by_score(c.low_scores, r.score, c.cfg.game.resign_cp, c.cfg.game.resign_moves)) {
    c.resign_result = c.person == Color::kWhite ? "1-0" : "0-1";
    return "the arm resigned (score " + std::to_string(r.score->value) + " cp)";
  }

  // Plan and check.
  auto t0 = Clock::now();
  auto q = c.arm->q();
  if (!q) throw PlayAbort{kPlayFailed, "arm: " + q.error().message};
  MoveFaults faults(c);
  faults.fling = inject_fling(c, ply);
  const planner::MovePlan plan = plan_checked(c, before, r, *q);
  c.timings["plan_s"] = seconds_since(t0);
  c.timings["arm_s"] = plan.total_arm_time_s;
  c.diagnostics["plan"] = {{"steps", plan.steps.size()},
                           {"min_clearance_m", plan.min_clearance_m},
                           {"closest", plan.min_clearance_pair}};

  // Serial faults strike in the middle of this move's motions.
  inject_serial_faults(c, ply);

  // Stream (the plan goes to the motion log first: what is streamed is on disk).
  c.motion_move_uci = r.uci;
  c.motion_seq = log_motion(c, "move", "arm plays " + r.san, before, r.uci, *q, plan, -1, 0);
  const auto t_exec = Clock::now();
  double stream_s = 0;
  if (c.world) c.world->mark_displacements();
  faults.loose = inject_loose(c, ply);
  execute(c, plan, *q, before, stream_s);
  faults.end();
  c.timings["stream_wall_s"] = stream_s;
  c.timings["execute_wall_s"] = seconds_since(t_exec);
  if (!plan.person_request.empty()) {
    c.say("please: ", plan.person_request);
    if (c.world) {
      sim::World* w = c.world.get();
      const board::Point3 centre = c.pcfg.board.p_BS(r.move.to);
      const Piece promoted{c.game.position().side_to_move(), *r.move.promotion};
      c.script.emplace_back([w, centre, promoted] { w->place(promoted, centre.x, centre.y); });
    }
  }
  c.diagnostics["tray"] = book_tray(c.pcfg, before, r.move, plan, c.diagnostics);

  (void)c.game.play(r.move);

  // Look: the board must show the new position.
  inject_knock(c, ply, r.move.to);
  note_displaced(c);
  t0 = Clock::now();
  Sighting view = look_stable(c, c.sim_camera() ? 40 : 100000, "checking the arm's move");
  await_position(c, c.game.position(), std::move(view), "position after " + r.san);
  c.timings["vision_s"] = seconds_since(t0);
  if (!c.opt.show_dir.empty()) {
    show_arm_ply(c.opt.show_dir, ply, c.last_view, c.camera_model, c.pcfg, plan);
  }
  record_ply(c, ply, r.move, r.san, "arm");
  return std::nullopt;
}

}  // namespace chessarm::app
