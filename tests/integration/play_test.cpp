// `chessarm play` end to end: the real binary with the firmware emulator on a pty, the
// rendered camera, Stockfish on both sides. Each game is deterministic (node budgets).
//
// CHESSARM_TEST_SHORT=1 (the CI sanitizer step, docs/static_analysis.md): the whole game starts
// from an endgame position the arm mates in 4 moves (8 plies) instead of from the initial
// position (~80 plies, 12 min under ASan); the same parts run (vision, planning, streaming,
// engine, record, result). The fault and kill -9 games are short already and do not change.
// CHESSARM_TEST_SEED=N: another seed for the kill -9 moment (default 20261213).
#include <doctest/doctest.h>
#include <csignal>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "calib/hand_eye.hpp"
#include "chessarm/test/files.hpp"
#include "chessarm/test/process.hpp"
#include "chessarm/board/notation.hpp"
#include "chessarm/board/pgn.hpp"
#include "chessarm/board/position.hpp"
#include "cli_run.hpp"
#include "config/app_config.hpp"
#include "play/camera_source.hpp"
#include "soak/assess.hpp"
#include "soak/checks.hpp"

namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) { return chessarm::test::scratch_dir("play", name); }

using chessarm::test::exit_code_of;
using chessarm::test::slurp;

struct Run {
  int exit_code = -1;
  std::string output;
};

pid_t spawn(const std::vector<std::string>& args, const fs::path& log) {
  return chessarm::test::spawn(CHESSARM_EXE, args, log);
}

Run run(const std::vector<std::string>& args, const fs::path& log) {
  const int code = chessarm::test::wait_exit(spawn(args, log));
  return {code, slurp(log)};
}

bool short_mode() {
  const char* v = std::getenv("CHESSARM_TEST_SHORT");
  return v != nullptr && std::string(v) == "1";
}

// Complete (newline-terminated) journal lines: a kill can leave a torn last line.
std::size_t journal_lines(const fs::path& game) {
  std::ifstream in(game / "journal.jsonl", std::ios::binary);
  std::size_t n = 0;
  for (char c = 0; in.get(c);) n += c == '\n' ? 1 : 0;
  return n;
}

std::vector<std::string> journal_moves(const fs::path& game) {
  std::vector<std::string> moves;
  std::ifstream in(game / "journal.jsonl");
  std::string line;
  while (std::getline(in, line)) moves.push_back(nlohmann::json::parse(line).at("uci"));
  return moves;
}

// One hand-eye calibration shared by every game of this binary (it costs ~30 s).
const fs::path& hand_eye_file() {
  static const fs::path path = [] {
    const fs::path d = scratch("handeye");
    const Run r = run({"calibrate", "hand-eye", "--out", (d / "hand_eye.yaml").string(), "--speed",
                       "3"},
                      d / "log.txt");
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    return d / "hand_eye.yaml";
  }();
  return path;
}

