// chessarm soak: the schedule, the process bookkeeping, a short soak through the real binary
// (real engine, emulator on a pty, rendered camera, kill -9 + --resume), and the independent
// checks failing on tampered records.
#include <doctest/doctest.h>
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "config/app_config.hpp"
#include "soak/assess.hpp"
#include "soak/checks.hpp"
#include "soak/motion_log.hpp"
#include "cli_run.hpp"
#include "soak/process.hpp"
#include "soak/soak.hpp"

namespace fs = std::filesystem;
using namespace chessarm::app;

namespace {

fs::path scratch(const std::string& name) { return cli_run::scratch("soak_" + name); }
using cli_run::slurp;

struct Run {
  int exit_code = -1;
  std::string output;
};

Run run_chessarm(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = soak::spawn_group(CHESSARM_EXE, args, log);
  const int rc = soak::wait_exit(pid, 900);
  return {rc, slurp(log)};
}

bool has(const std::vector<std::string>& v, const std::string& part) {
  for (const auto& s : v) {
    if (s.find(part) != std::string::npos) return true;
  }
  return false;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += x + "\n";
  return s;
}

// X_RC of the default simulated camera, from `chessarm calibrate hand-eye --speed 3` (commit
// 5fc5183, default config): the short soak skips the ~30 s calibration. Recalibrate when the
// simulated camera pose in assets/config/default.yaml changes.
const std::string kHandEye = CHESSARM_SOURCE_DIR "/tests/integration/soak_hand_eye.yaml";

// One short soak per test process: 1 game of 4 plies, a kill -9 + resume, an engine crash and
// a serial garble.
const fs::path& short_soak_dir() {
  static const fs::path dir = [] {
    const fs::path d = scratch("short");
    const Run r = run_chessarm({"soak", "--games", "1", "--seed", "11", "--max-plies", "4",
                                "--faults", "3", "--kinds", "kill,engine-crash,garble", "--out",
                                (d / "out").string(), "--hand-eye", kHandEye},
                               d / "log.txt");
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    CHECK(r.output.find("| kill | 1 | 1 | 1 | 1 |") != std::string::npos);
    CHECK(r.output.find("| engine-crash | 1 | 1 | 1 | 1 |") != std::string::npos);
    CHECK(r.output.find("0 violation(s)") != std::string::npos);
    // The resumed play process logged its streams' tracking ("arm: tracking:" line).
    CHECK(r.output.find("Max tracking error of the completed streams: -") == std::string::npos);
    CHECK(r.output.find("Max tracking error of the completed streams: ") != std::string::npos);
    return d / "out" / "game-01";
  }();
  return dir;
}

fs::path copy_game(const std::string& name) {
  const fs::path d = scratch(name);
  fs::copy(short_soak_dir(), d / "game", fs::copy_options::recursive);
  return d / "game";
}

std::vector<nlohmann::json> read_journal(const fs::path& game) {
  std::vector<nlohmann::json> out;
  std::ifstream in(game / "journal.jsonl");
  for (std::string line; std::getline(in, line);) out.push_back(nlohmann::json::parse(line));
  return out;
}

void write_journal(const fs::path& game, const std::vector<nlohmann::json>& lines) {
  std::ofstream out(game / "journal.jsonl", std::ios::trunc);
  for (const auto& j : lines) out << j.dump() << "\n";
}

soak::GameVerdict check(const fs::path& game) {
  return soak::check_game(game, AppConfig::defaults().planner, 4);
}

}  // namespace

