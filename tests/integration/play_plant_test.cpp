// `chessarm play` with the simulated arm's plant configured (sim.plant, docs/arm_driver.md
// "Plant: lost steps"): a held piece of 9 kg where the planner assumes its 0.06 kg. The
// planner's and the streamer's torque checks use the planner's piece and pass; the emulated
// steppers cannot carry it and lose steps, the ROS firmware's encoders show it, the driver
// stops the stream with kTrackingError and the game stops mid-carry with the arm at rest, the
// piece in the jaws (recorded in held_piece.json) and the record kept. A resume that claims a
// real arm stopped that way is refused before anything moves; the same game resumed in
// simulation with the nominal plant rebuilds the world and plays the arm's move without a
// lost step.
#include <doctest/doctest.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "chessarm/board/notation.hpp"
#include "chessarm/board/pgn.hpp"
#include "cli_run.hpp"

namespace fs = std::filesystem;
using cli_run::Run;

namespace {

// The endgame of play_test.cpp's short game: the person (white) plays first.
constexpr const char* kFen = "8/8/8/8/8/4k3/6P1/q6K w - - 0 1";

// The kinds of the game's motion-log files (motions/NNNN.json, written before each motion is
// streamed), in order.
std::vector<std::string> motion_kinds(const fs::path& game) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(game / "motions")) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::vector<std::string> kinds;
  kinds.reserve(files.size());
  for (const auto& f : files) {
    kinds.push_back(nlohmann::json::parse(cli_run::slurp(f)).at("kind").get<std::string>());
  }
  return kinds;
}

// The PGN on disk re-reads to exactly the journal's moves.
void check_record(const fs::path& game, std::size_t plies) {
  const auto journal = cli_run::journal(game);
  REQUIRE(journal.size() == plies);
  const auto games = chessarm::board::read_pgn(cli_run::slurp(game / "game.pgn"));
  REQUIRE(games.size() == 1);
  REQUIRE(games[0].game.has_value());
  const auto& nodes = games[0].game->mainline.nodes;
  REQUIRE(nodes.size() == plies);
  for (std::size_t i = 0; i < plies; ++i) {
    CHECK(chessarm::board::to_uci(nodes[i].move) == journal[i].at("uci").get<std::string>());
  }
}

}  // namespace

