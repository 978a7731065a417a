// Engine bridge overhead (issue 3, "Measurements"), against the real Debian Stockfish.
//
//   BM_GoDepth1Overhead   time from writing `go depth 1` to holding a validated move, minus the
//                         engine's own reported search time (`info time`, ms resolution).
//                         Manual time = that overhead; counters give the raw parts.
//   BM_ColdStartToReadyok spawn + `uci` handshake (all option lines) + `isready` -> `readyok`.
//   BM_ParseInfoLine      the parser alone on a typical Stockfish info line.
//
// Run: build-<you>/bin/bench_engine_bridge  (needs /usr/games/stockfish)

#include <benchmark/benchmark.h>

#include <chrono>
#include <vector>

#include "chessarm/board/position.hpp"
#include "chessarm/engine/engine.hpp"
#include "chessarm/engine/uci.hpp"

namespace {

using namespace chessarm;

engine::EngineConfig config() {
  engine::EngineConfig c;
  c.engine = "/usr/games/stockfish";
  c.options = {{"Threads", "1"}, {"Hash", "16"}};
  return c;
}

void BM_GoDepth1Overhead(benchmark::State& state) {
  engine::Engine eng;
  if (auto st = eng.start(config()); !st) {
    state.SkipWithError(st.error().message.c_str());
    return;
  }
  const board::Position start = board::Position::start();
  const std::vector<board::Move> none;
  engine::Limits limits;
  limits.depth = 1;
  double wall_us = 0.0;
  double engine_us = 0.0;
  double overhead_us_sum = 0.0;
  for (auto _ : state) {
    auto r = eng.best_move(start, none, limits);
    if (!r) {
      state.SkipWithError(r.error().message.c_str());
      return;
    }
    const auto wall = static_cast<double>(r->wall_time.count());
    const double reported = 1000.0 * static_cast<double>(r->engine_time_ms.value_or(0));
    const double overhead = std::max(0.0, wall - reported);
    wall_us += wall;
    engine_us += reported;
    overhead_us_sum += overhead;
    state.SetIterationTime(overhead * 1e-6);
  }
  const auto n = static_cast<double>(state.iterations());
  state.counters["wall_us"] = wall_us / n;
  state.counters["engine_reported_us"] = engine_us / n;
  state.counters["overhead_us"] = overhead_us_sum / n;
}
BENCHMARK(BM_GoDepth1Overhead)->UseManualTime()->Unit(benchmark::kMicrosecond);

void BM_ColdStartToReadyok(benchmark::State& state) {
  for (auto _ : state) {
    engine::Engine eng;
    const auto t0 = std::chrono::steady_clock::now();
    auto st = eng.start(config());
    const auto t1 = std::chrono::steady_clock::now();
    if (!st) {
      state.SkipWithError(st.error().message.c_str());
      return;
    }
    state.SetIterationTime(std::chrono::duration<double>(t1 - t0).count());
    eng.shutdown();
  }
}
BENCHMARK(BM_ColdStartToReadyok)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(10);

void BM_ParseInfoLine(benchmark::State& state) {
  const std::string line =
      "info depth 18 seldepth 24 multipv 1 score cp 31 wdl 62 915 23 nodes 412345 nps 1234567 "
      "hashfull 210 tbhits 0 time 334 pv e2e4 e7e5 g1f3 b8c6 f1b5 a7a6 b5a4 g8f6 e1g1 f8e7";
  for (auto _ : state) {
    auto info = engine::parse_info(line);
    benchmark::DoNotOptimize(info);
  }
}
BENCHMARK(BM_ParseInfoLine);

}  // namespace

BENCHMARK_MAIN();
