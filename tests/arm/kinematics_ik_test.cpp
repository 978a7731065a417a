// Inverse kinematics: analytic OPW branches, limit filtering with 2 pi copies, nearest-to-seed,
// failure reasons, and the numeric LM / BFGS solvers.
#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <string>

#include "chessarm/arm/kinematics.hpp"
#include "ik_internal.hpp"
#include "kinematics_test_util.hpp"

using namespace chessarm::arm;
using chessarm::arm::test::angle_diff;
using chessarm::arm::test::pose_distance;

namespace {

constexpr double kDeg = M_PI / 180.0;

bool same_angles(const Eigen::VectorXd& a, const Eigen::VectorXd& b, double tol) {
  for (int i = 0; i < a.size(); ++i)
    if (std::abs(angle_diff(a[i], b[i])) > tol) return false;
  return true;
}

bool within(const RobotModel& m, const Eigen::VectorXd& q) {
  for (int i = 0; i < m.dof(); ++i)
    if (q[i] < m.limits().lower[i] - 1e-12 || q[i] > m.limits().upper[i] + 1e-12) return false;
  return true;
}

}  // namespace

TEST_CASE("Ik analytic: its atan2 is within 4 ulp of std::atan2 in every octant and at zeros") {
  // Error in units of the last place of std::atan2's result (glibc's is correctly rounded in
  // practice, so this is our error).
  const auto ulps = [](double y, double x) {
    const double ref = std::atan2(y, x);
    const double ulp = std::nextafter(std::abs(ref), INFINITY) - std::abs(ref);
    return std::abs(detail::atan2_fast_for_test(y, x) - ref) / ulp;
  };
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> U(-1, 1);
  std::uniform_real_distribution<double> E(-30, 30);
  double worst = 0;
  for (int k = 0; k < 200000; ++k) {
    const double scale = std::pow(10.0, E(rng) / 3);
    const double y = U(rng) * scale, x = U(rng) * scale * (k % 7 == 0 ? 1e-3 : 1.0);
    worst = std::max(worst, ulps(y, x));
  }
  MESSAGE("worst atan2 error: " << worst << " ulp");
  CHECK(worst <= 4.0);  // measured: 3
  // Reduction boundaries, axes and signed zeros.
  for (double t : {1e-300, 0.19891236737965800691, 0.41421356237309504880, 0.66817863791929891999,
                   1.0, 1.5, 5.0, 1e300}) {
    for (double sy : {1.0, -1.0}) {
      for (double sx : {1.0, -1.0}) {
        CHECK(ulps(sy * t, sx) <= 4.0);
        CHECK(ulps(sy, sx * t) <= 4.0);
      }
    }
  }
  CHECK(detail::atan2_fast_for_test(0.0, 0.0) == 0.0);
  CHECK(detail::atan2_fast_for_test(0.0, -1.0) == doctest::Approx(M_PI).epsilon(1e-16));
  CHECK(std::signbit(detail::atan2_fast_for_test(-0.0, 1.0)));
}

TEST_CASE("Ik analytic: FK(IK(T)) = T to 1e-9 on every branch, and the source q is one of them") {
  for (Ar4Variant v : {Ar4Variant::kMk3, Ar4Variant::kMk1}) {
    const RobotModel m = RobotModel::ar4(v);
    std::mt19937_64 rng(11);
    double worst = 0;
    int missing = 0, branches = 0;
    for (int k = 0; k < 3000; ++k) {
      const Eigen::VectorXd q = test::random_full(6, rng);
      const Eigen::Isometry3d X = fk_tool(m, q);
      auto r = ik_analytic(m, X);
      REQUIRE(r.has_value());
      bool found = false;
      for (const IkBranch& b : r->branch) {
        if (!b.reachable) continue;
        ++branches;
        worst = std::max(worst, pose_distance(fk_tool(m, b.q), X));
        found = found || same_angles(b.q, q, 1e-7);
      }
      missing += found ? 0 : 1;
    }
    CHECK(worst < 1e-9);
    CHECK(missing == 0);
    CHECK(branches > 3000 * 4);  // most random poses have all 8 (some 4: the back pair unreachable)
  }
}

