#include "chessarm/planner/timing.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

using chessarm::arm::JointLimits;
using chessarm::arm::JointTrajectory;
using chessarm::planner::TimingOptions;
using chessarm::planner::time_parameterize;
using chessarm::planner::trapezoid_duration;

namespace {

JointLimits limits(int n, double v, double a) {
  JointLimits l;
  l.lower = Eigen::VectorXd::Constant(n, -10.0);
  l.upper = Eigen::VectorXd::Constant(n, 10.0);
  l.velocity = Eigen::VectorXd::Constant(n, v);
  l.acceleration = Eigen::VectorXd::Constant(n, a);
  return l;
}

Eigen::VectorXd vec(std::initializer_list<double> v) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double x : v) out[i++] = x;
  return out;
}

double max_abs_velocity(const JointTrajectory& t, int joint) {
  double m = 0.0;
  for (const auto& p : t.points) m = std::max(m, std::abs(p.qd[joint]));
  return m;
}

}  // namespace

TEST_CASE("Timing: analytic trapezoid duration, cruise and triangle cases") {
  const JointLimits l = limits(1, 1.0, 0.5);
  // d = 3 rad, v = 1, a = 0.5: 2 s to accelerate over 1 rad, 1 s cruise, 2 s to stop.
  CHECK(trapezoid_duration(vec({0.0}), vec({3.0}), l) == doctest::Approx(5.0));
  // d = 1 rad < v^2/a = 2 rad: triangle, T = 2 sqrt(d/a) = 2 sqrt(2).
  CHECK(trapezoid_duration(vec({0.0}), vec({1.0}), l) == doctest::Approx(2 * std::sqrt(2.0)));
  CHECK(trapezoid_duration(vec({1.0}), vec({1.0}), l) == 0.0);
  // Synchronised: the joint that moves furthest leads.
  const JointLimits l3 = limits(3, 1.0, 0.5);
  CHECK(trapezoid_duration(vec({0, 0, 0}), vec({3.0, -1.0, 0.5}), l3) == doctest::Approx(5.0));
}

TEST_CASE("Timing: TOPP-RA on a straight segment matches the analytic trapezoid") {
  const JointLimits l = limits(3, 1.0472, 0.5236);  // the AR4's 60 deg/s, 30 deg/s^2
  TimingOptions opt;
  opt.limit_fraction = 1.0;
  SUBCASE("cruise reached") {
    const Eigen::VectorXd q0 = vec({0.1, -0.2, 0.3});
    const Eigen::VectorXd q1 = vec({2.6, 0.4, -0.5});
    auto traj = time_parameterize({q0, q1}, l, opt);
    REQUIRE(traj.has_value());
    const double T = trapezoid_duration(q0, q1, l);
    CHECK(traj->duration() == doctest::Approx(T).epsilon(0.01));
    CHECK(traj->duration() >= T * (1 - 1e-9));  // never faster than the optimum
    CHECK((traj->points.front().q - q0).norm() < 1e-12);
    CHECK((traj->points.back().q - q1).norm() < 1e-12);
    CHECK(traj->points.back().qd.norm() == 0.0);
    // Bang-bang: the lead joint J1 really reaches its velocity limit.
    CHECK(max_abs_velocity(*traj, 0) == doctest::Approx(1.0472).epsilon(1e-3));
    CHECK(chessarm::arm::check_limits(*traj, l));
  }
  SUBCASE("triangle profile") {
    const Eigen::VectorXd q0 = vec({0.0, 0.0, 0.0});
    const Eigen::VectorXd q1 = vec({0.0, 0.3, 0.0});
    auto traj = time_parameterize({q0, q1}, l, opt);
    REQUIRE(traj.has_value());
    CHECK(traj->duration() == doctest::Approx(2 * std::sqrt(0.3 / 0.5236)).epsilon(0.01));
    CHECK(chessarm::arm::check_limits(*traj, l));
  }
  SUBCASE("the limit fraction slows the motion accordingly") {
    TimingOptions slow = opt;
    slow.limit_fraction = 0.5;
    const Eigen::VectorXd q0 = vec({0.0, 0.0, 0.0});
    const Eigen::VectorXd q1 = vec({1.0, 0.0, 0.0});
    auto fast = time_parameterize({q0, q1}, l, opt);
    auto half = time_parameterize({q0, q1}, l, slow);
    REQUIRE(fast.has_value());
    REQUIRE(half.has_value());
    CHECK(max_abs_velocity(*half, 0) <= 0.5 * 1.0472 * (1 + 1e-9));
    CHECK(half->duration() > fast->duration() * 1.3);
  }
}

