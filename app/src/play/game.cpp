// The play loop (DESIGN.md "The play loop"): start-up checks, then person / arm turns until
// the game ends, with the record written after every ply.
#include "play/game.hpp"

#include <chrono>
#include <cmath>
#include <csignal>
#include <deque>
#include <filesystem>
#include <functional>
#include <iostream>
#include <limits>
#include <optional>
#include <sstream>
#include <thread>

#include "calib/hand_eye.hpp"
#include "chessarm/arm/kinematics.hpp"
#include "chessarm/board/notation.hpp"
#include "chessarm/board/pgn.hpp"
#include "chessarm/engine/engine.hpp"
#include "chessarm/planner/planner.hpp"
#include "chessarm/planner/recovery.hpp"
#include "chessarm/vision/move_inference.hpp"
#include "chessarm/vision/renderer.hpp"
#include "game/record.hpp"
#include "play/arm_link.hpp"
#include "play/camera_source.hpp"
#include "play/eyes.hpp"
#include "play/hand_eye_flow.hpp"
#include "play/opponent.hpp"
#include "play/show.hpp"
#include "soak/motion_log.hpp"

namespace chessarm::app {
namespace {

namespace fs = std::filesystem;
using board::Color;
using board::Move;
using board::Piece;
using board::Position;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

const char* kFaultKinds[] = {"engine-crash", "engine-hang", "garble",    "drop", "disconnect",
                             "estop",        "cover-tag",   "knock",     "hand", "tip"};

/// Failure that ends the session (the record stays resumable).
struct Abort {
  int code;
  std::string message;
};

std::string color_name(Color c) { return c == Color::kWhite ? "white" : "black"; }

std::string diagram(const Position& p) {
  std::ostringstream o;
  for (int r = 7; r >= 0; --r) {
    o << "  " << r + 1 << " ";
    for (int f = 0; f < 8; ++f) {
      auto pc = p.piece_on(board::Square::at(f, r));
      o << (pc ? pc->to_char() : '.') << (f < 7 ? " " : "");
    }
    o << "\n";
  }
  o << "    a b c d e f g h\n";
  return o.str();
}

std::string occupancy_diff(const vision::SquareObservations& want,
                           const vision::SquareObservations& seen) {
  std::string out;
  for (int s = 0; s < 64; ++s) {
    const board::Square sq(s);
    if (want[sq].state != seen[sq].state) {
      if (!out.empty()) out += ", ";
      out += sq.to_string() + " expected " + vision::to_char(want[sq].state) + " seen " +
             vision::to_char(seen[sq].state);
    }
  }
  return out;
}

class Session {
 public:
  Session(const PlayOptions& options, std::ostream& out, std::ostream& err, std::istream& in)
      : opt_(options), cfg_(options.config), out_(out), err_(err), in_(in) {}

  int run() {
    try {
      start();
      return loop();
    } catch (const Abort& a) {
      err_ << "error: " << a.message << "\n";
      if (record_) err_ << "the game so far is saved in " << record_->dir().string()
                        << " (chessarm play --resume " << record_->dir().string() << ")\n";
      return a.code;
    }
  }

