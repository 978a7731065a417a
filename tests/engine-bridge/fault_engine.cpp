// A deliberately misbehaving UCI engine for the bridge's fault tests (issue 3).
//
//   fault_engine MODE [ARG]     (or FAULT_ENGINE_MODE / FAULT_ENGINE_ARG in the environment)
//
// It knows no chess: every legal-looking answer is "e2e4", so tests use the start position.
// Modes:
//   ok             well-behaved: answers uci/isready, "bestmove e2e4" after a few infos
//   hang_uci       prints an id line, never "uciok"; ignores quit and SIGTERM (forces SIGKILL)
//   crash_start    writes to stderr and exits with code 3 before answering anything
//   no_readyok     handshake ok, never answers isready
//   hang           handshake ok; after "go" answers nothing, ignores stop and quit
//   exit_mid       after "go" prints two infos and an stderr line, then exits with code 7
//   segv_mid       after "go" prints an info, then dies by SIGSEGV
//   garbage        junk on every occasion (banners, blank lines, \r\n, binary bytes, bogus
//                  options and info fields, an illegal pv move), then "bestmove e2e4"
//   bestmove TEXT  after "go" answers "bestmove TEXT" (e.g. a1a1, e2e5, 0000, "(none)")
//   ignore_limits  ignores depth/nodes/movetime (searches "forever") but obeys stop
//   ignore_stop    prints infos forever, ignores stop
//   flood          after "go" floods info lines as fast as it can, ignores stop
//   flood_obey     floods like flood, but answers stop with "bestmove e2e4"
//   fork FILE      like hang, and forks a sleeping grandchild whose pid goes to FILE
//   ponder [MOVE]  after "go ponder" waits: ponderhit -> info + "bestmove MOVE", stop ->
//                  "bestmove MOVE" (MOVE defaults to e2e4); a plain "go" answers e2e4
// Every mode except hang_uci/crash_start answers uci with id + options:
//   Hash (spin 1..1024), Style (combo Solid/Normal/Risky), Ponder (check), MultiPV (spin 1..4)

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <mutex>
#include <string>
#include <thread>

namespace {

std::mutex out_mu;
void say(const std::string& s) {
  std::lock_guard<std::mutex> lock(out_mu);
  std::fwrite(s.data(), 1, s.size(), stdout);
  std::fputc('\n', stdout);
  std::fflush(stdout);
}

void sleep_ms(int ms) { std::this_thread::sleep_for(std::chrono::milliseconds(ms)); }

[[noreturn]] void sleep_forever() {
  while (true) sleep_ms(1000);
}

void handshake(const std::string& mode) {
  if (mode == "garbage") {
    say("Garbage Engine 0.1 by nobody");
    say("");
    say("\x01\x02\xff\xfe binary junk");
  }
  say("id name Fault " + mode);
  say("id author chessarm tests");
  say("option name Hash type spin default 16 min 1 max 1024");
  say("option name Style type combo default Normal var Solid var Normal var Risky");
  say("option name Ponder type check default false");
  say("option name MultiPV type spin default 1 min 1 max 4");
  if (mode == "garbage") {
    say("option name Broken type spin default x min 1 max 2");
    say("option type check");
    say("option name Weird  Spaces   type string default two  words here\r");
  }
  say("uciok");
}

}  // namespace