TEST_CASE("Soak: the fault schedule is a pure function of the seed and spreads every kind") {
  soak::SoakOptions o;
  o.games = 10;
  o.seed = 77;
  o.max_plies = 16;
  o.faults_per_game = 3;
  const auto a = soak::schedule(o);
  const auto b = soak::schedule(o);
  REQUIRE(a.size() == 10);
  std::map<std::string, int> count;
  for (std::size_t i = 0; i < a.size(); ++i) {
    CHECK(a[i].seed == b[i].seed);
    CHECK(a[i].nodes == b[i].nodes);
    REQUIRE(a[i].faults.size() == b[i].faults.size());
    int kills = 0;
    for (std::size_t k = 0; k < a[i].faults.size(); ++k) {
      const auto& f = a[i].faults[k];
      CHECK(f.kind == b[i].faults[k].kind);
      CHECK(f.ply == b[i].faults[k].ply);
      ++count[f.kind];
      kills += f.kind == "kill";
      CHECK(f.ply >= 1);
      CHECK(f.ply <= 16);
      if (f.kind == "cover-tag" || f.kind == "hand") CHECK(f.ply % 2 == 1);  // the person's plies
      if (f.kind != "kill" && f.kind != "cover-tag" && f.kind != "hand") CHECK(f.ply % 2 == 0);
    }
    CHECK(kills <= 1);
  }
  // 30 faults over 13 kinds drawn from seeded shuffles: every kind comes up.
  REQUIRE(soak::fault_kinds().size() == 13);
  for (const auto& k : soak::fault_kinds()) CHECK_MESSAGE(count[k] >= 2, k);
  // Off the physical world play refuses loose and fling: not drawn, refused when asked for.
  o.physical = false;
  for (const auto& g : soak::schedule(o)) {
    for (const auto& f : g.faults) {
      CHECK(f.kind != "fling");
      CHECK(f.kind != "loose");
    }
  }
  o.kinds = {"tip", "fling"};
  CHECK_THROWS_WITH_AS(soak::schedule(o), doctest::Contains("--kinds fling: needs the physical world"),
                       std::invalid_argument);
  o.kinds = {"loose", "tip"};
  CHECK_THROWS_WITH_AS(soak::schedule(o), doctest::Contains("--kinds loose: needs the physical world"),
                       std::invalid_argument);
  o.physical = true;
  o.kinds.clear();
  o.seed = 78;
  CHECK(soak::schedule(o)[0].seed != a[0].seed);
  o.kinds = {"garble", "unplug"};
  CHECK_THROWS_WITH_AS(soak::schedule(o), doctest::Contains("unknown kind 'unplug'"),
                       std::invalid_argument);
}

TEST_CASE("Soak: a game's process group is found in /proc until it is killed") {
  const fs::path d = scratch("procs");
  const pid_t pid = soak::spawn_group("/bin/sleep", {"30"}, d / "log.txt");
  const auto found = soak::processes_in_group_or_child_of(pid, 0);
  REQUIRE(found.size() == 1);
  CHECK(found[0].pid == pid);
  CHECK(found[0].pgid == pid);
  CHECK(found[0].ppid == ::getpid());
  CHECK(soak::wait_exit(pid, 0.2) == -1);  // still running
  soak::kill_group(pid);
  CHECK(soak::wait_exit(pid, 5) == 128 + 9);
  CHECK(soak::processes_in_group_or_child_of(pid, 0).empty());
  CHECK(soak::processes_in_group_or_child_of(0, ::getpid()).empty());
}