 private:
  // ---------------------------------------------------------------- start-up
  void start() {
    sim_ = cfg_.arm.serial.empty();
    const bool sim_camera = cfg_.camera.source.empty();
    pcfg_ = cfg_.planner;

    // The game record: new or resumed.
    const fs::path dir = cfg_.game.game_dir;
    if (opt_.resume) {
      auto r = GameRecord::open(dir);
      if (!r) throw Abort{kPlayFailed, "cannot resume: " + r.error().message};
      record_ = std::move(*r);
      if (!record_->result().empty()) {
        throw Abort{kPlayFailed, "the game in " + dir.string() + " is already over (" +
                                     record_->result() + ")"};
      }
      // The board of a resumed game lies where it lay (the simulated world is rebuilt there).
      const nlohmann::json& settings = record_->setup().settings;
      std::vector<double> offset;
      try {
        if (settings.contains("sim_board_offset")) {
          offset = settings.at("sim_board_offset").get<std::vector<double>>();
        }
        cfg_.sim.resume_board_offset(offset);
        cfg_.validate();
      } catch (const std::exception& e) {
        throw Abort{kPlayBadInput, "cannot resume: " + std::string(e.what())};
      }
      restore_game();
    } else {
      Position start = Position::start();
      if (!opt_.start_fen.empty()) {
        auto p = Position::from_fen(opt_.start_fen);
        if (!p) throw Abort{kPlayBadInput, "--fen: " + p.error().message};
        start = *p;
      }
      game_ = board::Game(start);
      GameSetup setup;
      setup.start_fen = start.to_fen();
      setup.person_color = cfg_.game.person_color;
      setup.settings = {{"engine", cfg_.engine.path},
                        {"elo", cfg_.engine.elo},
                        {"simulated_arm", sim_},
                        {"simulated_camera", sim_camera},
                        {"seed", cfg_.sim.seed},
                        {"sim_board_offset", cfg_.sim.board_offset()}};
      auto r = GameRecord::create(dir, setup);
      if (!r) throw Abort{kPlayBadInput, r.error().message};
      record_ = std::move(*r);
      if (auto s = record_->write_pgn(pgn_text("*")); !s) throw Abort{kPlayFailed, s.error().message};
    }
    person_ = record_->setup().person_color == "white" ? Color::kWhite : Color::kBlack;
    motion_log_ = std::make_unique<MotionLog>(record_->dir());
    pcfg_.tray_occupancy.assign(pcfg_.board.tray_slots_B.size(), std::nullopt);
    pcfg_.reserve_available.assign(pcfg_.board.reserve_slots.size(), true);
    restore_tray();

    // The simulated world (true X_RB: sim.board_offset off the nominal pose, and the true
    // camera pose), before anything looks at it. The program itself knows only the nominal
    // pcfg_.X_RB until the camera has measured the board.
    auto cam = vision::CameraModel::load(resolve_data_path(cfg_.camera.calibration));
    if (!cam) throw Abort{kPlayBadInput, "camera calibration: " + cam.error().message};
    camera_model_ = *cam;
    if (sim_ || sim_camera) {
      world_ = std::make_unique<sim::World>(pcfg_.board, sim_board_pose_true(cfg_), pcfg_.model,
                                            cfg_.sim.seed);
      world_->reset(game_.position());
      for (std::size_t i = 0; i < pcfg_.tray_occupancy.size(); ++i) {
        if (pcfg_.tray_occupancy[i]) {
          world_->place(*pcfg_.tray_occupancy[i], pcfg_.board.tray_slots_B[i].x,
                        pcfg_.board.tray_slots_B[i].y);
        }
      }
      for (std::size_t i = 0; i < pcfg_.reserve_available.size(); ++i) {
        if (!pcfg_.reserve_available[i]) {
          world_->remove_near(pcfg_.board.reserve_slots[i].p_B.x,
                              pcfg_.board.reserve_slots[i].p_B.y, 0.01);
        }
      }
    }

    // Arm.
    auto link = ArmLink::open(cfg_, pcfg_.model, world_.get(), out_);
    if (!link) throw Abort{kPlayFailed, link.error().message};
    arm_ = std::move(*link);
    if (auto s = arm_->reference_encoders(cfg_.arm.calibrate, out_); !s) {
      throw Abort{kPlayFailed, "arm calibration failed: " + s.error().message};
    }

    // Engine.
    engine::EngineConfig ec;
    ec.engine = cfg_.engine.path;
    for (const auto& [k, v] : cfg_.engine.options) ec.options.emplace_back(k, v);
    if (cfg_.engine.elo > 0) ec.strength = engine::Strength::elo(cfg_.engine.elo);
    if (auto s = engine_.start(ec); !s) throw Abort{kPlayFailed, "engine: " + s.error().message};
    out_ << "engine: " << engine_.id().name << " (" << engine_.id().path << ")"
         << (cfg_.engine.elo > 0 ? ", Elo " + std::to_string(cfg_.engine.elo) : ", full strength")
         << "\n";
    (void)engine_.new_game();

    // The person's side in simulation.
    if (sim_ || sim_camera) {
      if (cfg_.game.opponent == "engine") {
        auto o = EngineOpponent::start(cfg_.engine.path, cfg_.game.opponent_skill,
                                       cfg_.game.opponent_nodes);
        if (!o) throw Abort{kPlayFailed, o.error().message};
        opponent_ = std::move(*o);
      } else if (cfg_.game.opponent == "script") {
        auto o = ScriptOpponent::load(cfg_.game.script);
        if (!o) throw Abort{kPlayBadInput, o.error().message};
        opponent_ = std::move(*o);
      } else {
        opponent_ = std::make_unique<StdinOpponent>(in_, out_);
      }
      out_ << "person (simulated): " << opponent_->describe() << ", plays "
           << color_name(person_) << "\n";
    }

    // Camera.
    if (sim_camera) {
      // The camera is fixed in the room where config.sim puts it relative to the nominal board;
      // it sees the board where the world truly has it.
      X_RC_true_ = cfg_.planner.X_RB * sim_camera_pose(cfg_).inverse();
      const Eigen::Isometry3d X_CB = X_RC_true_.inverse() * world_->X_RB();
      render_.noise_sigma = cfg_.sim.noise_sigma;
      render_.light_intensity = cfg_.sim.light_intensity;
      render_.light_dir_B = {cfg_.sim.light_dir_B[0], cfg_.sim.light_dir_B[1],
                             cfg_.sim.light_dir_B[2]};
      render_.seed = cfg_.sim.seed;
      camera_ = std::make_unique<SimCamera>(*world_, camera_model_, X_CB, render_);
    } else {
      auto c = DeviceCamera::open(cfg_.camera.source, camera_model_.size());
      if (!c) throw Abort{kPlayFailed, c.error().message};
      camera_ = std::move(*c);
    }
    eyes_ = std::make_unique<Eyes>(*camera_, camera_model_, pcfg_.board);
    out_ << "camera: " << camera_->describe() << ", " << camera_model_.width_px << "x"
         << camera_model_.height_px << "\n";

    // Hand-eye calibration X_RC.
    std::string he_path = cfg_.camera.hand_eye;
    if (he_path.empty()) he_path = (fs::path(cfg_.game.game_dir).parent_path() / "hand_eye.yaml").string();
    auto he = load_hand_eye(he_path);
    if (he) {
      X_RC_ = he->X_RC;
      out_ << "hand-eye: " << he_path << " (" << he->method << ", residual "
           << he->residual_translation_m * 1e3 << " mm)\n";
    } else if (sim_ && sim_camera) {
      out_ << "hand-eye: no calibration at " << he_path
           << "; calibrating the simulated camera first\n";
      X_RC_ = calibrate_hand_eye(he_path);
    } else {
      throw Abort{kPlayFailed, "hand-eye calibration missing: " + he.error().message};
    }

    // Board pose: X_RB = X_RC X_CB, the planner works with this estimate.
    auto view = eyes_->wait_stable(40);
    if (!view) throw Abort{kPlayFailed, "board: " + view.error().message};
    const vision::BoardPose& bp = view->pose;
    // The board lies flat on the table: keep the measured position and heading, drop the
    // residual tilt of the estimate (tenths of a degree) that the planner rejects.
    {
      const Eigen::Isometry3d X = X_RC_ * bp.X_CB;
      const Eigen::Vector3d x_B = X.linear().col(0);
      const double yaw = std::atan2(x_B.y(), x_B.x());
      pcfg_.X_RB = Eigen::Isometry3d::Identity();
      pcfg_.X_RB.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      pcfg_.X_RB.translation() = X.translation();
    }
    out_ << "board: found with " << bp.tags_used.size() << " of " << pcfg_.board.tags.size()
         << " tags, reprojection " << bp.rms_error_px << " px";
    {
      const auto [dt, dr] = pose_difference(pcfg_.X_RB, cfg_.planner.X_RB);
      out_ << "; the nominal pose (planner.board_pose) is off by " << dt * 1e3 << " mm, "
           << dr * 180 / M_PI << " deg";
    }
    if (world_) {
      const auto [dt, dr] = pose_difference(pcfg_.X_RB, world_->X_RB());
      out_ << "; X_RB error vs the simulated truth " << dt * 1e3 << " mm, " << dr * 180 / M_PI
           << " deg";
    }
    out_ << "\n";
    if (bp.tags_used.size() < 2) {
      throw Abort{kPlayFailed, "board: only " + std::to_string(bp.tags_used.size()) +
                                   " tag visible, need 2 (see docs/vision_perception.md)"};
    }

    // The board must show the position we think it shows.
    await_position(game_.position(), *view, opt_.resume ? "resumed game" : "start position");

    // Arm to its rest pose, clear of the camera's view.
    auto qh = planner::home_configuration(pcfg_);
    if (!qh) throw Abort{kPlayFailed, "rest pose: " + qh.error().message};
    q_home_ = *qh;
    move_joints_checked(q_home_, "to the rest pose");
    out_ << "\n" << diagram(game_.position());
  }

