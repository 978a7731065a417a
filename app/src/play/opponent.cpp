#include "play/opponent.hpp"

#include <cctype>
#include <fstream>
#include <sstream>

#include "chessarm/board/notation.hpp"

namespace chessarm::app {
namespace {
using Code = OpponentErrorCode;

bool is_move_number_or_result(const std::string& t) {
  if (t == "1-0" || t == "0-1" || t == "1/2-1/2" || t == "*") return true;
  std::size_t i = 0;
  while (i < t.size() && std::isdigit(static_cast<unsigned char>(t[i]))) ++i;
  if (i == 0) return false;
  while (i < t.size() && t[i] == '.') ++i;
  return i == t.size();
}
}  // namespace

Expected<PersonAction, OpponentError> parse_person_token(const board::Position& position,
                                                         const std::string& token) {
  if (token == "resign") return PersonAction{PersonAction::Kind::kResign, {}};
  if (token == "draw") return PersonAction{PersonAction::Kind::kOfferDraw, {}};
  if (auto m = board::parse_uci(position, token)) {
    return PersonAction{PersonAction::Kind::kMove, *m};
  }
  auto san = board::parse_san(position, token);
  if (!san) return fail(Code::kBadScript, "'" + token + "': " + san.error().message);
  return PersonAction{PersonAction::Kind::kMove, *san};
}

Expected<std::unique_ptr<EngineOpponent>, OpponentError> EngineOpponent::start(
    const std::string& path, int skill, long long nodes) {
  std::unique_ptr<EngineOpponent> o(new EngineOpponent());
  o->skill_ = skill;
  o->nodes_ = nodes;
  engine::EngineConfig cfg;
  cfg.engine = path;
  cfg.options = {{"Threads", "1"}, {"Hash", "16"}};
  if (auto s = o->engine_.start(cfg); !s) {
    return fail(Code::kEngine, "simulated person's engine: " + s.error().message);
  }
  if (auto s = o->engine_.set_option("Skill Level", std::to_string(skill)); !s) {
    return fail(Code::kEngine, "simulated person's engine: " + s.error().message);
  }
  return o;
}

Expected<PersonAction, OpponentError> EngineOpponent::decide(const board::Game& game) {
  if (auto s = engine_.new_game(); !s) {
    if (auto r = engine_.restart(); !r) return fail(Code::kEngine, r.error().message);
  }
  engine::Limits limits;
  limits.nodes = nodes_;
  auto r = engine_.best_move(game, limits);
  if (!r) return fail(Code::kEngine, "simulated person's engine: " + r.error().message);
  return PersonAction{PersonAction::Kind::kMove, r->move};
}

std::string EngineOpponent::describe() const {
  return "Stockfish at Skill Level " + std::to_string(skill_) + ", " + std::to_string(nodes_) +
         " nodes per move";
}

Expected<std::unique_ptr<ScriptOpponent>, OpponentError> ScriptOpponent::load(
    const std::string& path) {
  std::ifstream in(path);
  if (!in) return fail(Code::kBadScript, "cannot read the moves script " + path);
  std::unique_ptr<ScriptOpponent> o(new ScriptOpponent());
  o->path_ = path;
  std::string t;
  while (in >> t) {
    if (!is_move_number_or_result(t)) o->tokens_.push_back(t);
  }
  return o;
}

Expected<PersonAction, OpponentError> ScriptOpponent::decide(const board::Game& game) {
  // The script lists the person's moves only, in order; the person's k-th turn takes token k.
  const board::Color me = game.position().side_to_move();
  const board::Color first = game.start_position().side_to_move();
  const std::size_t ply = game.moves().size();
  const std::size_t turn = me == first ? ply / 2 : (ply - 1) / 2;
  if (turn >= tokens_.size()) {
    return fail(Code::kScriptEnded, "the moves script " + path_ + " has no move for turn " +
                                        std::to_string(turn + 1));
  }
  auto a = parse_person_token(game.position(), tokens_[turn]);
  if (!a) {
    return fail(Code::kBadScript, path_ + ", move " + std::to_string(turn + 1) + ": " +
                                      a.error().message);
  }
  return a;
}

Expected<PersonAction, OpponentError> StdinOpponent::decide(const board::Game& game) {
  for (;;) {
    out_ << "your move (SAN or UCI, 'resign', 'draw'): " << std::flush;
    std::string line;
    if (!std::getline(in_, line)) return fail(Code::kInputClosed, "stdin closed");
    std::istringstream words(line);
    std::string token;
    if (!(words >> token)) continue;
    auto a = parse_person_token(game.position(), token);
    if (a) return a;
    out_ << "  " << a.error().message << "\n";
  }
}

}  // namespace chessarm::app
