#pragma once
/// The game record on disk: a folder holding the PGN so far (`game.pgn`), one JSON line per
/// ply (`journal.jsonl`) and the game's set-up (`game.json`). Written after every ply so that
/// `chessarm play --resume` can continue after a crash at any point.
///
/// Durability: `game.pgn` and `game.json` are replaced atomically (write a temporary file in
/// the same folder, fsync, rename, fsync the folder); a journal line is appended with one
/// write() and fsync. A line cut short by a crash has no trailing newline and is ignored (and
/// truncated away) on resume, so the journal always describes a prefix of the game.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "chessarm/common/expected.hpp"

namespace chessarm::app {

enum class RecordErrorCode {
  kIo,         ///< a file could not be written or read
  kCorrupt,    ///< a journal line is not valid JSON or misses a field
  kNotFound,   ///< no game record in the folder
  kExists,     ///< a new record would overwrite an existing game
};
using RecordError = Error<RecordErrorCode>;

/// One ply as recorded: what was played and what it cost.
struct JournalEntry {
  int ply = 0;                 ///< 1 = White's first move
  std::string uci;             ///< e.g. "e7e8q"
  std::string san;             ///< e.g. "e8=Q+"
  std::string fen_after;       ///< position after the move
  std::string by;              ///< "person" or "arm"
  nlohmann::json timings;      ///< seconds: {"think_s", "plan_s", "arm_s", "vision_s", ...}
  nlohmann::json diagnostics;  ///< arm and vision details (clearance, tags used, margins, ...)
  /// Simulation only: what really happened in the simulated world (the person's true move, the
  /// true board after the ply, frames with the hand in view). Written for `chessarm soak`'s
  /// independent checks; never read by the program's decisions. Null on hardware.
  nlohmann::json sim_truth;
};

/// Set-up of a game: enough to restart the same game.
struct GameSetup {
  std::string start_fen;
  std::string person_color;    ///< "white" or "black"
  nlohmann::json settings;     ///< engine, elo, seed, config path, ...
};

class GameRecord {
 public:
  /// Starts a new record in `dir` (created if missing). Fails with kExists if the folder
  /// already holds a journal.
  static Expected<GameRecord, RecordError> create(const std::filesystem::path& dir,
                                                  const GameSetup& setup);
  /// Opens an existing record for resuming; drops a torn last journal line.
  static Expected<GameRecord, RecordError> open(const std::filesystem::path& dir);

  /// Appends one ply: journal line (fsync) and the whole PGN so far (atomic replace).
  Status<RecordError> append(const JournalEntry& entry, const std::string& pgn_text);
  /// Replaces the PGN only (e.g. to write the final result tag).
  Status<RecordError> write_pgn(const std::string& pgn_text);
  /// Stores the final outcome in game.json ("result", "reason").
  Status<RecordError> finish(const std::string& result, const std::string& reason);

  const std::filesystem::path& dir() const { return dir_; }
  const GameSetup& setup() const { return setup_; }
  const std::vector<JournalEntry>& entries() const { return entries_; }
  /// The result stored by finish(), empty while the game goes on.
  const std::string& result() const { return result_; }

 private:
  GameRecord() = default;
  Status<RecordError> write_setup();

  std::filesystem::path dir_;
  GameSetup setup_;
  std::vector<JournalEntry> entries_;
  std::string result_;
  std::string reason_;
};

/// Writes `text` to `path` atomically (temp file + fsync + rename + fsync of the folder).
Status<RecordError> write_file_atomic(const std::filesystem::path& path, const std::string& text);

}  // namespace chessarm::app
