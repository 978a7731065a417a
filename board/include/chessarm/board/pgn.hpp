#pragma once
/// PGN (Portable Game Notation, Steven J. Edwards, 1994) read and write.
///
/// Reading accepts: tag pairs with escaped quotes and backslashes, movetext with move
/// numbers ("12." and "12..."), SAN (leniently, see parse_san), brace and semicolon comments,
/// NAGs ("$1") and the suffix annotations "!", "?", "!!", "??", "!?", "?!" (mapped to NAGs
/// 1..6), recursive variations, a game termination marker, SetUp/FEN tags, "%" escape lines,
/// and any number of games per file. A bad game is reported with line and column and reading
/// continues with the next game.
///
/// Writing follows the export format (section 8.1/8.2): Seven Tag Roster first in its order,
/// the other tags after it, an empty line, movetext wrapped at 80 columns, move numbers,
/// the result at the end.

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "chessarm/board/position.hpp"
#include "chessarm/common/expected.hpp"

namespace chessarm::board {

struct PgnLine;

/// One move in a line, with its annotations and the alternatives to it.
struct PgnNode {
  Move move;
  std::string san;                    ///< as written by to_san (strict), not as read
  std::vector<int> nags;              ///< numeric annotation glyphs, e.g. 1 for "!"
  std::vector<std::string> comments;  ///< comments after the move, in order
  std::vector<PgnLine> variations;    ///< alternatives to this move, each from the same position
};

/// A sequence of moves (the main line, or a variation).
struct PgnLine {
  std::vector<std::string> comments_before;  ///< comments before the first move
  std::vector<PgnNode> nodes;
};

struct PgnGame {
  /// Tag pairs in file order (names unique). The Seven Tag Roster is filled in on writing if
  /// missing ("?" values, Result from `result`).
  std::vector<std::pair<std::string, std::string>> tags;
  Position start = Position::start();  ///< from the FEN tag when SetUp is "1"
  PgnLine mainline;
  /// Game termination marker: "1-0", "0-1", "1/2-1/2" or "*".
  std::string result = "*";

  /// The value of a tag, or "" if absent.
  std::string tag(std::string_view name) const;
  /// Sets a tag (replacing an existing one of that name).
  void set_tag(std::string name, std::string value);
  /// The main line as a Game (for outcome(), repetition checks, ...).
  Game to_game() const;
};

enum class PgnErrorCode {
  kSyntax,       ///< bad token, unterminated string/comment/variation, bad tag pair
  kIllegalMove,  ///< a SAN token that is not a legal move (or is ambiguous) in its position
  kBadFen,       ///< the FEN tag does not validate
  kNoGame,       ///< nothing but whitespace/comments
};

/// A failed game: where (1-based line and column of the offending token in the input) and
/// what; the message is "line L, column C: ...".
struct PgnError {
  PgnErrorCode code;
  int line = 0;
  int column = 0;
  std::string message;
};

/// One game's result when reading a file: a game, or an error; `first_line` is where the game
/// begins (1-based), for reports.
struct PgnReadResult {
  int first_line = 0;
  Expected<PgnGame, PgnError> game;
};

/// Reads every game in `text`. A syntax error skips to the next game start (a '[' tag at the
/// start of a line after the bad game's movetext).
std::vector<PgnReadResult> read_pgn(std::string_view text);

/// Export-format text of one game (ends with a newline; games are separated by an empty line
/// when concatenating).
std::string write_pgn(const PgnGame& game);

}  // namespace chessarm::board
