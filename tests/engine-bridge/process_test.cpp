#include <doctest/doctest.h>

#include <fcntl.h>

#include <cstdlib>
#include <thread>

#include "chessarm/engine/process.hpp"
#include "test_support.hpp"

using namespace chessarm::engine;
using namespace chessarm::engine::test;
using namespace std::chrono_literals;

namespace {

std::unique_ptr<ChildProcess> sh(const std::string& script, ProcessOptions opts = {}) {
  auto p = ChildProcess::spawn("/bin/sh", {"-c", script}, opts);
  REQUIRE(p);
  return std::move(*p);
}

}  // namespace

TEST_CASE("Process: resolve finds names on PATH and in /usr/games, reports missing ones") {
  CHECK(*ChildProcess::resolve("sh") != "");
  const std::string old_path = std::getenv("PATH") ? std::getenv("PATH") : "";
  ::setenv("PATH", "/bin", 1);
  auto sf = ChildProcess::resolve("stockfish");
  ::setenv("PATH", old_path.c_str(), 1);
  REQUIRE(sf);
  CHECK(*sf == "/usr/games/stockfish");
  auto missing = ChildProcess::resolve("no-such-engine-xyz");
  REQUIRE_FALSE(missing);
  CHECK(missing.error().code == ProcessErrorCode::kNotFound);
  CHECK(missing.error().message == "engine 'no-such-engine-xyz' not found on $PATH or in /usr/games");
  CHECK(ChildProcess::resolve("/etc/passwd").error().message ==
        "engine '/etc/passwd' is not an executable file");
}

TEST_CASE("Process: lines, CRLF, EOF, exit status and stderr tail") {
  auto p = sh(R"(printf 'hello\r\nworld\n'; echo oops >&2; printf 'tail'; exit 5)");
  const pid_t pid = p->pid();
  const auto deadline = Clock::now() + 2s;
  CHECK(*p->read_line(deadline) == "hello");
  CHECK(*p->read_line(deadline) == "world");
  CHECK(*p->read_line(deadline) == "tail");  // unterminated last line still delivered
  auto eof = p->read_line(deadline);
  REQUIRE_FALSE(eof);
  CHECK(eof.error().code == ProcessErrorCode::kEof);
  auto st = p->wait_exit(Clock::now() + 1s);
  REQUIRE(st);
  CHECK(st->exited);
  CHECK(st->code == 5);
  CHECK(st->describe() == "exit code 5");
  CHECK(p->stderr_tail() == std::vector<std::string>{"oops"});
  p.reset();
  CHECK(process_gone(pid));
  CHECK(no_children());
}

TEST_CASE("Process: read_line times out on a silent child and the destructor kills it") {
  auto p = sh("sleep 30");
  const pid_t pid = p->pid();
  const auto t0 = Clock::now();
  auto r = p->read_line(Clock::now() + 150ms);
  const double waited = seconds_since(t0);
  REQUIRE_FALSE(r);
  CHECK(r.error().code == ProcessErrorCode::kTimeout);
  CHECK(waited >= 0.14);
  CHECK(waited < 1.0);
  CHECK(p->running());
  p.reset();  // SIGKILL to the group: the shell and its sleep
  CHECK(process_gone(pid));
  CHECK(no_children());
}

TEST_CASE("Process: the child runs in its own process group") {
  auto p = sh("sleep 30");
  CHECK(::getpgid(p->pid()) == p->pid());
  CHECK(::getpgid(p->pid()) != ::getpgrp());
}

TEST_CASE("Process: an over-long line is delivered in pieces of max_line_bytes") {
  ProcessOptions opts;
  opts.max_line_bytes = 10;
  auto p = sh("printf '0123456789abcdefghijXYZ\\nnext\\n'", opts);
  const auto d = Clock::now() + 2s;
  CHECK(*p->read_line(d) == "0123456789");
  CHECK(*p->read_line(d) == "abcdefghij");
  CHECK(*p->read_line(d) == "XYZ");
  CHECK(*p->read_line(d) == "next");
}

