// chessarm vision types: the home-rank order check (vision/piece_types.hpp) over rendered
// Chess960 starts set up right and with two pieces swapped, or (--real) the per-type model of
// real photos (vision/real_types.hpp).
#include <cstdio>
#include <string>

#include "chessarm/vision/camera_model.hpp"
#include "chessarm/vision/home_rank_sweep.hpp"
#include "chessarm/vision/real_types.hpp"
#include "cli/args.hpp"
#include "commands/commands.hpp"
#include "config/app_config.hpp"

namespace chessarm::app {
namespace {

int run_real(const std::string& dir, double margin) {
  auto set = vision::load_real_dataset(dir);
  if (!set) {
    std::fprintf(stderr, "error: vision types: --real: %s\n", set.error().message.c_str());
    return 2;
  }
  if (!set->prewarped) {
    std::fprintf(stderr, "error: vision types: --real '%s': needs a pre-warped set with several "
                         "positions (raspberry-turk)\n", dir.c_str());
    return 2;
  }
  vision::RealTypesOptions o;
  o.refuse_margin = margin;
  const vision::RealTypesResult r = vision::run_real_types(*set, o);
  std::printf("learned on positions < %d (%d squares), read %d squares of %d photos\n",
              o.first_test_position, r.train_squares, r.test_squares, r.test_images);
  std::printf("per square: %d / %d right (%.1f %%); pieces other than pawns %d / %d (%.1f %%)\n",
              r.right, r.test_squares, 100.0 * r.right / std::max(1, r.test_squares),
              r.pieces_right, r.pieces, 100.0 * r.pieces_right / std::max(1, r.pieces));
  const char* names = "PNBRQK";
  std::printf("labelled \\ read     P     N     B     R     Q     K\n");
  for (size_t t = 0; t < 6; ++t) {
    std::printf("  %c            ", names[t]);
    for (size_t k = 0; k < 6; ++k) std::printf(" %5d", r.confusion[t][k]);
    std::printf("\n");
  }
  std::printf("order check (margin %.2f nats): labelled order accepted %d / %d; two swapped "
              "refused %d / %d (N-B %d / %d, K-R %d / %d, Q-K %d / %d)\n",
              margin, r.orders_accepted, r.orders, r.swaps_refused, r.swaps, r.refused_by_kind[0],
              r.swaps_by_kind[0], r.refused_by_kind[1], r.swaps_by_kind[1], r.refused_by_kind[2],
              r.swaps_by_kind[2]);
  return 0;
}

}  // namespace

int run_vision_types(const Args& args) {
  cli::ArgParser p("vision types",
                   "the home-rank order check over rendered Chess960 starts, set up right and "
                   "with two pieces swapped (exit 1 if any rank set up right was refused or a "
                   "swapped one accepted)");
  p.option("camera", "CAM.yaml", "camera intrinsics", "assets/cameras/sim_1280x720.yaml")
      .option("starts", "N", "Chess960 starts drawn at random", "20")
      .option("seed", "S", "random seed", "1")
      .option("margin", "M", "refuse margin (renders: of a square's area; --real: nats)")
      .option("jitter", "M", "largest off-centre placement of a piece [m]", "0.004")
      .flag("margins", "print every rank's margin (-1: set up right, 0-2: the swap kind)")
      .flag("play-view", "the play loop's camera for every start instead of random views")
      .option("real", "DIR", "a pre-warped real set (assets/testdata/real/raspberry-turk)");
  p.parse(args);
  if (p.has("real")) {
    const auto m = p.has("margin") ? p.get_double("margin") : std::optional<double>(2.0);
    if (!m || !(*m >= 0)) {
      std::fprintf(stderr, "error: vision types: --margin must be a number >= 0\n");
      return 2;
    }
    return run_real(resolve_data_path(*p.get("real")), *m);
  }
  const auto starts = p.get_int("starts");
  const auto seed = p.get_int("seed");
  if (!starts || *starts < 1 || *starts > 960 || !seed || *seed < 0) {
    std::fprintf(stderr, "error: vision types: --starts must be in [1, 960], --seed >= 0\n");
    return 2;
  }
  auto cam = vision::CameraModel::load(resolve_data_path(*p.get("camera")));
  if (!cam) {
    std::fprintf(stderr, "error: vision types: %s\n", cam.error().message.c_str());
    return 2;
  }
  vision::HomeRankSweepOptions o;
  o.starts = static_cast<int>(*starts);
  o.seed = static_cast<uint64_t>(*seed);
  o.camera = *cam;
  o.play_view = p.has("play-view");
  const auto jitter = p.get_double("jitter");
  if (!jitter || !(*jitter >= 0 && *jitter <= 0.01)) {
    std::fprintf(stderr, "error: vision types: --jitter must be in [0, 0.01] m\n");
    return 2;
  }
  o.jitter_max_m = *jitter;
  if (p.has("margin")) {
    const auto m = p.get_double("margin");
    if (!m) {
      std::fprintf(stderr, "error: vision types: --margin must be a number\n");
      return 2;
    }
    o.check.refuse_margin = *m;
  }
  try {
    o.check.validate();
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "error: vision types: --margin: %s\n", e.what());
    return 2;
  }
  const vision::HomeRankSweepReport r = vision::run_home_rank_sweep(o);
  std::printf("set up right: %d / %d accepted (largest margin %.3f)\n", r.right_accepted,
              r.right_setups, r.max_right_margin);
  const char* kinds[] = {"knight<->bishop", "king<->rook", "queen<->king"};
  int wrong = r.right_setups - r.right_accepted;
  for (size_t k = 0; k < 3; ++k) {
    std::printf("%s swapped: %d / %d refused, %d naming both squares\n", kinds[k], r.refused[k],
                r.swapped[k], r.named[k]);
    wrong += r.swapped[k] - r.refused[k];
  }
  std::printf("smallest margin of a swapped rank %.3f (refused above %.3f)\n", r.min_swapped_margin,
              o.check.refuse_margin);
  for (const auto& f : r.failures) std::printf("  %s\n", f.c_str());
  if (p.has("margins")) {
    for (const auto& [kind, m] : r.margins) std::printf("margin %d %.4f\n", kind, m);
  }
  return wrong == 0 ? 0 : 1;
}

}  // namespace chessarm::app
