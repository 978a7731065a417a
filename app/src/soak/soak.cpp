// chessarm soak: games as child processes, faults from a seed, independent checks, a table.
#include "soak/soak.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <deque>
#include <optional>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <ostream>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "config/app_config.hpp"
#include "soak/assess.hpp"
#include "soak/checks.hpp"
#include "soak/process.hpp"

namespace chessarm::app::soak {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

bool person_side(const std::string& kind) { return kind == "cover-tag" || kind == "hand"; }

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Complete journal lines on disk now.
int journal_lines(const fs::path& game_dir) {
  const std::string t = slurp(game_dir / "journal.jsonl");
  return static_cast<int>(std::count(t.begin(), t.end(), '\n'));
}

std::vector<nlohmann::json> journal(const fs::path& game_dir) {
  std::vector<nlohmann::json> out;
  std::ifstream in(game_dir / "journal.jsonl");
  std::string line;
  while (std::getline(in, line)) {
    auto j = nlohmann::json::parse(line, nullptr, false);
    if (!j.is_discarded()) out.push_back(std::move(j));
  }
  return out;
}

/// The last "error:" line of a log, or its last line.
std::string last_error(const fs::path& log) {
  std::istringstream in(slurp(log));
  std::string line, last, err;
  while (std::getline(in, line)) {
    if (line.rfind("error:", 0) == 0) err = line;
    if (!line.empty()) last = line;
  }
  return err.empty() ? last : err;
}

/// The arm's tracking in a game log: the largest "max tracking error X deg" of the play
/// processes' "arm: tracking:" lines (ArmLink, one per process that streamed; a process
/// killed by -9 writes none) [deg, -1 when there is none], and the streams stopped by the
/// tracking check ("deg off the plan").
struct Tracking {
  double max_deg = -1.0;
  int stops = 0;
};
Tracking tracking(const fs::path& log) {
  std::istringstream in(slurp(log));
  std::string line;
  Tracking t;
  const std::string key = "max tracking error ";
  while (std::getline(in, line)) {
    if (line.find("deg off the plan") != std::string::npos) ++t.stops;
    if (line.rfind("arm: tracking:", 0) != 0) continue;
    const auto at = line.find(key);
    if (at == std::string::npos) continue;
    t.max_deg = std::max(t.max_deg, std::atof(line.c_str() + at + key.size()));
  }
  return t;
}

struct GameRun {
  GamePlan plan;
  int exit_code = -1;
  double wall_s = 0;
  GameVerdict verdict;
  std::vector<FaultOutcome> faults;
  std::vector<std::string> violations;  ///< verdict's plus process/exit ones
  Tracking tracking;                    ///< from the game's log
};

std::string self_exe() {
  std::error_code ec;
  return fs::read_symlink("/proc/self/exe", ec).string();
}

class Runner {
 public:
  Runner(const SoakOptions& o, std::ostream& out) : o_(o), out_(out) {
    exe_ = o.exe.empty() ? self_exe() : o.exe;
    planner_ = (o.config.empty() ? AppConfig::defaults() : AppConfig::load(o.config)).planner;
    board_tags_ = static_cast<int>(AppConfig::defaults().planner.board.tags.size());
    pty_baseline_ = own_pty_fds();
  }

