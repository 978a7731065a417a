#pragma once
/// Child processes of `chessarm soak`: each `chessarm play` runs in its own process group so
/// that `kill -9` strikes the whole program (the play process and the engines it started),
/// and so that anything it leaves behind can be found afterwards in /proc.

#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

namespace chessarm::app::soak {

/// Starts `exe args...` with stdout+stderr appended to `log`, stdin from /dev/null, in a new
/// process group (pgid = pid). @throws std::runtime_error when fork fails.
pid_t spawn_group(const std::string& exe, const std::vector<std::string>& args,
                  const std::filesystem::path& log);

/// Waits for `pid` at most `timeout_s` [s]; returns the exit code (128 + signal when killed),
/// -1 on timeout (the child keeps running) or -2 when waitpid fails (not our child any more).
int wait_exit(pid_t pid, double timeout_s);

/// SIGKILL to every process of group `pgid`.
void kill_group(pid_t pgid);

/// A process found in /proc.
struct ProcInfo {
  pid_t pid = 0;
  pid_t ppid = 0;
  pid_t pgid = 0;
  char state = '?';
  std::string comm;
};

/// Every process whose process group is `pgid`, or whose parent is `parent` (0 = no parent
/// test).
std::vector<ProcInfo> processes_in_group_or_child_of(pid_t pgid, pid_t parent);
/// The pty handles (/dev/ptmx, /dev/pts/N) among this process's open descriptors.
std::vector<std::string> own_pty_fds();
/// "stockfish (pid 123, ppid 1, state S)".
std::string describe(const ProcInfo& p);

}  // namespace chessarm::app::soak
