// The arm's motions in the play loop (play/steps.hpp): checked plans streamed step by step,
// recovery after a link fault, joint motions, the motion log, the built-in hand-eye
// calibration.
#include <chrono>
#include <cmath>
#include <limits>

#include "chessarm/planner/recovery.hpp"
#include "play/hand_eye_flow.hpp"
#include "play/held_piece.hpp"
#include "play/steps.hpp"

namespace chessarm::app {
namespace {

using board::Position;
using Clock = std::chrono::steady_clock;

/// Simulation truth of a release (journal only): the ply's largest placement error is kept.
void note_placement(PlayContext& c, const sim::GripperOutcome& g) {
  const double e = placement_error_m(c.pcfg.board, g.p_BG.x(), g.p_BG.y());
  c.sim_truth["placement_error_m"] = std::max(c.sim_truth.value("placement_error_m", 0.0), e);
}

/// One step of a plan: a streamed trajectory or a gripper action.
Status<arm::driver::DriverError> run_step(PlayContext& c, const planner::PlanStep& step,
                                          double& stream_s) {
  if (step.kind == planner::PlanStep::Kind::kMotion) {
    const auto t0 = Clock::now();
    auto r = c.arm->stream(step.trajectory);
    stream_s += seconds_since(t0);
    if (!r) return fail(r.error().code, r.error().message);
    return {};
  }
  sim::GripperOutcome g;
  Status<arm::driver::DriverError> st = c.arm->gripper(step.gripper_width_m, step.grasp, &g);
  if (st && c.world && !g.note.empty()) c.diagnostics["gripper_notes"].push_back(g.note);
  if (st && c.world && !g.closed && g.piece) note_placement(c, g);
  if (st) note_carry(c);
  return st;
}

/// The arm is not where it was commanded: a joint left its planned path (ROS firmware: the
/// encoders, kTrackingError) or the Annin firmware's encoder check flagged it (kCollision).
/// On a stepper arm that is a motor that lost steps or an arm that hit something; moving it
/// on could drop the piece it holds or push on what it hit, so the game stops with the arm at
/// rest (docs/play.md "Time scale and tracking").
bool off_its_path(const arm::driver::DriverError& e) {
  return e.code == arm::driver::DriverErrorCode::kTrackingError ||
         e.code == arm::driver::DriverErrorCode::kCollision;
}

/// Ends the game after off_its_path(): what happened, and what to check before --resume.
/// `held`: the piece in the jaws ("black queen on a1"), "" when they hold none; it is
/// recorded for --resume (play/held_piece.hpp) and stays in the jaws: opening them off the
/// planned path would drop it.
[[noreturn]] void stop_off_its_path(PlayContext& c, const std::string& what,
                                    const arm::driver::DriverError& e,
                                    const std::string& held = {}) {
  const bool simulated = c.arm && c.arm->simulated();
  std::string next =
      "next step: a motor lost steps (its drive could not give the torque the motion needed: a "
      "heavier load than planned, too little drive current or supply voltage) or the arm hit "
      "something; check that the arm moves freely and what it carries";
  next += simulated ? " (in simulation: the drives and loads of sim.plant, docs/arm_driver.md)"
                    : " and its drives";
  next += " before resuming the game";
  std::string message = "arm: " + what + ": " + e.message +
                        "; the arm is off its planned path (lost steps or a collision), it is "
                        "stopped and not moved on";
  if (!held.empty()) {
    message += "; the gripper still holds the " + held;
    const std::string file = (c.record->dir() / kHeldPieceFile).string();
    if (const std::string w = write_held_piece(c.record->dir(), {held, what, simulated});
        !w.empty()) {
      message += " (cannot record it: " + w + ")";
    }
    next += simulated ? "; --resume rebuilds the simulated world from the record, the piece on "
                        "its square"
                      : "; take the piece out of the jaws, set it back on its square, delete " +
                            file + " and resume";
  }
  throw PlayAbort{kPlayFailed, message, next};
}

}  // namespace

double placement_error_m(const board::BoardGeometry& board, double x, double y) {
  double e = std::numeric_limits<double>::infinity();
  if (auto sq = board.square_at(x, y)) {
    const board::Point3 centre = board.p_BS(*sq);
    e = std::hypot(centre.x - x, centre.y - y);
  } else {
    for (const board::Point3& t : board.tray_slots_B) e = std::min(e, std::hypot(t.x - x, t.y - y));
  }
  return e;
}

int log_motion(PlayContext& c, const std::string& kind, const std::string& what,
               const Position& position, const std::string& move_uci,
               const Eigen::VectorXd& q_start, const planner::MovePlan& plan, int original,
               int done) {
  MotionRecord m;
  m.ply = static_cast<int>(c.game.moves().size()) + (kind == "joint" ? 0 : 1);
  m.kind = kind;
  m.what = what;
  m.fen = position.to_fen();
  m.move_uci = move_uci;
  m.q_start = q_start;
  m.X_RB = c.pcfg.X_RB.matrix();
  m.tray = c.pcfg.tray_occupancy;
  m.reserve = c.pcfg.reserve_available;
  m.plan = plan;
  m.original = original;
  m.done = done;
  m.accel_scale = c.arm->accel_scale();
  const int ply = m.ply;
  std::string error;
  const int seq = c.motion_log->write(std::move(m), &error);
  if (seq < 0) throw PlayAbort{kPlayFailed, "cannot save the motion log: " + error};
  c.bus.emit(PlanReady{ply, kind, what, move_uci,
                       std::make_shared<const planner::MovePlan>(plan), q_start});
  return seq;
}

Eigen::VectorXd recover_arm(PlayContext& c, const arm::driver::DriverError& error) {
  if (auto r = c.arm->recover(error, c.out); !r) {
    throw PlayAbort{kPlayFailed, "arm link lost: " + r.error().message};
  }
  auto q = c.arm->settle();
  if (!q) throw PlayAbort{kPlayFailed, "arm: " + q.error().message};
  return *q;
}

void execute(PlayContext& c, const planner::MovePlan& plan, const Eigen::VectorXd& q_start,
             const Position& position, double& stream_s) {
  const int ply = c.ply();
  planner::MovePlan current = plan;
  std::vector<int> orig_index(plan.steps.size());
  for (std::size_t i = 0; i < orig_index.size(); ++i) orig_index[i] = static_cast<int>(i);
  std::size_t done = 0;  // original steps completed
  int recoveries = 0;
  std::string held;  // the piece in the jaws (PlanStep::held of the last grasp), "" when none
  for (std::size_t k = 0; k < current.steps.size();) {
    const planner::PlanStep& step = current.steps[k];
    const bool motion = step.kind == planner::PlanStep::Kind::kMotion;
    const int steps = static_cast<int>(current.steps.size());
    c.bus.emit(StreamProgress{ply, static_cast<int>(k), steps, step.description, motion, false});
    const Status<arm::driver::DriverError> st = run_step(c, step, stream_s);
    if (st) {
      if (!motion) held = step.grasp ? step.held : std::string();
      c.bus.emit(StreamProgress{ply, static_cast<int>(k), steps, step.description, motion, true});
      if (orig_index[k] >= 0) done = static_cast<std::size_t>(orig_index[k]) + 1;
      ++k;
      continue;
    }
    const auto t_fault = Clock::now();
    c.bus.emit(Fault{ply, "arm", step.description, st.error().message});
    (void)c.arm->driver().stop();
    if (off_its_path(st.error())) stop_off_its_path(c, step.description, st.error(), held);
    if (++recoveries > 3) throw PlayAbort{kPlayFailed, "arm: giving up after 3 recoveries"};
    const Eigen::VectorXd q_now = recover_arm(c, st.error());
    auto resumed = planner::resume_plan(c.pcfg, position, plan, q_start, done, q_now);
    if (!resumed) {
      throw PlayAbort{kPlayFailed, "cannot continue the move: " + resumed.error().message};
    }
    log_motion(c, "resume", "continuation after: " + st.error().message, position,
               c.motion_move_uci, q_now, *resumed, c.motion_seq, static_cast<int>(done));
    std::vector<int> idx;
    if (resumed->steps.size() > plan.steps.size() - done) idx.push_back(-1);
    for (std::size_t i = done; i < plan.steps.size(); ++i) idx.push_back(static_cast<int>(i));
    current = std::move(*resumed);
    orig_index = std::move(idx);
    k = 0;
    const double recovery_s = seconds_since(t_fault);
    c.diagnostics["recoveries"].push_back({{"error", arm::driver::to_string(st.error().code)},
                                           {"message", st.error().message},
                                           {"recovery_s", recovery_s}});
    c.bus.emit(Recovery{ply, "arm", recovery_s, "continuing the move"});
  }
}

void move_joints_checked(PlayContext& c, const Eigen::VectorXd& goal, const std::string& what) {
  for (int attempt = 1;; ++attempt) {
    auto q = c.arm->q();
    if (!q) throw PlayAbort{kPlayFailed, "arm: " + q.error().message};
    auto traj = planner::plan_joint_motion(c.pcfg, c.game.position(), *q, goal);
    if (!traj) throw PlayAbort{kPlayFailed, "arm motion " + what + ": " + traj.error().message};
    if (traj->points.size() < 2) return;
    planner::MovePlan one;
    one.steps.push_back({planner::PlanStep::Kind::kMotion, "joint motion " + what, *traj, 0.0,
                         false, 0.0, false, {}});
    log_motion(c, "joint", "joint motion " + what, c.game.position(), "", *q, one, -1, 0);
    const auto t_fault = Clock::now();
    auto r = c.arm->stream(*traj);
    if (r) return;
    c.bus.emit(Fault{c.ply(), "arm", "motion " + what, r.error().message});
    if (off_its_path(r.error())) {
      (void)c.arm->driver().stop();
      stop_off_its_path(c, "joint motion " + what, r.error());
    }
    if (attempt >= 3) throw PlayAbort{kPlayFailed, "arm motion " + what + ": " + r.error().message};
    (void)recover_arm(c, r.error());
    c.bus.emit(Recovery{c.ply(), "arm", seconds_since(t_fault), ""});
  }
}

Eigen::Isometry3d calibrate_hand_eye(PlayContext& c, const std::string& path) {
  auto q0 = c.arm->q();
  if (!q0) throw PlayAbort{kPlayFailed, "arm: " + q0.error().message};
  HandEyeFlowOptions ho = hand_eye_options(c.cfg);
  ho.out_path = path;
  HandEyeSimCamera frames(*c.world, *c.arm, c.pcfg.model, c.camera_model, c.X_RC_true,
                          c.world->X_RB(), c.render, ho, c.pcfg.gripper);
  if (c.opt.sim_hide_tag_percent > 0) frames.hide_tag(c.opt.sim_hide_tag_percent / 100.0, ho.seed);
  const HandEyeTruth truth{c.X_RC_true, [&frames] { return frames.last_X_CT_true(); }};
  auto rough = rough_camera_from_board(frames, c.camera_model, c.pcfg.board, c.pcfg.X_RB);
  if (!rough) throw PlayAbort{kPlayFailed, "hand-eye calibration: " + rough.error().message};
  auto r = run_hand_eye_flow(*c.arm, frames, c.pcfg, c.camera_model, *rough, c.game.position(),
                             ho, c.out, &truth);
  const std::string returned = [&]() -> std::string {
    auto q_now = c.arm->q();
    if (!q_now) return "arm: " + q_now.error().message;
    auto back = planner::plan_joint_motion(c.pcfg, c.game.position(), *q_now, *q0,
                                           tag_plate_tool(ho));
    if (!back) return back.error().message;
    if (back->points.size() > 1) {
      if (auto st = c.arm->stream(*back); !st) return st.error().message;
    }
    auto q_end = c.arm->q();
    if (!q_end) return "arm: " + q_end.error().message;
    c.say("hand-eye: back at the start pose (joints within ",
          (*q_end - *q0).cwiseAbs().maxCoeff() * 180 / M_PI, " deg)");
    return "";
  }();
  std::string why;
  if (!r) why = r.error().message;
  if (!returned.empty()) {
    why += (why.empty() ? "" : "; ") + std::string("return to the start pose: ") + returned;
  }
  if (!why.empty()) throw PlayAbort{kPlayFailed, "hand-eye calibration: " + why};
  return r->X_RC;
}

}  // namespace chessarm::app
