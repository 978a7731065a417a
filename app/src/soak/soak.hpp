#pragma once
/// `chessarm soak`: N simulated games, each a child `chessarm play` process (the real program
/// with the real engine, the firmware emulator on a pty and the rendered camera), with faults
/// injected at plies drawn from a fixed seed and a `kill -9` of the whole program followed by
/// `--resume`. After each game the record is checked independently (soak/checks.hpp) and
/// /proc is searched for anything the game left behind.

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

namespace chessarm::app::soak {

struct SoakOptions {
  int games = 1;
  std::uint64_t seed = 1;
  double speed = 3.0;         ///< simulated seconds per wall second (play --speed)
  int max_plies = 16;         ///< per game; a capped game ends unfinished ("*")
  int faults_per_game = 3;    ///< besides the kill (which is one of the drawn kinds)
  int jobs = 1;               ///< games in parallel
  std::filesystem::path out;  ///< one folder per game, plus the shared hand_eye.yaml
  std::string exe;            ///< the chessarm binary (default: this process's)
  std::string hand_eye;       ///< copy this X_RC file instead of calibrating once
  /// Every game's `play --config` (e.g. sim.physics.enabled: true); "" = the defaults. Its
  /// planner section is the one the checks re-verify against.
  std::string config;
  std::vector<std::string> kinds;  ///< fault kinds to draw from (default: all, incl. "kill")
  /// The games run on the physical world (`config`'s sim.physics.enabled): else "loose" and
  /// "fling" are not drawn, and refused in `kinds`.
  bool physical = true;
  double game_timeout_s = 0;  ///< 0 = 120 s + 40 s per ply
};

/// A fault drawn for one game. For "kill": strike `delay_ms` after the journal holds `ply`
/// plies (so in ply + 1 or later), then `--resume`.
struct ScheduledFault {
  std::string kind;
  int ply = 1;
  int delay_ms = 0;
};

struct GamePlan {
  int index = 0;            ///< 1-based
  unsigned seed = 1;        ///< play --seed (sensor noise, placement noise)
  long long nodes = 20000;  ///< play --nodes (the arm's strength: varies the games)
  std::vector<ScheduledFault> faults;
};

/// All fault kinds the soak draws from: play's --inject kinds and "kill".
const std::vector<std::string>& fault_kinds();

/// The games and their faults, a pure function of the options (seed, games, max_plies,
/// faults_per_game, kinds, physical). Kinds are drawn round-robin from seeded shuffles so that every
/// kind comes up equally often; arm-side faults land on the arm's plies, person-side ones
/// (cover-tag, hand) on the person's. @throws std::invalid_argument for an unknown kind.
std::vector<GamePlan> schedule(const SoakOptions& options);

/// Runs the soak, prints progress and the tables to `out`; returns 0 when no violation was
/// found, 1 otherwise.
int run_soak(const SoakOptions& options, std::ostream& out);

}  // namespace chessarm::app::soak
