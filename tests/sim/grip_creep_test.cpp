// A held piece stays where the fingers hold it: static friction at the pads, no creep
// (docs/sim_physics.md "Grip"). Without the fingers' friction anchors the first two cases fail:
// the knight crept 1.2 mm in the carries, the pawn 2.9 mm under the jitter. With the palm placed
// by the samples' count instead of by each physics step's time the third fails: the king slipped
// 1.0 mm under irregularly timed samples.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "sim_test_util.hpp"

using namespace chessarm;
using sim::test::move_line;
using sim::test::top_down;

namespace {

// Grasps the piece on `square` (2 mm narrower than its grasp diameter) and lifts it 8 cm;
// returns the lifted tool pose, `t` the arm's time.
Eigen::Isometry3d grasp_and_lift(sim::PhysicalWorld& w, const char* square, double& t) {
  const board::BoardGeometry& g = w.geometry();
  const board::Square s = *board::Square::parse(square);
  const auto piece = w.occupancy()[static_cast<std::size_t>(s.index())];
  REQUIRE(piece.has_value());
  const board::PieceDimensions& d = g.piece(piece->type);
  const board::Point3 c = g.p_BS(s);
  const double zg = d.grasp_height_m, up = zg + 0.08;
  w.move_tool(t, top_down(c.x, c.y, up));
  w.gripper_at(d.grasp_diameter_m + 0.008, top_down(c.x, c.y, up));
  t = move_line(w, t, top_down(c.x, c.y, up), top_down(c.x, c.y, zg), 0.8);
  REQUIRE(w.gripper_at(d.grasp_diameter_m - 0.002, top_down(c.x, c.y, zg)).closed);
  t = move_line(w, t, top_down(c.x, c.y, zg), top_down(c.x, c.y, up), 0.8);
  REQUIRE(w.held().has_value());
  return top_down(c.x, c.y, up);
}

}  // namespace

TEST_CASE("PhysicalWorld: a held piece does not creep in the jaws (carries along the jaw axis, a jittering wrist)") {
  SUBCASE("the g1 knight carried 8 cm along the jaw axis and back, twice (6 s)") {
    sim::PhysicalWorld w = sim::test::make_world();
    w.reset(board::Position::start());
    double t = 0;
    const Eigen::Isometry3d X0 = grasp_and_lift(w, "g1", t);
    Eigen::Isometry3d X1 = X0;
    X1.translation() += X0.linear().col(1) * 0.08;  // y_G: the jaws' axis
    for (int r = 0; r < 2; ++r) {
      t = move_line(w, t, X0, X1, 1.5);
      t = move_line(w, t, X1, X0, 1.5);
    }
    CHECK(w.held().has_value());
    CHECK(w.carry().slip_m < 0.0005);
  }
  SUBCASE("the e2 pawn held still while the wrist jitters +-0.01 rad about the jaw axis (5 s)") {
    sim::PhysicalWorld w = sim::test::make_world();
    w.reset(board::Position::start());
    double t = 0;
    const Eigen::Isometry3d X0 = grasp_and_lift(w, "e2", t);
    // A 2 ms sample alternating +-0.01 rad about y_G: 10 rad/s of wrist rate, reversed every
    // sample (far beyond the arm's; it excites every friction-only direction of the grip).
    for (int i = 1; i <= 2500; ++i) {
      Eigen::Isometry3d X = X0;
      const double a = i == 2500 ? 0.0 : (i % 2 == 1 ? 0.01 : -0.01);
      X.linear() = X0.linear() * Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).matrix();
      w.move_tool(t + i * 0.002, X);
    }
    CHECK(w.held().has_value());
    CHECK(w.carry().slip_m < 0.0005);
  }
  SUBCASE("the e1 king carried 10 cm and back, its samples 0.3-6 ms apart as an emulator's wake-ups") {
    sim::PhysicalWorld w = sim::test::make_world();
    w.reset(board::Position::start());
    double t = 0;
    const Eigen::Isometry3d X0 = grasp_and_lift(w, "e1", t);
    // Samples of a smooth path at irregular times: the palm must be where the path is at each
    // physics step's time, whatever the samples' spacing.
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> gap(0.0003, 0.006);
    for (int r = 0; r < 2; ++r) {
      const double t0 = t, seconds = 1.2;
      while (t < t0 + seconds) {
        t = std::min(t0 + seconds, t + gap(rng));
        const double s = 0.5 - 0.5 * std::cos(std::numbers::pi * (t - t0) / seconds);
        Eigen::Isometry3d X = X0;
        X.translation() += X0.linear().col(0) * (r == 0 ? 0.10 * s : 0.10 * (1 - s));  // x_G
        w.move_tool(t, X);
      }
    }
    CHECK(w.held().has_value());
    CHECK(w.carry().slip_m < 0.0005);
  }
}