  void restore_game() {
    auto start = Position::from_fen(record_->setup().start_fen);
    if (!start) throw Abort{kPlayFailed, "record: start FEN: " + start.error().message};
    game_ = board::Game(*start);
    for (const JournalEntry& e : record_->entries()) {
      auto m = board::parse_uci(game_.position(), e.uci);
      if (!m) {
        throw Abort{kPlayFailed, "record: ply " + std::to_string(e.ply) + " " + e.uci + ": " +
                                     m.error().message};
      }
      (void)game_.play(*m);
      if (game_.position().to_fen() != e.fen_after) {
        throw Abort{kPlayFailed, "record: ply " + std::to_string(e.ply) +
                                     " does not lead to the recorded FEN"};
      }
    }
    out_ << "resuming " << record_->dir().string() << " after " << record_->entries().size()
         << " plies\n";
  }

  void restore_tray() {
    for (const JournalEntry& e : record_->entries()) {
      const auto& d = e.diagnostics;
      if (d.contains("tray")) {
        for (const auto& t : d["tray"]) {
          const int slot = t.at("slot").get<int>();
          auto pc = Piece::from_char(t.at("piece").get<std::string>().at(0));
          if (slot >= 0 && static_cast<std::size_t>(slot) < pcfg_.tray_occupancy.size() && pc) {
            pcfg_.tray_occupancy[static_cast<std::size_t>(slot)] = *pc;
          }
        }
      }
      if (d.contains("reserve_slot")) {
        const int slot = d["reserve_slot"].get<int>();
        if (slot >= 0 && static_cast<std::size_t>(slot) < pcfg_.reserve_available.size()) {
          pcfg_.reserve_available[static_cast<std::size_t>(slot)] = false;
        }
      }
    }
  }

  // ---------------------------------------------------------------- seeing
  /// Runs the simulation's scripted world events, one per frame.
  void world_tick() {
    if (!script_.empty()) {
      auto f = std::move(script_.front());
      script_.pop_front();
      f();
    }
  }

  Sighting look_stable(int frames, const std::string& what) {
    auto s = eyes_->wait_stable(frames, [&](int) { world_tick(); });
    if (!s) throw Abort{kPlayFailed, what + ": " + s.error().message};
    return std::move(*s);
  }

  /// Waits until the camera shows `position`; says what differs. In simulation the person
  /// fixes the board after being asked.
  void await_position(const Position& position, Sighting view, const std::string& what) {
    const auto want = vision::SquareObservations::from_position(position);
    for (int attempt = 0;; ++attempt) {
      std::string diff;
      if (view.squares.to_string() == want.to_string()) {
        // The right squares are occupied; a piece tipped over in place still occupies its square.
        for (const auto& l : vision::find_lying_pieces(view.image, camera_model_, view.pose.X_CB,
                                                       pcfg_.board, vision::square_pieces(position))) {
          diff += (diff.empty() ? "piece lying on " : ", ") + l.square.to_string();
        }
        if (diff.empty()) {
          eyes_->learn(view, position);
          reference_ = view.squares;
          last_view_ = view;
          return;
        }
      } else {
        diff = occupancy_diff(want, view.squares);
      }
      out_ << "board: does not show the " << what << " (" << diff << "); please fix it\n";
      diagnostics_["board_fixes"].push_back(diff);
      if (attempt >= 2 && person_confirms_board(position, diff)) {
        // The person, who sees the real board, says it is right: the camera misreads a square
        // (recorded in the journal). Learn the board's look from this frame and go on.
        diagnostics_["board_confirmed_by_person"].push_back(diff);
        eyes_->learn(view, position);
        // Keep the camera's own reading as the reference: inference scores changes, so a square
        // misread the same way before and after the person's move costs nothing.
        reference_ = view.squares;
        last_view_ = view;
        return;
      }
      if (attempt >= 3) throw Abort{kPlayFailed, "the board still does not show the " + what};
      if (world_) {
        const Position fixed = position;
        script_.emplace_back([this, fixed] { world_->set_occluder(world_->hand_over(board::Square(27))); });
        script_.emplace_back([this, fixed] { world_->fix_board(fixed); });
        script_.emplace_back([this] { world_->set_occluder(std::nullopt); });
      }
      view = look_stable(sim_camera() ? 40 : 100000, "waiting for the board to be fixed");
    }
  }

  bool sim_camera() const { return cfg_.camera.source.empty(); }

  /// Asks the person whether the board is right although the camera disagrees. The simulated
  /// person looks at the simulated world; a real one answers on stdin.
  bool person_confirms_board(const Position& position, const std::string& diff) {
    out_ << "board: I still read " << diff << ". Is the board right as it is? [y/N] " << std::flush;
    if (world_ && opponent_) {
      const auto occ = world_->occupancy();
      bool same = true;
      for (int s = 0; s < 64; ++s) {
        const auto want = position.piece_on(board::Square(s));
        const auto& got = occ[static_cast<std::size_t>(s)];
        same = same && want.has_value() == got.has_value() && (!want || *want == *got);
      }
      out_ << (same ? "y" : "n") << " (simulated person)\n";
      return same;
    }
    std::string line;
    return std::getline(in_, line) && !line.empty() && (line[0] == 'y' || line[0] == 'Y');
  }

