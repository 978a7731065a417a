#pragma once
/// `chessarm play`: a person plays the arm (DESIGN.md "The play loop").
///
/// Simulated by default: the arm is the firmware emulator on a pty driven by the real driver,
/// the camera is the renderer drawing the simulated world, the person is simulated by an
/// Opponent whose moves only change that world (the program has to see them). Real parts by
/// configuration: arm.serial, camera.source, engine.path.

#include <functional>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "chessarm/arm/driver/arm_driver.hpp"
#include "config/app_config.hpp"
#include "play/events.hpp"

namespace chessarm::app {

/// A fault for tests and the soak: `kind@ply`, ply 1-based (the ply being played when it
/// strikes). Kinds: engine-crash, engine-hang, garble, drop, disconnect, estop, cover-tag,
/// knock, hand, tip, loose (the gripper's force limit halved for the arm's move; the physical
/// world only: sim.physics.enabled), setup-swap (@1: the simulated person sets the start up with
/// White's first knight and first bishop swapped; the start-up check refuses it).
struct InjectedFault {
  std::string kind;
  int ply = 1;
};
/// Parses "garble@7". @throws std::invalid_argument naming the text and the known kinds.
InjectedFault parse_injected_fault(const std::string& text);

struct PlayOptions {
  AppConfig config;
  bool resume = false;
  std::string start_fen;        ///< "" = the standard start position
  /// Chess960: the start position's Scharnagl number (0..959), or -1 with a start_fen read as
  /// Chess960 (X-FEN/Shredder-FEN castling); nullopt = standard chess.
  std::optional<int> chess960_start;
  std::string show_dir;         ///< "" = no per-ply images
  std::vector<InjectedFault> faults;
  bool quiet = false;           ///< no board diagram per ply
  bool json = false;            ///< one JSON line per ply on stdout instead of text
  /// Simulation fault of the built-in hand-eye calibration: the tag hidden in this percentage
  /// of the frames (HandEyeSimCamera::hide_tag).
  double sim_hide_tag_percent = 0;
  /// Every streamer cycle of the arm (the web view's joint state); on the loop's thread.
  std::function<void(const arm::driver::StreamCycle&)> on_stream_cycle;
};

/// Exit codes of play().
enum PlayExit : int {
  kPlayFinished = 0,   ///< the game reached a result
  kPlayFailed = 1,     ///< a part failed and could not be recovered (record saved, resumable)
  kPlayBadInput = 2,   ///< bad configuration or arguments
  kPlayPlyLimit = 5,   ///< game.max_plies reached without a result (record saved)
};

/// Plays (or resumes) one game; writes the record into config.game.game_dir after every ply.
/// The game's events go to the journal, the terminal printer (and the `--json` lines) on
/// `out`, then to `subscribers` (e.g. the web view), on this thread.
int play(const PlayOptions& options, std::ostream& out, std::ostream& err, std::istream& in,
         const std::vector<EventBus::Handler>& subscribers = {});

}  // namespace chessarm::app