  int run() {
    const auto t0 = Clock::now();
    fs::create_directories(o_.out);
    if (!prepare_hand_eye()) return 1;
    const std::vector<GamePlan> plans = schedule(o_);
    out_ << "soak: " << plans.size() << " games, seed " << o_.seed << ", speed " << o_.speed
         << ", max " << o_.max_plies << " plies, " << o_.jobs << " in parallel, in "
         << o_.out.string() << "\n";
    for (const GamePlan& g : plans) {
      out_ << "  game " << g.index << ": seed " << g.seed << ", nodes " << g.nodes << ", faults";
      for (const auto& f : g.faults) {
        out_ << " " << f.kind << "@" << f.ply << (f.kind == "kill" ? "+" + std::to_string(f.delay_ms) + "ms" : "");
      }
      out_ << "\n";
    }
    out_ << std::flush;
    std::vector<GameRun> runs(plans.size());
    std::atomic<std::size_t> next{0};
    auto worker = [&] {
      for (std::size_t i = next++; i < plans.size(); i = next++) {
        runs[i] = run_game(plans[i]);
        std::lock_guard<std::mutex> lock(mu_);
        const GameRun& r = runs[i];
        out_ << "game " << r.plan.index << ": " << (r.verdict.result.empty() ? "-" : r.verdict.result)
             << ", " << r.verdict.plies << " plies, " << std::fixed << std::setprecision(1)
             << r.wall_s << " s, " << (r.violations.empty() ? "ok" : "VIOLATIONS") << "\n";
        for (const auto& f : r.faults) {
          out_ << "  " << f.fault.kind << "@" << f.fault.ply << ": " << f.evidence << "\n";
        }
        for (const auto& v : r.violations) out_ << "  violation: " << v << "\n";
        out_ << std::defaultfloat << std::flush;
      }
    };
    std::vector<std::thread> pool;
    for (int k = 0; k < std::max(1, o_.jobs); ++k) pool.emplace_back(worker);
    for (auto& t : pool) t.join();

    // Nothing of ours may outlive the games.
    std::vector<std::string> global;
    for (const ProcInfo& p : processes_in_group_or_child_of(0, ::getpid())) {
      global.push_back("child process left behind: " + describe(p));
    }
    for (const std::string& fd : own_pty_fds()) {
      if (std::find(pty_baseline_.begin(), pty_baseline_.end(), fd) == pty_baseline_.end()) {
        global.push_back("pty handle left open in the soak process: " + fd);
      }
    }
    print_tables(runs, global, since(t0));
    bool ok = global.empty();
    for (const auto& r : runs) ok = ok && r.violations.empty();
    return ok ? 0 : 1;
  }

 private:
  bool prepare_hand_eye() {
    const fs::path he = o_.out / "hand_eye.yaml";
    if (!o_.hand_eye.empty()) {
      std::error_code ec;
      fs::copy_file(o_.hand_eye, he, fs::copy_options::overwrite_existing, ec);
      if (ec) {
        out_ << "soak: cannot copy " << o_.hand_eye << ": " << ec.message() << "\n";
        return false;
      }
      return true;
    }
    if (fs::exists(he)) return true;
    out_ << "soak: hand-eye calibration of the simulated camera (once, " << he.string() << ")\n"
         << std::flush;
    const fs::path log = o_.out / "hand_eye.log";
    const pid_t pid = spawn_group(exe_, {"calibrate", "hand-eye", "--out", he.string(), "--speed",
                                         std::to_string(o_.speed)},
                                  log);
    const int rc = wait_exit(pid, 600);
    if (rc != 0) {
      if (rc == -1) kill_group(pid), (void)wait_exit(pid, 10);
      out_ << "soak: hand-eye calibration failed (exit " << rc << "): " << last_error(log) << "\n";
      return false;
    }
    return true;
  }

  std::vector<std::string> play_args(const GamePlan& g, const fs::path& dir) const {
    char speed[32];
    std::snprintf(speed, sizeof speed, "%g", o_.speed);
    std::vector<std::string> a = {"play",    "--game-dir", dir.string(), "--seed",
                                  std::to_string(g.seed), "--nodes", std::to_string(g.nodes),
                                  "--speed", speed,  "--max-plies", std::to_string(o_.max_plies),
                                  "--quiet"};
    if (!o_.config.empty()) a.insert(a.end(), {"--config", o_.config});
    for (const auto& f : g.faults) {
      if (f.kind == "kill") continue;
      a.emplace_back("--inject");
      a.push_back(f.kind + "@" + std::to_string(f.ply));
    }
    return a;
  }

