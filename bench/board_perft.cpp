// Perft speed of chessarm::board against Stockfish's `go perft` (Debian's /usr/games/stockfish)
// on the same positions in the same run. Both count leaves in bulk at depth 1.
//
// Each iteration runs our perft in-process and then Stockfish's over a pipe to one persistent
// Stockfish process (so its start-up and NNUE loading are not counted). Counters:
//   nps        our nodes per second        sf_nps   Stockfish's (wall time of the exchange)
//   ratio      nps / sf_nps (goal: >= 0.5)
//   ratio_cpu  the same from CPU time (ours: this thread; Stockfish: utime+stime of its process
//              from /proc/PID/stat, 10 ms ticks) -- robust when other jobs share the cores
#include <benchmark/benchmark.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "chessarm/board/perft.hpp"
#include "chessarm/board/position.hpp"

namespace {

using chessarm::board::Position;

class Stockfish {
 public:
  Stockfish() {
    int to_child[2];
    int from_child[2];
    if (pipe(to_child) != 0 || pipe(from_child) != 0) throw std::runtime_error("pipe failed");
    pid_ = fork();
    if (pid_ == 0) {
      dup2(to_child[0], 0);
      dup2(from_child[1], 1);
      close(to_child[1]);
      close(from_child[0]);
      execl("/usr/games/stockfish", "stockfish", static_cast<char*>(nullptr));
      _exit(127);
    }
    close(to_child[0]);
    close(from_child[1]);
    in_ = fdopen(to_child[1], "w");
    out_ = fdopen(from_child[0], "r");
    send("uci\nsetoption name Threads value 1\nisready\n");
    wait_for("readyok");
  }
  ~Stockfish() {
    send("quit\n");
    std::fclose(in_);
    std::fclose(out_);
    waitpid(pid_, nullptr, 0);
  }
  Stockfish(const Stockfish&) = delete;
  Stockfish& operator=(const Stockfish&) = delete;

  /// CPU seconds (user + system) the Stockfish process has used so far.
  double cpu_seconds() const {
    std::ifstream in("/proc/" + std::to_string(pid_) + "/stat");
    std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::istringstream fields(stat.substr(stat.rfind(')') + 2));
    std::string f;
    unsigned long long utime = 0;
    unsigned long long stime = 0;
    for (int i = 3; i <= 15 && fields >> f; ++i) {
      if (i == 14) utime = std::stoull(f);
      if (i == 15) stime = std::stoull(f);
    }
    return static_cast<double>(utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
  }

  /// Runs `go perft depth` on the FEN; returns the node count.
  uint64_t perft(const std::string& fen, int depth) {
    send("position fen " + fen + "\ngo perft " + std::to_string(depth) + "\n");
    const std::string line = wait_for("Nodes searched:");
    return std::stoull(line.substr(line.find(':') + 1));
  }

 private:
  void send(const std::string& s) {
    std::fputs(s.c_str(), in_);
    std::fflush(in_);
  }
  std::string wait_for(const std::string& prefix) {
    char buf[4096];
    while (std::fgets(buf, sizeof buf, out_) != nullptr) {
      if (std::string(buf).rfind(prefix, 0) == 0) return buf;
    }
    throw std::runtime_error("stockfish closed its output before '" + prefix + "'");
  }

  pid_t pid_ = -1;
  FILE* in_ = nullptr;
  FILE* out_ = nullptr;
};

Stockfish& stockfish() {
  static Stockfish sf;
  return sf;
}

void BM_PerftVsStockfish(benchmark::State& state, const char* fen, int depth) {
  const Position pos = Position::from_fen(fen).value();
  uint64_t ours_nodes = 0;
  uint64_t sf_nodes = 0;
  double ours_s = 0.0;
  double sf_s = 0.0;
  double ours_cpu = 0.0;
  double sf_cpu = 0.0;
  auto thread_cpu = [] {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  };
  for (auto _ : state) {
    const double c0 = thread_cpu();
    auto t0 = std::chrono::steady_clock::now();
    const uint64_t n = chessarm::board::perft(pos, depth);
    auto t1 = std::chrono::steady_clock::now();
    ours_cpu += thread_cpu() - c0;
    benchmark::DoNotOptimize(n);
    const double s0 = stockfish().cpu_seconds();
    const uint64_t m = stockfish().perft(fen, depth);
    auto t2 = std::chrono::steady_clock::now();
    sf_cpu += stockfish().cpu_seconds() - s0;
    if (n != m) {
      state.SkipWithError("node counts differ from Stockfish");
      break;
    }
    const double dt = std::chrono::duration<double>(t1 - t0).count();
    state.SetIterationTime(dt);
    ours_s += dt;
    sf_s += std::chrono::duration<double>(t2 - t1).count();
    ours_nodes += n;
    sf_nodes += m;
  }
  if (ours_s > 0 && sf_s > 0) {
    const double nps = static_cast<double>(ours_nodes) / ours_s;
    const double sf_nps = static_cast<double>(sf_nodes) / sf_s;
    state.counters["nps"] = nps;
    state.counters["sf_nps"] = sf_nps;
    state.counters["ratio"] = nps / sf_nps;
    state.counters["nodes"] = static_cast<double>(ours_nodes) / static_cast<double>(state.iterations());
    if (sf_cpu > 0 && ours_cpu > 0) {
      state.counters["ratio_cpu"] =
          (static_cast<double>(ours_nodes) / ours_cpu) / (static_cast<double>(sf_nodes) / sf_cpu);
    }
  }
}

// Chess Programming Wiki "Perft Results" positions 1, 2, 3, 5.
BENCHMARK_CAPTURE(BM_PerftVsStockfish, start_d5,
                  "rnbqkbnr/pppppppp/8/8/8/8/PPPPPPPP/RNBQKBNR w KQkq - 0 1", 5)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PerftVsStockfish, kiwipete_d4,
                  "r3k2r/p1ppqpb1/bn2pnp1/3PN3/1p2P3/2N2Q1p/PPPBBPPP/R3K2R w KQkq - 0 1", 4)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PerftVsStockfish, endgame_d6, "8/2p5/3p4/KP5r/1R3p1k/8/4P1P1/8 w - - 0 1", 6)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PerftVsStockfish, talkchess_d4,
                  "rnbq1k1r/pp1Pbppp/2p5/8/2B5/8/PPP1NnPP/RNBQK2R w KQ - 1 8", 4)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

void BM_LegalMoves(benchmark::State& state) {
  const Position pos =
      Position::from_fen("r3k2r/p1ppqpb1/bn2pnp1/3PN3/1p2P3/2N2Q1p/PPPBBPPP/R3K2R w KQkq - 0 1")
          .value();
  for (auto _ : state) benchmark::DoNotOptimize(pos.legal_moves());
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_LegalMoves);

}  // namespace

BENCHMARK_MAIN();
