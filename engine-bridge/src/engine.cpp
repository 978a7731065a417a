#include "chessarm/engine/engine.hpp"

#include <algorithm>
#include <ctime>
#include <stdexcept>

#include "chessarm/board/notation.hpp"

namespace chessarm::engine {
namespace {

using std::chrono::milliseconds;
using E = EngineErrorCode;

std::string ms_text(milliseconds d) { return std::to_string(d.count()) + " ms"; }

bool is_managed(std::string_view name) { return iequals(name, "MultiPV") || iequals(name, "Ponder"); }

std::string position_command(const board::Position& root, std::span<const board::Move> moves) {
  std::string cmd = root == board::Position::start() ? std::string("position startpos")
                                                     : "position fen " + root.to_fen();
  if (!moves.empty()) {
    cmd += " moves";
    for (const auto& m : moves) {
      cmd += ' ';
      cmd += board::to_uci(m);
    }
  }
  return cmd;
}

std::string go_command(const Limits& l, bool ponder) {
  std::string cmd = "go";
  auto add = [&](const char* key, auto v) {
    if (v) {
      cmd += ' ';
      cmd += key;
      cmd += ' ';
      cmd += std::to_string(*v);
    }
  };
  if (ponder) cmd += " ponder";
  add("wtime", l.wtime_ms);
  add("btime", l.btime_ms);
  add("winc", l.winc_ms);
  add("binc", l.binc_ms);
  add("movestogo", l.movestogo);
  add("depth", l.depth);
  add("nodes", l.nodes);
  add("mate", l.mate);
  add("movetime", l.movetime_ms);
  if (l.infinite) cmd += " infinite";
  if (!l.searchmoves.empty()) {
    cmd += " searchmoves";
    for (const auto& m : l.searchmoves) cmd += " " + board::to_uci(m);
  }
  return cmd;
}

// Converts an engine pv (text) into its legal prefix with UCI and SAN strings.
PvLine make_line(const board::Position& pos, const Info& info) {
  PvLine line;
  line.multipv = info.multipv.value_or(1);
  line.score = info.score;
  line.wdl = info.wdl;
  line.depth = info.depth;
  line.seldepth = info.seldepth;
  board::Position p = pos;
  for (const auto& text : info.pv) {
    auto m = board::parse_uci(p, text);
    if (!m) {
      line.pv_truncated = true;
      break;
    }
    if (!line.pv.empty()) {
      line.pv_uci += ' ';
      line.pv_san += ' ';
    }
    line.pv_uci += board::to_uci(*m);
    line.pv_san += board::to_san(p, *m);
    line.pv.push_back(*m);
    p = p.play(*m);
  }
  return line;
}

void merge_stats(Info& into, const Info& from) {
  if (from.depth) into.depth = from.depth;
  if (from.seldepth) into.seldepth = from.seldepth;
  if (from.nodes) into.nodes = from.nodes;
  if (from.nps) into.nps = from.nps;
  if (from.time_ms) into.time_ms = from.time_ms;
}

}  // namespace

const char* to_string(EngineErrorCode code) {
  switch (code) {
    case E::kNotFound: return "not found";
    case E::kSpawnFailed: return "spawn failed";
    case E::kHandshakeTimeout: return "handshake timeout";
    case E::kNotRunning: return "not running";
    case E::kCrashed: return "crashed";
    case E::kTimeout: return "timeout";
    case E::kBusy: return "busy";
    case E::kUnknownOption: return "unknown option";
    case E::kBadOptionValue: return "bad option value";
    case E::kManagedOption: return "managed option";
    case E::kUnsupported: return "unsupported";
    case E::kInvalidPosition: return "invalid position";
    case E::kInvalidLimits: return "invalid limits";
    case E::kNoLegalMoves: return "no legal moves";
    case E::kNoMove: return "no move";
    case E::kIllegalMove: return "illegal engine move";
  }
  return "?";
}

void EngineConfig::validate() const {
  auto positive = [](const char* field, milliseconds v) {
    if (v.count() <= 0) {
      throw std::invalid_argument(std::string("engine.") + field + " = " +
                                  std::to_string(v.count()) + ": must be > 0");
    }
  };
  if (engine.empty()) throw std::invalid_argument("engine.engine = \"\": must name an engine");
  positive("handshake_timeout_ms", handshake_timeout);
  positive("ready_timeout_ms", ready_timeout);
  positive("untimed_search_timeout_ms", untimed_search_timeout);
  positive("stop_grace_ms", stop_grace);
  positive("quit_grace_ms", quit_grace);
  positive("term_grace_ms", term_grace);
  if (watchdog_margin.count() < 0) {
    throw std::invalid_argument("engine.watchdog_margin_ms = " +
                                std::to_string(watchdog_margin.count()) + ": must be >= 0");
  }
  for (const auto& [name, value] : options) {
    if (name.empty()) {
      throw std::invalid_argument("engine.options: an option with value '" + value +
                                  "' has an empty name");
    }
  }
}

Status<EngineError> Limits::validate() const {
  auto bad = [](const std::string& msg) -> Status<EngineError> {
    return fail(E::kInvalidLimits, "limits." + msg);
  };
  struct Check {
    const char* field;
    std::optional<long long> value;
    long long lo;
  };
  auto opt = [](auto v) -> std::optional<long long> {
    return v ? std::optional<long long>(static_cast<long long>(*v)) : std::nullopt;
  };
  const Check checks[] = {{"movetime_ms", opt(movetime_ms), 1}, {"depth", opt(depth), 1},
                          {"nodes", opt(nodes), 1},            {"mate", opt(mate), 1},
                          {"wtime_ms", opt(wtime_ms), 0},      {"btime_ms", opt(btime_ms), 0},
                          {"winc_ms", opt(winc_ms), 0},        {"binc_ms", opt(binc_ms), 0},
                          {"movestogo", opt(movestogo), 1}};
  for (const auto& c : checks) {
    if (c.value && *c.value < c.lo) {
      return bad(std::string(c.field) + " = " + std::to_string(*c.value) + ": must be >= " +
                 std::to_string(c.lo));
    }
  }
  if (multipv < 1) return bad("multipv = " + std::to_string(multipv) + ": must be >= 1");
  if (watchdog && watchdog->count() <= 0) {
    return bad("watchdog = " + ms_text(*watchdog) + ": must be > 0");
  }
  if ((winc_ms || binc_ms || movestogo) && !(wtime_ms || btime_ms)) {
    return bad("winc/binc/movestogo need wtime_ms/btime_ms");
  }
  const bool any = movetime_ms || depth || nodes || mate || wtime_ms || btime_ms;
  if (infinite && any) {
    return bad("infinite = true: cannot be combined with movetime/depth/nodes/mate/clock limits");
  }
  if (!infinite && !any) {
    return bad("no limit given: set movetime_ms, depth, nodes, mate, wtime_ms/btime_ms or "
               "infinite");
  }
  return {};
}

Engine::Engine() : search_pos_(board::Position::start()) {}

Engine::~Engine() {
  shutdown();
  if (transcript_ && transcript_owned_) std::fclose(transcript_);
}

void Engine::transcript(char direction, std::string_view line) {
  if (!transcript_) return;
  const double t = std::chrono::duration<double>(Clock::now() - started_at_).count();
  std::fprintf(transcript_, "%.6f %c %.*s\n", t, direction, static_cast<int>(line.size()),
               line.data());
  std::fflush(transcript_);
}

std::string Engine::stderr_summary() const {
  if (last_stderr_.empty()) return "; stderr: (empty)";
  std::string out = "; last stderr:";
  for (const auto& l : last_stderr_) out += " | " + l;
  return out;
}

EngineError Engine::died(const std::string& during) {
  ExitStatus st{};
  if (proc_) {
    // stdout closed or a write failed: give the process a moment to finish exiting.
    auto exited = proc_->wait_exit(Clock::now() + milliseconds(200));
    st = exited ? *exited : proc_->kill_now();
    last_stderr_ = proc_->stderr_tail();
    proc_.reset();
  }
  last_exit_ = st;
  state_ = State::kStopped;
  std::string msg = "engine '" + (id_.name.empty() ? config_.engine : id_.name) + "' " +
                    (st.exited && st.code == 0 ? "exited" : "crashed") + " " + during + " (" +
                    st.describe() + ")";
  if (!st.exited && st.signal == 4) msg += " -- binary not compatible with this CPU?";
  return EngineError{E::kCrashed, msg + stderr_summary()};
}

EngineError Engine::timed_out(const std::string& what, EngineErrorCode code) {
  ExitStatus st{};
  if (proc_) {
    st = proc_->kill_now();
    last_stderr_ = proc_->stderr_tail();
    proc_.reset();
  }
  last_exit_ = st;
  state_ = State::kStopped;
  return EngineError{code, "engine '" + (id_.name.empty() ? config_.engine : id_.name) +
                                      "' " + what + "; engine killed" + stderr_summary()};
}

Status<EngineError> Engine::send(std::string_view line) {
  if (!proc_) {
    return fail(E::kNotRunning, "engine is not running" +
                                    (last_exit_ ? " (it ended: " + last_exit_->describe() +
                                                      "); call restart()"
                                                : std::string("; call start()")));
  }
  if (auto st = proc_->write_line(line); !st) {
    return Unexpected(died("while sending '" + std::string(line) + "': " + st.error().message));
  }
  return {};
}

Status<EngineError> Engine::require_idle(const char* what) {
  if (!proc_ || state_ == State::kStopped) {
    return fail(E::kNotRunning, std::string("cannot ") + what + ": engine is not running" +
                                    (last_exit_ ? " (it ended: " + last_exit_->describe() +
                                                      "); call restart()"
                                                : std::string("; call start()")));
  }
  if (searching()) {
    return fail(E::kBusy, std::string("cannot ") + what +
                              " while a search is running; call stop() or wait() first");
  }
  return {};
}

Status<EngineError> Engine::start(const EngineConfig& config) {
  config.validate();
  shutdown();
  config_ = config;
  configured_ = true;
  applied_.clear();
  strength_.reset();
  game_started_ = false;
  last_exit_.reset();
  if (transcript_ && transcript_owned_) std::fclose(transcript_);
  transcript_ = nullptr;
  transcript_owned_ = false;
  if (config_.transcript_path == "-") {
    transcript_ = stderr;
  } else if (!config_.transcript_path.empty()) {
    transcript_ = std::fopen(config_.transcript_path.c_str(), "a");
    if (!transcript_) {
      throw std::invalid_argument("engine.transcript_path = \"" + config_.transcript_path +
                                  "\": cannot open for appending");
    }
    transcript_owned_ = true;
  }
  if (auto st = spawn_and_handshake(); !st) return st;
  for (const auto& [name, value] : config_.options) {
    if (auto st = set_option(name, value); !st) {
      shutdown();
      return st;
    }
  }
  if (config_.strength) {
    if (auto st = set_strength(*config_.strength); !st) {
      shutdown();
      return Unexpected(st.error());
    }
  }
  if (auto st = sync(); !st) return st;
  return {};
}

Status<EngineError> Engine::spawn_and_handshake() {
  auto path = ChildProcess::resolve(config_.engine);
  if (!path) return fail(E::kNotFound, path.error().message);
  id_ = EngineId{};
  id_.path = *path;
  options_.clear();
  managed_sent_.clear();
  started_at_ = Clock::now();
  if (transcript_) {
    const std::time_t now = std::time(nullptr);
    char stamp[32];
    std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
    transcript(
        '#', "start " + id_.path + " at " + stamp);
  }
  ProcessOptions popts;
  popts.stderr_tail_lines = std::max<std::size_t>(1, config_.stderr_tail_lines);
  auto proc = ChildProcess::spawn(*path, config_.args, popts,
                                  [this](char d, std::string_view l) { transcript(d, l); });
  if (!proc) return fail(E::kSpawnFailed, proc.error().message);
  proc_ = std::move(*proc);
  state_ = State::kIdle;

  if (auto st = send("uci"); !st) return st;
  const Deadline deadline = Clock::now() + config_.handshake_timeout;
  int lines = 0;
  std::string last;
  while (true) {
    auto line = proc_->read_line(deadline);
    if (!line) {
      if (line.error().code == ProcessErrorCode::kTimeout) {
        return Unexpected(timed_out("sent no 'uciok' within " + ms_text(config_.handshake_timeout) +
                                    " of 'uci' (" + std::to_string(lines) + " lines received" +
                                    (last.empty() ? std::string() : ", last: '" + last + "'") +
                                    ")",
                                E::kHandshakeTimeout));
      }
      return Unexpected(died("during the uci handshake"));
    }
    ++lines;
    const auto tok = tokenize(*line);
    if (tok.empty()) continue;
    last = line->substr(0, 80);
    if (tok[0] == "uciok") break;
    if (tok[0] == "id" && tok.size() >= 2) {
      const auto at = line->find(tok[1]) + tok[1].size();
      std::string value = line->substr(std::min(at, line->size()));
      const auto b = value.find_first_not_of(" \t");
      value = b == std::string::npos ? std::string() : value.substr(b);
      while (!value.empty() && (value.back() == ' ' || value.back() == '\t')) value.pop_back();
      if (tok[1] == "name") id_.name = value;
      if (tok[1] == "author") id_.author = value;
    } else if (tok[0] == "option") {
      auto spec = parse_option(*line);
      if (!spec) {
        transcript('#', "ignored option line: " + spec.error().message);
        continue;
      }
      const bool dup = std::any_of(options_.begin(), options_.end(),
                                   [&](const OptionSpec& o) { return iequals(o.name, spec->name); });
      if (!dup) options_.push_back(std::move(*spec));
    }
  }
  for (const auto& o : options_) {
    if (is_managed(o.name)) managed_sent_.emplace_back(o.name, o.default_value);
  }
  return {};
}

Status<EngineError> Engine::restart() {
  if (!configured_) return fail(E::kNotRunning, "restart() before start()");
  if (proc_) {
    last_exit_ = proc_->kill_now();
    proc_.reset();
  }
  state_ = State::kStopped;
  if (auto st = spawn_and_handshake(); !st) return st;
  const auto saved = applied_;
  for (const auto& [name, value] : saved) {
    const OptionSpec* spec = find_option(name);
    if (!spec) {
      shutdown();
      return fail(E::kUnknownOption, "restart: the restarted engine no longer declares option '" +
                                         name + "'");
    }
    if (auto st = apply_option(*spec, value, false); !st) return st;
  }
  if (strength_) {
    if (auto st = set_strength(*strength_); !st) return Unexpected(st.error());
  }
  if (game_started_) {
    if (auto st = send("ucinewgame"); !st) return st;
  }
  return sync();
}

void Engine::shutdown() {
  if (proc_) {
    last_exit_ = proc_->shutdown("quit", config_.quit_grace, config_.term_grace);
    last_stderr_ = proc_->stderr_tail();
    proc_.reset();
  }
  state_ = State::kStopped;
}

bool Engine::running() {
  if (!proc_) return false;
  if (proc_->running()) return true;
  last_exit_ = proc_->exit_status();
  last_stderr_ = proc_->stderr_tail();
  proc_.reset();
  state_ = State::kStopped;
  return false;
}

pid_t Engine::pid() const { return proc_ ? proc_->pid() : -1; }

const OptionSpec* Engine::find_option(std::string_view name) const {
  for (const auto& o : options_) {
    if (iequals(o.name, name)) return &o;
  }
  return nullptr;
}

Status<EngineError> Engine::apply_option(const OptionSpec& spec, const std::string& value,
                                         bool remember) {
  auto v = validate_option_value(spec, value);
  if (!v) return fail(E::kBadOptionValue, v.error().message);
  std::string cmd = "setoption name " + spec.name;
  if (spec.type != OptionType::kButton) cmd += " value " + *v;
  if (auto st = send(cmd); !st) return st;
  if (remember && spec.type != OptionType::kButton) {
    auto it = std::find_if(applied_.begin(), applied_.end(),
                           [&](const auto& p) { return iequals(p.first, spec.name); });
    if (it != applied_.end()) {
      it->second = *v;
    } else {
      applied_.emplace_back(spec.name, *v);
    }
  }
  return {};
}

Status<EngineError> Engine::set_option(std::string_view name, std::string_view value) {
  if (is_managed(name)) {
    return fail(E::kManagedOption, "option '" + std::string(name) +
                                       "' is set by the bridge per search (use Limits::multipv "
                                       "or go(..., ponder = true))");
  }
  if (auto st = require_idle("set an option"); !st) return st;
  const OptionSpec* spec = find_option(name);
  if (!spec) {
    std::string names;
    for (const auto& o : options_) names += (names.empty() ? "" : ", ") + o.name;
    return fail(E::kUnknownOption, "engine '" + id_.name + "' has no option '" +
                                       std::string(name) + "' (it has: " + names + ")");
  }
  if (auto st = apply_option(*spec, std::string(value), true); !st) return st;
  return sync();
}

Status<EngineError> Engine::set_managed(std::string_view name, const std::string& value) {
  const OptionSpec* spec = find_option(name);
  if (!spec) return {};
  auto it = std::find_if(managed_sent_.begin(), managed_sent_.end(),
                         [&](const auto& p) { return iequals(p.first, name); });
  if (it != managed_sent_.end() && it->second == value) return {};
  if (auto st = apply_option(*spec, value, false); !st) return st;
  if (it != managed_sent_.end()) {
    it->second = value;
  } else {
    managed_sent_.emplace_back(spec->name, value);
  }
  return {};
}

Expected<std::string, EngineError> Engine::set_strength(const Strength& strength) {
  if (auto st = require_idle("set the strength"); !st) return Unexpected(st.error());
  auto plan = plan_strength(options_, strength);
  if (!plan) {
    return fail(plan.error().code == StrengthErrorCode::kUnsupported ? E::kUnsupported
                                                                     : E::kBadOptionValue,
                "engine '" + id_.name + "': " + plan.error().message);
  }
  for (const auto& [name, value] : plan->settings) {
    const OptionSpec* spec = find_option(name);
    CHESSARM_ASSERT(spec != nullptr);
    if (auto st = apply_option(*spec, value, false); !st) return Unexpected(st.error());
  }
  if (auto st = sync(); !st) return Unexpected(st.error());
  strength_ = strength;
  return plan->description;
}

Status<EngineError> Engine::new_game() {
  if (auto st = require_idle("start a new game"); !st) return st;
  if (auto st = send("ucinewgame"); !st) return st;
  game_started_ = true;
  return sync();
}

Status<EngineError> Engine::sync() {
  if (auto st = require_idle("sync"); !st) return st;
  if (auto st = send("isready"); !st) return st;
  const Deadline deadline = Clock::now() + config_.ready_timeout;
  while (true) {
    auto line = proc_->read_line(deadline);
    if (!line) {
      if (line.error().code == ProcessErrorCode::kTimeout) {
        return Unexpected(
            timed_out("sent no 'readyok' within " + ms_text(config_.ready_timeout) + " of 'isready'"));
      }
      return Unexpected(died("while waiting for 'readyok'"));
    }
    const auto tok = tokenize(*line);
    if (!tok.empty() && tok[0] == "readyok") return {};
  }
}

Deadline Engine::search_deadline(const Limits& l) const {
  const auto now = Clock::now();
  if (l.watchdog) return now + *l.watchdog;
  if (l.infinite) return Deadline::max();
  std::optional<std::int64_t> budget_ms = l.movetime_ms;
  const bool white = search_pos_.side_to_move() == board::Color::kWhite;
  const auto clock = white ? l.wtime_ms : l.btime_ms;
  if (clock) {
    const std::int64_t c = *clock + (white ? l.winc_ms : l.binc_ms).value_or(0);
    budget_ms = budget_ms ? std::min(*budget_ms, c) : c;
  }
  if (budget_ms) return now + milliseconds(*budget_ms) + config_.watchdog_margin;
  return now + config_.untimed_search_timeout;
}

Status<EngineError> Engine::go(const board::Position& root, std::span<const board::Move> moves,
                               const Limits& limits, bool ponder) {
  if (auto st = require_idle("start a search"); !st) return st;
  if (auto st = limits.validate(); !st) return st;
  board::Position pos = root;
  for (std::size_t i = 0; i < moves.size(); ++i) {
    if (!pos.is_legal(moves[i])) {
      return fail(E::kInvalidPosition, "move " + std::to_string(i + 1) + " (" +
                                           board::to_uci(moves[i]) + ") is illegal in " +
                                           pos.to_fen() + "; nothing sent to the engine");
    }
    pos = pos.play(moves[i]);
  }
  if (pos.legal_moves().empty()) {
    const char* who = pos.side_to_move() == board::Color::kWhite ? "white" : "black";
    return fail(E::kNoLegalMoves, pos.in_check()
                                      ? std::string("checkmate: ") + who + " to move is mated"
                                      : std::string("stalemate: ") + who +
                                            " to move has no legal move");
  }
  for (const auto& m : limits.searchmoves) {
    if (!pos.is_legal(m)) {
      return fail(E::kInvalidLimits, "limits.searchmoves: " + board::to_uci(m) +
                                         " is illegal in " + pos.to_fen());
    }
  }
  if (limits.multipv > 1) {
    const OptionSpec* mpv = find_option("MultiPV");
    if (!mpv) {
      return fail(E::kUnsupported, "engine '" + id_.name +
                                       "' has no MultiPV option; cannot return " +
                                       std::to_string(limits.multipv) + " lines");
    }
    if (mpv->max && limits.multipv > *mpv->max) {
      return fail(E::kUnsupported, "limits.multipv = " + std::to_string(limits.multipv) +
                                       ": engine allows at most " + std::to_string(*mpv->max));
    }
  }
  if (auto st = set_managed("MultiPV", std::to_string(limits.multipv)); !st) return st;
  if (ponder) {
    if (auto st = set_managed("Ponder", "true"); !st) return st;
  }
  search_pos_ = pos;
  search_limits_ = limits;
  search_ponder_ = ponder;
  progress_.clear();
  deferred_info_.clear();
  stats_ = Info{};
  bestmove_.reset();
  stop_sent_ = false;
  watchdog_fired_ = false;
  if (auto st = send(position_command(root, moves)); !st) return st;
  go_sent_at_ = Clock::now();
  if (auto st = send(go_command(limits, ponder)); !st) return st;
  state_ = ponder ? State::kPondering : State::kSearching;
  search_deadline_ = ponder ? Deadline::max() : search_deadline(limits);
  deadline_is_stop_ = limits.infinite && limits.watchdog.has_value();
  return {};
}

void Engine::handle_search_line(const std::string& line) {
  // Fast first-token dispatch: most lines are `info`.
  std::size_t b = line.find_first_not_of(" \t\r");
  if (b == std::string::npos) return;
  const std::string_view rest(line.data() + b, line.size() - b);
  if (rest.starts_with("info")) {
    if (stop_sent_) {
      // After `stop` only the bestmove matters; an engine that flooded may have a backlog to
      // read through within the grace period. Keep the last few info lines unparsed and parse
      // them once bestmove arrives (Stockfish sends its final info right before bestmove).
      deferred_info_.push_back(line);
      const std::size_t keep = 2 * static_cast<std::size_t>(search_limits_.multipv) + 2;
      if (deferred_info_.size() > 2 * keep) {
        deferred_info_.erase(deferred_info_.begin(),
                             deferred_info_.end() - static_cast<std::ptrdiff_t>(keep));
      }
      return;
    }
    apply_info(line);
  } else if (rest.starts_with("bestmove")) {
    const auto tok = tokenize(rest);
    if (tok.front() != "bestmove") return;  // "bestmovefoo": junk
    auto bm = parse_bestmove(rest);
    bestmove_ = bm ? *bm : BestMove{"", std::nullopt};
    for (const auto& deferred : deferred_info_) apply_info(deferred);
    deferred_info_.clear();
  }
  // Anything else (banners, junk, `info string` variants) is ignored.
}

void Engine::apply_info(const std::string& line) {
  auto info = parse_info(line);
  if (!info) return;
  merge_stats(stats_, *info);
  if (info->pv.empty() && !info->score) return;
  const int k = info->multipv.value_or(1);
  if (k < 1 || k > 500) return;
  if (static_cast<int>(progress_.size()) < k) progress_.resize(static_cast<std::size_t>(k));
  Info& slot = progress_[static_cast<std::size_t>(k - 1)];
  // Keep the last pv when an info line has only a score (and vice versa).
  if (info->pv.empty()) info->pv = std::move(slot.pv);
  if (!info->score) info->score = slot.score;
  slot = std::move(*info);
}

Expected<bool, EngineError> Engine::pump(Deadline until) {
  while (!bestmove_) {
    const auto now = Clock::now();
    const Deadline guard = stop_sent_ ? stop_deadline_ : search_deadline_;
    if (now >= guard) {
      if (!stop_sent_) {
        watchdog_fired_ = !deadline_is_stop_;
        if (auto st = send("stop"); !st) return Unexpected(st.error());
        stop_sent_ = true;
        stop_deadline_ = Clock::now() + config_.stop_grace;
        continue;
      }
      const auto waited =
          std::chrono::duration_cast<milliseconds>(now - go_sent_at_);
      return Unexpected(timed_out("sent no 'bestmove' " + ms_text(waited) +
                                  " after 'go' (watchdog" +
                                  (deadline_is_stop_ ? std::string(" stop") : std::string()) +
                                  ", then 'stop' and " + ms_text(config_.stop_grace) +
                                  " grace)"));
    }
    if (now >= until) return false;
    auto line = proc_->read_line(std::min(until, guard));
    if (!line) {
      if (line.error().code == ProcessErrorCode::kTimeout) continue;
      return Unexpected(died("during the search"));
    }
    handle_search_line(*line);
  }
  return true;
}

Expected<SearchResult, EngineError> Engine::finish() {
  state_ = State::kIdle;
  const BestMove bm = *bestmove_;
  bestmove_.reset();
  if (bm.move.empty() || bm.move == "(none)" || bm.move == "0000") {
    return fail(E::kNoMove, "engine '" + id_.name + "' answered 'bestmove " +
                                (bm.move.empty() ? std::string() : bm.move) + "' although " +
                                std::to_string(search_pos_.legal_moves().size()) +
                                " legal moves exist in " + search_pos_.to_fen());
  }
  auto move = board::parse_uci(search_pos_, bm.move);
  if (!move) {
    return fail(E::kIllegalMove, "engine '" + id_.name + "' answered illegal move '" + bm.move +
                                     "' in " + search_pos_.to_fen() + ": " +
                                     move.error().message);
  }
  if (!search_limits_.searchmoves.empty() &&
      std::find(search_limits_.searchmoves.begin(), search_limits_.searchmoves.end(), *move) ==
          search_limits_.searchmoves.end()) {
    return fail(E::kIllegalMove, "engine '" + id_.name + "' answered '" + bm.move +
                                     "', which is not among the searchmoves");
  }
  SearchResult r;
  r.move = *move;
  r.uci = board::to_uci(*move);
  r.san = board::to_san(search_pos_, *move);
  if (bm.ponder) {
    const board::Position after = search_pos_.play(*move);
    if (auto p = board::parse_uci(after, *bm.ponder)) {
      r.ponder = *p;
      r.ponder_uci = board::to_uci(*p);
    }
  }
  for (const auto& info : progress_) {
    if (info.pv.empty() && !info.score) continue;
    r.lines.push_back(make_line(search_pos_, info));
  }
  if (!r.lines.empty()) {
    r.score = r.lines.front().score;
    r.wdl = r.lines.front().wdl;
  }
  r.depth = stats_.depth;
  r.seldepth = stats_.seldepth;
  r.nodes = stats_.nodes;
  r.nps = stats_.nps;
  r.engine_time_ms = stats_.time_ms;
  r.stopped_by_watchdog = watchdog_fired_;
  r.wall_time = std::chrono::duration_cast<std::chrono::microseconds>(Clock::now() - go_sent_at_);
  return r;
}

Expected<bool, EngineError> Engine::poll(milliseconds timeout) {
  if (!searching()) return bestmove_.has_value();
  return pump(Clock::now() + timeout);
}

Status<EngineError> Engine::ponderhit() {
  if (state_ != State::kPondering) {
    return fail(E::kBusy, "ponderhit() without a running ponder search");
  }
  if (auto st = send("ponderhit"); !st) return st;
  state_ = State::kSearching;
  search_deadline_ = search_deadline(search_limits_);
  return {};
}

Expected<SearchResult, EngineError> Engine::wait() {
  if (state_ == State::kPondering) {
    return fail(E::kBusy, "wait() while pondering: call ponderhit() or stop() first");
  }
  if (state_ != State::kSearching) return fail(E::kBusy, "wait() without a running search");
  if (search_deadline_ == Deadline::max() && !bestmove_) {
    return fail(E::kBusy, "wait() on 'go infinite' without Limits::watchdog would never return; "
                          "call stop()");
  }
  auto done = pump(Deadline::max());
  if (!done) return Unexpected(done.error());
  return finish();
}

Expected<SearchResult, EngineError> Engine::stop() {
  if (!searching()) return fail(E::kBusy, "stop() without a running search");
  if (!bestmove_ && !stop_sent_) {
    if (auto st = send("stop"); !st) return Unexpected(st.error());
    stop_sent_ = true;
    stop_deadline_ = Clock::now() + config_.stop_grace;
  }
  auto done = pump(Deadline::max());
  if (!done) return Unexpected(done.error());
  return finish();
}

Expected<SearchResult, EngineError> Engine::best_move(const board::Position& root,
                                                      std::span<const board::Move> moves,
                                                      const Limits& limits) {
  if (limits.infinite && !limits.watchdog) {
    return fail(E::kInvalidLimits,
                "limits.infinite in a blocking search needs limits.watchdog (when to stop)");
  }
  if (auto st = go(root, moves, limits, false); !st) return Unexpected(st.error());
  return wait();
}

Expected<SearchResult, EngineError> Engine::best_move(const board::Game& game,
                                                      const Limits& limits) {
  return best_move(game.start_position(), game.moves(), limits);
}

Expected<SearchResult, EngineError> Engine::analyse(const board::Position& root,
                                                    std::span<const board::Move> moves,
                                                    const Limits& limits, int multipv) {
  Limits l = limits;
  l.multipv = multipv;
  return best_move(root, moves, l);
}

}  // namespace chessarm::engine
