#pragma once
// Runs a `chessarm` subcommand in-process with stdout and stderr captured (shared by the CLI
// tests of tests/app). Exception-safe: the streams are restored also when the command throws
// (usage errors propagate to the caller, as they do to main()).
#include <unistd.h>

#include <cstdio>
#include <string>

#include "commands/commands.hpp"

namespace chessarm::test {

struct Run {
  int rc = 0;
  std::string out;
  std::string err;
};

inline std::string drain(FILE* f) {
  std::string s;
  std::rewind(f);
  char buf[4096];
  size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) s.append(buf, n);
  return s;
}

inline Run run(int (*cmd)(const chessarm::app::Args&), const chessarm::app::Args& args) {
  std::fflush(stdout);
  std::fflush(stderr);
  struct Capture {
    FILE* out = std::tmpfile();
    FILE* err = std::tmpfile();
    int saved_out = dup(1);
    int saved_err = dup(2);
    Capture() {
      dup2(fileno(out), 1);
      dup2(fileno(err), 2);
    }
    void restore() {
      if (saved_out < 0) return;
      std::fflush(stdout);
      std::fflush(stderr);
      dup2(saved_out, 1);
      dup2(saved_err, 2);
      close(saved_out);
      close(saved_err);
      saved_out = saved_err = -1;
    }
    ~Capture() {
      restore();
      std::fclose(out);
      std::fclose(err);
    }
  } capture;
  Run r;
  r.rc = cmd(args);
  capture.restore();
  r.out = drain(capture.out);
  r.err = drain(capture.err);
  return r;
}

}  // namespace chessarm::test
