// chessarm soak: a fault soak of whole simulated games (docs/soak.md).
#include <filesystem>
#include <iostream>
#include <sstream>

#include "cli/args.hpp"
#include "commands/commands.hpp"
#include "config/app_config.hpp"
#include "soak/soak.hpp"

namespace chessarm::app {

int run_soak(const Args& args) {
  cli::ArgParser p("chessarm soak",
                   "Play N simulated games (each a child `chessarm play`: real engine, firmware "
                   "emulator on a pty, rendered camera) with faults injected at plies drawn from "
                   "the seed, including kill -9 of the whole program and --resume; then check "
                   "each record independently (PGN = journal, legal and complete; vision never "
                   "accepted a wrong move; every streamed trajectory passes an independent "
                   "re-check: limits and continuity always, collisions for every move plan and "
                   "every continuation before its first grasp; nothing left running) and print a table.\nExit codes: 0 no "
                   "violation, 1 a violation, 2 bad input.");
  p.option("games", "N", "number of games", "1")
      .option("seed", "S", "seed of the fault schedule and the games", "1")
      .option("speed", "X", "simulation speed of each game (play --speed)", "3")
      .option("max-plies", "P", "plies per game (a capped game ends unfinished, '*')", "16")
      .option("faults", "N", "faults drawn per game (the kill is one of the kinds)", "3")
      .list("kinds", "K,K", "fault kinds to draw from (default: all: engine-crash, "
                                "engine-hang, garble, drop, disconnect, estop, cover-tag, knock, tip, "
                                "hand, loose, fling, kill; loose and fling on the physical world only)")
      .option("out", "DIR", "one folder per game, logs and soak_report.md", "soak")
      .option("jobs", "J", "games in parallel", "1")
      .option("hand-eye", "FILE", "use this X_RC instead of calibrating once")
      .option("config", "FILE", "every game's play --config (e.g. sim.physics.enabled: true)")
      .option("timeout", "S", "per game wall-time limit [s] (default 120 + 40 per ply)")
      .option("exe", "PATH", "the chessarm binary for the games (default: this one)");
  p.parse(args);
  soak::SoakOptions o;
  auto positive = [&](const char* name, long long lo) {
    const long long v = *p.get_int(name);
    if (v < lo) {
      throw cli::UsageError(std::string("chessarm soak: --") + name + " = " + std::to_string(v) +
                            ": must be >= " + std::to_string(lo));
    }
    return v;
  };
  o.games = static_cast<int>(positive("games", 1));
  o.seed = static_cast<std::uint64_t>(positive("seed", 0));
  o.speed = *p.get_double("speed");
  if (!(o.speed > 0)) throw cli::UsageError("chessarm soak: --speed must be > 0");
  o.max_plies = static_cast<int>(positive("max-plies", 2));
  o.faults_per_game = static_cast<int>(positive("faults", 0));
  o.jobs = static_cast<int>(positive("jobs", 1));
  o.out = p.get_or("out", "soak");
  o.hand_eye = p.get_or("hand-eye", "");
  if (p.has("config")) o.config = std::filesystem::absolute(*p.get("config")).string();
  o.physical = (o.config.empty() ? AppConfig::defaults() : AppConfig::load(o.config)).sim.physics_enabled;
  o.exe = p.get_or("exe", "");
  if (auto t = p.get_double("timeout")) o.game_timeout_s = *t;
  for (const std::string& text : p.get_all("kinds")) {
    std::stringstream in(text);
    for (std::string k; std::getline(in, k, ',');) {
      if (!k.empty()) o.kinds.push_back(k);
    }
  }
  try {
    (void)soak::schedule(o);
  } catch (const std::invalid_argument& e) {
    throw cli::UsageError(std::string("chessarm soak: ") + e.what());
  }
  return soak::run_soak(o, std::cout);
}

}  // namespace chessarm::app
