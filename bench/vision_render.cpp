// The simulated camera's frame time: 1280x720 renders of the starting position through the
// shipped sim camera (docs/vision_render.md). Reported per frame; threads = OpenCV worker
// threads used by the row-parallel loops (1 = the one-core figure).
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>

#include "chessarm/board/position.hpp"
#include "chessarm/vision/renderer.hpp"

namespace {

using namespace chessarm;

vision::CameraModel sim_camera() {
  auto cam = vision::CameraModel::load(CHESSARM_SOURCE_DIR "/assets/cameras/sim_1280x720.yaml");
  if (!cam) throw std::runtime_error(cam.error().message);
  return *cam;
}

void run(benchmark::State& state, const vision::SceneDescription& scene, vision::RenderOptions o) {
  const int threads = static_cast<int>(state.range(0));
  const int saved = cv::getNumThreads();
  cv::setNumThreads(threads);
  const vision::CameraModel cam = sim_camera();
  const Eigen::Isometry3d X_CB = vision::default_camera_pose(scene.geometry);
  vision::Renderer renderer;
  cv::Mat img = renderer.render(scene, cam, X_CB, o);  // warm the ray and texture caches
  for (auto _ : state) {
    o.seed++;
    img = renderer.render(scene, cam, X_CB, o);
    benchmark::DoNotOptimize(img.data);
  }
  cv::setNumThreads(saved);
  state.SetLabel(std::to_string(img.cols) + "x" + std::to_string(img.rows));
}

void BM_RenderStart(benchmark::State& state) {
  vision::RenderOptions o;
  o.noise_sigma = 2.0;
  run(state, vision::SceneDescription::from_position(board::Position::start()), o);
}

void BM_RenderStartHandBlur(benchmark::State& state) {
  vision::SceneDescription scene = vision::SceneDescription::from_position(board::Position::start());
  scene.occluder = vision::Occluder{};
  vision::RenderOptions o;
  o.noise_sigma = 2.0;
  o.blur_sigma_px = 1.0;
  run(state, scene, o);
}

void BM_RenderEmptyBoard(benchmark::State& state) {
  run(state, vision::SceneDescription{}, vision::RenderOptions{});
}

void BM_RenderStartSupersample2(benchmark::State& state) {
  vision::RenderOptions o;
  o.supersample = 2;
  run(state, vision::SceneDescription::from_position(board::Position::start()), o);
}

}  // namespace

BENCHMARK(BM_RenderStart)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RenderStartHandBlur)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RenderEmptyBoard)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RenderStartSupersample2)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