  // ---------------------------------------------------------------- arm motions
  /// The simulated hand-eye calibration, run when no X_RC is saved: the procedure of
  /// `chessarm calibrate hand-eye` (poses aimed at the rough camera pose from the nominal board
  /// pose and the board seen now), saved to `path`; then back to the start pose by a checked
  /// motion with the tag plate -- also after a failure, so the arm is not left over the board.
  Eigen::Isometry3d calibrate_hand_eye(const std::string& path) {
    auto q0 = arm_->q();
    if (!q0) throw Abort{kPlayFailed, "arm: " + q0.error().message};
    HandEyeFlowOptions ho = hand_eye_options(cfg_);
    ho.out_path = path;
    HandEyeSimCamera frames(*world_, *arm_, pcfg_.model, camera_model_, X_RC_true_,
                            world_->X_RB(), render_, ho, pcfg_.gripper);
    if (opt_.sim_hide_tag_percent > 0) frames.hide_tag(opt_.sim_hide_tag_percent / 100.0, ho.seed);
    const HandEyeTruth truth{X_RC_true_, [&frames] { return frames.last_X_CT_true(); }};
    auto rough = rough_camera_from_board(frames, camera_model_, pcfg_.board, pcfg_.X_RB);
    if (!rough) throw Abort{kPlayFailed, "hand-eye calibration: " + rough.error().message};
    auto r = run_hand_eye_flow(*arm_, frames, pcfg_, camera_model_, *rough, game_.position(), ho,
                               out_, &truth);
    const std::string returned = [&]() -> std::string {
      auto q_now = arm_->q();
      if (!q_now) return "arm: " + q_now.error().message;
      auto back = planner::plan_joint_motion(pcfg_, game_.position(), *q_now, *q0,
                                             tag_plate_tool(ho));
      if (!back) return back.error().message;
      if (back->points.size() > 1) {
        if (auto st = arm_->stream(*back); !st) return st.error().message;
      }
      auto q_end = arm_->q();
      if (!q_end) return "arm: " + q_end.error().message;
      out_ << "hand-eye: back at the start pose (joints within "
           << (*q_end - *q0).cwiseAbs().maxCoeff() * 180 / M_PI << " deg)\n";
      return "";
    }();
    std::string why;
    if (!r) why = r.error().message;
    if (!returned.empty()) {
      why += (why.empty() ? "" : "; ") + std::string("return to the start pose: ") + returned;
    }
    if (!why.empty()) throw Abort{kPlayFailed, "hand-eye calibration: " + why};
    return r->X_RC;
  }

  void move_joints_checked(const Eigen::VectorXd& goal, const std::string& what) {
    for (int attempt = 1;; ++attempt) {
      auto q = arm_->q();
      if (!q) throw Abort{kPlayFailed, "arm: " + q.error().message};
      auto traj = planner::plan_joint_motion(pcfg_, game_.position(), *q, goal);
      if (!traj) throw Abort{kPlayFailed, "arm motion " + what + ": " + traj.error().message};
      if (traj->points.size() < 2) return;
      planner::MovePlan one;
      one.steps.push_back({planner::PlanStep::Kind::kMotion, "joint motion " + what, *traj, 0.0,
                           false, 0.0, false});
      log_motion("joint", "joint motion " + what, game_.position(), "", *q, one, -1, 0);
      auto r = arm_->stream(*traj);
      if (r) return;
      out_ << "arm: motion " << what << " failed: " << r.error().message << "\n";
      if (attempt >= 3) throw Abort{kPlayFailed, "arm motion " + what + ": " + r.error().message};
      if (auto rec = arm_->recover(r.error(), out_); !rec) {
        throw Abort{kPlayFailed, "arm link lost: " + rec.error().message};
      }
      if (auto q_rest = settle(); !q_rest) throw Abort{kPlayFailed, "arm: " + q_rest.error().message};
    }
  }

  /// ArmLink::settle (stop again, wait for rest) before anything is planned after a fault.
  Expected<Eigen::VectorXd, arm::driver::DriverError> settle() { return arm_->settle(); }

  /// Simulation truth of a release (journal only): how far from the nearest square centre, or
  /// tray slot off the board, the tool put the piece down [m]; the ply's largest is kept.
  void note_placement(const sim::GripperOutcome& g) {
    const board::BoardGeometry& b = pcfg_.board;
    const double x = g.p_BG.x(), y = g.p_BG.y();
    double e = std::numeric_limits<double>::infinity();
    if (auto sq = b.square_at(x, y)) {
      const board::Point3 c = b.p_BS(*sq);
      e = std::hypot(c.x - x, c.y - y);
    } else {
      for (const board::Point3& t : b.tray_slots_B) e = std::min(e, std::hypot(t.x - x, t.y - y));
    }
    sim_truth_["placement_error_m"] = std::max(sim_truth_.value("placement_error_m", 0.0), e);
  }

