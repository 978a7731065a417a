#include "soak/process.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace chessarm::app::soak {

namespace fs = std::filesystem;

pid_t spawn_group(const std::string& exe, const std::vector<std::string>& args,
                  const fs::path& log) {
  std::vector<std::string> all{exe};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  argv.reserve(all.size() + 1);
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("soak: fork failed");
  if (pid == 0) {
    ::setpgid(0, 0);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    const int null = ::open("/dev/null", O_RDONLY);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
    }
    if (null >= 0) ::dup2(null, 0);
    // Nothing else of the soak's reaches the game: not these two descriptors, not the files
    // other games' threads have open at this moment (std::ofstream sets no O_CLOEXEC).
    ::close_range(3, ~0U, 0);
    ::execv(exe.c_str(), argv.data());
    ::_exit(127);
  }
  ::setpgid(pid, pid);  // also from the parent: no race with an early kill_group
  return pid;
}

int wait_exit(pid_t pid, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    int status = 0;
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    if (r < 0) return -2;
    if (std::chrono::steady_clock::now() > deadline) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

void kill_group(pid_t pgid) {
  if (pgid > 1) ::kill(-pgid, SIGKILL);
}

namespace {

bool read_stat(pid_t pid, ProcInfo& out) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text;
  if (!std::getline(in, text)) return false;
  // pid (comm) state ppid pgrp ...; comm may hold spaces and parentheses: split at the last ')'.
  const auto open = text.find('(');
  const auto close = text.rfind(')');
  if (open == std::string::npos || close == std::string::npos || close < open) return false;
  out.pid = pid;
  out.comm = text.substr(open + 1, close - open - 1);
  std::istringstream rest(text.substr(close + 1));
  long ppid = 0, pgrp = 0;
  rest >> out.state >> ppid >> pgrp;
  out.ppid = static_cast<pid_t>(ppid);
  out.pgid = static_cast<pid_t>(pgrp);
  return true;
}

}  // namespace

std::vector<ProcInfo> processes_in_group_or_child_of(pid_t pgid, pid_t parent) {
  std::vector<ProcInfo> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/proc", ec)) {
    const std::string name = e.path().filename().string();
    if (name.empty() || name.find_first_not_of("0123456789") != std::string::npos) continue;
    ProcInfo p;
    if (!read_stat(static_cast<pid_t>(std::stol(name)), p)) continue;
    if ((pgid > 0 && p.pgid == pgid) || (parent > 0 && p.ppid == parent)) out.push_back(p);
  }
  return out;
}

std::vector<std::string> own_pty_fds() {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/proc/self/fd", ec)) {
    std::error_code ec2;
    const std::string target = fs::read_symlink(e.path(), ec2).string();
    if (target == "/dev/ptmx" || target.rfind("/dev/pts/", 0) == 0) {
      out.push_back("fd " + e.path().filename().string() + " -> " + target);
    }
  }
  return out;
}

std::string describe(const ProcInfo& p) {
  return p.comm + " (pid " + std::to_string(p.pid) + ", ppid " + std::to_string(p.ppid) +
         ", state " + std::string(1, p.state) + ")";
}

}  // namespace chessarm::app::soak
