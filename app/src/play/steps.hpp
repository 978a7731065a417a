#pragma once
/// The play loop's steps (DESIGN.md "The play loop"), each a free function on the game's
/// PlayContext. A step reports what happens as events (play/events.hpp) and throws PlayAbort
/// when the game cannot go on. game.cpp strings them together:
///
///   start_up -> { person_turn | arm_turn } per ply -> record_ply -> ... -> finish
///   arm_turn = engine_turn -> plan_checked -> execute (recover_arm on a link fault)
///              -> post-move check (await_position) -> record_ply

#include <Eigen/Core>
#include <chrono>
#include <optional>
#include <string>

#include "chessarm/engine/engine.hpp"
#include "play/context.hpp"

namespace chessarm::app {

/// Seconds [s] of the steady clock since t0 (the steps' timing figures).
inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// ---------------------------------------------------------------- start-up (startup.cpp)
/// The record (new or resumed), the simulated world, arm, engine, person, camera, hand-eye
/// calibration, the board's pose X_RB, the board checked against the position, the arm at
/// rest; ends with GameStarted.
void start_up(PlayContext& c);
/// The camera the game watches: the simulated camera (renders c.world) when camera.source is
/// empty, else a device or stream OpenCV opens. @pre c.camera_model and (simulation) c.world.
std::unique_ptr<FrameSource> open_camera(PlayContext& c);
/// X_RB from one stable view: X_RC X_CB with the residual tilt dropped (the board lies flat).
/// Sets c.pcfg.X_RB; returns the view.
Sighting locate_board(PlayContext& c);

// ---------------------------------------------------------------- seeing (seeing.cpp)
/// Runs the simulation's next scripted world event (one per frame).
void world_tick(PlayContext& c);
/// A stable view within `frames` frames (the world ticks before each); emits FrameRead.
Sighting look_stable(PlayContext& c, int frames, const std::string& what);
/// Emits FrameRead for a view the loop acts on.
void emit_frame(const PlayContext& c, const Sighting& view, const std::string& purpose);
/// Waits until the camera shows `position` (the post-move check); emits BoardMismatch for
/// each view that differs and asks the person to fix the board (the simulated person does).
/// On success the view becomes c.reference / c.last_view.
void await_position(PlayContext& c, const board::Position& position, Sighting view,
                    const std::string& what);
/// The reason the camera cannot read the board with the arm at joints `q` ("the arm hides d7,
/// e7 from the camera": squares behind the arm's bodies as the program places them with its
/// X_RC and X_RB; arm_in_view.hpp), or nullopt when the arm hides none. (clear_view.cpp)
std::optional<std::string> arm_hides_squares(PlayContext& c, const Eigen::VectorXd& q);
/// Before the camera reads: when the arm hides squares it parks at the rest pose (a checked
/// motion; Note and diagnostics "arm_in_view"); when it hides squares there too the game ends
/// naming them (a rest pose in the camera's view is a configuration error). Nothing to do
/// without tags (corners or grid: no X_RC). (clear_view.cpp)
void clear_view(PlayContext& c, const std::string& what);
/// "e4 expected w seen ., d5 unreadable (expected b), ..." for the squares whose state differs
/// and those read too unsure to count.
std::string occupancy_diff(const vision::SquareObservations& want,
                           const vision::SquareObservations& seen);

// ---------------------------------------------------------------- turns
/// The person's ply: (simulation) the person acts, then the camera is watched until a stable
/// view differs from the reference and a legal move explains it. Returns the reason when the
/// turn ends the game (resignation, agreed draw; c.resign_result set). (person_turn.cpp)
std::optional<std::string> person_turn(PlayContext& c, int ply);
/// The arm's ply: engine, plan, stream, check, record. Returns the reason when it resigns.
/// (arm_turn.cpp)
std::optional<std::string> arm_turn(PlayContext& c, int ply);

// ---------------------------------------------------------------- engine (engine_turn.cpp)
/// Errors after which a restarted engine is asked again (a crash, a hang, no or an illegal
/// move); the others end the game.
bool engine_error_restartable(engine::EngineErrorCode code);
/// The resignation rule: counts consecutive scores below -resign_cp (centipawns only; other
/// scores leave the count alone); true when `resign_moves` in a row are. resign_cp <= 0: never.
bool resign_by_score(int& low_scores, const std::optional<engine::Score>& score, int resign_cp,
                     int resign_moves);
/// The engine's move for the position (injected engine faults strike first); restarts the
/// engine up to twice on a restartable error; emits Fault / Recovery / EngineResult.
engine::SearchResult engine_turn(PlayContext& c, int ply);

// ---------------------------------------------------------------- arm motion (motion.cpp)
/// Plans the arm's move from `q` and re-checks the plan (planner::verify) with the joints'
/// acceleration limits x the arm's accel_scale() (fault `fling`: 4, scaled_limits); emits
/// nothing. (arm_turn.cpp)
planner::MovePlan plan_checked(PlayContext& c, const board::Position& before,
                               const engine::SearchResult& r, const Eigen::VectorXd& q);
/// Executes a checked plan step by step (StreamProgress); on a link fault stops, recovers
/// (recover_arm) and continues the interrupted step from where the arm stopped
/// (planner::resume_plan, logged as a "resume" motion). Adds the streaming wall time to
/// `stream_s`.
void execute(PlayContext& c, const planner::MovePlan& plan, const Eigen::VectorXd& q_start,
             const board::Position& position, double& stream_s);
/// A joint motion to `goal`, planned and checked from where the arm is, retried after a
/// recovered fault (3 attempts).
void move_joints_checked(PlayContext& c, const Eigen::VectorXd& goal, const std::string& what);
/// After a failed exchange: the link recovered (ArmLink::recover) and the arm at rest
/// (ArmLink::settle); returns the rest pose [rad].
Eigen::VectorXd recover_arm(PlayContext& c, const arm::driver::DriverError& error);
/// Writes a plan to the motion log before it is streamed and emits PlanReady; returns its
/// file number.
int log_motion(PlayContext& c, const std::string& kind, const std::string& what,
               const board::Position& position, const std::string& move_uci,
               const Eigen::VectorXd& q_start, const planner::MovePlan& plan, int original,
               int done);
/// How far a released piece at (x, y) in B lies from the nearest square centre, or off the
/// board from the nearest tray slot [m].
double placement_error_m(const board::BoardGeometry& board, double x, double y);
/// The simulated hand-eye calibration (no X_RC saved): `chessarm calibrate hand-eye`'s
/// procedure, saved to `path`, then back to the start pose by a checked motion -- also after
/// a failure, so the arm is not left over the board.
Eigen::Isometry3d calibrate_hand_eye(PlayContext& c, const std::string& path);

// ---------------------------------------------------------------- record (record_ply.cpp)
/// The PGN of the game so far with `result`.
std::string game_pgn(const board::Game& game, board::Color person, bool simulated_arm,
                     const std::string& result);
/// The tray and reserve bookkeeping of the arm's move: marks the slots the plan used in
/// `pcfg`; returns the journal's "tray" list, sets diagnostics "reserve_slot".
nlohmann::json book_tray(planner::PlannerConfig& pcfg, const board::Position& before,
                         const board::Move& move, const planner::MovePlan& plan,
                         nlohmann::json& diagnostics);
/// Simulation truth of a carry on the physical world (journal only): after a gripper action
/// that ended one (released or dropped), appends the held piece's peak finger contact force,
/// its slip in the jaws and whether it was dropped to sim_truth "carries".
void note_carry(PlayContext& c);
/// Simulation truth on the physical world (journal only): sim_truth "displaced" lists every
/// piece the arm did not grasp that moved more than 2 mm since the arm's move began.
void note_displaced(PlayContext& c);
/// The ply is played (c.game is after it): builds its journal entry and emits PlyRecorded
/// (the journal subscriber writes it).
void record_ply(PlayContext& c, int ply, const board::Move& m, const std::string& san,
                const std::string& by);
/// The game has a result: emits GameOver (the journal subscriber writes the result).
int finish(PlayContext& c, const std::string& result, const std::string& reason);

}  // namespace chessarm::app