TEST_CASE("Ik analytic: finds every in-limit solution that numeric search from many seeds finds") {
  const RobotModel m = RobotModel::ar4(Ar4Variant::kMk3);
  std::mt19937_64 rng(23);
  int lm_solutions = 0;
  for (int k = 0; k < 40; ++k) {
    const Eigen::VectorXd q = test::random_in_limits(m, rng);
    const Eigen::Isometry3d X = fk_tool(m, q);
    const auto all = ik_all_within_limits(m, X);
    REQUIRE(!all.empty());
    bool source_found = false;
    for (const auto& [qa, label] : all) {
      CHECK(within(m, qa));
      CHECK(pose_distance(fk_tool(m, qa), X) < 1e-9);
      source_found = source_found || (qa - q).norm() < 1e-7;
    }
    CHECK(source_found);
    // Independent search: LM from 25 random in-limit seeds, no restarts.
    IkNumericOptions o;
    o.max_restarts = 0;
    for (int s = 0; s < 25; ++s) {
      auto r = ik_lm(m, X, test::random_in_limits(m, rng), o);
      if (!r) continue;
      REQUIRE(within(m, r->q));
      ++lm_solutions;
      bool listed = false;
      for (const auto& [qa, label] : all) listed = listed || (qa - r->q).norm() < 1e-6;
      CHECK_MESSAGE(listed, "LM found an in-limit solution the analytic solver missed: ", r->q.transpose());
    }
  }
  CHECK(lm_solutions > 40 * 10);
}

TEST_CASE("Ik analytic: branch labels describe the arm's shape") {
  const RobotModel m = RobotModel::ar4(Ar4Variant::kMk3);
  std::mt19937_64 rng(31);
  int checked = 0;
  for (int k = 0; k < 500; ++k) {
    const Eigen::VectorXd q = test::random_full(6, rng);
    auto r = ik_analytic(m, fk_tool(m, q));
    REQUIRE(r.has_value());
    for (const IkBranch& b : r->branch) {
      if (!b.reachable || b.wrist_singular) continue;
      CHECK(b.label.index() == static_cast<int>(&b - &r->branch[0]));
      const auto L = link_poses(m, b.q);
      const Eigen::Vector3d shoulder = L[1].translation(), elbow = L[2].translation(), wrist = L[3].translation();
      // Shoulder front: the wrist centre lies on the side J1 points the arm to (x of link 1).
      const Eigen::Vector3d forward = L[0].linear().col(0);
      const double reach = (wrist - L[0].translation()).dot(forward);
      if (std::abs(reach) > 0.01) CHECK(b.label.shoulder_back == (reach < 0));
      // Elbow up: the elbow lies above the shoulder-wrist line (in the arm's vertical plane)
      // whenever the wrist centre is on the reaching side of the shoulder (IkBranchLabel).
      const Eigen::Vector3d u = (wrist - shoulder).normalized();
      const Eigen::Vector3d e = elbow - shoulder;
      const Eigen::Vector3d off = e - u * e.dot(u);
      const double ahead = u.dot(forward) * (b.label.shoulder_back ? -1.0 : 1.0);
      if (std::abs(u.z()) < 0.9 && off.norm() > 0.01 && ahead > 0.05) {
        CHECK_MESSAGE(b.label.elbow_down == (off.z() < 0), b.label.text());
        ++checked;
      }
      // Wrist flipped: J5 negative for the AR4 (sign +1, offset 0).
      CHECK(b.label.wrist_flipped == (b.q[4] < 0));
    }
  }
  CHECK(checked > 1000);
}