TEST_CASE("Process: writing to a child that closed its input fails without SIGPIPE") {
  auto p = sh("exec 0<&-; echo closed; sleep 5");
  REQUIRE(*p->read_line(Clock::now() + 2s) == "closed");
  auto st = p->write_line("uci");
  REQUIRE_FALSE(st);
  CHECK(st.error().code == ProcessErrorCode::kWriteFailed);
  CHECK(st.error().message.find("cannot write to engine") != std::string::npos);
}

TEST_CASE("Process: a stderr flood neither blocks the reader nor grows without bound") {
  ProcessOptions opts;
  opts.stderr_tail_lines = 3;
  auto p = sh("while :; do echo spam >&2; done", opts);
  const auto t0 = Clock::now();
  auto r = p->read_line(Clock::now() + 200ms);
  CHECK(r.error().code == ProcessErrorCode::kTimeout);
  CHECK(seconds_since(t0) < 1.0);
  const auto tail = p->stderr_tail();
  CHECK(tail.size() <= 4);
  CHECK(tail.front() == "spam");
}

TEST_CASE("Process: shutdown escalates quit -> SIGTERM -> SIGKILL for a child ignoring both") {
  auto p = ChildProcess::spawn(fault_engine(), {"hang_uci"});
  REQUIRE(p);
  const pid_t pid = (*p)->pid();
  // Its answer to `uci` proves it has already set SIGTERM to ignored.
  REQUIRE((*p)->write_line("uci"));
  REQUIRE(*(*p)->read_line(Clock::now() + 5s) == "id name Hang");
  const auto t0 = Clock::now();
  const ExitStatus st = (*p)->shutdown("quit", 100ms, 100ms);
  CHECK(seconds_since(t0) < 1.0);
  CHECK_FALSE(st.exited);
  CHECK(st.signal == SIGKILL);
  CHECK(st.describe() == "killed by signal 9 (SIGKILL)");
  p->reset();
  CHECK(process_gone(pid));
  CHECK(no_children());
}

TEST_CASE("Process: killing the group also kills the engine's own children") {
  TempFile pidfile("grandchild");
  auto p = ChildProcess::spawn(fault_engine(), {"fork", pidfile.path});
  REQUIRE(p);
  pid_t grandchild = 0;
  for (int i = 0; i < 200 && grandchild == 0; ++i) {
    std::this_thread::sleep_for(5ms);
    const std::string text = read_file(pidfile.path);
    if (!text.empty() && text.back() == '\n') grandchild = std::stoi(text);
  }
  REQUIRE(grandchild > 0);
  CHECK_FALSE(process_gone(grandchild));
  (*p)->kill_now();
  for (int i = 0; i < 100 && !process_gone(grandchild); ++i) std::this_thread::sleep_for(5ms);
  CHECK(process_gone(grandchild));
  p->reset();
  CHECK(no_children());
}

TEST_CASE("Process: a crash is reported with the signal") {
  auto p = sh("kill -SEGV $$");
  auto r = p->read_line(Clock::now() + 2s);
  CHECK(r.error().code == ProcessErrorCode::kEof);
  auto st = p->wait_exit(Clock::now() + 1s);
  REQUIRE(st);
  CHECK_FALSE(st->exited);
  CHECK(st->signal == SIGSEGV);
  CHECK(st->describe() == "killed by signal 11 (SIGSEGV)");
}

TEST_CASE("Process: descriptors of the host without O_CLOEXEC do not leak into the engine") {
  const int fd = ::open("/dev/null", O_RDONLY);  // deliberately without O_CLOEXEC
  REQUIRE(fd > 2);
  auto p = sh("if [ -e /proc/$$/fd/" + std::to_string(fd) + " ]; then echo leaked; else echo closed; fi");
  CHECK(*p->read_line(Clock::now() + 2s) == "closed");
  ::close(fd);
}