  /// Executes a checked plan; on a link fault stops, recovers the link and continues the
  /// interrupted step from where the arm stopped (planner::resume_plan).
  void execute(const planner::MovePlan& plan, const Eigen::VectorXd& q_start,
               const Position& position, nlohmann::json& diag, double& stream_s) {
    planner::MovePlan current = plan;
    std::vector<int> orig_index(plan.steps.size());
    for (std::size_t i = 0; i < orig_index.size(); ++i) orig_index[i] = static_cast<int>(i);
    std::size_t done = 0;  // original steps completed
    int recoveries = 0;
    for (std::size_t k = 0; k < current.steps.size();) {
      const planner::PlanStep& step = current.steps[k];
      Status<arm::driver::DriverError> st;
      if (step.kind == planner::PlanStep::Kind::kMotion) {
        const auto t0 = Clock::now();
        auto r = arm_->stream(step.trajectory);
        stream_s += seconds_since(t0);
        if (!r) st = fail(r.error().code, r.error().message);
      } else {
        sim::GripperOutcome g;
        st = arm_->gripper(step.gripper_width_m, step.grasp, &g);
        if (st && world_ && !g.note.empty()) diag["gripper_notes"].push_back(g.note);
        if (st && world_ && !g.closed && g.piece) note_placement(g);
      }
      if (st) {
        if (orig_index[k] >= 0) done = static_cast<std::size_t>(orig_index[k]) + 1;
        ++k;
        continue;
      }
      const auto t_fault = Clock::now();
      out_ << "arm: " << step.description << " failed: " << st.error().message << "\n";
      (void)arm_->driver().stop();
      if (++recoveries > 3) throw Abort{kPlayFailed, "arm: giving up after 3 recoveries"};
      if (auto r = arm_->recover(st.error(), out_); !r) {
        throw Abort{kPlayFailed, "arm link lost: " + r.error().message};
      }
      auto q_now = settle();
      if (!q_now) throw Abort{kPlayFailed, "arm: " + q_now.error().message};
      auto resumed = planner::resume_plan(pcfg_, position, plan, q_start, done, *q_now);
      if (!resumed) throw Abort{kPlayFailed, "cannot continue the move: " + resumed.error().message};
      log_motion("resume", "continuation after: " + st.error().message, position, motion_move_uci_,
                 *q_now, *resumed, motion_seq_, static_cast<int>(done));
      std::vector<int> idx;
      if (resumed->steps.size() > plan.steps.size() - done) idx.push_back(-1);
      for (std::size_t i = done; i < plan.steps.size(); ++i) idx.push_back(static_cast<int>(i));
      current = std::move(*resumed);
      orig_index = std::move(idx);
      k = 0;
      const double recovery_s = seconds_since(t_fault);
      diag["recoveries"].push_back({{"error", arm::driver::to_string(st.error().code)},
                                    {"message", st.error().message},
                                    {"recovery_s", recovery_s}});
      out_ << "arm: recovered in " << recovery_s << " s, continuing the move\n";
    }
  }

  // ---------------------------------------------------------------- turns
  int loop() {
    for (;;) {
      const board::Outcome oc = game_.outcome();
      if (oc.result != board::GameResult::kOngoing) {
        return finish(std::string(board::to_string(oc.result)),
                      std::string(board::to_string(oc.termination)) +
                          (oc.claimable ? " (claimed)" : ""));
      }
      if (static_cast<int>(game_.moves().size()) >= cfg_.game.max_plies) {
        out_ << "stopping: game.max_plies = " << cfg_.game.max_plies << " reached\n";
        return kPlayPlyLimit;
      }
      const int ply = static_cast<int>(game_.moves().size()) + 1;
      diagnostics_ = nlohmann::json::object();
      timings_ = nlohmann::json::object();
      sim_truth_ = nlohmann::json::object();
      std::optional<std::string> ended;
      if (game_.position().side_to_move() == person_) {
        ended = person_turn(ply);
      } else {
        ended = arm_turn(ply);
      }
      if (ended) return finish(resign_result_, *ended);
    }
  }

  bool fault_at(const std::string& kind, int ply) const {
    for (const InjectedFault& f : opt_.faults) {
      if (f.kind == kind && f.ply == ply) return true;
    }
    return false;
  }

