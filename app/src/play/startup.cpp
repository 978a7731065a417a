// The play loop's start-up (play/steps.hpp): record, world, arm, engine, person, camera,
// hand-eye calibration, board pose, the board checked, the arm at rest.
#include <cmath>
#include <filesystem>

#include "calib/hand_eye.hpp"
#include "play/arm_scene.hpp"
#include "play/held_piece.hpp"
#include "chessarm/board/notation.hpp"
#include "chessarm/vision/board_location.hpp"
#include "play/steps.hpp"
#include "setup/next_step.hpp"

namespace chessarm::app {
namespace {

namespace fs = std::filesystem;
using board::Color;
using board::Piece;
using board::Position;

std::string color_name(Color c) { return c == Color::kWhite ? "white" : "black"; }

/// A start-up failure of a part: with a real part (`real`), the one command that fixes it.
[[noreturn]] void fail_part(const PlayContext& c, bool real, SetupStep step, std::string message) {
  throw PlayAbort{kPlayFailed, std::move(message), real ? next_step(c.cfg, step) : std::string()};
}

/// Replays the journal's moves on the record's start position; each must lead to its FEN.
void restore_game(PlayContext& c) {
  const nlohmann::json& settings = c.record->setup().settings;
  const board::Variant variant = settings.value("variant", "standard") == "chess960"
                                     ? board::Variant::kChess960
                                     : board::Variant::kStandard;
  auto start = Position::from_fen(c.record->setup().start_fen, variant);
  if (!start) throw PlayAbort{kPlayFailed, "record: start FEN: " + start.error().message};
  c.game = board::Game(*start);
  for (const JournalEntry& e : c.record->entries()) {
    auto m = board::parse_uci(c.game.position(), e.uci);
    if (!m) {
      throw PlayAbort{kPlayFailed, "record: ply " + std::to_string(e.ply) + " " + e.uci + ": " +
                                       m.error().message};
    }
    (void)c.game.play(*m);
    if (c.game.position().to_fen() != e.fen_after) {
      throw PlayAbort{kPlayFailed, "record: ply " + std::to_string(e.ply) +
                                       " does not lead to the recorded FEN"};
    }
  }
  c.say("resuming ", c.record->dir().string(), " after ", c.record->entries().size(), " plies");
}

/// The tray slots filled and reserve slots emptied by the journalled plies.
void restore_tray(PlayContext& c) {
  for (const JournalEntry& e : c.record->entries()) {
    const auto& d = e.diagnostics;
    if (d.contains("tray")) {
      for (const auto& t : d["tray"]) {
        const int slot = t.at("slot").get<int>();
        auto pc = Piece::from_char(t.at("piece").get<std::string>().at(0));
        if (slot >= 0 && static_cast<std::size_t>(slot) < c.pcfg.tray_occupancy.size() && pc) {
          c.pcfg.tray_occupancy[static_cast<std::size_t>(slot)] = *pc;
        }
      }
    }
    if (d.contains("reserve_slot")) {
      const int slot = d["reserve_slot"].get<int>();
      if (slot >= 0 && static_cast<std::size_t>(slot) < c.pcfg.reserve_available.size()) {
        c.pcfg.reserve_available[static_cast<std::size_t>(slot)] = false;
      }
    }
  }
}

/// A game that stopped with a piece in the jaws (play/held_piece.hpp): on a real arm refused
/// until the person has taken it out; in simulation the world is rebuilt without it.
void resume_held_piece(PlayContext& c) {
  std::optional<HeldPiece> h;
  try {
    h = read_held_piece(c.record->dir());
  } catch (const std::exception& e) {
    throw PlayAbort{kPlayBadInput, "cannot resume: " + std::string(e.what())};
  }
  if (!h) return;
  const fs::path file = c.record->dir() / kHeldPieceFile;
  if (!h->simulated) {
    throw PlayAbort{kPlayFailed,
                    "cannot resume: the game stopped during '" + h->step +
                        "' with the gripper holding the " + h->piece + " (" + file.string() +
                        "); the arm would move without knowing it carries it",
                    "next step: take the piece out of the jaws, set it back on its square, "
                    "delete " + file.string() + " and resume"};
  }
  std::error_code ec;
  fs::remove(file, ec);
  if (ec) {
    throw PlayAbort{kPlayFailed, "cannot resume: cannot remove " + file.string() + ": " +
                                     ec.message()};
  }
  c.say("resume: the game stopped during '", h->step, "' with the simulated gripper holding the ",
        h->piece, "; the simulated world is rebuilt from the record, the piece on its square");
}

/// The game record: a resumed one (its board offset taken over) or a new one.
void open_record(PlayContext& c) {
  const fs::path dir = c.cfg.game.game_dir;
  if (c.opt.resume) {
    auto r = GameRecord::open(dir);
    if (!r) throw PlayAbort{kPlayFailed, "cannot resume: " + r.error().message};
    c.record = std::move(*r);
    if (!c.record->result().empty()) {
      throw PlayAbort{kPlayFailed, "the game in " + dir.string() + " is already over (" +
                                       c.record->result() + ")"};
    }
    // The board of a resumed game lies where it lay (the simulated world is rebuilt there).
    const nlohmann::json& settings = c.record->setup().settings;
    std::vector<double> offset;
    try {
      if (settings.contains("sim_board_offset")) {
        offset = settings.at("sim_board_offset").get<std::vector<double>>();
      }
      c.cfg.sim.resume_board_offset(offset);
      c.cfg.validate();
    } catch (const std::exception& e) {
      throw PlayAbort{kPlayBadInput, "cannot resume: " + std::string(e.what())};
    }
    restore_game(c);
    resume_held_piece(c);
    return;
  }
  Position start = Position::start();
  if (!c.opt.start_fen.empty()) {
    auto p = c.opt.chess960_start ? Position::from_fen(c.opt.start_fen, board::Variant::kChess960)
                                  : Position::from_fen(c.opt.start_fen);
    if (!p) throw PlayAbort{kPlayBadInput, "--fen: " + p.error().message};
    start = *p;
  } else if (c.opt.chess960_start) {
    start = Position::chess960_start(*c.opt.chess960_start);
  }
  if (start.chess960()) {
    std::string rank;
    for (int f = 0; f < 8; ++f) {
      const auto pc = start.piece_on(board::Square::at(f, 0));
      rank += pc ? pc->to_char() : '.';
    }
    const auto n = start.chess960_number();
    c.say("Chess960", n ? ": start position " + std::to_string(*n) : std::string(),
          ", white's back rank ", rank,
          c.sim_camera() ? " (the camera checks it)"
                         : " (the camera checks which squares hold which colour, not the order)");
  }
  c.game = board::Game(start);
  GameSetup setup;
  setup.start_fen = start.to_fen();
  setup.person_color = c.cfg.game.person_color;
  setup.settings = {{"engine", c.cfg.engine.path},
                    {"elo", c.cfg.engine.elo},
                    {"simulated_arm", c.sim},
                    {"simulated_camera", c.sim_camera()},
                    {"seed", c.cfg.sim.seed},
                    {"sim_board_offset", c.cfg.sim.board_offset()},
                    {"variant", std::string(board::to_string(start.variant()))}};
  auto r = GameRecord::create(dir, setup);
  if (!r) throw PlayAbort{kPlayBadInput, r.error().message};
  c.record = std::move(*r);
  const Color person = setup.person_color == "white" ? Color::kWhite : Color::kBlack;
  if (auto s = c.record->write_pgn(game_pgn(c.game, person, c.sim, "*")); !s) {
    throw PlayAbort{kPlayFailed, s.error().message};
  }
}

/// --inject setup-swap@1: `start` as the simulated person sets it up by mistake, White's first
/// knight and first bishop (by file) on each other's squares; `start` when rank 1 lacks either.
Position setup_swapped(const Position& start) {
  std::optional<board::Square> knight, bishop;
  for (int f = 7; f >= 0; --f) {
    const board::Square s = board::Square::at(f, 0);
    const auto p = start.piece_on(s);
    if (p && p->color == Color::kWhite && p->type == board::PieceType::kKnight) knight = s;
    if (p && p->color == Color::kWhite && p->type == board::PieceType::kBishop) bishop = s;
  }
  if (!knight || !bishop) return start;
  std::string fen = start.to_fen();
  const std::size_t rank1 = fen.rfind('/', fen.find(' ')) + 1;
  if (fen.substr(rank1, 8).find_first_of("12345678 ") != std::string::npos) return start;
  std::swap(fen[rank1 + static_cast<std::size_t>(knight->file())],
            fen[rank1 + static_cast<std::size_t>(bishop->file())]);
  auto p = Position::from_fen(fen, start.variant());
  return p ? *p : start;
}

/// The simulated world (true X_RB: sim.board_offset off the nominal pose), before anything
/// looks at it, with the tray and reserve as the record left them. The program itself knows
/// only the nominal c.pcfg.X_RB until the camera has measured the board.
void build_world(PlayContext& c) {
  c.world = std::make_unique<sim::World>(c.pcfg.board, sim_board_pose_true(c.cfg), c.pcfg.model,
                                         c.cfg.sim.seed, sim_physics_config(c.cfg));
  c.world->reset(c.game.position());
  if (c.fault_at("setup-swap", 1) && c.game.moves().empty()) {
    c.world->reset(setup_swapped(c.game.position()));
    c.bus.emit(Fault{1, "injected", "setup-swap",
                     "the person sets up White's first knight and first bishop swapped"});
  }
  const board::BoardGeometry& b = c.pcfg.board;
  for (std::size_t i = 0; i < c.pcfg.tray_occupancy.size(); ++i) {
    if (c.pcfg.tray_occupancy[i]) {
      c.world->place(*c.pcfg.tray_occupancy[i], b.tray_slots_B[i].x, b.tray_slots_B[i].y);
    }
  }
  for (std::size_t i = 0; i < c.pcfg.reserve_available.size(); ++i) {
    if (!c.pcfg.reserve_available[i]) {
      c.world->remove_near(b.reserve_slots[i].p_B.x, b.reserve_slots[i].p_B.y, 0.01);
    }
  }
}

void start_engine(PlayContext& c) {
  engine::EngineConfig ec;
  ec.engine = c.cfg.engine.path;
  for (const auto& [k, v] : c.cfg.engine.options) ec.options.emplace_back(k, v);
  if (c.cfg.engine.elo > 0) ec.strength = engine::Strength::elo(c.cfg.engine.elo);
  if (auto s = c.engine.start(ec); !s) fail_part(c, true, SetupStep::kEngine, "engine: " + s.error().message);
  c.say("engine: ", c.engine.id().name, " (", c.engine.id().path, ")",
        c.cfg.engine.elo > 0 ? ", Elo " + std::to_string(c.cfg.engine.elo) : ", full strength");
  (void)c.engine.new_game();
}

/// Who moves the person's pieces in simulation.
void start_opponent(PlayContext& c) {
  if (c.cfg.game.opponent == "engine") {
    auto o = EngineOpponent::start(c.cfg.engine.path, c.cfg.game.opponent_skill,
                                   c.cfg.game.opponent_nodes);
    if (!o) throw PlayAbort{kPlayFailed, o.error().message};
    c.opponent = std::move(*o);
  } else if (c.cfg.game.opponent == "script") {
    auto o = ScriptOpponent::load(c.cfg.game.script);
    if (!o) throw PlayAbort{kPlayBadInput, o.error().message};
    c.opponent = std::move(*o);
  } else {
    c.opponent = std::make_unique<StdinOpponent>(c.console.in, c.console.out);
  }
  c.say("person (simulated): ", c.opponent->describe(), ", plays ", color_name(c.person));
}

/// X_RC: the saved calibration, or (simulated arm and camera) a calibration made now.
void load_or_calibrate_hand_eye(PlayContext& c) {
  std::string he_path = c.cfg.camera.hand_eye;
  if (he_path.empty()) {
    he_path = (fs::path(c.cfg.game.game_dir).parent_path() / "hand_eye.yaml").string();
  }
  auto he = load_hand_eye(he_path);
  if (he) {
    c.X_RC = he->X_RC;
    c.say("hand-eye: ", he_path, " (", he->method, ", residual ",
          he->residual_translation_m * 1e3, " mm)");
  } else if (c.sim && c.sim_camera()) {
    c.say("hand-eye: no calibration at ", he_path, "; calibrating the simulated camera first");
    c.X_RC = calibrate_hand_eye(c, he_path);
  } else {
    fail_part(c, true, SetupStep::kHandEye, "hand-eye calibration missing: " + he.error().message);
  }
}

}  // namespace

std::unique_ptr<FrameSource> open_camera(PlayContext& c) {
  if (c.sim_camera()) {
    // The camera is fixed in the room where config.sim puts it relative to the nominal board;
    // it sees the board where the world truly has it.
    c.X_RC_true = c.cfg.planner.X_RB * sim_camera_pose(c.cfg).inverse();
    const Eigen::Isometry3d X_CB = c.X_RC_true.inverse() * c.world->X_RB();
    c.render.noise_sigma = c.cfg.sim.noise_sigma;
    c.render.light_intensity = c.cfg.sim.light_intensity;
    c.render.light_dir_B = {c.cfg.sim.light_dir_B[0], c.cfg.sim.light_dir_B[1],
                            c.cfg.sim.light_dir_B[2]};
    c.render.seed = c.cfg.sim.seed;
    auto cam = std::make_unique<SimCamera>(*c.world, c.camera_model, X_CB, c.render);
    if (c.cfg.sim.draw_arm && c.arm && c.arm->simulated()) {
      // The arm where the emulator truly has it at the moment of each frame.
      auto scene = std::make_shared<const ArmScene>(c.pcfg.model, c.pcfg.gripper);
      ArmLink* link = c.arm.get();
      const Eigen::Isometry3d X_BR = c.world->X_RB().inverse();
      cam->set_bodies([scene, link, X_BR] {
        const std::optional<ArmState> s = true_arm_state(*link);
        return s ? scene->bodies(X_BR, *s) : std::vector<vision::SceneBody>();
      });
    }
    return cam;
  }
  if (RecordedCamera::is_recording(c.cfg.camera.source)) {
    // With corners no intrinsics are used: the recording may have any (constant) size.
    const bool tagless = !c.cfg.camera.board_corners_px.empty() || c.cfg.camera.board_grid;
    const cv::Size size = tagless ? cv::Size() : c.camera_model.size();
    auto rec = RecordedCamera::open(c.cfg.camera.source, size);
    if (!rec) throw PlayAbort{kPlayFailed, rec.error().message};
    return std::move(*rec);
  }
  auto cam = DeviceCamera::open(c.cfg.camera.source, c.camera_model.size());
  if (!cam) fail_part(c, true, SetupStep::kCamera, cam.error().message);
  return std::move(*cam);
}

/// Eyes on the AprilTags, on camera.board_corners_px, or on the grid (camera.board_grid).
std::unique_ptr<Eyes> open_eyes(PlayContext& c) {
  EyesSetup setup;
  setup.start = c.game.position();
  // auto: the renderer-tuned classifier only where the renderer draws the frames.
  const std::string& reader = c.cfg.camera.square_reader;
  if (reader == "set" || (reader == "auto" && !c.sim_camera())) setup.reader = SquareReader::kSet;
  const std::vector<double>& v = c.cfg.camera.board_corners_px;
  if (!v.empty()) {
    setup.finder = BoardFinder::kCorners;
    for (std::size_t k = 0; k < 4; ++k) setup.corners_px[k] = {v[2 * k], v[2 * k + 1]};
  } else if (c.cfg.camera.board_grid) {
    setup.finder = BoardFinder::kGrid;
  }
  return std::make_unique<Eyes>(*c.camera, c.camera_model, c.pcfg.board, setup);
}

Sighting locate_board(PlayContext& c) {
  clear_view(c, "locating the board");
  auto view = c.eyes->wait_stable(40);
  if (!view) fail_part(c, !c.sim_camera(), SetupStep::kBoard, "board: " + view.error().message);
  if (c.eyes->finder() == BoardFinder::kGrid) {
    c.say("board: found by its grid at " + vision::format_corners(*c.eyes->corners()) + " (" +
          c.eyes->grid_note() + "; no tags); the arm takes it at planner.board_pose");
    emit_frame(c, *view, "locating the board");
    return std::move(*view);
  }
  if (c.eyes->tagless()) {
    c.say("board: at camera.board_corners_px (no tags); the arm takes it at planner.board_pose");
    emit_frame(c, *view, "locating the board");
    return std::move(*view);
  }
  const vision::BoardPose& bp = view->pose;
  // The board lies flat on the table: keep the measured position and heading, drop the
  // residual tilt of the estimate (tenths of a degree) that the planner rejects.
  {
    const Eigen::Isometry3d X = c.X_RC * bp.X_CB;
    const Eigen::Vector3d x_B = X.linear().col(0);
    const double yaw = std::atan2(x_B.y(), x_B.x());
    c.pcfg.X_RB = Eigen::Isometry3d::Identity();
    c.pcfg.X_RB.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    c.pcfg.X_RB.translation() = X.translation();
  }
  std::ostringstream line;
  line << "board: found with " << bp.tags_used.size() << " of " << c.pcfg.board.tags.size()
       << " tags, reprojection " << bp.rms_error_px << " px";
  {
    const auto [dt, dr] = pose_difference(c.pcfg.X_RB, c.cfg.planner.X_RB);
    line << "; the nominal pose (planner.board_pose) is off by " << dt * 1e3 << " mm, "
         << dr * 180 / M_PI << " deg";
  }
  if (c.world) {
    const auto [dt, dr] = pose_difference(c.pcfg.X_RB, c.world->X_RB());
    line << "; X_RB error vs the simulated truth " << dt * 1e3 << " mm, " << dr * 180 / M_PI
         << " deg";
  }
  c.say(line.str());
  if (bp.tags_used.size() < 2) {
    fail_part(c, !c.sim_camera(), SetupStep::kBoard,
              "board: only " + std::to_string(bp.tags_used.size()) +
                  " tag visible, need 2 (see docs/vision_perception.md)");
  }
  emit_frame(c, *view, "locating the board");
  return std::move(*view);
}

void start_up(PlayContext& c) {
  c.sim = c.cfg.arm.serial.empty();
  c.pcfg = c.cfg.planner;

  open_record(c);
  c.person = c.record->setup().person_color == "white" ? Color::kWhite : Color::kBlack;
  c.motion_log = std::make_unique<MotionLog>(c.record->dir());
  c.pcfg.tray_occupancy.assign(c.pcfg.board.tray_slots_B.size(), std::nullopt);
  c.pcfg.reserve_available.assign(c.pcfg.board.reserve_slots.size(), true);
  restore_tray(c);

  auto cam = vision::CameraModel::load(resolve_data_path(c.cfg.camera.calibration));
  if (!cam) {
    throw PlayAbort{kPlayBadInput, "camera calibration: " + cam.error().message,
                    c.sim_camera() ? "" : next_step(c.cfg, SetupStep::kCameraCalibration)};
  }
  c.camera_model = *cam;
  if (c.sim || c.sim_camera()) build_world(c);

  auto link = ArmLink::open(c.cfg, c.pcfg.model, c.world.get(), c.out);
  if (!link) fail_part(c, !c.sim, SetupStep::kArm, link.error().message);
  c.arm = std::move(*link);
  if (c.opt.on_stream_cycle) c.arm->set_cycle_observer(c.opt.on_stream_cycle);
  if (auto s = c.arm->reference_encoders(c.cfg.arm.calibrate, c.out); !s) {
    fail_part(c, !c.sim, SetupStep::kArmCalibration, "arm calibration failed: " + s.error().message);
  }

  start_engine(c);
  // A recording played as the camera shows the person's moves itself.
  if ((c.sim || c.sim_camera()) && !RecordedCamera::is_recording(c.cfg.camera.source)) {
    start_opponent(c);
  }

  c.camera = open_camera(c);
  c.eyes = open_eyes(c);
  if (c.eyes->tagless()) {
    c.say("camera: ", c.camera->describe(), " (board by ",
          c.eyes->finder() == BoardFinder::kGrid ? "its grid" : "corners",
          ": no intrinsics used)");
  } else {
    c.say("camera: ", c.camera->describe(), ", ", c.camera_model.width_px, "x",
          c.camera_model.height_px);
  }

  if (c.eyes->tagless()) {
    c.say("hand-eye: not used (the board is located without tags)");
  } else {
    load_or_calibrate_hand_eye(c);
  }
  Sighting view = locate_board(c);
  // The board must show the position we think it shows.
  await_position(c, c.game.position(), std::move(view),
                 c.opt.resume ? "resumed game" : "start position");

  // Arm to its rest pose, clear of the camera's view.
  auto qh = planner::home_configuration(c.pcfg);
  if (!qh) throw PlayAbort{kPlayFailed, "rest pose: " + qh.error().message};
  c.q_home = *qh;
  move_joints_checked(c, c.q_home, "to the rest pose");

  GameStarted g;
  g.start = c.game.start_position();
  g.position = c.game.position();
  Position p = g.start;
  for (const board::Move& m : c.game.moves()) {
    g.moves_uci.push_back(board::to_uci(m));
    g.moves_san.push_back(board::to_san(p, m));
    p = p.play(m);
  }
  g.person = c.person;
  g.resumed = c.opt.resume;
  g.game_dir = c.record->dir().string();
  g.X_RB = c.pcfg.X_RB.matrix();
  c.bus.emit(g);
}

}  // namespace chessarm::app