int main(int argc, char** argv) {
  // Mode and argument from argv, else from $FAULT_ENGINE_MODE / $FAULT_ENGINE_ARG (for runs
  // through `chessarm engine --engine PATH`, which passes no arguments).
  const char* env_mode = std::getenv("FAULT_ENGINE_MODE");
  const char* env_arg = std::getenv("FAULT_ENGINE_ARG");
  const std::string mode = argc > 1 ? argv[1] : (env_mode ? env_mode : "ok");
  const std::string arg = argc > 2 ? argv[2] : (env_arg ? env_arg : "");
  std::atomic<bool> stop_requested{false};
  bool pondering = false;
  const std::string ponder_answer = arg.empty() ? "e2e4" : arg;
  std::thread worker;

  if (mode == "crash_start") {
    std::fprintf(stderr, "fault_engine: cannot load network file nn-missing.nnue\n");
    std::fprintf(stderr, "fault_engine: giving up\n");
    return 3;
  }
  if (mode == "hang_uci") signal(SIGTERM, SIG_IGN);
  if (mode == "fork") {
    const pid_t child = fork();
    if (child == 0) sleep_forever();
    std::ofstream(arg) << child << "\n";
  }

  auto join = [&] {
    if (worker.joinable()) worker.join();
  };

  std::string line;
  while (std::getline(std::cin, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string cmd = line.substr(0, line.find(' '));
    if (cmd == "uci") {
      if (mode == "hang_uci") {
        say("id name Hang");
        continue;
      }
      handshake(mode);
    } else if (cmd == "isready") {
      if (mode == "no_readyok") continue;
      if (mode == "garbage") say("info string   ready soon  ");
      say("readyok");
    } else if (cmd == "quit") {
      if (mode == "hang_uci" || mode == "hang" || mode == "fork" || mode == "ignore_stop" || mode == "flood") continue;
      stop_requested = true;
      join();
      return 0;
    } else if (cmd == "stop") {
      if (mode == "hang" || mode == "fork" || mode == "ignore_stop" || mode == "flood") continue;
      stop_requested = true;
      join();
      if (mode == "ponder" && pondering) {
        pondering = false;
        say("bestmove " + ponder_answer);
      }
    } else if (cmd == "ponderhit") {
      if (mode == "ponder" && pondering) {
        pondering = false;
        say("info depth 3 score cp 30 time 5 nodes 300 pv " + ponder_answer);
        say("bestmove " + ponder_answer);
      }
    } else if (cmd == "go") {
      join();
      stop_requested = false;
      const bool ponder = line.find(" ponder") != std::string::npos;
      if (mode == "ok") {
        say("info depth 1 seldepth 1 score cp 20 nodes 20 nps 20000 time 1 pv e2e4");
        say("info depth 2 seldepth 2 score cp 25 nodes 60 nps 60000 time 1 pv e2e4 e7e5");
        say("bestmove e2e4 ponder e7e5");
      } else if (mode == "hang" || mode == "fork") {
        // nothing
      } else if (mode == "exit_mid") {
        say("info depth 1 score cp 10 pv e2e4");
        say("info depth 2 score cp 12 pv e2e4 e7e5");
        std::fprintf(stderr, "fault_engine: out of memory in search\n");
        std::fflush(stderr);
        std::_Exit(7);
      } else if (mode == "segv_mid") {
        say("info depth 1 score cp 10 pv e2e4");
        std::fprintf(stderr, "fault_engine: about to crash\n");
        std::fflush(stderr);
        signal(SIGSEGV, SIG_DFL);  // die at once, even when a sanitizer handler is installed
        raise(SIGSEGV);
      } else if (mode == "garbage") {
        say("");
        say("   ");
        say("info depth  3   seldepth 5 bogus 17 score   cp  15 upperbound nodes 99 "
            "time 2 wibble pv e2e4 e7e5\r");
        say("info multipv 1 depth 4 score cp notanumber pv e2e4 e2e5 e7e5");
        say("\xff\xfe\xfd");
        say("random text from the engine");
        say("info string this is a string with pv and score words");
        say("bestmoves are overrated");
        say("bestmove    e2e4    ponder   e7e5  \r");
      } else if (mode == "bestmove") {
        say("info depth 1 score cp 0 pv " + arg);
        say("bestmove " + arg);
      } else if (mode == "ponder") {
        if (!ponder) {
          say("info depth 1 score cp 20 pv e2e4");
          say("bestmove e2e4 ponder e7e5");
          continue;
        }
        pondering = true;
        say("info depth 1 score cp 20 pv e2e4 e7e5");
      } else if (mode == "ignore_limits" || mode == "ignore_stop" || mode == "flood" ||
                 mode == "flood_obey") {
        const bool flood = mode == "flood" || mode == "flood_obey";
        const bool obey = mode == "ignore_limits" || mode == "flood_obey";
        worker = std::thread([&, flood, obey] {
          long long n = 0;
          while (!(obey && stop_requested)) {
            ++n;
            say("info depth " + std::to_string(n % 100 + 1) + " score cp " +
                std::to_string(n % 50) + " nodes " + std::to_string(n * 1000) +
                " pv e2e4 e7e5 g1f3 b8c6 f1b5");
            if (!flood) sleep_ms(10);
          }
          say("bestmove e2e4");
        });
      } else {
        say("bestmove e2e4");
      }
    }
  }
  stop_requested = true;
  join();
  return 0;
}