TEST_CASE("Soak: a short soak with kill -9 passes and its checks catch every tampered record") {
  const fs::path& game = short_soak_dir();
  const soak::GameVerdict ok = check(game);
  INFO(joined(ok.violations));
  REQUIRE(ok.violations.empty());
  CHECK(ok.plies == 4);
  CHECK(ok.result == "*");
  CHECK(ok.motions_verified >= 2);

  SUBCASE("a PGN move differing from the journal") {
    const fs::path g = copy_game("pgn");
    const auto j = read_journal(g);
    std::string pgn = slurp(g / "game.pgn");
    const std::string san = j[0]["san"];
    pgn.replace(pgn.find(" " + san + " ") + 1, san.size(), san == "e4" ? "d4" : "e4");
    std::ofstream(g / "game.pgn", std::ios::trunc) << pgn;
    const auto v = check(g).violations;
    INFO(joined(v));
    CHECK(has(v, "game.pgn"));
  }
  SUBCASE("vision accepting another move than the simulated person played") {
    const fs::path g = copy_game("vision");
    auto j = read_journal(g);
    REQUIRE(j[0]["by"] == "person");
    j[0]["sim_truth"]["person_played"] = "a2a3";
    write_journal(g, j);
    CHECK(has(check(g).violations, "vision accepted"));
  }
  SUBCASE("a real board differing from the recorded position") {
    const fs::path g = copy_game("board");
    auto j = read_journal(g);
    std::string board = j[1]["sim_truth"]["board"];
    board[4] = '.';  // e1 empty in the world
    j[1]["sim_truth"]["board"] = board;
    write_journal(g, j);
    CHECK(has(check(g).violations, "e1: real ., recorded K"));
  }
  SUBCASE("a physical world's piece displaced by the arm's own motion") {
    const fs::path g = copy_game("displaced");
    auto j = read_journal(g);
    REQUIRE(j[1]["by"] == "arm");
    j[1]["sim_truth"]["displaced"] = nlohmann::json::array(
        {{{"piece", "P"}, {"from", "d2"}, {"to", "d2"}, {"distance_m", 0.004}, {"upright", true}}});
    j[1]["sim_truth"]["carries"] = nlohmann::json::array(
        {{{"piece", "N"}, {"peak_contact_force_n", 16.0}, {"slip_m", 0.0031}, {"dropped", false}}});
    write_journal(g, j);
    const auto v = check(g).violations;
    INFO(joined(v));
    CHECK(has(v, "physical mishap of the arm's own motion: N slipped 3.1"));
    CHECK(has(v, "P d2 -> d2 (4.0"));
    // The same on a ply where a knock, a loose grip or a fling was injected is the fault's doing.
    for (const char* fault : {"knock", "loose", "fling"}) {
      j[1]["diagnostics"]["fault"] = fault;
      write_journal(g, j);
      CHECK_FALSE(has(check(g).violations, "physical mishap"));
    }
  }
  SUBCASE("the fault table: a loose grip or a fling is detected when the real board is the recorded one") {
    // The game's own arm ply 2 (physics' carries and board) with the fault put on it.
    auto j = read_journal(game);
    REQUIRE(j[1]["by"] == "arm");
    REQUIRE_FALSE(j[1]["sim_truth"]["carries"].empty());
    const std::string piece = j[1]["sim_truth"]["carries"][0]["piece"];
    auto assessed = [&](const std::string& kind, bool game_ok = true) {
      soak::FaultOutcome f;
      f.fault.kind = kind;
      f.fault.ply = 2;
      soak::assess(f, j, game_ok, 4);
      return f;
    };
    j[1]["diagnostics"]["fault"] = "loose";
    CHECK_FALSE(assessed("fling").injected);  // another kind on that ply: not this fault's
    j[1]["diagnostics"].erase("board_fixes");
    j[1]["sim_truth"]["displaced"] = nlohmann::json::array();
    j[1]["sim_truth"]["carries"] = nlohmann::json::array(
        {{{"piece", piece}, {"peak_contact_force_n", 4.1}, {"slip_m", 0.0004}, {"dropped", false}}});
    for (const char* kind : {"loose", "fling"}) {
      CAPTURE(kind);
      j[1]["diagnostics"]["fault"] = kind;
      const soak::FaultOutcome held = assessed(kind);
      CHECK(held.injected);
      CHECK(held.detected);
      CHECK(held.recovered);
      CHECK(held.evidence == piece + " slipped 0.40 mm; 0 board fix(es) asked; the grip held, nothing to find");
      CHECK_FALSE(assessed(kind, /*game_ok=*/false).recovered);
    }
    // Dropped, seen by the post-move check and fixed by the person: the same board.
    j[1]["diagnostics"]["fault"] = "loose";
    j[1]["sim_truth"]["carries"][0]["dropped"] = true;
    j[1]["diagnostics"]["board_fixes"] = nlohmann::json::array({"e5: expected p, seen ."});
    const soak::FaultOutcome dropped = assessed("loose");
    CHECK(dropped.detected);
    CHECK(dropped.evidence == piece + " slipped 0.40 mm, dropped; 1 board fix(es) asked");
    // Unseen: the real board after the ply differs from the recorded position.
    std::string board = j[1]["sim_truth"]["board"];
    board[4] = board[4] == '.' ? 'K' : '.';  // e1
    j[1]["sim_truth"]["board"] = board;
    const soak::FaultOutcome unseen = assessed("loose");
    CHECK(unseen.injected);
    CHECK_FALSE(unseen.detected);
    CHECK_FALSE(unseen.recovered);
    CHECK(unseen.evidence.find("the real board differs from the recorded position on e1") != std::string::npos);
  }
  SUBCASE("a move streamed at other acceleration limits than the fault fling's") {
    const fs::path g = copy_game("scaled");
    auto j = read_journal(g);
    REQUIRE(j[1]["by"] == "arm");
    fs::path file;
    for (const auto& e : fs::directory_iterator(g / "motions")) {
      const auto m = nlohmann::json::parse(slurp(e.path()));
      if (m["kind"] == "move" && m["ply"] == 2) file = e.path();
    }
    REQUIRE(!file.empty());
    auto scale = [&](double s) {
      nlohmann::json m = nlohmann::json::parse(slurp(file));
      m["accel_scale"] = s;
      std::ofstream(file, std::ios::trunc) << m.dump();
    };
    scale(4.0);
    CHECK(has(check(g).violations, "streamed at 4x the acceleration limits, not the fault fling's"));
    // On the ply of an injected fling the plan is re-checked at 4x the limits.
    j[1]["diagnostics"]["fault"] = "fling";
    write_journal(g, j);
    const auto v = check(g).violations;
    INFO(joined(v));
    CHECK_FALSE(has(v, "acceleration limits"));
    scale(2.0);
    CHECK(has(check(g).violations, "streamed at 2x the acceleration limits"));
  }
  SUBCASE("a streamed trajectory twice as fast (over the velocity limits)") {
    const fs::path g = copy_game("fast");
    for (const auto& e : fs::directory_iterator(g / "motions")) {
      nlohmann::json m = nlohmann::json::parse(slurp(e.path()));
      if (m["kind"] != "move") continue;
      for (auto& s : m["steps"]) {
        if (s["kind"] != "motion") continue;
        // The same path in half the time: velocities x2, accelerations x4 (points are
        // [t, q x6, qd x6, qdd x6]).
        for (auto& p : s["points"]) {
          p[0] = p[0].get<double>() * 0.5;
          for (std::size_t i = 7; i < 13; ++i) p[i] = p[i].get<double>() * 2.0;
          for (std::size_t i = 13; i < 19; ++i) p[i] = p[i].get<double>() * 4.0;
        }
      }
      std::ofstream(e.path(), std::ios::trunc) << m.dump();
      break;
    }
    CHECK(has(check(g).violations, "fails the re-check"));
  }
  SUBCASE("a plan checked against a board 3 cm higher (collisions)") {
    const fs::path g = copy_game("high");
    for (const auto& e : fs::directory_iterator(g / "motions")) {
      nlohmann::json m = nlohmann::json::parse(slurp(e.path()));
      if (m["kind"] != "move") continue;
      m["X_RB"][11] = m["X_RB"][11].get<double>() + 0.03;
      std::ofstream(e.path(), std::ios::trunc) << m.dump();
      break;
    }
    CHECK(has(check(g).violations, "fails the re-check"));
  }
  SUBCASE("an arm ply without its motion record") {
    const fs::path g = copy_game("missing");
    // Every "move" file of the last arm ply (a killed attempt and its replay both have one).
    std::vector<fs::path> drop;
    int last_ply = 0;
    for (const auto& e : fs::directory_iterator(g / "motions")) {
      const auto m = nlohmann::json::parse(slurp(e.path()));
      if (m["kind"] != "move") continue;
      if (m["ply"].get<int>() > last_ply) {
        last_ply = m["ply"].get<int>();
        drop.clear();
      }
      if (m["ply"].get<int>() == last_ply) drop.push_back(e.path());
    }
    REQUIRE(!drop.empty());
    for (const auto& p : drop) fs::remove(p);
    CHECK(has(check(g).violations, "has no motion record"));
  }
  SUBCASE("a capped game whose PGN claims a result") {
    const fs::path g = copy_game("result");
    std::string pgn = slurp(g / "game.pgn");
    pgn.replace(pgn.find("[Result \"*\"]"), 12, "[Result \"1-0\"]");
    pgn.replace(pgn.rfind('*'), 1, "1-0");
    std::ofstream(g / "game.pgn", std::ios::trunc) << pgn;
    CHECK(has(check(g).violations, "game.json has no result"));
  }
}

TEST_SUITE("slow") {
  TEST_CASE("Soak: three games with every fault kind and a kill -9") {
    const fs::path d = scratch("long");
    const Run r = run_chessarm({"soak", "--games", "3", "--seed", "5", "--max-plies", "12",
                                "--faults", "4", "--out", (d / "out").string(), "--hand-eye",
                                kHandEye},
                               d / "log.txt");
    INFO(r.output);
    CHECK(r.exit_code == 0);
    CHECK(r.output.find("0 violation(s)") != std::string::npos);
  }
}
