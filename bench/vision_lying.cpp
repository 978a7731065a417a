// vision-lying: cost per frame of find_lying_pieces (the play loop's post-move check for a piece
// lying on its side on its own square) next to observe_squares on the same frame: the play
// loop's simulated camera (1280x720, assets/config/default.yaml sim.camera_eye_B / target_B),
// a rendered start position and a middlegame (docs/vision_perception.md). One core.
#include <benchmark/benchmark.h>

#include <array>
#include <string>

#include "chessarm/board/position.hpp"
#include "chessarm/vision/renderer.hpp"
#include "chessarm/vision/scene.hpp"
#include "chessarm/vision/squares.hpp"

using namespace chessarm;
using namespace chessarm::vision;

namespace {

struct Frame {
  CameraModel camera;
  board::BoardGeometry geometry;
  board::Position position;
  cv::Mat image;
  Eigen::Isometry3d X_CB;
};

// Arg 0: the start position (32 pieces), 1: a middlegame (28 pieces).
const Frame& frame(int which) {
  static const std::array<Frame, 2> frames = [] {
    const std::array<const char*, 2> fens = {
        "rnbqkbnr/pppppppp/8/8/8/8/PPPPPPPP/RNBQKBNR w KQkq - 0 1",
        "r1bq1rk1/pp2bppp/2n1pn2/3p4/2PP4/2N1PN2/PP3PPP/R2QKB1R w KQ - 0 8"};
    std::array<Frame, 2> out;
    for (std::size_t i = 0; i < out.size(); ++i) {
      Frame& f = out[i];
      f.camera = CameraModel::load(std::string(CHESSARM_SOURCE_DIR) +
                                   "/assets/cameras/sim_1280x720.yaml")
                     .value();
      f.X_CB = look_at({0.195, 0.115, 0.80}, {0.195, 0.195, 0.0});
      f.position = board::Position::from_fen(fens[i]).value();
      RenderOptions ro;
      ro.noise_sigma = 2.0;
      ro.seed = 3;
      f.image = render(SceneDescription::from_position(f.position, f.geometry), f.camera, f.X_CB, ro);
    }
    return out;
  }();
  return frames[static_cast<std::size_t>(which)];
}

void BM_FindLyingPieces(benchmark::State& state) {
  const Frame& f = frame(static_cast<int>(state.range(0)));
  const SquarePieces pieces = square_pieces(f.position);
  std::size_t flagged = 0;
  for (auto _ : state) {
    auto lying = find_lying_pieces(f.image, f.camera, f.X_CB, f.geometry, pieces);
    flagged = lying.size();
    benchmark::DoNotOptimize(lying);
  }
  state.counters["flagged"] = static_cast<double>(flagged);
}
BENCHMARK(BM_FindLyingPieces)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)
    ->Repetitions(3)->ReportAggregatesOnly(true);

void BM_ObserveSquares(benchmark::State& state) {
  const Frame& f = frame(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    auto obs = observe_squares(f.image, f.camera, f.X_CB, f.geometry);
    benchmark::DoNotOptimize(obs);
  }
}
BENCHMARK(BM_ObserveSquares)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)
    ->Repetitions(3)->ReportAggregatesOnly(true);

}  // namespace

BENCHMARK_MAIN();
