// vision-lying: cost per frame of find_lying_pieces (the play loop's post-move check for a piece
// lying on its side on its own square) next to observe_squares on the same frame: the play
// loop's simulated camera (1280x720, assets/config/default.yaml sim.camera_eye_B / target_B),
// a rendered start position and a middlegame (docs/vision_perception.md). One core.
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <string>

#include "chessarm/board/position.hpp"
#include "chessarm/vision/renderer.hpp"
#include "chessarm/vision/scene.hpp"
#include "chessarm/vision/squares.hpp"
#include "vision_frames.hpp"

using namespace chessarm;
using namespace chessarm::vision;

namespace {

struct Frame : bench::Frame {
  board::Position position;
};

// Arg 0: the start position (32 pieces), 1: a middlegame (28 pieces), 2: a position of 30
// pieces with the black pawn of d5 tipped against the white pawn of d4 (the rings fit it
// standing 10 mm off centre, so the search and the whole-shape fit run: the slow path).
const Frame& frame(int which) {
  static const std::array<Frame, 3> frames = [] {
    const std::array<const char*, 3> fens = {
        "rnbqkbnr/pppppppp/8/8/8/8/PPPPPPPP/RNBQKBNR w KQkq - 0 1", bench::kMiddlegameFen,
        "rnbqkb1r/pp3ppp/4pn2/2pp4/3P1B2/2P2N2/PP2PPPP/RN1QKB1R w KQkq - 0 5"};
    std::array<Frame, 3> out;
    for (std::size_t i = 0; i < out.size(); ++i) {
      Frame& f = out[i];
      f.camera = bench::sim_camera();
      f.X_CB = bench::play_camera_X_CB();
      f.position = board::Position::from_fen(fens[i]).value();
      SceneDescription scene = SceneDescription::from_position(f.position, f.geometry);
      if (i == 2) {
        const board::Point3 d5 = f.geometry.p_BS(board::Square::parse("d5").value());
        for (PhysicalPiece& p : scene.pieces) {
          if (p.x_m == d5.x && p.y_m == d5.y) p = {p.piece, d5.x, d5.y - 0.0037, false, -M_PI / 2};
        }
      }
      f.image = render(scene, f.camera, f.X_CB, bench::noisy_render());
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
BENCHMARK(BM_FindLyingPieces)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)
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
