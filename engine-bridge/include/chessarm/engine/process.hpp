#pragma once
/// A child process with line-oriented pipes that never blocks its caller.
///
/// `ChildProcess` runs a program in its own process group (so a Ctrl+C in the terminal does not
/// reach the engine, and every process it forks can be killed as a group), talks to it over
/// non-blocking file descriptors, and reads with `poll(2)` against a wall-clock deadline. Exit
/// is detected three ways: EOF on stdout, a Linux pidfd becoming readable (the kernel's
/// per-process SIGCHLD equivalent, no process-wide signal handler is installed), and
/// `waitpid(WNOHANG)`. The last stderr lines are kept for error reports. The destructor always
/// kills the group and reaps the child: no zombies.
///
/// stdin is a `socketpair(AF_UNIX, SOCK_STREAM)` instead of a pipe so writes can use
/// `MSG_NOSIGNAL`: writing to an engine that died gives EPIPE, never a process-wide SIGPIPE.

#include <sys/types.h>

#include <chrono>
#include <cstddef>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "chessarm/common/expected.hpp"

namespace chessarm::engine {

using Clock = std::chrono::steady_clock;
using Deadline = Clock::time_point;

/// Why a process operation did not succeed.
enum class ProcessErrorCode {
  kNotFound,     ///< no executable of that name/path
  kSpawnFailed,  ///< posix_spawn / pipe creation failed
  kTimeout,      ///< the deadline passed before a full line arrived
  kEof,          ///< stdout closed (the process exited or closed it)
  kWriteFailed,  ///< the process does not read (EPIPE, or the write did not finish in time)
  kNotRunning,   ///< operation on a process that has already been reaped
};

using ProcessError = Error<ProcessErrorCode>;

/// How a process ended, as reported by waitpid.
struct ExitStatus {
  bool exited = false;  ///< true: exit(code); false: killed by `signal`
  int code = 0;         ///< exit code when `exited`
  int signal = 0;       ///< terminating signal number otherwise

  /// "exit code 3" / "killed by signal 9 (SIGKILL)".
  std::string describe() const;
};

/// Traffic observer: `direction` is '>' (sent), '<' (stdout line), '!' (stderr line).
using TrafficHook = std::function<void(char direction, std::string_view line)>;

/// Tunables of a child process; all limits are per process.
struct ProcessOptions {
  std::size_t stderr_tail_lines = 20;    ///< stderr lines kept for error reports
  std::size_t max_line_bytes = 1 << 16;  ///< a longer stdout line is cut into pieces this long
  std::chrono::milliseconds write_timeout{1000};  ///< a write that cannot finish fails after this
};

class ChildProcess {
 public:
  /// Resolves an engine path or name: a string containing '/' is used as is; otherwise it is
  /// looked up on $PATH and then in /usr/games. Returns the path of an executable file.
  static Expected<std::string, ProcessError> resolve(std::string_view path_or_name);

  /// Starts `executable` with `args` (argv[1..]) in a new process group.
  /// @pre `executable` is a path (see resolve()).
  static Expected<std::unique_ptr<ChildProcess>, ProcessError> spawn(
      const std::string& executable, const std::vector<std::string>& args,
      const ProcessOptions& options = {}, TrafficHook hook = {});

  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  /// Kills the process group (SIGKILL) if still alive and reaps the child.
  ~ChildProcess();

  /// The child's pid (also its process-group id).
  pid_t pid() const { return pid_; }

  /// Writes `line` plus '\n'. Fails with kWriteFailed when the child is gone or does not read
  /// within ProcessOptions::write_timeout.
  Status<ProcessError> write_line(std::string_view line);

  /// Returns the next stdout line without its line terminator ('\r' stripped), waiting at most
  /// until `deadline`. kTimeout: nothing complete before the deadline (partial data is kept);
  /// kEof: stdout closed and no buffered line is left. stderr is drained meanwhile.
  Expected<std::string, ProcessError> read_line(Deadline deadline);

  /// True while the child has not exited (non-blocking check).
  bool running();

  /// Waits until the child exits or `deadline` passes; returns its status if it exited.
  std::optional<ExitStatus> wait_exit(Deadline deadline);

  /// The exit status once the child has been reaped.
  const std::optional<ExitStatus>& exit_status() const { return exit_status_; }

  /// The last stderr lines (oldest first); a partial last line is included.
  std::vector<std::string> stderr_tail() const;

  /// Orderly stop: writes `quit_line` (if not empty), waits `quit_grace` for the child to exit,
  /// then SIGTERM to the group and waits `term_grace`, then SIGKILL; always reaps.
  ExitStatus shutdown(std::string_view quit_line, std::chrono::milliseconds quit_grace,
                      std::chrono::milliseconds term_grace);

  /// SIGKILL to the whole group and reap; returns the status.
  ExitStatus kill_now();

 private:
  ChildProcess() = default;
  void drain_stderr();
  void handle_stderr_bytes(const char* data, std::size_t n);
  void push_stderr_line(std::string line);
  bool try_reap();
  void close_fds();

  pid_t pid_ = -1;
  int stdin_fd_ = -1;
  int stdout_fd_ = -1;
  int stderr_fd_ = -1;
  int pidfd_ = -1;
  bool stdout_eof_ = false;
  std::string stdout_buf_;
  std::string stderr_partial_;
  std::deque<std::string> stderr_lines_;
  std::optional<ExitStatus> exit_status_;
  ProcessOptions options_;
  TrafficHook hook_;
};

}  // namespace chessarm::engine
