// Planner benchmarks: planning time per chess move over a full game (median, p99, max) and
// arm time per plain move at the AR4's 60 deg/s, 30 deg/s^2 (docs/planner.md).
//
// The game is Morphy vs Duke of Brunswick and Count Isouard, Paris 1858 ("the Opera game"):
// 33 plies with 14 captures (the tray fills up), queenside castling and a mate.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <vector>

#include "chessarm/board/notation.hpp"
#include "chessarm/planner/planner.hpp"

using namespace chessarm;

namespace {

constexpr const char* kOperaGame[] = {
    "e2e4", "e7e5", "g1f3", "d7d6", "d2d4", "c8g4", "d4e5", "g4f3", "d1f3", "d6e5", "f1c4",
    "g8f6", "f3b3", "d8e7", "b1c3", "c7c6", "c1g5", "b7b5", "c3b5", "c6b5", "c4b5", "b8d7",
    "e1c1", "a8d8", "d1d7", "d8d7", "h1d1", "e7e6", "b5d7", "f6d7", "b3b8", "d7b8", "d1d8"};

// CPU time of this thread [s]: the machine is shared, wall time includes other processes.
double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const double idx = p * (static_cast<double>(v.size()) - 1);
  const auto lo = static_cast<std::size_t>(idx);
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (idx - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

// Plans every move of the game from the arm's state after the previous one, with the tray
// filling up; returns per-move planning times [s] and arm times [s].
void play_game(std::vector<double>& plan_s, std::vector<double>& cpu_s, std::vector<double>& arm_s,
               int& rrt_moves) {
  planner::PlannerConfig config = planner::default_planner_config();
  config.tray_occupancy.assign(config.board.tray_slots_B.size(), std::nullopt);
  auto home = planner::home_configuration(config);
  if (!home) throw std::runtime_error(home.error().message);
  Eigen::VectorXd q = *home;
  board::Position pos = board::Position::start();
  for (const char* text : kOperaGame) {
    auto move = board::parse_uci(pos, text);
    if (!move) throw std::runtime_error(std::string("bad move ") + text);
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = thread_cpu_s();
    auto plan = planner::plan_move(config, pos, *move, q);
    cpu_s.push_back(thread_cpu_s() - c0);
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!plan) throw std::runtime_error(std::string(text) + ": " + plan.error().message);
    plan_s.push_back(dt);
    arm_s.push_back(plan->total_arm_time_s);
    bool rrt = false;
    for (const auto& s : plan->steps) rrt = rrt || s.used_rrt;
    rrt_moves += rrt ? 1 : 0;
    const auto info = pos.classify(*move);
    for (int slot : plan->tray_slots_used) {
      config.tray_occupancy[slot] = info.captured ? *info.captured : info.moved;
    }
    q = plan->q_end;
    pos = pos.play(*move);
  }
}

void BM_PlanFullGame(benchmark::State& state) {
  std::vector<double> plan_s, cpu_s, arm_s;
  int rrt_moves = 0;
  for (auto _ : state) {
    plan_s.clear();
    cpu_s.clear();
    arm_s.clear();
    rrt_moves = 0;
    play_game(plan_s, cpu_s, arm_s, rrt_moves);
  }
  state.counters["cpu_median_ms"] = 1e3 * percentile(cpu_s, 0.5);
  state.counters["cpu_p99_ms"] = 1e3 * percentile(cpu_s, 0.99);
  state.counters["cpu_max_ms"] = 1e3 * *std::max_element(cpu_s.begin(), cpu_s.end());
  state.counters["moves"] = static_cast<double>(plan_s.size());
  state.counters["plan_median_ms"] = 1e3 * percentile(plan_s, 0.5);
  state.counters["plan_p99_ms"] = 1e3 * percentile(plan_s, 0.99);
  state.counters["plan_max_ms"] = 1e3 * *std::max_element(plan_s.begin(), plan_s.end());
  state.counters["arm_median_s"] = percentile(arm_s, 0.5);
  state.counters["arm_max_s"] = *std::max_element(arm_s.begin(), arm_s.end());
  state.counters["rrt_moves"] = rrt_moves;
}
BENCHMARK(BM_PlanFullGame)->Unit(benchmark::kMillisecond)->Iterations(3);

// One plain (non-capture) move from the rest pose back to the rest pose: the wall/CPU time is
// the planning time, the arm time a counter. 0-3: white moves from the start position; 4-7:
// black replies to 1.e4 (the arm sits behind rank 8 and plays black).
void BM_PlainMove(benchmark::State& state) {
  const planner::PlannerConfig config = planner::default_planner_config();
  const auto home = planner::home_configuration(config);
  const board::Position start = board::Position::start();
  const board::Position after_e4 = start.play(*board::parse_uci(start, "e2e4"));
  const char* moves[] = {"e2e4", "g1f3", "b1c3", "h2h4", "e7e5", "g8f6", "b8c6", "d7d6"};
  const int k = static_cast<int>(state.range(0));
  const board::Position& pos = k < 4 ? start : after_e4;
  const auto move = *board::parse_uci(pos, moves[k]);
  auto first = planner::plan_move(config, pos, move, *home);
  if (!first) {
    state.SkipWithError(first.error().message.c_str());
    return;
  }
  const double arm = first->total_arm_time_s;
  for (auto _ : state) {
    auto plan = planner::plan_move(config, pos, move, *home);
    benchmark::DoNotOptimize(plan);
  }
  state.SetLabel(moves[k]);
  state.counters["arm_time_s"] = arm;
}
BENCHMARK(BM_PlainMove)->DenseRange(0, 7)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
