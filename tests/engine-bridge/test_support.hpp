#pragma once
// Helpers shared by the engine-bridge tests: paths of the peers and "no child survives" checks.

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <fstream>
#include <string>

namespace chessarm::engine::test {

inline const char* fault_engine() { return CHESSARM_FAULT_ENGINE; }
inline constexpr const char* kStockfish = "/usr/games/stockfish";

/// True when `pid` no longer runs: gone, or a zombie waiting for a parent that is not us
/// (an orphaned grandchild re-parented to a pid 1 that does not reap).
inline bool process_gone(pid_t pid) {
  if (::kill(pid, 0) != 0 && errno == ESRCH) return true;
  std::ifstream f("/proc/" + std::to_string(pid) + "/stat");
  std::string s;
  std::getline(f, s);
  const auto p = s.rfind(')');
  return p != std::string::npos && p + 2 < s.size() && s[p + 2] == 'Z';
}

/// True when this process has no child at all, live or zombie.
inline bool no_children() { return ::waitpid(-1, nullptr, WNOHANG) == -1 && errno == ECHILD; }

inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

inline std::string read_file(const std::string& path) {
  std::ifstream f(path);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

inline int count_occurrences(const std::string& text, const std::string& needle) {
  int n = 0;
  for (auto p = text.find(needle); p != std::string::npos; p = text.find(needle, p + 1)) ++n;
  return n;
}

/// A unique temporary file path (removed by the destructor).
struct TempFile {
  std::string path;
  explicit TempFile(const std::string& stem)
      : path("/tmp/chessarm_engine_test_" + stem + "_" + std::to_string(::getpid())) {
    ::unlink(path.c_str());
  }
  ~TempFile() { ::unlink(path.c_str()); }
};

}  // namespace chessarm::engine::test
