// The play loop (DESIGN.md "The play loop"): start-up, then person / arm turns until the game
// ends; the steps are in play/steps.hpp, what they report goes to the subscribers.
#include "play/game.hpp"

#include <ostream>

#include "play/context.hpp"
#include "play/steps.hpp"
#include "play/subscribers.hpp"

namespace chessarm::app {
namespace {

const char* kFaultKinds[] = {"engine-crash", "engine-hang", "garble", "drop",
                             "disconnect",   "estop",       "cover-tag", "knock",
                             "hand",         "tip",         "loose",
                             "setup-swap",   "fling"};

/// Turns until a result or the ply limit.
int loop(PlayContext& c) {
  for (;;) {
    const board::Outcome oc = c.game.outcome();
    if (oc.result != board::GameResult::kOngoing) {
      return finish(c, std::string(board::to_string(oc.result)),
                    std::string(board::to_string(oc.termination)) +
                        (oc.claimable ? " (claimed)" : ""));
    }
    if (static_cast<int>(c.game.moves().size()) >= c.cfg.game.max_plies) {
      GameOver g;
      g.finished = false;
      g.result = "*";
      g.reason = "game.max_plies reached";
      g.plies = static_cast<int>(c.game.moves().size());
      g.max_plies = c.cfg.game.max_plies;
      g.game_dir = c.record->dir().string();
      c.bus.emit(g);
      return kPlayPlyLimit;
    }
    const int ply = c.ply();
    c.diagnostics = nlohmann::json::object();
    c.timings = nlohmann::json::object();
    c.sim_truth = nlohmann::json::object();
    const std::optional<std::string> ended =
        c.game.position().side_to_move() == c.person ? person_turn(c, ply) : arm_turn(c, ply);
    if (ended) return finish(c, c.resign_result, *ended);
  }
}

}  // namespace

bool PlayContext::fault_at(const std::string& kind, int ply) const {
  for (const InjectedFault& f : opt.faults) {
    if (f.kind == kind && f.ply == ply) return true;
  }
  return false;
}

InjectedFault parse_injected_fault(const std::string& text) {
  const auto at = text.find('@');
  std::string known;
  for (const char* k : kFaultKinds) known += std::string(known.empty() ? "" : ", ") + k;
  if (at == std::string::npos) {
    throw std::invalid_argument("--inject '" + text + "': expected KIND@PLY (kinds: " + known + ")");
  }
  InjectedFault f;
  f.kind = text.substr(0, at);
  bool ok = false;
  for (const char* k : kFaultKinds) ok = ok || f.kind == k;
  if (!ok) throw std::invalid_argument("--inject '" + text + "': unknown kind (kinds: " + known + ")");
  try {
    std::size_t used = 0;
    f.ply = std::stoi(text.substr(at + 1), &used);
    if (used != text.size() - at - 1 || f.ply < 1) throw std::invalid_argument("ply");
  } catch (const std::exception&) {
    throw std::invalid_argument("--inject '" + text + "': PLY must be a number >= 1");
  }
  return f;
}

int play(const PlayOptions& options, std::ostream& out, std::ostream& err, std::istream& in,
         const std::vector<EventBus::Handler>& subscribers) {
  // Faults of the physical world need it.
  for (const InjectedFault& f : options.faults) {
    if ((f.kind == "loose" || f.kind == "fling") && (!options.config.sim.physics_enabled || !options.config.arm.serial.empty())) {
      err << "error: --inject " << f.kind << "@" << f.ply
          << ": needs the simulated arm on the physical world (sim.physics.enabled: true)\n";
      return kPlayBadInput;
    }
  }
  PlayContext c(options, out, in);
  // The journal first: a ply is on disk before anything reports it.
  c.bus.subscribe([&c](const PlayEvent& e) {
    if (c.record) JournalWriter(*c.record, c.game, c.person, c.sim)(e);
  });
  c.bus.subscribe(TerminalPrinter(out, options.quiet, options.json));
  if (options.json) c.bus.subscribe(JsonLines(out));
  for (const auto& s : subscribers) c.bus.subscribe(s);
  try {
    start_up(c);
    return loop(c);
  } catch (const PlayAbort& a) {
    err << "error: " << a.message << "\n";
    if (!a.next_step.empty()) err << a.next_step << "\n";
    if (c.record) {
      err << "the game so far is saved in " << c.record->dir().string()
          << " (chessarm play --resume " << c.record->dir().string() << ")\n";
    }
    return a.code;
  }
}

}  // namespace chessarm::app
