#pragma once
/// The simulated person's mind: decides what the person does on their turn. Their hands are
/// the simulated world's (sim::World::person_move); the program only learns the move through
/// the camera.

#include <istream>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "chessarm/board/position.hpp"
#include "chessarm/common/expected.hpp"
#include "chessarm/engine/engine.hpp"

namespace chessarm::app {

/// What the person does on their turn.
struct PersonAction {
  enum class Kind { kMove, kResign, kOfferDraw };
  Kind kind = Kind::kMove;
  board::Move move{board::Square(0), board::Square(0), std::nullopt};
};

enum class OpponentErrorCode { kEngine, kScriptEnded, kBadScript, kInputClosed };
using OpponentError = Error<OpponentErrorCode>;

class Opponent {
 public:
  virtual ~Opponent() = default;
  virtual Expected<PersonAction, OpponentError> decide(const board::Game& game) = 0;
  virtual std::string describe() const = 0;
};

/// A Stockfish instance at a low skill level with a node budget (deterministic: ucinewgame
/// before each search, so a resumed game gets the same replies).
class EngineOpponent : public Opponent {
 public:
  static Expected<std::unique_ptr<EngineOpponent>, OpponentError> start(const std::string& path,
                                                                        int skill, long long nodes);
  Expected<PersonAction, OpponentError> decide(const board::Game& game) override;
  std::string describe() const override;

 private:
  engine::Engine engine_;
  int skill_ = 0;
  long long nodes_ = 0;
};

/// Moves from a file: SAN or UCI tokens separated by white space; move numbers ("12.",
/// "12...") and a trailing result are ignored; "resign" / "draw" are actions.
class ScriptOpponent : public Opponent {
 public:
  static Expected<std::unique_ptr<ScriptOpponent>, OpponentError> load(const std::string& path);
  Expected<PersonAction, OpponentError> decide(const board::Game& game) override;
  std::string describe() const override { return "script " + path_; }

 private:
  std::string path_;
  std::vector<std::string> tokens_;
};

/// Moves typed at a prompt (SAN or UCI, or "resign" / "draw").
class StdinOpponent : public Opponent {
 public:
  StdinOpponent(std::istream& in, std::ostream& out) : in_(in), out_(out) {}
  Expected<PersonAction, OpponentError> decide(const board::Game& game) override;
  std::string describe() const override { return "moves typed on stdin"; }

 private:
  std::istream& in_;
  std::ostream& out_;
};

/// Parses one token (SAN, lenient, or UCI) or "resign"/"draw" in `position`.
Expected<PersonAction, OpponentError> parse_person_token(const board::Position& position,
                                                         const std::string& token);

}  // namespace chessarm::app
