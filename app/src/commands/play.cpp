// chessarm play: a game against the arm (simulated by default).
#include <ctime>
#include <filesystem>
#include <iostream>
#include <random>

#include "cli/args.hpp"
#include "commands/commands.hpp"
#include "commands/position_option.hpp"
#include "config/app_config.hpp"
#include "play/game.hpp"
#include "web/live_state.hpp"
#include "web/server.hpp"

namespace chessarm::app {

int run_play(const Args& args) {
  cli::ArgParser p("chessarm play",
                   "Play chess against the AR4. Simulated arm, camera and person by default; "
                   "--serial / --camera switch to real hardware.\nExit codes: 0 game over, 1 a "
                   "part failed (record saved, --resume continues), 2 bad input, 5 ply limit.");
  p.option("config", "FILE", "YAML configuration (keys of assets/config/default.yaml)")
      .option("serial", "PATH", "the AR4 Teensy's serial device (default: simulated arm)")
      .option("gripper-serial", "PATH", "the gripper Nano's serial device")
      .option("protocol", "NAME", "firmware protocol ros-2.1 | annin-6")
      .option("camera", "INDEX|URL", "real camera (default: simulated camera)")
      .option("engine", "PATH|NAME", "UCI engine for the arm")
      .option("elo", "N", "the arm's playing strength (UCI_Elo / Skill Level)")
      .option("movetime", "MS", "engine time per move")
      .option("nodes", "N", "engine node budget per move (deterministic games)")
      .option("color", "white|black", "the person's colour")
      .option("opponent", "engine|script|stdin", "who moves the simulated person's pieces")
      .option("script", "FILE", "moves file for --opponent script")
      .option("fen", "FEN", "start from this position instead of the initial one")
      .list("chess960", "[N]",
            "Chess960: start position N (0..959, Scharnagl numbering; default: drawn at "
            "random), or with --fen read its castling field as X-FEN/Shredder-FEN")
      .option("game-dir", "DIR", "where the game record is written")
      .option("speed", "X", "simulation: simulated seconds per wall second")
      .option("seed", "N", "simulation seed")
      .option("sim-board-offset", "DX,DY,YAW_DEG",
              "simulation: the true board off its nominal pose (planner.board_pose) by DX, DY "
              "[m, |d| <= 0.05] along the board axes and YAW [deg, |yaw| <= 5] about its centre")
      .option("sim-hide-tag", "PERCENT",
              "simulation fault: the built-in hand-eye calibration's tag is hidden in PERCENT % "
              "of the frames")
      .option("max-plies", "N", "stop after this many plies")
      .option("show", "DIR", "write per-ply images (camera view, arm path, joint plot)")
      .repeated("inject", "KIND@PLY", "inject a fault (tests, soak): engine-crash, engine-hang, "
                                     "garble, drop, disconnect, estop, cover-tag, knock, hand, tip, "
                                     "loose, setup-swap (@1)")
      .positional("GAME_DIR", "with --resume: the game folder", false)
      .flag("resume", "continue the game in --game-dir (or GAME_DIR) after a crash")
      .flag("confirm", "ask the person to confirm each move read by the camera")
      .flag("calibrate", "run the arm's limit-switch calibration at start-up")
      .flag("quiet", "no board diagram after every ply")
      .flag("json", "one JSON line per ply")
      .option("web", "[HOST:]PORT",
              "serve the live 3-D web view (read-only) on HOST:PORT; HOST 127.0.0.1 unless "
              "named, PORT 0 = any free port");
  p.parse(args);

  PlayOptions o;
  o.config = p.has("config") ? AppConfig::load(*p.get("config")) : AppConfig::defaults();
  AppConfig& c = o.config;
  if (auto v = p.get("serial")) c.arm.serial = *v;
  if (auto v = p.get("gripper-serial")) c.arm.gripper_serial = *v;
  if (auto v = p.get("protocol")) c.arm.protocol = *v;
  if (auto v = p.get("camera")) c.camera.source = *v;
  if (auto v = p.get("engine")) c.engine.path = *v;
  if (auto v = p.get_int("elo")) c.engine.elo = static_cast<int>(*v);
  if (auto v = p.get_int("movetime")) c.engine.movetime_ms = static_cast<int>(*v);
  if (auto v = p.get_int("nodes")) c.engine.nodes = *v;
  if (auto v = p.get("color")) c.game.person_color = *v;
  if (auto v = p.get("opponent")) c.game.opponent = *v;
  if (auto v = p.get("script")) {
    c.game.script = *v;
    if (!p.has("opponent")) c.game.opponent = "script";
  }
  if (auto v = p.get("game-dir")) c.game.game_dir = *v;
  if (auto v = p.get("GAME_DIR")) c.game.game_dir = *v;
  if (auto v = p.get_double("speed")) c.arm.speed = *v;
  if (auto v = p.get_int("seed")) c.sim.seed = static_cast<unsigned>(*v);
  if (auto v = p.get_int("max-plies")) c.game.max_plies = static_cast<int>(*v);
  if (p.has("confirm")) c.game.confirm = true;
  if (p.has("calibrate")) c.arm.calibrate = true;
  if (auto v = p.get("sim-board-offset")) c.sim.set_board_offset(*v);
  c.validate();
  o.sim_hide_tag_percent = p.get_double("sim-hide-tag").value_or(0.0);
  if (!(o.sim_hide_tag_percent >= 0 && o.sim_hide_tag_percent <= 100)) {
    throw cli::UsageError("--sim-hide-tag must be in [0, 100] percent");
  }
  if (o.sim_hide_tag_percent > 0 && !(c.arm.serial.empty() && c.camera.source.empty())) {
    throw cli::UsageError("--sim-hide-tag is for the simulation only");
  }
  o.resume = p.has("resume");
  if (c.game.game_dir.empty()) {
    namespace fs = std::filesystem;
    if (o.resume) {
      std::string newest;
      std::error_code ec;
      for (const auto& e : fs::directory_iterator("games", ec)) {
        if (e.is_directory() && fs::exists(e.path() / "journal.jsonl")) {
          newest = std::max(newest, e.path().string());
        }
      }
      if (newest.empty()) throw cli::UsageError("chessarm play --resume: no game in games/");
      c.game.game_dir = newest;
    } else {
      char stamp[32];
      const std::time_t now = std::time(nullptr);
      std::strftime(stamp, sizeof stamp, "games/%Y%m%d-%H%M%S", std::localtime(&now));
      c.game.game_dir = stamp;
    }
  }
  o.start_fen = p.get_or("fen", "");
  if (p.has("chess960")) {
    const auto words = p.get_all("chess960");
    const std::optional<int> n = chess960_start_number(words);
    if (!n) {
      throw cli::UsageError("--chess960 N '" + words[0] + "' must be one integer in 0..959");
    }
    if (*n != kAnyChess960Start && !o.start_fen.empty()) {
      throw cli::UsageError("chessarm play: give --chess960 N or --fen FEN, not both");
    }
    o.chess960_start = *n;
    if (*n == kAnyChess960Start && o.start_fen.empty()) {
      std::random_device entropy;
      o.chess960_start = std::uniform_int_distribution<int>(0, 959)(entropy);
    }
  }
  o.show_dir = p.get_or("show", "");
  o.quiet = p.has("quiet");
  o.json = p.has("json");
  for (const std::string& f : p.get_all("inject")) o.faults.push_back(parse_injected_fault(f));
  if (o.resume && (!o.start_fen.empty() || o.chess960_start)) {
    throw cli::UsageError(std::string("chessarm play: ") +
                          (o.start_fen.empty() ? "--chess960" : "--fen") +
                          " and --resume exclude each other (the record has the start position)");
  }
  if (!p.has("web")) return play(o, std::cout, std::cerr, std::cin);

  // The web view: bound before the game starts (a bad or busy port ends here, nothing moved).
  web::WebAddress address;
  try {
    address = web::parse_web_address(*p.get("web"));
  } catch (const std::invalid_argument& e) {
    throw cli::UsageError(e.what());
  }
  auto camera = vision::CameraModel::load(resolve_data_path(c.camera.calibration));
  if (!camera) {
    std::cerr << "error: camera calibration: " << camera.error().message << "\n";
    return kPlayBadInput;
  }
  web::LiveState live(c.planner, *camera);
  auto server = web::WebServer::start(address, live);
  if (!server) {
    std::cerr << "error: " << server.error().message << "\n";
    return kPlayBadInput;
  }
  std::cout << "web: " << (*server)->url() << " (read-only)" << std::endl;
  o.on_stream_cycle = [&live](const arm::driver::StreamCycle& s) { live.on_cycle(s); };
  return play(o, std::cout, std::cerr, std::cin,
              {[&live](const PlayEvent& e) { live.on_event(e); }});
}

}  // namespace chessarm::app
