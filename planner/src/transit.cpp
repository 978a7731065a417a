// plan_transit: direct joint segment first, OMPL RRTConnect + simplification as the fallback.
// Kept in its own translation unit: the OMPL headers are heavy to compile
// (research/planning.md §3.3).
#include <ompl/base/MotionValidator.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <chrono>
#include <queue>

#include "chessarm/planner/motion.hpp"

namespace chessarm::planner {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

Eigen::VectorXd to_eigen(const ob::State* s, int n) {
  const double* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
  return Eigen::Map<const Eigen::VectorXd>(v, n);
}

// OMPL's default motion validator steps by a fraction of the state-space extent; this one
// steps by robot-point travel in metres (MotionOptions::check_resolution_m).
class TravelMotionValidator : public ob::MotionValidator {
 public:
  TravelMotionValidator(const ob::SpaceInformationPtr& si, CollisionScene& scene, int n,
                        double resolution_m)
      : ob::MotionValidator(si), scene_(scene), n_(n), resolution_m_(resolution_m) {}

  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const bool ok =
        !first_collision_on_segment(scene_, to_eigen(s1, n_), to_eigen(s2, n_), resolution_m_);
    if (ok) {
      ++valid_;
    } else {
      ++invalid_;
    }
    return ok;
  }

  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    const Eigen::VectorXd q1 = to_eigen(s1, n_);
    const Eigen::VectorXd q2 = to_eigen(s2, n_);
    const int steps = segment_steps(scene_, q1, q2, resolution_m_);
    double good = 0.0;
    for (int k = 1; k <= steps; ++k) {
      const double u = static_cast<double>(k) / steps;
      if (scene_.in_collision(q1 + u * (q2 - q1))) {
        if (last_valid.first != nullptr) {
          si_->getStateSpace()->interpolate(s1, s2, good, last_valid.first);
        }
        last_valid.second = good;
        ++invalid_;
        return false;
      }
      good = u;
    }
    ++valid_;
    return true;
  }

 private:
  CollisionScene& scene_;
  int n_;
  double resolution_m_;
};

}  // namespace

Expected<TransitResult, MotionError> plan_transit(CollisionScene& scene, const Eigen::VectorXd& q0,
                                                  const Eigen::VectorXd& q1,
                                                  const arm::JointLimits& limits,
                                                  const MotionOptions& options) {
  using Code = MotionErrorCode;
  options.validate();
  const int n = static_cast<int>(q0.size());
  Contact c;
  if (scene.in_collision(q0, &c)) {
    return fail(Code::kStartInCollision,
                "transit start in collision: " + c.a + " touches " + c.b);
  }
  if (scene.in_collision(q1, &c)) {
    return fail(Code::kGoalInCollision, "transit goal in collision: " + c.a + " touches " + c.b);
  }
  TransitResult result;
  const auto blocked = first_collision_on_segment(scene, q0, q1, options.check_resolution_m);
  if (!blocked) {
    result.path = {q0, q1};
    return result;
  }
  c = blocked->contact;

  const auto t_start = std::chrono::steady_clock::now();
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  ompl::RNG::setSeed(options.seed);
  auto space = std::make_shared<ob::RealVectorStateSpace>(n);
  ob::RealVectorBounds bounds(n);
  for (int j = 0; j < n; ++j) {
    bounds.setLow(j, limits.lower[j]);
    bounds.setHigh(j, limits.upper[j]);
  }
  space->setBounds(bounds);
  og::SimpleSetup ss(space);
  auto si = ss.getSpaceInformation();
  ss.setStateValidityChecker(
      [&scene, n](const ob::State* s) { return !scene.in_collision(to_eigen(s, n)); });
  si->setMotionValidator(
      std::make_shared<TravelMotionValidator>(si, scene, n, options.check_resolution_m));
  ob::ScopedState<> start(space), goal(space);
  for (int j = 0; j < n; ++j) {
    start[j] = q0[j];
    goal[j] = q1[j];
  }
  ss.setStartAndGoalStates(start, goal);
  auto planner = std::make_shared<og::RRTConnect>(si);
  ss.setPlanner(planner);
  ss.setup();
  const ob::PlannerStatus status = ss.solve(options.rrt_time_budget_s);
  if (status != ob::PlannerStatus::EXACT_SOLUTION) {
    return fail(Code::kNoPath, "no collision-free transit found by RRTConnect within " +
                                   std::to_string(options.rrt_time_budget_s) +
                                   " s (direct segment blocked: " + c.a + " would touch " + c.b +
                                   ")");
  }
  if (options.simplify_time_s > 0.0) ss.simplifySolution(options.simplify_time_s);
  og::PathGeometric& path = ss.getSolutionPath();
  result.path.clear();
  for (std::size_t i = 0; i < path.getStateCount(); ++i) {
    result.path.push_back(to_eigen(path.getState(i), n));
  }
  result.path.front() = q0;
  result.path.back() = q1;
  result.used_rrt = true;
  result.planning_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return result;
}

}  // namespace chessarm::planner