  std::optional<std::string> person_turn(int ply) {
    const auto t0 = Clock::now();
    const Position before = game_.position();
    std::optional<PersonAction> truth;
    if (opponent_) {
      auto a = opponent_->decide(game_);
      if (!a) throw Abort{kPlayFailed, "simulated person: " + a.error().message};
      truth = *a;
      if (truth->kind == PersonAction::Kind::kResign) {
        resign_result_ = person_ == Color::kWhite ? "0-1" : "1-0";
        return "the person resigned";
      }
      if (truth->kind == PersonAction::Kind::kOfferDraw) {
        auto eval = engine_.best_move(game_, engine::Limits{.movetime_ms = 100});
        const bool accept = eval && eval->score && eval->score->kind == engine::Score::Kind::kCentipawns &&
                            eval->score->value <= 20;
        if (accept) {
          resign_result_ = "1/2-1/2";
          return "draw agreed";
        }
        out_ << "the arm declines the draw offer\n";
        auto a2 = opponent_->decide(game_);
        if (!a2 || a2->kind != PersonAction::Kind::kMove) {
          throw Abort{kPlayFailed, "simulated person has no move after the declined draw"};
        }
        truth = *a2;
      }
      // The person's hand: think, reach for the piece, move it, withdraw.
      const Move m = truth->move;
      for (int i = 0; i < cfg_.game.think_frames; ++i) script_.emplace_back([] {});
      script_.emplace_back([this, m] { world_->set_occluder(world_->hand_over(m.from)); });
      script_.emplace_back([this, m, before] {
        world_->person_move(before, m, cfg_.sim.placement_noise_m);
        world_->set_occluder(world_->hand_over(m.to));
      });
      const bool linger = fault_at("hand", ply);
      for (int i = 0; i < (linger ? 8 : 0); ++i) {
        script_.emplace_back([this, m] { world_->set_occluder(world_->hand_over(m.to)); });
      }
      script_.emplace_back([this] { world_->set_occluder(std::nullopt); });
      if (linger) diagnostics_["fault"] = "hand";
    } else {
      out_ << "your move (" << color_name(person_) << "): waiting for the board...\n";
    }
    if (fault_at("cover-tag", ply) && world_) {
      // A hand rests on the border over tag 0 for the whole turn: the pose uses the others.
      diagnostics_["fault"] = "cover-tag";
      covered_tag_ = true;
    }

    // Watch until a stable view differs from the reference, then infer.
    int failures = 0;
    const int budget = sim_camera() ? 60 : 1000000;
    const long frames_at_start = eyes_->frames();
    for (int waited = 0;;) {
      auto view = eyes_->wait_stable(budget, [&](int) {
        world_tick();
        if (world_ && world_->hand_in_view()) sim_truth_["hand_frames"] = sim_truth_.value("hand_frames", 0) + 1;
        if (covered_tag_ && world_ && !world_->hand_in_view()) {
          const auto& tag = pcfg_.board.tags.front();
          vision::Occluder o;
          o.p_B_palm = Eigen::Vector3d(tag.p_BM.x, tag.p_BM.y - 0.03, 0.02);
          world_->set_occluder(o);
        }
      });
      if (!view) throw Abort{kPlayFailed, "watching the person's move: " + view.error().message};
      ++waited;
      if (view->squares.to_string() == reference_.to_string()) {
        if (sim_camera() && script_.empty() && waited > 4) {
          throw Abort{kPlayFailed, "the simulated person moved but the camera sees no change"};
        }
        continue;
      }
      vision::InferenceOptions io;
      auto inferred = vision::infer_move(before, reference_, view->squares, io);
      if (!inferred && inferred.error().code == vision::InferenceErrorCode::kPromotionPiece) {
        io.promotion = ask_promotion(truth);
        inferred = vision::infer_move(before, reference_, view->squares, io);
      }
      if (!inferred) {
        out_ << "I cannot read your move: " << inferred.error().message << "\n";
        // A motionless hand still over the board can look stable; only once the simulated
        // person has finished acting do repeated failures mean the camera cannot read it.
        if (script_.empty() && ++failures >= 3 && sim_camera()) {
          throw Abort{kPlayFailed, "the camera could not read the simulated person's move 3 times: " +
                                       inferred.error().message};
        }
        continue;
      }
      Move m = inferred->move;
      if (cfg_.game.confirm) m = confirm(before, m, truth);
      if (truth) sim_truth_["person_played"] = board::to_uci(truth->move);
      if (truth && !(truth->move == m)) {
        // Only the simulation can know: vision accepted a wrong move. Never continue on it.
        throw Abort{kPlayFailed, "vision read " + board::to_uci(m) + " but the simulated person played " +
                                     board::to_uci(truth->move)};
      }
      diagnostics_["vision"] = {{"cost", inferred->cost},
                                {"margin", std::isfinite(inferred->margin) ? inferred->margin : 99.0},
                                {"tags_used", view->pose.tags_used.size()},
                                {"pose_reused", view->pose_reused},
                                {"rms_px", view->pose.rms_error_px},
                                {"frames", eyes_->frames()},
                                {"frames_watched", eyes_->frames() - frames_at_start}};
      if (covered_tag_ && world_) {
        world_->set_occluder(std::nullopt);
        covered_tag_ = false;
      }
      const std::string san = board::to_san(before, m);
      (void)game_.play(m);
      eyes_->learn(*view, game_.position());
      reference_ = view->squares;
      last_view_ = *view;
      timings_["vision_s"] = seconds_since(t0);
      if (!opt_.show_dir.empty()) show_person_ply(opt_.show_dir, ply, *view, camera_model_, pcfg_.board);
      record_ply(ply, m, san, "person");
      return std::nullopt;
    }
  }

  board::PieceType ask_promotion(const std::optional<PersonAction>& truth) {
    if (truth && truth->move.promotion) {
      out_ << "promotion: the simulated person answers "
           << Piece{person_, *truth->move.promotion}.to_char() << "\n";
      return *truth->move.promotion;
    }
    out_ << "promotion: which piece did you take? [q/r/b/n] (default q): " << std::flush;
    std::string line;
    if (!std::getline(in_, line) || line.empty()) return board::PieceType::kQueen;
    switch (line[0]) {
      case 'r': return board::PieceType::kRook;
      case 'b': return board::PieceType::kBishop;
      case 'n': return board::PieceType::kKnight;
      default: return board::PieceType::kQueen;
    }
  }

  Move confirm(const Position& before, Move m, const std::optional<PersonAction>& truth) {
    out_ << "I read " << board::to_san(before, m) << ". Correct? [Y/n] " << std::flush;
    if (truth) {
      const bool yes = truth->move == m;
      out_ << (yes ? "y" : "n") << " (simulated person)\n";
      return yes ? m : truth->move;
    }
    std::string line;
    if (!std::getline(in_, line) || line.empty() || line[0] == 'y' || line[0] == 'Y') return m;
    for (;;) {
      out_ << "type your move: " << std::flush;
      if (!std::getline(in_, line)) return m;
      auto a = parse_person_token(before, line);
      if (a && a->kind == PersonAction::Kind::kMove) return a->move;
      out_ << "  " << (a ? "not a move" : a.error().message) << "\n";
    }
  }

  Expected<engine::SearchResult, engine::EngineError> search() {
    engine::Limits limits;
    if (cfg_.engine.nodes > 0) {
      limits.nodes = cfg_.engine.nodes;
      (void)engine_.new_game();  // fresh hash: the same position gives the same move on resume
    } else {
      limits.movetime_ms = cfg_.engine.movetime_ms;
    }
    return engine_.best_move(game_, limits);
  }

