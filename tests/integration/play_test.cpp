// `chessarm play` end to end: the real binary with the firmware emulator on a pty, the
// rendered camera, Stockfish on both sides. Each game is deterministic (node budgets).
#include <doctest/doctest.h>
#include <signal.h>
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "chessarm/board/notation.hpp"
#include "chessarm/board/pgn.hpp"

namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("chessarm_play_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

struct Run {
  int exit_code = -1;
  std::string output;
};

pid_t spawn(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(CHESSARM_EXE));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(CHESSARM_EXE, argv.data());
    ::_exit(127);
  }
  return pid;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

Run run(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = spawn(args, log);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), slurp(log)};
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

}  // namespace

TEST_CASE("Play: a whole simulated game reaches a result with a complete record") {
  const fs::path d = scratch("full");
  const Run r = run(game_args(d, {"--max-plies", "300"}), d / "log.txt");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(r.output.find("game over:") != std::string::npos);
  const auto setup = nlohmann::json::parse(slurp(d / "game" / "game.json"));
  CHECK(setup.contains("result"));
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

TEST_CASE("Play: killed with SIGKILL at a random moment, --resume finishes the same game") {
  const fs::path ref = scratch("reference");
  const Run a = run(game_args(ref, {"--max-plies", "10"}), ref / "log.txt");
  INFO(a.output);
  REQUIRE(a.exit_code == 5);
  const auto want = journal_moves(ref / "game");
  REQUIRE(want.size() == 10);

  const fs::path d = scratch("killed");
  std::mt19937 rng(20261213);
  const int delay_ms = std::uniform_int_distribution<int>(6000, 20000)(rng);
  const pid_t pid = spawn(game_args(d, {"--max-plies", "10"}), d / "log1.txt");
  std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  const auto before = journal_moves(d / "game");
  INFO("killed after " << delay_ms << " ms with " << before.size() << " plies recorded");
  const Run b = run(game_args(d, {"--max-plies", "10", "--resume"}), d / "log2.txt");
  INFO(b.output);
  REQUIRE(b.exit_code == 5);
  CHECK(journal_moves(d / "game") == want);
  check_record(d / "game");
}