TEST_CASE("Timing: a curved path respects velocity and acceleration between samples") {
  const JointLimits l = limits(2, 1.0, 0.5);
  std::vector<Eigen::VectorXd> arc;
  for (int k = 0; k <= 60; ++k) {
    const double th = std::numbers::pi / 2 * k / 60.0;
    arc.push_back(vec({std::cos(th), std::sin(th)}));
  }
  auto traj = time_parameterize(arc, l);
  REQUIRE(traj.has_value());
  CHECK(chessarm::arm::check_limits(*traj, l, 1e-6, 1e-9, 16));
  // Lower bound: the chord length at the most favourable speed.
  CHECK(traj->duration() > trapezoid_duration(arc.front(), arc.back(), l) * 0.99);
  // The interpolated trajectory stays on the unit circle.
  for (double t = 0; t < traj->duration(); t += 0.01) {
    CHECK(traj->at(t).q.norm() == doctest::Approx(1.0).epsilon(1e-3));
  }
}

TEST_CASE("Timing: blending a corner avoids the stop and stays within the radius") {
  const JointLimits l = limits(2, 1.0, 0.5);
  const std::vector<Eigen::VectorXd> corner = {vec({0, 0}), vec({1, 0}), vec({1, 1})};
  TimingOptions sharp;
  TimingOptions blended;
  blended.blend_radius_rad = 0.2;
  auto a = time_parameterize(corner, l, sharp);
  auto b = time_parameterize(corner, l, blended);
  REQUIRE(a.has_value());
  REQUIRE(b.has_value());
  CHECK(chessarm::arm::check_limits(*a, l, 1e-6, 1e-9, 16));
  CHECK(chessarm::arm::check_limits(*b, l, 1e-6, 1e-9, 16));
  // The sharp corner is close to two rest-to-rest legs; the blend is clearly faster.
  const double two_stops = 2 * trapezoid_duration(vec({0, 0}), vec({1, 0}), l);
  CHECK(a->duration() > 0.9 * two_stops);
  CHECK(b->duration() < 0.9 * a->duration());
  // Nearest approach to the corner: within the Bezier's mid-point distance r / 2.
  double closest = 1e9;
  double speed_there = 0.0;
  for (const auto& p : b->points) {
    const double d = (p.q - vec({1, 0})).norm();
    if (d < closest) {
      closest = d;
      speed_there = p.qd.norm();
    }
  }
  CHECK(closest <= 0.2 / 2 + 0.02);
  CHECK(speed_there > 0.1);
}

TEST_CASE("Timing: bad input is named") {
  const JointLimits l = limits(2, 1.0, 0.5);
  SUBCASE("empty path") {
    auto r = time_parameterize({}, l);
    REQUIRE_FALSE(r.has_value());
    CHECK(r.error().message.find("empty") != std::string::npos);
  }
  SUBCASE("wrong joint count") {
    auto r = time_parameterize({vec({0, 0}), vec({1, 0, 0})}, l);
    REQUIRE_FALSE(r.has_value());
    CHECK(r.error().message.find("waypoint 1 has 3 joints") != std::string::npos);
  }
  SUBCASE("non-positive limit") {
    JointLimits z = l;
    z.velocity[1] = 0.0;
    auto r = time_parameterize({vec({0, 0}), vec({1, 0})}, z);
    REQUIRE_FALSE(r.has_value());
    CHECK(r.error().message.find("J2") != std::string::npos);
  }
  SUBCASE("options") {
    TimingOptions o;
    o.grid_step_rad = -1;
    CHECK_THROWS_WITH_AS(o.validate(), "planner.timing.grid_step_rad = -1: must be in (0, 0.5]",
                         std::invalid_argument);
  }
  SUBCASE("a single waypoint is a zero-length trajectory") {
    auto r = time_parameterize({vec({0.5, 0.5})}, l);
    REQUIRE(r.has_value());
    CHECK(r->points.size() == 1);
    CHECK(r->duration() == 0.0);
  }
}