  GameRun run_game(const GamePlan& g) {
    GameRun run;
    run.plan = g;
    char name[32];
    std::snprintf(name, sizeof name, "game-%02d", g.index);
    const fs::path dir = o_.out / name;
    const fs::path log = o_.out / (std::string(name) + ".log");
    std::error_code ec;
    fs::remove_all(dir, ec);
    fs::remove(log, ec);
    const double timeout = o_.game_timeout_s > 0 ? o_.game_timeout_s : 120.0 + 40.0 * o_.max_plies;
    const auto t0 = Clock::now();
    const std::vector<std::string> args = play_args(g, dir);
    std::vector<pid_t> groups;

    const ScheduledFault* kill = nullptr;
    for (const auto& f : g.faults) {
      if (f.kind == "kill") kill = &f;
    }
    FaultOutcome kill_outcome;
    if (kill) kill_outcome.fault = *kill;

    pid_t pid = spawn_group(exe_, args, log);
    groups.push_back(pid);
    int rc = -1;
    if (kill) {
      // Wait for the ply count, then the delay, then kill -9 the whole program.
      std::optional<Clock::time_point> armed;
      for (;;) {
        rc = wait_exit(pid, 0.05);
        if (rc != -1) break;
        if (since(t0) > timeout) break;
        if (!armed && journal_lines(dir) >= kill->ply) armed = Clock::now();
        if (armed && since(*armed) * 1000 >= kill->delay_ms) {
          kill_group(pid);
          rc = wait_exit(pid, 10);
          kill_outcome.injected = true;
          break;
        }
      }
      if (kill_outcome.injected) {
        const int plies_at_kill = journal_lines(dir);
        const auto t_kill = Clock::now();
        std::ofstream(log, std::ios::app) << "\n=== soak: kill -9 of the process group after "
                                          << plies_at_kill << " plies; --resume ===\n";
        std::vector<std::string> resume = args;
        resume.emplace_back("--resume");
        pid = spawn_group(exe_, resume, log);
        groups.push_back(pid);
        for (;;) {
          rc = wait_exit(pid, 0.05);
          if (!kill_outcome.detected && journal_lines(dir) > plies_at_kill) {
            kill_outcome.detected = true;
            kill_outcome.recovery_s = since(t_kill);
          }
          if (rc != -1 || since(t0) > timeout) break;
        }
        if (!kill_outcome.detected && (rc == 0 || rc == 5)) {
          kill_outcome.detected = true;  // the game had nothing left to play after the resume
          kill_outcome.recovery_s = since(t_kill);
        }
        kill_outcome.evidence = "killed after " + std::to_string(plies_at_kill) + " plies";
      } else {
        kill_outcome.evidence = "the game ended before the kill";
      }
    } else {
      rc = wait_exit(pid, timeout);
    }
    if (rc == -1) {
      kill_group(pid);
      (void)wait_exit(pid, 10);
      run.violations.push_back("timed out after " + std::to_string(static_cast<int>(timeout)) +
                               " s (killed)");
    } else if (rc == -2) {
      kill_group(pid);
      run.violations.emplace_back("lost track of the game process (waitpid failed; group killed)");
    }
    run.exit_code = rc;
    run.wall_s = since(t0);
    run.tracking = tracking(log);
    if (rc >= 0 && rc != 0 && rc != 5) {
      run.violations.push_back("chessarm play exited " + std::to_string(rc) + ": " + last_error(log));
    }

    // Leftovers: every process of the game's process groups must be gone (2 s grace).
    for (pid_t pg : groups) {
      std::vector<ProcInfo> left;
      for (int i = 0; i < 40; ++i) {
        left = processes_in_group_or_child_of(pg, 0);
        if (left.empty()) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
      for (const ProcInfo& p : left) {
        run.violations.push_back("process left behind: " + describe(p));
        ::kill(p.pid, SIGKILL);
      }
    }

    run.verdict = check_game(dir, planner_, o_.max_plies);
    for (const auto& v : run.verdict.violations) run.violations.push_back(v);
    const bool ok = run.violations.empty();
    const auto j = journal(dir);
    for (const auto& f : g.faults) {
      if (f.kind == "kill") {
        kill_outcome.recovered = kill_outcome.detected && ok;
        run.faults.push_back(kill_outcome);
        continue;
      }
      FaultOutcome fo;
      fo.fault = f;
      // A fault injected but not recovered in a game that passed is no record violation; the
      // fault table marks it "(!)".
      assess(fo, j, ok, board_tags_);
      run.faults.push_back(fo);
    }
    if (kill_outcome.injected && !kill_outcome.detected) {
      run.violations.emplace_back("after the kill -9, --resume recorded no further ply");
    }
    return run;
  }

  void print_tables(const std::vector<GameRun>& runs, const std::vector<std::string>& global,
                    double total_s) {
    struct Row {
      int scheduled = 0, injected = 0, detected = 0, recovered = 0;
      double worst_s = 0;
    };
    std::map<std::string, Row> rows;
    for (const auto& k : fault_kinds()) rows[k];
    for (const auto& r : runs) {
      for (const auto& f : r.faults) {
        Row& row = rows[f.fault.kind];
        ++row.scheduled;
        row.injected += f.injected;
        row.detected += f.detected;
        row.recovered += f.recovered;
        if (f.detected) row.worst_s = std::max(row.worst_s, f.recovery_s);
      }
    }
    static const std::map<std::string, std::string> measured = {
        {"engine-crash", "think time of the ply"},  {"engine-hang", "think time of the ply"},
        {"garble", "stop -> continuing the move"}, {"drop", "stop -> continuing the move"},
        {"disconnect", "stop -> continuing the move"}, {"estop", "stop -> continuing the move"},
        {"cover-tag", "reading the person's move"}, {"hand", "reading the person's move"},
        {"knock", "checking + fixing the board"},  {"tip", "checking + fixing the board"},
        {"loose", "checking (+ fixing) the board"}, {"fling", "checking (+ fixing) the board"},
        {"kill", "kill -> next ply recorded"}};
    std::ostringstream t;
    t << "\n| fault | scheduled | injected | detected | recovered | worst recovery [s] | measured |\n"
      << "|---|---:|---:|---:|---:|---:|---|\n";
    for (const auto& k : fault_kinds()) {
      const Row& r = rows[k];
      char worst[32];
      std::snprintf(worst, sizeof worst, "%.2f", r.worst_s);
      t << "| " << k << " | " << r.scheduled << " | " << r.injected << " | " << r.detected << " | "
        << r.recovered << " | " << (r.detected ? worst : "-") << " | " << measured.at(k) << " |\n";
    }
    t << "\n| game | seed | nodes | faults | result | plies | wall [s] | motions verified / limits only | max tracking [deg] | violations |\n"
      << "|---:|---:|---:|---|---|---:|---:|---|---:|---:|\n";
    int violations = static_cast<int>(global.size());
    double wall = 0;
    Tracking all;
    for (const auto& r : runs) {
      std::string faults;
      for (const auto& f : r.faults) {
        faults += (faults.empty() ? "" : " ") + f.fault.kind + "@" + std::to_string(f.fault.ply) +
                  (f.recovered ? "" : f.injected ? "(!)" : "(-)");
      }
      char w[32];
      std::snprintf(w, sizeof w, "%.1f", r.wall_s);
      std::string result = r.verdict.result.empty() ? "-" : r.verdict.result;
      if (!r.verdict.reason.empty()) result += " " + r.verdict.reason;
      t << "| " << r.plan.index << " | " << r.plan.seed << " | " << r.plan.nodes << " | " << faults
        << " | " << result << " | " << r.verdict.plies << " | " << w << " | "
        << r.verdict.motions_verified << " / " << r.verdict.motions_limits_only << " | ";
      char tr[48];
      std::snprintf(tr, sizeof tr, "%.2f", r.tracking.max_deg);
      t << (r.tracking.max_deg >= 0 ? tr : "-")
        << (r.tracking.stops > 0 ? " (" + std::to_string(r.tracking.stops) + " stops)" : "")
        << " | " << r.violations.size() << " |\n";
      all.max_deg = std::max(all.max_deg, r.tracking.max_deg);
      all.stops += r.tracking.stops;
      violations += static_cast<int>(r.violations.size());
      wall += r.wall_s;
    }
    char tot[64];
    std::snprintf(tot, sizeof tot, "%.1f s (games %.1f s)", total_s, wall);
    char tr_all[64];
    std::snprintf(tr_all, sizeof tr_all, "%.2f deg", all.max_deg);
    t << "\n(!) injected but not detected/recovered, (-) not struck (ply not reached or the\n"
         "motion too short). Max tracking error of the completed streams: "
      << (all.max_deg >= 0 ? tr_all : "-") << ", tracking stops: " << all.stops << ". Total "
      << tot << ", " << violations << " violation(s).\n";
    for (const auto& g : global) t << "violation: " << g << "\n";
    out_ << t.str() << std::flush;
    std::ofstream(o_.out / "soak_report.md") << t.str();
  }

  const SoakOptions& o_;
  std::ostream& out_;
  std::string exe_;
  planner::PlannerConfig planner_;
  int board_tags_ = 0;
  std::vector<std::string> pty_baseline_;
  std::mutex mu_;
};

}  // namespace

const std::vector<std::string>& fault_kinds() {
  static const std::vector<std::string> k = {
      "engine-crash", "engine-hang", "garble", "drop", "disconnect", "estop", "cover-tag",
      "knock",        "tip",         "hand",   "loose", "fling",     "kill"};
  return k;
}

std::vector<GamePlan> schedule(const SoakOptions& o) {
  std::vector<std::string> kinds = o.kinds.empty() ? fault_kinds() : o.kinds;
  for (const auto& k : kinds) {
    if (std::find(fault_kinds().begin(), fault_kinds().end(), k) == fault_kinds().end()) {
      std::string all;
      for (const auto& a : fault_kinds()) all.append(all.empty() ? "" : ", ").append(a);
      std::string message = "--kinds: unknown kind '";
      message.append(k).append("' (kinds: ").append(all).append(")");
      throw std::invalid_argument(message);
    }
  }
  if (!o.physical) {
    // play refuses loose and fling off the physical world (exit 2): not drawn by default,
    // refused if asked.
    for (const char* k : {"loose", "fling"}) {
      if (!o.kinds.empty() && std::find(kinds.begin(), kinds.end(), k) != kinds.end()) {
        throw std::invalid_argument(std::string("--kinds ") + k +
                                    ": needs the physical world (sim.physics.enabled: true in "
                                    "--config)");
      }
      kinds.erase(std::remove(kinds.begin(), kinds.end(), k), kinds.end());
    }
  }
  if (o.max_plies < 2) throw std::invalid_argument("--max-plies = " + std::to_string(o.max_plies) + ": must be >= 2");
  std::mt19937_64 rng(o.seed);
  std::deque<std::string> pool;
  auto next_kind = [&] {
    if (pool.empty()) {
      std::vector<std::string> c = kinds;
      std::shuffle(c.begin(), c.end(), rng);
      pool.insert(pool.end(), c.begin(), c.end());
    }
    std::string k = pool.front();
    pool.pop_front();
    return k;
  };
  auto uniform = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  std::vector<GamePlan> plans;
  for (int i = 1; i <= o.games; ++i) {
    GamePlan g;
    g.index = i;
    g.seed = static_cast<unsigned>(rng() % 1000000 + 1);
    g.nodes = 5000 + uniform(0, 30) * 1000;
    std::set<int> used;
    std::vector<std::string> deferred;
    bool has_kill = false;
    for (int n = 0; n < o.faults_per_game && n < 16; ++n) {
      std::string k = next_kind();
      if (k == "kill" && has_kill) {
        deferred.push_back(k);
        --n;
        if (deferred.size() > kinds.size()) break;
        continue;
      }
      ScheduledFault f;
      f.kind = k;
      if (k == "kill") {
        f.ply = uniform(1, std::max(1, o.max_plies - 2));
        f.delay_ms = uniform(0, 4000);
        has_kill = true;
        g.faults.push_back(f);
        continue;
      }
      // Person plies are odd (the person plays White), arm plies even. A serial fault strikes
      // ~60 command lines into the move, so it is kept off the last arm ply when possible.
      std::vector<int> candidates;
      const int last = serial_kind(k) && o.max_plies >= 6 ? o.max_plies - 2 : o.max_plies;
      for (int p = 1; p <= last; ++p) {
        if ((p % 2 == 1) == person_side(k) && !used.count(p)) candidates.push_back(p);
      }
      if (candidates.empty()) continue;
      f.ply = candidates[static_cast<std::size_t>(uniform(0, static_cast<int>(candidates.size()) - 1))];
      used.insert(f.ply);
      g.faults.push_back(f);
    }
    pool.insert(pool.begin(), deferred.begin(), deferred.end());  // back to the front, in order
    std::sort(g.faults.begin(), g.faults.end(),
              [](const ScheduledFault& a, const ScheduledFault& b) { return a.ply < b.ply; });
    plans.push_back(g);
  }
  return plans;
}

int run_soak(const SoakOptions& options, std::ostream& out) {
  Runner r(options, out);
  return r.run();
}

}  // namespace chessarm::app::soak
