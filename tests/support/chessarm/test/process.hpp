#pragma once
// Programs a test or a bench runs: fork + exec with the output to files, and the exit code.

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

namespace chessarm::test {

/// Starts `exe args...` (argv[0] = exe) with stdout written to `out` and stderr to `err`, or
/// both to `out` when `err` is empty (each file truncated); with `own_group` in a process group
/// of its own (pgid = pid), so that a kill of the group strikes what it started too.
inline pid_t spawn(const std::string& exe, const std::vector<std::string>& args,
                   const std::filesystem::path& out, const std::filesystem::path& err = {},
                   bool own_group = false) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fo = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int fe = err.empty() ? fo : ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fo, 1);
    ::dup2(fe, 2);
    if (own_group) ::setpgid(0, 0);
    std::vector<char*> argv;
    argv.reserve(args.size() + 2);
    argv.push_back(const_cast<char*>(exe.c_str()));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(exe.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

/// The exit code in a waitpid status: the program's, or 128 + the signal that ended it.
inline int exit_code_of(int status) {
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

/// Waits for `pid` to end; its exit_code_of.
inline int wait_exit(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return exit_code_of(status);
}

}  // namespace chessarm::test
