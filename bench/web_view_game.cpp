// Game wall time with and without the web view (docs/play.md "Web view"): the real `chessarm
// play` binary plays the same short game (the 8-ply mating endgame, --nodes 20000 --speed 3,
// one saved hand-eye calibration) plain, and with --web and a reader that follows the event
// stream and fetches every camera frame as the page does. One game per repetition;
// --benchmark_enable_random_interleaving alternates the two variants. A game takes ~20 s, so
// these cases exist only when CHESSARM_BENCH_GAME=1 (the smoke run of bench_web_view stays fast):
//   CHESSARM_BENCH_GAME=1 build/bin/bench_web_view --benchmark_filter=Game
//     --benchmark_repetitions=3 --benchmark_enable_random_interleaving=true
#include <benchmark/benchmark.h>
#include <httplib.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "chessarm/test/files.hpp"
#include "chessarm/test/process.hpp"

namespace {

namespace fs = std::filesystem;

using chessarm::test::slurp;
using chessarm::test::wait_exit;

pid_t spawn(const std::vector<std::string>& args, const fs::path& out) {
  return chessarm::test::spawn(CHESSARM_EXE, args, out);
}

/// A folder with one hand-eye calibration for all games (made once, ~20-30 s).
const fs::path& bench_dir() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("chessarm_bench_web_" + std::to_string(::getpid()));
    fs::create_directories(d);
    const pid_t pid = spawn({"calibrate", "hand-eye", "--out",
                             (d / "hand_eye.yaml").string(), "--speed", "3"},
                            d / "calibrate.out");
    if (wait_exit(pid) != 0) throw std::runtime_error("hand-eye calibration failed: " + slurp(d / "calibrate.out"));
    return d;
  }();
  return dir;
}

/// Follows /api/events and fetches /api/frame.jpg after every "frame" event, until the server
/// goes away. Counts the bytes it received.
void follow(const std::string& host, int port, std::atomic<long>* bytes) {
  httplib::Client events(host, port);
  httplib::Client frames(host, port);
  events.set_read_timeout(5, 0);
  std::string pending;
  (void)events.Get("/api/events", [&](const char* data, std::size_t n) {
    *bytes += static_cast<long>(n);
    pending.append(data, n);
    for (std::size_t at; (at = pending.find("\n\n")) != std::string::npos;) {
      if (pending.substr(0, at).find("\nevent: frame\n") != std::string::npos) {
        if (auto r = frames.Get("/api/frame.jpg")) *bytes += static_cast<long>(r->body.size());
      }
      pending.erase(0, at + 2);
    }
    return true;
  });
}

void BM_GameWallTime(benchmark::State& state) {
  const bool web = state.range(0) != 0;
  const fs::path& dir = bench_dir();
  long bytes_seen = 0;
  for (auto _ : state) {
    const fs::path game = dir / ("game_" + std::to_string(::getpid()) + (web ? "_web" : "_plain"));
    fs::remove_all(game);
    std::vector<std::string> args = {"play", "--game-dir", game.string(),
                                     "--nodes", "20000", "--speed", "3", "--quiet", "--fen",
                                     "8/8/8/8/8/4k3/6P1/q6K w - - 0 1"};
    if (web) args.insert(args.end(), {"--web", "0"});
    const fs::path out = dir / "play.out";
    fs::remove(out);  // the URL is read from it: never the previous game's
    const auto t0 = std::chrono::steady_clock::now();
    const pid_t pid = spawn(args, out);
    std::thread reader;
    std::atomic<long> bytes{0};
    if (web) {
      const std::regex url(R"(web: http://([0-9.]+):(\d+)/)");
      std::smatch m;
      std::string text;
      while (!std::regex_search(text = slurp(out), m, url)) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      reader = std::thread(follow, m[1].str(), std::stoi(m[2].str()), &bytes);
    }
    const int rc = wait_exit(pid);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (reader.joinable()) reader.join();
    if (rc != 0) {
      state.SkipWithError(("chessarm play exited " + std::to_string(rc) + ": " + slurp(out)).c_str());
      break;
    }
    state.SetIterationTime(wall);
    bytes_seen = bytes;
  }
  state.counters["reader_bytes"] = static_cast<double>(bytes_seen);
}

// Registered only on request (one game per iteration).
const bool kRegistered = [] {
  if (std::getenv("CHESSARM_BENCH_GAME") == nullptr) return false;
  benchmark::RegisterBenchmark("BM_GameWallTime/plain", BM_GameWallTime)
      ->Arg(0)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);
  benchmark::RegisterBenchmark("BM_GameWallTime/web", BM_GameWallTime)
      ->Arg(1)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);
  return true;
}();

}  // namespace