std::vector<std::string> game_args(const fs::path& dir, std::vector<std::string> extra) {
  fs::copy_file(hand_eye_file(), dir / "hand_eye.yaml", fs::copy_options::overwrite_existing);
  std::vector<std::string> a = {"play", "--game-dir", (dir / "game").string(), "--nodes", "20000",
                                "--speed", "3", "--quiet"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

// The endgame of the short whole game (CHESSARM_TEST_SHORT=1): the person (white) has a king
// and a pawn, the arm (black) king and queen; with the default node budgets the arm mates on
// its 4th move (stockfish 15: h1h2 e3f4 g2g4 a1b2 h2g1 f4f3 g4g5 b2g2#), a result in 8 plies.
constexpr const char* kShortGameFen = "8/8/8/8/8/4k3/6P1/q6K w - - 0 1";

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// What the test saw of one game: when each ply reached the journal [s after the spawn].
struct Life {
  int exit_code = -1;
  std::string output;
  std::vector<double> ply_s;  ///< ply_s[i]: ply i + 1 journalled
  double end_s = 0.0;         ///< the process exited
};

// Runs a game to its end, watching its journal every 20 ms.
Life watch(const std::vector<std::string>& args, const fs::path& game, const fs::path& log) {
  const auto t0 = Clock::now();
  const pid_t pid = spawn(args, log);
  Life life;
  int status = 0;
  for (;;) {
    const pid_t w = ::waitpid(pid, &status, WNOHANG);
    const double t = seconds_since(t0);
    while (journal_lines(game) > life.ply_s.size()) life.ply_s.push_back(t);
    if (w == pid) {
      life.end_s = t;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  life.exit_code = exit_code_of(status);
  life.output = slurp(log);
  return life;
}

unsigned kill_seed() {
  const char* v = std::getenv("CHESSARM_TEST_SEED");
  return v != nullptr ? static_cast<unsigned>(std::strtoul(v, nullptr, 10)) : 20261213U;
}

// The PGN on disk re-reads to exactly the journal's moves.
void check_record(const fs::path& game) {
  const auto moves = journal_moves(game);
  const auto games = chessarm::board::read_pgn(slurp(game / "game.pgn"));
  REQUIRE(games.size() == 1);
  REQUIRE(games[0].game.has_value());
  const auto& nodes = games[0].game->mainline.nodes;
  REQUIRE(nodes.size() == moves.size());
  for (std::size_t i = 0; i < moves.size(); ++i) {
    CHECK(chessarm::board::to_uci(nodes[i].move) == moves[i]);
  }
}

using cli_run::journal;
using cli_run::occupancy_of;

// "<prefix>A mm, B deg" in `text` -> (A, B); (-1, -1) when missing.
std::pair<double, double> mm_deg_after(const std::string& text, const std::string& prefix) {
  const auto at = text.find(prefix);
  if (at == std::string::npos) return {-1, -1};
  std::istringstream in(text.substr(at + prefix.size()));
  double mm = -1, deg = -1;
  std::string unit;
  in >> mm >> unit >> deg;
  return {mm, deg};
}

// The board offset of the offset games: placed by hand 3 cm / 2 cm and 3 deg off the nominal.
constexpr const char* kBoardOffset = "0.03,-0.02,3";

}  // namespace

TEST_CASE("Play: a whole simulated game reaches a result with a complete record") {
  const fs::path d = scratch("full");
  std::vector<std::string> extra = {"--max-plies", "300"};
  if (short_mode()) extra.insert(extra.end(), {"--fen", kShortGameFen});
  const Run r = run(game_args(d, extra), d / "log.txt");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(r.output.find("game over:") != std::string::npos);
  const auto setup = nlohmann::json::parse(slurp(d / "game" / "game.json"));
  CHECK(setup.contains("result"));
  if (short_mode()) {
    CHECK(setup["start_fen"] == kShortGameFen);
    CHECK(setup["result"] == "0-1");  // the arm's queen mates; a draw would be a wrong game
  }
  check_record(d / "game");
  const std::string pgn = slurp(d / "game" / "game.pgn");
  CHECK(pgn.find("[Result \"" + setup["result"].get<std::string>() + "\"]") != std::string::npos);
}

TEST_CASE("Play: engine crash, serial garble, a covered tag and a knocked-over piece are survived") {
  const fs::path d = scratch("faults");
  const Run r = run(game_args(d, {"--max-plies", "8", "--inject", "engine-crash@2", "--inject",
                                  "garble@4", "--inject", "cover-tag@5", "--inject", "knock@6",
                                  "--inject", "hand@7"}),
                    d / "log.txt");
  INFO(r.output);
  REQUIRE(r.exit_code == 5);  // the ply limit, after 8 plies
  CHECK(r.output.find("engine: restarted") != std::string::npos);
  CHECK(r.output.find("recovered") != std::string::npos);
  CHECK(r.output.find("does not show the position after") != std::string::npos);
  CHECK(journal_moves(d / "game").size() == 8);
  check_record(d / "game");
}

// The rule world (sim.physics.enabled: false) tips the arm's piece over with its middle on its
// own square; the physical world's tip is physics' (the physical game below).
TEST_CASE("Play: a start set up with two pieces swapped, then a piece tipped over on its own square, are reported and fixed before the game goes on") {
  const fs::path d = scratch("tip");
  std::ofstream(d / "rules.yaml") << "sim:\n  physics:\n    enabled: false\n";
  const Run r = run(game_args(d, {"--max-plies", "3", "--config", (d / "rules.yaml").string(),
                                  "--inject", "setup-swap@1", "--inject", "tip@2"}),
                    d / "log.txt");
  INFO(r.output);
  REQUIRE(r.exit_code == 5);  // the ply limit, after 3 plies
  // The simulated person set b1's knight and c1's bishop on each other's squares: every square
  // holds the right colour, the camera sees the order of the pieces (vision/piece_types.hpp).
  CHECK(r.output.find("board: does not show the start position (pieces in another order: b1 "
                      "expected N seen B, c1 expected B seen N); please fix it") != std::string::npos);
  // The arm's piece lies with its middle on its target square: every square reads as expected,
  // only the lying cue tells.
  CHECK(r.output.find("does not show the position after") != std::string::npos);
  const auto moves = journal_moves(d / "game");
  REQUIRE(moves.size() == 3);
  // The square reported is the arm's target square of ply 2.
  const std::string target = moves[1].substr(2, 2);
  CHECK(r.output.find("(piece lying on " + target + ")") != std::string::npos);
  CHECK(slurp(d / "game" / "journal.jsonl").find("\"board_fixes\":[\"piece lying on " + target) !=
        std::string::npos);
  check_record(d / "game");
}

// The kill moment is random (seeded) within the observed life of the game, so it does not
// depend on how fast this build runs (a sanitized binary is several times slower): a ply
// k in [0, 10) and a fraction f in [0, 1); the game is killed once k plies are journalled, f
// times the reference game's duration of ply k + 1 later: during start-up (k = 0, before the
// record exists), between plies, while the engine thinks, mid-move or while the record is
// written. Killed before the record existed, --resume must say so (exit 1, "no game record")
// and a new game in the same folder must play the same game; otherwise --resume finishes it.
TEST_CASE("Play: killed with SIGKILL at a random moment, --resume finishes the same game") {
  const fs::path ref = scratch("reference");
  const Life a = watch(game_args(ref, {"--max-plies", "10"}), ref / "game", ref / "log.txt");
  REQUIRE_MESSAGE(a.exit_code == 5, a.output);
  const auto want = journal_moves(ref / "game");
  REQUIRE(want.size() == 10);
  REQUIRE(a.ply_s.size() == 10);

  std::mt19937 rng(kill_seed());
  bool killed = false;
  // A run faster than the reference can finish before a late kill: that attempt is checked as a
  // whole game and another moment drawn (at most 3 attempts).
  for (int attempt = 1; attempt <= 3 && !killed; ++attempt) {
    const int k = std::uniform_int_distribution<int>(0, 9)(rng);
    const double f = std::uniform_real_distribution<double>(0.0, 1.0)(rng);
    const double ply_s = k == 0 ? a.ply_s[0] : a.ply_s[static_cast<std::size_t>(k)] -
                                                   a.ply_s[static_cast<std::size_t>(k) - 1];
    const auto delay = std::chrono::duration<double>(f * ply_s);
    const fs::path d = scratch("killed" + std::to_string(attempt));
    const fs::path game = d / "game";
    const auto t0 = Clock::now();
    const pid_t pid = spawn(game_args(d, {"--max-plies", "10"}), d / "log1.txt");
    int status = 0;
    bool exited = false;
    while (journal_lines(game) < static_cast<std::size_t>(k)) {
      if (::waitpid(pid, &status, WNOHANG) == pid) {
        exited = true;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    if (!exited) {
      std::this_thread::sleep_for(delay);
      exited = ::waitpid(pid, &status, WNOHANG) == pid;
    }
    const std::string moment = "ply " + std::to_string(k + 1) + " + " +
                               std::to_string(f * ply_s).substr(0, 5) + " s (" +
                               std::to_string(seconds_since(t0)).substr(0, 5) + " s after the start)";
    if (exited) {
      MESSAGE("attempt " << attempt << ": the game ended before the kill at " << moment);
      REQUIRE_MESSAGE(exit_code_of(status) == 5, slurp(d / "log1.txt"));
      CHECK(journal_moves(game) == want);
      continue;
    }
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
    killed = true;
    const bool record = fs::exists(game / "game.json") && fs::exists(game / "journal.jsonl");
    const std::string when = "killed at " + moment + " with " + std::to_string(journal_lines(game)) +
                             " plies recorded" + (record ? "" : ", before the record existed");
    MESSAGE(when);
    INFO(when);
    const Run b = run(game_args(d, {"--max-plies", "10", "--resume"}), d / "log2.txt");
    if (!record) {
      REQUIRE_MESSAGE(b.exit_code == 1, b.output);
      CHECK_MESSAGE(b.output.find("no game record in " + game.string()) != std::string::npos, b.output);
      const Run c = run(game_args(d, {"--max-plies", "10"}), d / "log3.txt");
      REQUIRE_MESSAGE(c.exit_code == 5, c.output);
    } else {
      REQUIRE_MESSAGE(b.exit_code == 5, b.output);
    }
    CHECK(journal_moves(game) == want);
    check_record(game);
  }
  REQUIRE(killed);
}

// The board placed by hand, off the pose the config says: the program knows the nominal pose
// and what its camera measures (X_RB = X_RC X_CB); the simulated world and camera have the board
// at the true pose. X_RC does not depend on the board, so the shared calibration holds. The
// pieces the arm puts down must stand on the TRUE squares: the play loop's camera check after
// every move, the world's own occupancy after every ply and the tool's release points say so.
TEST_CASE("Play: a board off its nominal pose is located by the camera and played on") {
  const fs::path d = scratch("offset");
  const auto t0 = Clock::now();
  const Run r = run(game_args(d, {"--max-plies", "20", "--fen", kShortGameFen,
                                  "--sim-board-offset", kBoardOffset}),
                    d / "log.txt");
  const double wall_s = seconds_since(t0);
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const auto setup = nlohmann::json::parse(slurp(d / "game" / "game.json"));
  CHECK(setup["result"] == "0-1");  // the same game as on the nominal board
  CHECK(r.output.find("does not show") == std::string::npos);
  // The estimate follows the camera, not the config: ~50 mm / 3 deg from the nominal pose (the
  // a1 corner moves by the shift and the turn about the centre), under 1 mm / 0.1 deg from the
  // truth.
  const auto [nominal_mm, nominal_deg] = mm_deg_after(r.output, "the nominal pose (planner.board_pose) is off by ");
  CHECK(nominal_mm > 30);
  CHECK(nominal_deg == doctest::Approx(3.0).epsilon(0.03));
  const auto [err_mm, err_deg] = mm_deg_after(r.output, "X_RB error vs the simulated truth ");
  CHECK(err_mm >= 0);
  CHECK(err_mm < 1.0);
  CHECK(err_deg >= 0);
  CHECK(err_deg < 0.1);
  const auto lines = journal(d / "game");
  REQUIRE(lines.size() == 8);
  double max_placement_m = 0;
  int arm_plies = 0;
  for (const auto& j : lines) {
    CAPTURE(j.dump());
    CHECK(j.at("sim_truth").at("board") == occupancy_of(j.at("fen_after")));
    if (j.at("by") == "arm") {
      ++arm_plies;
      REQUIRE(j.at("sim_truth").contains("placement_error_m"));
      max_placement_m = std::max(max_placement_m, j["sim_truth"]["placement_error_m"].get<double>());
      CHECK_FALSE(j.at("diagnostics").contains("gripper_notes"));
    }
  }
  CHECK(arm_plies == 4);
  CHECK(max_placement_m < 0.001);
  MESSAGE("offset game: " << wall_s << " s wall, largest placement error " << max_placement_m * 1e3
                          << " mm, X_RB " << err_mm << " mm / " << err_deg << " deg from the truth");
}

// The negative of the case above: a calibration file whose X_RC turns the measured board into
// exactly the nominal pose (X_RC' = X_RB_nominal X_CB_true^-1), i.e. a program that ignored the
// camera's board pose. The arm reaches for the nominal squares, 3-5 cm off the real pieces: the
// gripper closes on nothing and the camera check after the move reports the board wrong.
TEST_CASE("Play: on an offset board the nominal board pose misses the pieces, and says so") {
  const fs::path d = scratch("offset_nominal");
  const auto args = game_args(d, {"--max-plies", "2", "--fen", kShortGameFen,
                                  "--sim-board-offset", kBoardOffset});
  chessarm::app::AppConfig cfg = chessarm::app::AppConfig::defaults();
  cfg.sim.set_board_offset(kBoardOffset);
  const Eigen::Isometry3d X_RC_true = cfg.planner.X_RB * chessarm::app::sim_camera_pose(cfg).inverse();
  chessarm::app::HandEyeFile f;
  f.X_RC = cfg.planner.X_RB * chessarm::app::sim_board_pose_true(cfg).inverse() * X_RC_true;
  f.method = "test: nominal board pose";
  REQUIRE(chessarm::app::save_hand_eye((d / "hand_eye.yaml").string(), f));
  const Run r = run(args, d / "log.txt");
  INFO(r.output);
  CHECK(r.exit_code == 5);  // the person fixed the board, the game went on to the ply limit
  const auto [nominal_mm, nominal_deg] = mm_deg_after(r.output, "the nominal pose (planner.board_pose) is off by ");
  CHECK(nominal_mm >= 0);
  CHECK(nominal_mm < 1.0);  // the program's X_RB is the nominal one
  CHECK(nominal_deg < 0.1);
  CHECK(r.output.find("does not show the position after") != std::string::npos);
  const auto lines = journal(d / "game");
  REQUIRE(lines.size() >= 2);
  const auto& arm = lines[1];
  CAPTURE(arm.dump());
  CHECK(arm.at("by") == "arm");
  REQUIRE(arm.at("diagnostics").contains("gripper_notes"));
  CHECK(arm["diagnostics"]["gripper_notes"][0].get<std::string>().find("closed on nothing") == 0);
  CHECK(arm.at("diagnostics").contains("board_fixes"));
}

// Without a saved X_RC, play calibrates the simulated camera first; when that fails (the tag
// hidden in most frames) the arm goes back to where it started, as `calibrate hand-eye` does.
TEST_CASE("Play: a failed built-in hand-eye calibration returns the arm to its start pose") {
  const fs::path d = scratch("handeye_fail");
  const Run r = run({"play", "--game-dir", (d / "game").string(), "--speed", "3", "--quiet",
                     "--max-plies", "2", "--sim-hide-tag", "80"},
                    d / "log.txt");
  INFO(r.output);
  CHECK(r.exit_code == 1);
  CHECK(r.output.find("calibrating the simulated camera first") != std::string::npos);
  CHECK(r.output.find("did not detect the calibration tag (tag36h11 id 100) in 8 of") !=
        std::string::npos);
  const std::string back = "hand-eye: back at the start pose (joints within ";
  const auto at = r.output.find(back);
  REQUIRE(at != std::string::npos);
  CHECK(std::stod(r.output.substr(at + back.size())) < 0.1);
  CHECK(r.output.find("return to the start pose:") == std::string::npos);
  CHECK_FALSE(fs::exists(d / "hand_eye.yaml"));
}

TEST_CASE("Play: a board offset beyond its bounds is refused before anything starts") {
  const fs::path d = scratch("offset_usage");
  const Run r = run({"play", "--game-dir", (d / "game").string(), "--sim-board-offset", "0.2,0,0"},
                    d / "log.txt");
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("--sim-board-offset '0.2,0,0': the shift must be within +-0.05 m") !=
        std::string::npos);
  CHECK_FALSE(fs::exists(d / "game"));
}

TEST_CASE("Play: a bad --chess960 start number, or one with --fen, is refused before anything starts") {
  const fs::path d = scratch("chess960_usage");
  Run r = run({"play", "--game-dir", (d / "game").string(), "--chess960", "960"}, d / "log.txt");
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("--chess960 N '960' must be one integer in 0..959") != std::string::npos);
  r = run({"play", "--game-dir", (d / "game").string(), "--chess960", "12", "--fen",
           "rbbqnnkr/pppppppp/8/8/8/8/PPPPPPPP/RBBQNNKR w KQkq - 0 1"},
          d / "log.txt");
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("give --chess960 N or --fen FEN, not both") != std::string::npos);
  CHECK_FALSE(fs::exists(d / "game"));
}

// A first run on real parts: whatever is missing, start-up stops with one error and the one
// command that fixes it (setup/next_step.hpp), and the record of the game is kept.
TEST_CASE("Play: a missing real part stops start-up with the one next step to take") {
  const fs::path d = scratch("next_step");
  Run r = run({"play", "--game-dir", (d / "arm").string(), "--serial", "/nonexistent/ttyACM9"},
              d / "arm.txt");
  INFO(r.output);
  CHECK(r.exit_code == 1);
  CHECK(r.output.find("next step: chessarm arm connect --serial /nonexistent/ttyACM9") !=
        std::string::npos);
  CHECK(fs::exists(d / "arm" / "game.json"));

  r = run({"play", "--game-dir", (d / "engine").string(), "--engine", "/nonexistent/stockfish"},
          d / "engine.txt");
  INFO(r.output);
  CHECK(r.exit_code == 1);
  CHECK(r.output.find("next step: install Stockfish (./scripts/setup) or set engine.path") !=
        std::string::npos);

  r = run({"play", "--game-dir", (d / "camera").string(), "--camera", "/nonexistent/camera.mp4",
           "--speed", "3"},
          d / "camera.txt");
  INFO(r.output);
  CHECK(r.exit_code == 1);
  CHECK(r.output.find("next step: chessarm setup-check --camera /nonexistent/camera.mp4") !=
        std::string::npos);
  // One step, not a stack of errors.
  CHECK(r.output.find("next step:") == r.output.rfind("next step:"));
}

TEST_SUITE("slow") {
// sim.physics.enabled: the short game on the world under Bullet physics, one game for all of
// it. Every grasp, carry and release is decided by friction under the servo's force limit and
// the fingers following the emulator's true joints; the camera sees where physics put the
// pieces. Faults: knock and tip push the arm's piece (a blow at 0.7 of its height, a nudge at
// its top) and physics lets it fall; loose halves the servo's force for one move; fling plays
// the mating move at 4x the joints' acceleration limits. The post-move check through the
// camera must find the two fallen pieces and nothing else; the journal has what physics
// measured; the arm's queen mates as in the rule world; the soak's checks pass on the record,
// the flung move's plan re-verified at the limits it was streamed at.
TEST_CASE("Play: on the physical world a pushed piece is seen and fixed, each carry is journalled, the arm mates") {
  const fs::path d = scratch("physics_faults");
  const Run r = run(game_args(d, {"--max-plies", "40", "--fen", kShortGameFen, "--inject",
                                  "knock@2", "--inject", "tip@4", "--inject", "loose@6",
                                  "--inject", "fling@8"}),
                    d / "log.txt");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  // The post-move check reports the knocked and the tipped piece, and no other ply.
  std::size_t reports = 0;
  for (auto at = r.output.find("does not show the position after"); at != std::string::npos;
       at = r.output.find("does not show the position after", at + 1)) {
    ++reports;
  }
  CHECK(reports == 2);
  CHECK(r.output.find("closed on nothing") == std::string::npos);
  std::map<int, nlohmann::json> ply;
  std::istringstream lines(slurp(d / "game" / "journal.jsonl"));
  for (std::string line; std::getline(lines, line);) {
    if (line.empty()) continue;
    const auto j = nlohmann::json::parse(line);
    ply[j["ply"].get<int>()] = j;
  }
  REQUIRE(ply.size() >= 8);
  // Knocked (ply 2) and tipped (ply 4): the camera saw it and the person fixed the board.
  for (const int p : {2, 4}) {
    CAPTURE(p);
    CHECK(ply[p]["diagnostics"]["fault"] == (p == 2 ? "knock" : "tip"));
    CHECK_FALSE(ply[p]["diagnostics"].value("board_fixes", nlohmann::json::array()).empty());
  }
  // Every arm ply carried a piece held at the servo's force, none dropped or slipped in the
  // jaws by more than the soak allows (2 mm; the flung queen of ply 8 by at most 5 mm: it
  // slipped 1.35 mm, docs/sim_physics.md "Limits"); loose (ply 6) at half of the force.
  auto peak = [&](int p) {
    const auto& carries = ply[p]["sim_truth"]["carries"];
    REQUIRE(carries.is_array());
    REQUIRE_FALSE(carries.empty());
    double f = 0;
    for (const auto& c : carries) {
      CHECK_FALSE(c["dropped"].get<bool>());
      CHECK(c["slip_m"].get<double>() < (p == 8 ? 0.005 : 0.002));
      f = std::max(f, c["peak_contact_force_n"].get<double>());
    }
    return f;
  };
  CHECK(peak(2) > 10.0);  // knock and tip push the piece after its carry
  CHECK(peak(4) > 10.0);
  const double held = peak(8), loose = peak(6);
  CHECK(ply[6]["diagnostics"]["fault"] == "loose");
  CHECK(held > 10.0);
  CHECK(loose < 0.7 * held);
  // Fling at ply 8: its plan accelerates the joints beyond the normal limit (the firmware's
  // 30 deg/s^2) and within 4x it; the grip held (above), nothing else was displaced.
  CHECK(ply[8]["diagnostics"]["fault"] == "fling");
  double qdd_max = 0;
  fs::path fling_file;
  for (const auto& e : fs::directory_iterator(d / "game" / "motions")) {
    const auto m = nlohmann::json::parse(slurp(e.path()));
    if (m["kind"] != "move" || m["ply"] != 8) continue;
    CHECK(m["accel_scale"] == 4.0);
    fling_file = e.path();
    for (const auto& s : m["steps"]) {
      if (s["kind"] != "motion") continue;
      for (const auto& p : s["points"]) {  // [t, q x6, qd x6, qdd x6]
        for (std::size_t i = 13; i < 19; ++i) qdd_max = std::max(qdd_max, std::abs(p[i].get<double>()));
      }
    }
  }
  const double limit = 30.0 * 3.14159265358979 / 180.0;
  CHECK(qdd_max > 1.5 * limit);
  CHECK(qdd_max < 4.0 * limit * 1.01);
  CHECK(ply[8]["sim_truth"]["displaced"].is_array());
  CHECK(ply[8]["sim_truth"]["displaced"].empty());
  const auto setup = nlohmann::json::parse(slurp(d / "game" / "game.json"));
  CHECK(setup["result"] == "0-1");
  check_record(d / "game");
  const auto planner = chessarm::app::AppConfig::defaults().planner;
  const auto verdict = chessarm::app::soak::check_game(d / "game", planner, 40);
  for (const auto& v : verdict.violations) MESSAGE(v);
  CHECK(verdict.violations.empty());
  // The soak's fault table on this game: loose and fling detected and recovered.
  std::vector<nlohmann::json> journal;
  journal.reserve(ply.size());
  for (const auto& entry : ply) journal.push_back(entry.second);
  for (const auto& [at, kind] : {std::pair{6, "loose"}, std::pair{8, "fling"}}) {
    chessarm::app::soak::FaultOutcome f;
    f.fault.kind = kind;
    f.fault.ply = at;
    chessarm::app::soak::assess(f, journal, verdict.violations.empty(), 4);
    const std::string what = std::string(kind) + ": " + f.evidence;
    INFO(what);
    CHECK(f.injected);
    CHECK(f.recovered);
  }
  // Re-checked at the normal limits, the flung move's plan fails.
  REQUIRE(!fling_file.empty());
  auto m = nlohmann::json::parse(slurp(fling_file));
  m.erase("accel_scale");
  std::ofstream(fling_file, std::ios::trunc) << m.dump();
  const auto normal = chessarm::app::soak::check_game(d / "game", planner, 40).violations;
  REQUIRE(!normal.empty());
  CHECK(normal[0].find("fails the re-check") != std::string::npos);
}
}  // TEST_SUITE("slow")