  std::optional<std::string> arm_turn(int ply) {
    const Position before = game_.position();
    auto t0 = Clock::now();
    if (fault_at("engine-crash", ply) && engine_.pid() > 0) {
      ::kill(engine_.pid(), SIGKILL);
      diagnostics_["fault"] = "engine-crash";
    }
    if (fault_at("engine-hang", ply) && engine_.pid() > 0) {
      ::kill(engine_.pid(), SIGSTOP);  // it stops answering: the watchdog must catch it
      diagnostics_["fault"] = "engine-hang";
    }
    auto found = search();
    for (int attempt = 1; !found && attempt <= 2; ++attempt) {
      const auto code = found.error().code;
      const bool restartable = code == engine::EngineErrorCode::kCrashed ||
                               code == engine::EngineErrorCode::kTimeout ||
                               code == engine::EngineErrorCode::kNotRunning ||
                               code == engine::EngineErrorCode::kNoMove ||
                               code == engine::EngineErrorCode::kIllegalMove;
      out_ << "engine: " << found.error().message << "\n";
      if (!restartable) break;
      const auto tr = Clock::now();
      if (auto s = engine_.restart(); !s) {
        throw Abort{kPlayFailed, "engine restart failed: " + s.error().message};
      }
      out_ << "engine: restarted with its options in " << seconds_since(tr) << " s\n";
      diagnostics_["engine_restarts"] = attempt;
      found = search();
    }
    if (!found) throw Abort{kPlayFailed, "engine: " + found.error().message};
    const engine::SearchResult r = *found;
    timings_["think_s"] = seconds_since(t0);

    // Resignation by score.
    if (cfg_.game.resign_cp > 0 && r.score && r.score->kind == engine::Score::Kind::kCentipawns) {
      low_scores_ = r.score->value < -cfg_.game.resign_cp ? low_scores_ + 1 : 0;
      if (low_scores_ >= cfg_.game.resign_moves) {
        resign_result_ = person_ == Color::kWhite ? "1-0" : "0-1";
        return "the arm resigned (score " + std::to_string(r.score->value) + " cp)";
      }
    }

    // Plan and check.
    t0 = Clock::now();
    auto q = arm_->q();
    if (!q) throw Abort{kPlayFailed, "arm: " + q.error().message};
    auto plan = planner::plan_move(pcfg_, before, r.move, *q);
    if (!plan) {
      throw Abort{kPlayFailed, "cannot play " + r.san + ": " + plan.error().message +
                                   " (no motion was sent; the arm is at rest)"};
    }
    if (auto v = planner::verify(pcfg_, before, r.move, *plan, *q); !v) {
      throw Abort{kPlayFailed, "the plan for " + r.san + " failed its re-check: " + v.error().message};
    }
    timings_["plan_s"] = seconds_since(t0);
    timings_["arm_s"] = plan->total_arm_time_s;
    diagnostics_["plan"] = {{"steps", plan->steps.size()},
                            {"min_clearance_m", plan->min_clearance_m},
                            {"closest", plan->min_clearance_pair}};
    out_ << "arm plays " << r.san << " (" << r.uci << "): " << plan->steps.size() << " steps, "
         << plan->total_arm_time_s << " s of arm time, min clearance "
         << plan->min_clearance_m * 1e3 << " mm\n";

    // Serial faults strike in the middle of this move's motions.
    if (arm_->emulator()) {
      using FK = arm::driver::Fault::Kind;
      const std::pair<const char*, FK> kinds[] = {{"garble", FK::kGarble},
                                                 {"drop", FK::kDropReply},
                                                 {"disconnect", FK::kDisconnect},
                                                 {"estop", FK::kEstop}};
      for (const auto& [name, kind] : kinds) {
        if (!fault_at(name, ply)) continue;
        arm::driver::Fault f;
        f.kind = kind;
        f.after_command = arm_->emulator()->received_lines() + 60;
        arm_->emulator()->inject(f);
        diagnostics_["fault"] = name;
      }
    }

    // Stream (the plan goes to the motion log first: what is streamed is on disk).
    motion_move_uci_ = r.uci;
    motion_seq_ = log_motion("move", "arm plays " + r.san, before, r.uci, *q, *plan, -1, 0);
    const auto t_exec = Clock::now();
    double stream_s = 0;
    execute(*plan, *q, before, diagnostics_, stream_s);
    timings_["stream_wall_s"] = stream_s;
    timings_["execute_wall_s"] = seconds_since(t_exec);
    if (!plan->person_request.empty()) {
      out_ << "please: " << plan->person_request << "\n";
      if (world_) {
        const Move m = r.move;
        const Piece promoted{game_.position().side_to_move(), *r.move.promotion};
        script_.emplace_back([this, m, promoted] {
          const board::Point3 c = pcfg_.board.p_BS(m.to);
          world_->place(promoted, c.x, c.y);
        });
      }
    }
    // Bookkeeping of the tray and the reserve.
    nlohmann::json tray = nlohmann::json::array();
    {
      const board::MoveInfo info = before.classify(r.move);
      std::vector<Piece> to_tray;
      if (info.captured) to_tray.emplace_back(*info.captured);
      if (info.promotion) to_tray.emplace_back(info.moved);
      for (std::size_t i = 0; i < plan->tray_slots_used.size() && i < to_tray.size(); ++i) {
        const int slot = plan->tray_slots_used[i];
        pcfg_.tray_occupancy[static_cast<std::size_t>(slot)] = to_tray[i];
        tray.push_back({{"slot", slot}, {"piece", std::string(1, to_tray[i].to_char())}});
      }
      if (plan->reserve_slot_used) {
        pcfg_.reserve_available[static_cast<std::size_t>(*plan->reserve_slot_used)] = false;
        diagnostics_["reserve_slot"] = *plan->reserve_slot_used;
      }
    }
    diagnostics_["tray"] = tray;

    const std::string san = r.san;
    (void)game_.play(r.move);

    // Look: the board must show the new position.
    if (fault_at("knock", ply) && world_ && world_->knock_over(r.move.to)) {
      diagnostics_["fault"] = "knock";
    }
    if (fault_at("tip", ply) && world_ && world_->knock_over(r.move.to, /*in_place=*/true)) {
      diagnostics_["fault"] = "tip";
    }
    t0 = Clock::now();
    Sighting view = look_stable(sim_camera() ? 40 : 100000, "checking the arm's move");
    await_position(game_.position(), view, "position after " + san);
    timings_["vision_s"] = seconds_since(t0);
    if (!opt_.show_dir.empty()) {
      show_arm_ply(opt_.show_dir, ply, last_view_, camera_model_, pcfg_, *plan);
    }
    record_ply(ply, r.move, san, "arm");
    return std::nullopt;
  }

  // ---------------------------------------------------------------- record
  /// Writes a plan to the motion log before it is streamed (soak/motion_log.hpp); returns its
  /// file number.
  int log_motion(const std::string& kind, const std::string& what, const Position& position,
                 const std::string& move_uci, const Eigen::VectorXd& q_start,
                 const planner::MovePlan& plan, int original, int done) {
    MotionRecord m;
    m.ply = static_cast<int>(game_.moves().size()) + (kind == "joint" ? 0 : 1);
    m.kind = kind;
    m.what = what;
    m.fen = position.to_fen();
    m.move_uci = move_uci;
    m.q_start = q_start;
    m.X_RB = pcfg_.X_RB.matrix();
    m.tray = pcfg_.tray_occupancy;
    m.reserve = pcfg_.reserve_available;
    m.plan = plan;
    m.original = original;
    m.done = done;
    std::string error;
    const int seq = motion_log_->write(std::move(m), &error);
    if (seq < 0) throw Abort{kPlayFailed, "cannot save the motion log: " + error};
    return seq;
  }

