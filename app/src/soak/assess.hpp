#pragma once
/// The soak's fault table: what the play loop's journal says one scheduled fault did
/// (injected, detected, recovered, how long it took), docs/soak.md "Table".

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "soak/soak.hpp"

namespace chessarm::app::soak {

/// The serial-link faults the firmware emulator strikes ~60 command lines into a move.
bool serial_kind(const std::string& kind);

/// One fault as it went: the counters of the table.
struct FaultOutcome {
  ScheduledFault fault;
  bool injected = false;
  bool detected = false;
  bool recovered = false;
  double recovery_s = 0;
  std::string evidence;
};

/// Reads the fault's effect from the game's journal lines `j` (the play loop's diagnostics and
/// sim_truth); `game_ok`: the game passed every check; `board_tags`: the board's tag count.
/// "kill" is assessed by the runner.
void assess(FaultOutcome& f, const std::vector<nlohmann::json>& j, bool game_ok, int board_tags);

}  // namespace chessarm::app::soak
