#pragma once
// Running the real `chessarm` binary from the integration tests of the arm's special moves,
// --show and hand-eye calibration: fork + exec with stdout and stderr to files.
#include <doctest/doctest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "chessarm/board/position.hpp"
#include "chessarm/test/files.hpp"
#include "chessarm/test/process.hpp"

namespace cli_run {

namespace fs = std::filesystem;

/// <temp>/chessarm_it_<name>_<pid>, created empty.
inline fs::path scratch(const std::string& name) { return chessarm::test::scratch_dir("it", name); }

using chessarm::test::slurp;

struct Run {
  int exit_code = -1;
  std::string out;  ///< stdout
  std::string err;  ///< stderr
};

/// Runs `exe args...` to completion; stdout and stderr are kept apart.
inline Run run(const std::string& exe, const std::vector<std::string>& args, const fs::path& dir,
               const std::string& tag) {
  const fs::path out = dir / (tag + ".out"), err = dir / (tag + ".err");
  const int code = chessarm::test::wait_exit(chessarm::test::spawn(exe, args, out, err));
  return {code, slurp(out), slurp(err)};
}

/// The journal's lines (one JSON object per ply).
inline std::vector<nlohmann::json> journal(const fs::path& game) {
  std::vector<nlohmann::json> out;
  std::ifstream in(game / "journal.jsonl");
  for (std::string line; std::getline(in, line);) out.push_back(nlohmann::json::parse(line));
  return out;
}

/// What stands on each square of `fen`, a1, b1, ..., h8 ('.' empty), as the journal's
/// sim_truth.board and the web page's drawn board.
inline std::string occupancy_of(const std::string& fen) {
  const auto p = chessarm::board::Position::from_fen(fen);
  REQUIRE(p.has_value());
  std::string occ;
  for (int s = 0; s < 64; ++s) {
    const auto pc = p->piece_on(chessarm::board::Square(s));
    occ += pc ? pc->to_char() : '.';
  }
  return occ;
}

/// A shell wrapper that starts the scripted UCI peer on `moves` (the engine option takes a
/// single path).
inline fs::path scripted_engine(const fs::path& dir, const std::string& peer_exe,
                                const std::vector<std::string>& all_plies) {
  const fs::path moves = dir / "engine_moves.txt";
  fs::path sh = dir / "scripted_engine.sh";
  {
    std::ofstream m(moves);
    for (const auto& p : all_plies) m << p << "\n";
    std::ofstream s(sh);
    s << "#!/bin/sh\nexec '" << peer_exe << "' '" << moves.string() << "'\n";
  }
  fs::permissions(sh, fs::perms::owner_all, fs::perm_options::add);
  return sh;
}

/// One hand-eye calibration per build of `exe`, shared by the games of the integration tests
/// across test processes (a calibration costs ~30 s; the result is a pure function of the
/// binary and its default configuration). Written by rename, so a half-written file is never
/// read.
inline fs::path shared_hand_eye_file(const std::string& exe) {
  struct stat st {};
  ::stat(exe.c_str(), &st);
  const fs::path dir = fs::temp_directory_path() /
                       ("chessarm_it_handeye_" + std::to_string(static_cast<long long>(st.st_mtime)));
  fs::path file = dir / "hand_eye.yaml";
  if (fs::exists(file)) return file;
  fs::create_directories(dir);
  const fs::path tmp = dir / ("hand_eye." + std::to_string(::getpid()) + ".yaml");
  const Run r = run(exe, {"calibrate", "hand-eye", "--out", tmp.string(), "--speed", "3"}, dir,
                    "calibrate_" + std::to_string(::getpid()));
  if (r.exit_code != 0) throw std::runtime_error("hand-eye calibration failed: " + r.out + r.err);
  fs::rename(tmp, file);
  return file;
}

/// The scratch folder `name` for a game of `exe` with the shared hand-eye calibration copied in
/// (`chessarm play` reads hand_eye.yaml beside its game folder: no 30 s calibration per game).
inline fs::path game_scratch(const std::string& exe, const std::string& name) {
  fs::path d = scratch(name);
  fs::copy_file(shared_hand_eye_file(exe), d / "hand_eye.yaml");
  return d;
}

}  // namespace cli_run
