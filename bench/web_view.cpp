// The web view's cost on the play loop's thread (docs/play.md "Web view"): what LiveState does
// per event (a frame with its 1280x720 image, a plan's tool path, a ply, a streamer cycle) and
// what an HTTP reader costs (the state as JSON, the frame as JPEG). The page's weight (bytes
// of every file it loads) is reported as counters of BM_PageWeight.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "chessarm/board/notation.hpp"
#include "config/app_config.hpp"
#include "web/live_state.hpp"
#include "web/server.hpp"

using namespace chessarm::app;
using namespace chessarm::app::web;

namespace {

chessarm::vision::CameraModel camera() {
  return *chessarm::vision::CameraModel::load(resolve_data_path("assets/cameras/sim_1280x720.yaml"));
}

// A plan of 6 steps with two 8 s motions sampled at 100 Hz (a typical move's size).
std::shared_ptr<chessarm::planner::MovePlan> plan() {
  auto p = std::make_shared<chessarm::planner::MovePlan>();
  using K = chessarm::planner::PlanStep::Kind;
  for (int m = 0; m < 2; ++m) {
    chessarm::arm::JointTrajectory t;
    for (int i = 0; i <= 800; ++i) {
      Eigen::VectorXd q = Eigen::VectorXd::Constant(6, 0.3 * std::sin(i * 0.004 + m));
      t.points.push_back({i * 0.01, q, Eigen::VectorXd::Zero(6), Eigen::VectorXd::Zero(6)});
    }
    p->steps.push_back({K::kGripper, "open", {}, 0.02, false, 0.0, false, {}});
    p->steps.push_back({K::kMotion, "transfer", t, 0.0, false, 0.0, false, {}});
    p->steps.push_back({K::kGripper, "close", {}, 0.012, true, 0.0, false, {}});
  }
  p->total_arm_time_s = 16;
  return p;
}

FrameRead frame() {
  FrameRead f;
  f.image = cv::Mat(720, 1280, CV_8UC3, cv::Scalar(90, 120, 140));
  cv::randu(f.image, cv::Scalar::all(0), cv::Scalar::all(255));
  f.squares = chessarm::vision::SquareObservations::from_position(chessarm::board::Position::start());
  Eigen::Isometry3d X_CB = Eigen::Isometry3d::Identity();
  X_CB.translation() = Eigen::Vector3d(-0.2, -0.1, 0.6);
  f.X_CB = X_CB.matrix();
  f.world_pieces = chessarm::vision::SceneDescription::from_position(chessarm::board::Position::start()).pieces;
  return f;
}

void BM_OnFrame(benchmark::State& state) {
  LiveState live({}, camera());
  const FrameRead f = frame();
  for (auto _ : state) live.on_event(f);
}
BENCHMARK(BM_OnFrame)->Unit(benchmark::kMicrosecond);

void BM_OnPlan(benchmark::State& state) {
  LiveState live({}, camera());
  PlanReady p{2, "move", "arm plays e5", "e7e5", plan(), Eigen::VectorXd::Zero(6)};
  for (auto _ : state) live.on_event(p);
}
BENCHMARK(BM_OnPlan)->Unit(benchmark::kMicrosecond);

void BM_OnPly(benchmark::State& state) {
  LiveState live({}, camera());
  live.on_event(frame());
  PlyRecorded r;
  const auto start = chessarm::board::Position::start();
  r.after = start.play(*chessarm::board::parse_uci(start, "e2e4"));
  r.entry = {1, "e2e4", "e4", r.after.to_fen(), "person", {}, {}, {}};
  for (auto _ : state) live.on_event(r);
}
BENCHMARK(BM_OnPly)->Unit(benchmark::kMicrosecond);

// A streamer cycle: throttled to one arm message per 50 ms, so most cycles only compare a time.
void BM_OnCycleThrottled(benchmark::State& state) {
  LiveState live({}, camera());
  chessarm::arm::driver::StreamCycle c;
  c.q_measured = Eigen::VectorXd::Constant(6, 0.2);
  for (auto _ : state) live.on_cycle(c);
}
BENCHMARK(BM_OnCycleThrottled);

// A cycle that is sent: the body poses of the arm and the message.
void BM_OnCycleSent(benchmark::State& state) {
  LiveState live({}, camera());
  live.arm_period = std::chrono::milliseconds(0);
  chessarm::arm::driver::StreamCycle c;
  c.q_measured = Eigen::VectorXd::Constant(6, 0.2);
  for (auto _ : state) live.on_cycle(c);
}
BENCHMARK(BM_OnCycleSent)->Unit(benchmark::kMicrosecond);

void BM_StateJson(benchmark::State& state) {
  LiveState live({}, camera());
  live.on_event(frame());
  live.on_event(PlanReady{2, "move", "arm plays e5", "e7e5", plan(), Eigen::VectorXd::Zero(6)});
  std::size_t bytes = 0;
  for (auto _ : state) bytes = live.state().dump().size();
  state.counters["bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_StateJson)->Unit(benchmark::kMicrosecond);

// The reader's JPEG of a new frame (encoded on the HTTP thread, cached until the next frame).
void BM_FrameJpeg(benchmark::State& state) {
  LiveState live({}, camera());
  const FrameRead f = frame();
  std::size_t bytes = 0;
  for (auto _ : state) {
    state.PauseTiming();
    live.on_event(f);
    state.ResumeTiming();
    bytes = live.frame_jpeg().size();
  }
  state.counters["bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_FrameJpeg)->Unit(benchmark::kMillisecond);

void BM_PageWeight(benchmark::State& state) {
  auto paths = web_asset_paths();
  double total = 0;
  for (auto _ : state) {
    total = 0;
    for (const std::string& p : *paths) total += static_cast<double>(std::filesystem::file_size(p));
  }
  state.counters["page_bytes"] = total;
}
BENCHMARK(BM_PageWeight);

}  // namespace

BENCHMARK_MAIN();