TEST_CASE("Ik analytic: 2 pi copies are listed when a joint spans more than 360 deg") {
  RobotModel m = RobotModel::ar4(Ar4Variant::kMk3);
  JointLimits L = m.limits();
  L.lower[5] = -350 * kDeg;
  L.upper[5] = 350 * kDeg;
  m.set_limits(L);
  Eigen::VectorXd q(6);
  q << 0.1, 0.2, -0.3, 0.4, 0.9, 100 * kDeg;
  const auto all = ik_all_within_limits(m, fk_tool(m, q));
  int copies = 0;
  for (const auto& [qa, label] : all)
    if ((qa.head(5) - q.head(5)).norm() < 1e-9) {
      ++copies;
      CHECK((std::abs(qa[5] - q[5]) < 1e-9 || std::abs(qa[5] - (q[5] - 2 * M_PI)) < 1e-9));
    }
  CHECK(copies == 2);
  // The nearest solution to a seed near -260 deg is the copy, not the +100 deg original.
  Eigen::VectorXd seed = q;
  seed[5] = -250 * kDeg;
  auto near = ik_nearest(m, fk_tool(m, q), seed);
  REQUIRE(near.has_value());
  CHECK((*near)[5] == doctest::Approx(q[5] - 2 * M_PI));
}

TEST_CASE("Ik nearest: picks the in-limit solution nearest the seed") {
  const RobotModel m = RobotModel::ar4(Ar4Variant::kMk3);
  std::mt19937_64 rng(41);
  std::normal_distribution<double> noise(0.0, 0.02);
  for (int k = 0; k < 500; ++k) {
    const Eigen::VectorXd q = test::random_in_limits(m, rng);
    Eigen::VectorXd seed = q;
    for (int i = 0; i < 6; ++i) seed[i] += noise(rng);
    auto r = ik_nearest(m, fk_tool(m, q), seed);
    REQUIRE(r.has_value());
    // Unless q sits next to another branch, the nearest solution is q itself.
    const auto all = ik_all_within_limits(m, fk_tool(m, q));
    double best = 1e9;
    for (const auto& [qa, label] : all) best = std::min(best, (qa - seed).norm());
    CHECK((*r - seed).norm() == doctest::Approx(best).epsilon(1e-12));
    CHECK(within(m, *r));
  }
}

TEST_CASE("Ik nearest: says out of reach, limits or wrist singular") {
  const RobotModel m = RobotModel::ar4(Ar4Variant::kMk3);
  const Eigen::VectorXd seed = Eigen::VectorXd::Zero(6);
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() << 1.5, 0, 0.3;
  auto r = ik_nearest(m, far, seed);
  REQUIRE(!r.has_value());
  CHECK(r.error().code == IkErrorCode::kOutOfReach);
  CHECK(r.error().message.starts_with("out of reach: wrist centre"));
  CHECK(r.error().message.find("the arm reaches 0.0824 .. 0.5276 m") != std::string::npos);

  // J3 = 80 deg is beyond its +52 deg limit; search seeded poses until no branch is within limits.
  std::mt19937_64 rng(3);
  bool saw_limits = false;
  for (int k = 0; k < 200 && !saw_limits; ++k) {
    Eigen::VectorXd q = test::random_in_limits(m, rng);
    q[2] = 80 * kDeg;
    auto res = ik_nearest(m, fk_tool(m, q), seed);
    if (res.has_value()) continue;
    CHECK(res.error().code == IkErrorCode::kJointLimits);
    CHECK(res.error().message.find("none within the joint limits") != std::string::npos);
    CHECK(res.error().message.find("J3 = 80.0 deg outside [-89.0, 52.0] deg") != std::string::npos);
    saw_limits = true;
  }
  CHECK(saw_limits);

  Eigen::VectorXd qs(6);
  qs << 0.3, 0.2, -0.4, 0.5, 0.0, 0.2;  // J5 = 0: wrist singular
  auto s = ik_nearest(m, fk_tool(m, qs), seed);
  REQUIRE(!s.has_value());
  CHECK(s.error().code == IkErrorCode::kWristSingular);
  IkNearestOptions allow;
  allow.allow_wrist_singular = true;
  auto s2 = ik_nearest(m, fk_tool(m, qs), qs, allow);
  REQUIRE(s2.has_value());
  CHECK(pose_distance(fk_tool(m, *s2), fk_tool(m, qs)) < 1e-9);
  CHECK((*s2)[3] == doctest::Approx(qs[3]));  // J4 kept at the seed's value

  Eigen::Isometry3d nan_pose = far;
  nan_pose.translation().x() = NAN;
  auto bad = ik_analytic(m, nan_pose);
  REQUIRE(!bad.has_value());
  CHECK(bad.error().code == IkErrorCode::kBadInput);
  auto wrong_seed = ik_nearest(m, far, Eigen::VectorXd::Zero(5));
  REQUIRE(!wrong_seed.has_value());
  CHECK(wrong_seed.error().message == "ik_nearest: seed has 5 joints, model has 6");
}