TEST_SUITE("slow") {
TEST_CASE("Play: a piece heavier than planned stops the carry with the record kept, a real arm's resume is refused, the nominal plant resumes it") {
  const fs::path d = cli_run::game_scratch(CHESSARM_EXE, "plant_heavy");
  const fs::path heavy = d / "heavy.yaml";
  std::ofstream(heavy) << "sim:\n  plant:\n    piece_kg: 9\n";
  const fs::path game = d / "game";
  const fs::path held_file = game / "held_piece.json";
  auto args = [&](const std::string& max_plies, std::vector<std::string> extra) {
    std::vector<std::string> a = {"play",    "--game-dir", game.string(), "--nodes", "20000",
                                  "--speed", "3",          "--quiet",     "--max-plies", max_plies};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };

  // The person's first ply, nominal plant.
  const Run a = cli_run::run(CHESSARM_EXE, args("1", {"--fen", kFen}), d, "first");
  REQUIRE_MESSAGE(a.exit_code == 5, a.out << a.err);
  check_record(game, 1);
  const std::string journal_before = cli_run::slurp(game / "journal.jsonl");
  const std::size_t motions_before = motion_kinds(game).size();

  // Resumed with the heavy piece: the rest pose is reached, the arm's move loses steps once
  // the jaws hold the piece.
  const Run b = cli_run::run(CHESSARM_EXE, args("2", {"--resume", "--config", heavy.string()}), d,
                             "heavy");
  std::string piece, step;
  std::size_t motions_after_stop = 0;
  {
    INFO(b.out << b.err);
    REQUIRE(b.exit_code == 1);
    CHECK(b.out.find("arm: simulated drives at 1 x the motors' pull-out torque, pull-in 200 "
                     "rpm, gripper 0.1 kg, held piece 9 kg (sim.plant)") != std::string::npos);
    // The driver saw it: a joint off the plan, while carrying; the message says what happened,
    // what the jaws hold and what to do.
    CHECK(b.err.find("error: arm: carry the black ") == 0);
    CHECK(b.err.find(" deg off the plan (measured ") != std::string::npos);
    CHECK(b.err.find("the arm is off its planned path (lost steps or a collision), it is "
                     "stopped and not moved on; the gripper still holds the black ") !=
          std::string::npos);
    CHECK(b.err.find("next step: a motor lost steps") != std::string::npos);
    CHECK(b.err.find("sim.plant") != std::string::npos);
    CHECK(b.err.find("--resume rebuilds the simulated world from the record") != std::string::npos);
    CHECK(b.err.find("the game so far is saved in " + game.string()) != std::string::npos);
    // The simulation's truth: the plant lost steps (ArmLink's closing line).
    CHECK(b.out.find("; steps lost ") != std::string::npos);
    CHECK(b.out.find("no step lost") == std::string::npos);
    // Nothing was planned or streamed after the fault: no recovery, no continuation, the
    // arm's move is the last motion in the motion log.
    CHECK(b.out.find("recovered") == std::string::npos);
    const auto kinds = motion_kinds(game);
    REQUIRE(kinds.size() > motions_before);
    CHECK(kinds.back() == "move");
    CHECK(std::count(kinds.begin() + static_cast<long>(motions_before), kinds.end(), "move") == 1);
    motions_after_stop = kinds.size();
    // The record is as it was, and says what the jaws hold.
    CHECK(cli_run::slurp(game / "journal.jsonl") == journal_before);
    check_record(game, 1);
    REQUIRE(fs::exists(held_file));
    const auto held = nlohmann::json::parse(cli_run::slurp(held_file));
    piece = held.at("piece").get<std::string>();
    CHECK(piece.find("black ") == 0);
    step = held.at("step").get<std::string>();
    CHECK(step.find("carry the " + piece + " to ") == 0);
    CHECK(held.at("simulated") == true);
  }

  // Had a real arm stopped so, its jaws would still hold the piece: the resume is refused
  // before anything moves, naming the piece and what to do.
  {
    const std::string simulated_held = cli_run::slurp(held_file);
    auto real = nlohmann::json::parse(simulated_held);
    real["simulated"] = false;
    std::ofstream(held_file) << real.dump();
    const Run r = cli_run::run(CHESSARM_EXE, args("2", {"--resume"}), d, "real_held");
    INFO(r.out << r.err);
    CHECK(r.exit_code == 1);
    CHECK(r.err.find("error: cannot resume: the game stopped during '" + step +
                     "' with the gripper holding the " + piece + " (" + held_file.string() +
                     "); the arm would move without knowing it carries it") != std::string::npos);
    CHECK(r.err.find("next step: take the piece out of the jaws, set it back on its square, "
                     "delete " + held_file.string() + " and resume") != std::string::npos);
    CHECK(r.out.find("arm: ") == std::string::npos);  // the arm was not opened
    CHECK(motion_kinds(game).size() == motions_after_stop);
    std::ofstream(held_file) << simulated_held;
  }

  // Resumed in simulation with the nominal plant: the world is rebuilt with the piece on its
  // square, the arm plays its move, no step lost.
  const Run c = cli_run::run(CHESSARM_EXE, args("2", {"--resume"}), d, "nominal");
  INFO(c.out << c.err);
  REQUIRE(c.exit_code == 5);  // the ply limit, after the arm's move
  CHECK(c.out.find("resume: the game stopped during '" + step +
                   "' with the simulated gripper holding the " + piece +
                   "; the simulated world is rebuilt from the record, the piece on its square") !=
        std::string::npos);
  CHECK_FALSE(fs::exists(held_file));
  CHECK(c.out.find("; no step lost") != std::string::npos);
  CHECK(c.out.find("(sim.plant)") == std::string::npos);
  check_record(game, 2);
  CHECK(cli_run::journal(game)[1].at("by") == "arm");
  const auto kinds = motion_kinds(game);
  CHECK(std::count(kinds.begin() + static_cast<long>(motions_after_stop), kinds.end(), "move") == 1);
}
}  // TEST_SUITE("slow")