  std::string pgn_text(const std::string& result) const {
    board::PgnGame pg;
    pg.set_tag("Event", "chessarm game");
    pg.set_tag("Site", sim_ ? "chessarm simulation" : "chessarm AR4");
    pg.set_tag("White", person_ == Color::kWhite ? "Person" : "chessarm");
    pg.set_tag("Black", person_ == Color::kWhite ? "chessarm" : "Person");
    pg.start = game_.start_position();
    if (!(game_.start_position() == Position::start())) {
      pg.set_tag("SetUp", "1");
      pg.set_tag("FEN", game_.start_position().to_fen());
    }
    Position p = game_.start_position();
    for (const Move& m : game_.moves()) {
      board::PgnNode node{m, board::to_san(p, m), {}, {}, {}};
      pg.mainline.nodes.push_back(node);
      p = p.play(m);
    }
    pg.result = result;
    pg.set_tag("Result", result);
    return board::write_pgn(pg);
  }

  void record_ply(int ply, const Move& m, const std::string& san, const std::string& by) {
    JournalEntry e;
    e.ply = ply;
    e.uci = board::to_uci(m);
    e.san = san;
    e.fen_after = game_.position().to_fen();
    e.by = by;
    e.timings = timings_;
    e.diagnostics = diagnostics_;
    if (world_) {
      e.sim_truth = sim_truth_;
      e.sim_truth["label"] = "simulation ground truth, not used by the program";
      std::string occ;
      for (const auto& pc : world_->occupancy()) occ += pc ? pc->to_char() : '.';
      e.sim_truth["board"] = occ;  // a1, b1, ..., h8: what really stands on each square
    }
    if (auto s = record_->append(e, pgn_text("*")); !s) {
      throw Abort{kPlayFailed, "cannot save the game record: " + s.error().message};
    }
    if (opt_.json) {
      out_ << nlohmann::json{{"ply", ply}, {"by", by}, {"uci", e.uci}, {"san", san},
                             {"fen", e.fen_after}, {"timings", timings_}}
                  .dump()
           << "\n";
      return;
    }
    const int move_no = (ply + 1) / 2 + (game_.start_position().fullmove_number() - 1);
    out_ << (by == "person" ? "person" : "arm   ") << " " << move_no
         << (game_.position().side_to_move() == Color::kBlack ? ". " : "... ") << san << "\n";
    if (!opt_.quiet) out_ << diagram(game_.position());
  }

  int finish(const std::string& result, const std::string& reason) {
    out_ << "game over: " << result << " (" << reason << ") after " << game_.moves().size()
         << " plies; record in " << record_->dir().string() << "\n";
    if (auto s = record_->write_pgn(pgn_text(result)); !s) {
      throw Abort{kPlayFailed, "cannot save the game record: " + s.error().message};
    }
    if (auto s = record_->finish(result, reason); !s) {
      throw Abort{kPlayFailed, "cannot save the game record: " + s.error().message};
    }
    return kPlayFinished;
  }

  const PlayOptions& opt_;
  AppConfig cfg_;
  std::ostream& out_;
  std::ostream& err_;
  std::istream& in_;

  bool sim_ = true;
  planner::PlannerConfig pcfg_;
  Eigen::VectorXd q_home_;
  std::unique_ptr<sim::World> world_;
  std::unique_ptr<ArmLink> arm_;
  engine::Engine engine_;
  std::unique_ptr<Opponent> opponent_;
  vision::CameraModel camera_model_;
  vision::RenderOptions render_;
  std::unique_ptr<FrameSource> camera_;
  std::unique_ptr<Eyes> eyes_;
  Eigen::Isometry3d X_RC_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_RC_true_ = Eigen::Isometry3d::Identity();
  board::Game game_;
  std::optional<GameRecord> record_;
  Color person_ = Color::kWhite;
  vision::SquareObservations reference_;
  Sighting last_view_;
  std::deque<std::function<void()>> script_;
  nlohmann::json diagnostics_;
  nlohmann::json timings_;
  nlohmann::json sim_truth_;  ///< simulation ground truth of the ply (journal only)
  std::unique_ptr<MotionLog> motion_log_;
  std::string motion_move_uci_;  ///< the move being executed (for "resume" motion records)
  int motion_seq_ = -1;          ///< its "move" motion record
  std::string resign_result_;
  int low_scores_ = 0;
  bool covered_tag_ = false;
};

}  // namespace

InjectedFault parse_injected_fault(const std::string& text) {
  const auto at = text.find('@');
  std::string known;
  for (const char* k : kFaultKinds) known += std::string(known.empty() ? "" : ", ") + k;
  if (at == std::string::npos) {
    throw std::invalid_argument("--inject '" + text + "': expected KIND@PLY (kinds: " + known + ")");
  }
  InjectedFault f;
  f.kind = text.substr(0, at);
  bool ok = false;
  for (const char* k : kFaultKinds) ok = ok || f.kind == k;
  if (!ok) throw std::invalid_argument("--inject '" + text + "': unknown kind (kinds: " + known + ")");
  try {
    std::size_t used = 0;
    f.ply = std::stoi(text.substr(at + 1), &used);
    if (used != text.size() - at - 1 || f.ply < 1) throw std::invalid_argument("ply");
  } catch (const std::exception&) {
    throw std::invalid_argument("--inject '" + text + "': PLY must be a number >= 1");
  }
  return f;
}

int play(const PlayOptions& options, std::ostream& out, std::ostream& err, std::istream& in) {
  Session s(options, out, err, in);
  return s.run();
}

}  // namespace chessarm::app