TEST_CASE("Ik numeric: LM and BFGS reach random in-limit poses from the mid-range seed") {
  const RobotModel m = RobotModel::ar4(Ar4Variant::kMk3);
  const Eigen::VectorXd mid = (m.limits().lower + m.limits().upper) / 2;
  std::mt19937_64 rng(51);
  int lm_ok = 0, bfgs_ok = 0;
  const int n = 300;
  for (int k = 0; k < n; ++k) {
    const Eigen::VectorXd q = test::random_in_limits(m, rng);
    const Eigen::Isometry3d X = fk_tool(m, q);
    auto a = ik_lm(m, X, mid);
    if (a && pose_distance(fk_tool(m, a->q), X) < 1e-9 && within(m, a->q)) ++lm_ok;
    auto b = ik_bfgs(m, X, mid);
    if (b && pose_distance(fk_tool(m, b->q), X) < 1e-9 && within(m, b->q)) ++bfgs_ok;
  }
  CHECK(lm_ok == n);
  CHECK(bfgs_ok >= n * 98 / 100);
}

TEST_CASE("Ik numeric: unreachable targets fail with the reason and the best error") {
  const RobotModel m = RobotModel::ar4(Ar4Variant::kMk3);
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() << 2.0, 0, 0;
  IkNumericOptions o;
  o.max_restarts = 2;
  auto a = ik_lm(m, far, Eigen::VectorXd::Zero(6), o);
  REQUIRE(!a.has_value());
  CHECK(a.error().code == IkErrorCode::kNoConvergence);
  CHECK(a.error().message.starts_with("LM IK: no convergence after 3 attempts"));
  auto b = ik_bfgs(m, far, Eigen::VectorXd::Zero(6), o);
  REQUIRE(!b.has_value());
  CHECK(b.error().message.starts_with("BFGS IK: no convergence after 3 attempts"));
  auto c = ik_lm(m, far, Eigen::VectorXd::Zero(4), o);
  REQUIRE(!c.has_value());
  CHECK(c.error().code == IkErrorCode::kBadInput);
}

TEST_CASE("Ik numeric: works on a chain without analytic structure (URDF, 2 joints, flange target)") {
  const RobotModel two = RobotModel::from_urdf_string(R"(<robot name="two">
  <link name="base"/><link name="a"/><link name="b"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="2" effort="0"/></joint>
  <joint name="j2" type="prismatic"><parent link="a"/><child link="b"/>
    <origin xyz="0.2 0 0"/><axis xyz="1 0 0"/><limit lower="0" upper="0.3" velocity="2" effort="0"/></joint>
</robot>)");
  Eigen::VectorXd q(2);
  q << 1.0, 0.2;
  IkNumericOptions o;
  o.target = IkTarget::kFlange;
  auto r = ik_lm(two, fk(two, q), Eigen::VectorXd::Zero(2), o);
  REQUIRE(r.has_value());
  CHECK((r->q - q).norm() < 1e-9);
  auto b = ik_bfgs(two, fk(two, q), Eigen::VectorXd::Zero(2), o);
  REQUIRE(b.has_value());
  CHECK((b->q - q).norm() < 1e-8);
  auto an = ik_analytic(two, fk(two, q));
  REQUIRE(!an.has_value());
  CHECK(an.error().code == IkErrorCode::kNotSupported);
}
