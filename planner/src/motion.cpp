#include "chessarm/planner/motion.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "chessarm/arm/kinematics.hpp"

namespace chessarm::planner {
namespace {

std::string mm(double m) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f mm", m * 1000.0);
  return buf;
}

}  // namespace

void MotionOptions::validate() const {
  auto bad = [](const char* field, double v, const char* rule) {
    throw std::invalid_argument(std::string("planner.motion.") + field + " = " +
                                std::to_string(v) + ": " + rule);
  };
  if (!(check_resolution_m > 0.0 && check_resolution_m <= 0.05)) {
    bad("check_resolution_m", check_resolution_m, "must be in (0, 0.05] m");
  }
  if (!(rrt_time_budget_s > 0.0 && std::isfinite(rrt_time_budget_s))) {
    bad("rrt_time_budget_s", rrt_time_budget_s, "must be > 0");
  }
  if (!(simplify_time_s >= 0.0 && std::isfinite(simplify_time_s))) {
    bad("simplify_time_s", simplify_time_s, "must be >= 0");
  }
}

int segment_steps(CollisionScene& scene, const Eigen::VectorXd& q0, const Eigen::VectorXd& q1,
                  double resolution_m) {
  const Eigen::VectorXd r = scene.lever_arms(q0).cwiseMax(scene.lever_arms(q1));
  // Lever arms change along the segment; 10 % headroom (they vary by far less over the
  // segments this is used on, which are split further when long).
  const double travel = 1.1 * r.dot((q1 - q0).cwiseAbs());
  return std::max(1, static_cast<int>(std::ceil(travel / resolution_m)));
}

std::optional<CollisionHit> first_collision_on_segment(CollisionScene& scene,
                                                       const Eigen::VectorXd& q0,
                                                       const Eigen::VectorXd& q1,
                                                       double resolution_m) {
  const int steps = segment_steps(scene, q0, q1, resolution_m);
  Contact c;
  // Ends first (cheap rejection), then the interior in order.
  if (scene.in_collision(q1, &c)) return CollisionHit{1.0, c, q1};
  for (int k = 0; k < steps; ++k) {
    const double u = static_cast<double>(k) / steps;
    const Eigen::VectorXd q = q0 + u * (q1 - q0);
    if (scene.in_collision(q, &c)) return CollisionHit{u, c, q};
  }
  return std::nullopt;
}

std::optional<CollisionHit> first_collision_on_trajectory(CollisionScene& scene,
                                                          const arm::JointTrajectory& traj,
                                                          double resolution_m) {
  const auto& pts = traj.points;
  Contact c;
  Eigen::VectorXd r_next = pts.empty() ? Eigen::VectorXd() : scene.lever_arms(pts[0].q);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (scene.in_collision(pts[i].q, &c)) return CollisionHit{pts[i].t, c, pts[i].q};
    if (i + 1 == pts.size()) break;
    // Lever arms at both ends (each sample's computed once), 10 % headroom as in
    // segment_steps.
    const Eigen::VectorXd r_here = r_next;
    r_next = scene.lever_arms(pts[i + 1].q);
    const double travel =
        1.1 * r_here.cwiseMax(r_next).dot((pts[i + 1].q - pts[i].q).cwiseAbs());
    const int steps = std::max(1, static_cast<int>(std::ceil(travel / resolution_m)));
    for (int k = 1; k < steps; ++k) {
      const double t = pts[i].t + (pts[i + 1].t - pts[i].t) * k / steps;
      const Eigen::VectorXd q = traj.at(t).q;
      if (scene.in_collision(q, &c)) return CollisionHit{t, c, q};
    }
  }
  return std::nullopt;
}

std::pair<double, Contact> min_clearance_on_trajectory(CollisionScene& scene,
                                                       const arm::JointTrajectory& traj,
                                                       int stride) {
  double best = std::numeric_limits<double>::infinity();
  Contact pair;
  const auto& pts = traj.points;
  for (std::size_t i = 0; i < pts.size(); i += static_cast<std::size_t>(std::max(1, stride))) {
    Contact c;
    const double d = scene.clearance(pts[i].q, &c);
    if (d < best) {
      best = d;
      pair = c;
    }
  }
  if (!pts.empty()) {
    Contact c;
    const double d = scene.clearance(pts.back().q, &c);
    if (d < best) {
      best = d;
      pair = c;
    }
  }
  return {best, pair};
}

Expected<std::vector<Eigen::VectorXd>, MotionError> cartesian_line(
    const arm::RobotModel& model, const Eigen::Isometry3d& X_RG0, const Eigen::Isometry3d& X_RG1,
    const Eigen::VectorXd& q_seed, double step_m, double max_joint_step_rad) {
  using Code = MotionErrorCode;
  const Eigen::Vector3d p0 = X_RG0.translation();
  const Eigen::Vector3d p1 = X_RG1.translation();
  const Eigen::Quaterniond r0(X_RG0.linear());
  const Eigen::Quaterniond r1(X_RG1.linear());
  const double len = (p1 - p0).norm();
  const double ang = r0.angularDistance(r1);
  // Rotation counts like 0.1 m per rad for the step count.
  const int steps = std::max(1, static_cast<int>(std::ceil(std::max(len, 0.1 * ang) / step_m)));
  std::vector<Eigen::VectorXd> out;
  out.reserve(steps + 1);
  Eigen::VectorXd seed = q_seed;
  for (int k = 0; k <= steps; ++k) {
    const double u = static_cast<double>(k) / steps;
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = p0 + u * (p1 - p0);
    X.linear() = r0.slerp(u, r1).toRotationMatrix();
    auto q = arm::ik_nearest(model, X, seed);
    if (!q) {
      return fail(Code::kUnreachable,
                  "tool pose at (" + mm(X.translation().x()) + ", " + mm(X.translation().y()) +
                      ", " + mm(X.translation().z()) + ") in R: " + q.error().message);
    }
    if (k > 0) {
      const Eigen::VectorXd dq = *q - out.back();
      Eigen::Index j = 0;
      const double jump = dq.cwiseAbs().maxCoeff(&j);
      if (jump > max_joint_step_rad) {
        return fail(Code::kBranchFlip,
                    "Cartesian line: J" + std::to_string(j + 1) + " jumps by " +
                        std::to_string(jump * 180.0 / 3.14159265358979) + " deg between " +
                        "consecutive points " + std::to_string(k - 1) + " and " +
                        std::to_string(k) + " (IK branch change or singularity)");
      }
    }
    out.push_back(*q);
    seed = *q;
  }
  return out;
}

}  // namespace chessarm::planner
