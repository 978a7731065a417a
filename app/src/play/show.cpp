#include "play/show.hpp"

#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "chessarm/arm/kinematics.hpp"
#include "chessarm/vision/board_pose.hpp"

namespace chessarm::app {
namespace {

std::string name(const std::string& dir, int ply, const char* what) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "ply_%03d_%s.png", ply, what);
  return (std::filesystem::path(dir) / buf).string();
}

cv::Mat annotated(const Sighting& view, const vision::CameraModel& camera,
                  const board::BoardGeometry& g) {
  cv::Mat img = view.image.clone();
  std::vector<cv::Point3d> grid;
  const double b = g.border_width_m, s = g.square_size_m;
  for (int i = 0; i <= 8; ++i) {
    for (int j = 0; j <= 8; ++j) grid.emplace_back(b + j * s, b + i * s, 0.0);
  }
  vision::draw_pose_overlay(img, camera, view.pose, view.detections, grid, 9, 0.05);
  for (int sq = 0; sq < 64; ++sq) {
    const board::Square q(sq);
    const board::Point3 c = g.p_BS(q);
    auto uv = camera.project(view.pose.X_CB, Eigen::Vector3d(c.x, c.y, 0));
    if (!uv) continue;
    const char ch = vision::to_char(view.squares[q].state);
    if (ch == '.') continue;
    cv::putText(img, std::string(1, ch), cv::Point(static_cast<int>(uv->x()) - 5, static_cast<int>(uv->y()) + 5),
                cv::FONT_HERSHEY_SIMPLEX, 0.5, ch == 'w' ? cv::Scalar(0, 200, 255) : cv::Scalar(255, 0, 200), 2);
  }
  return img;
}

}  // namespace

void show_person_ply(const std::string& dir, int ply, const Sighting& view,
                     const vision::CameraModel& camera, const board::BoardGeometry& geometry) {
  std::filesystem::create_directories(dir);
  cv::imwrite(name(dir, ply, "camera"), annotated(view, camera, geometry));
}

void show_arm_ply(const std::string& dir, int ply, const Sighting& view,
                  const vision::CameraModel& camera, const planner::PlannerConfig& config,
                  const planner::MovePlan& plan) {
  std::filesystem::create_directories(dir);
  cv::imwrite(name(dir, ply, "camera"), annotated(view, camera, config.board));
  cv::Mat path = view.image.clone();
  const Eigen::Isometry3d X_BR = config.X_RB.inverse();
  arm::JointTrajectory all;
  double t_off = 0;
  for (const planner::PlanStep& step : plan.steps) {
    if (step.kind != planner::PlanStep::Kind::kMotion) continue;
    std::vector<cv::Point> pts;
    for (const auto& p : step.trajectory.points) {
      const Eigen::Vector3d p_B = X_BR * arm::fk_tool(config.model, p.q).translation();
      if (auto uv = camera.project(view.pose.X_CB, p_B)) {
        pts.emplace_back(static_cast<int>(uv->x()), static_cast<int>(uv->y()));
      }
      arm::TrajectoryPoint q = p;
      q.t += t_off;
      if (all.points.empty() || q.t > all.points.back().t) all.points.push_back(q);
    }
    t_off += step.trajectory.duration();
    if (pts.size() > 1) cv::polylines(path, pts, false, cv::Scalar(0, 255, 0), 2, cv::LINE_AA);
  }
  cv::imwrite(name(dir, ply, "path"), path);
  if (!all.points.empty()) {
    cv::imwrite(name(dir, ply, "joints"), plot_trajectory(all, config.model.limits()));
  }
}

cv::Mat plot_trajectory(const arm::JointTrajectory& trajectory, const arm::JointLimits& limits,
                        int width, int height) {
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  if (trajectory.points.empty()) return img;
  const cv::Scalar colours[6] = {{200, 0, 0},   {0, 150, 0},   {0, 0, 200},
                                 {200, 150, 0}, {150, 0, 200}, {0, 150, 200}};
  const double T = std::max(trajectory.duration(), 1e-6);
  const int left = 70, right = 20, half = height / 2;
  auto draw_panel = [&](int top, int h, bool velocity) {
    double lo = 0, hi = 0;
    for (int j = 0; j < limits.dof(); ++j) {
      lo = std::min(lo, velocity ? -limits.velocity[j] : limits.lower[j]);
      hi = std::max(hi, velocity ? limits.velocity[j] : limits.upper[j]);
    }
    auto Y = [&](double v) { return top + 10 + static_cast<int>((hi - v) / (hi - lo) * (h - 40)); };
    auto X = [&](double t) { return left + static_cast<int>(t / T * (width - left - right)); };
    cv::rectangle(img, {left, top + 10}, {width - right, top + h - 30}, cv::Scalar(0, 0, 0), 1);
    cv::putText(img, velocity ? "qd [rad/s]" : "q [rad]", {5, top + 25}, cv::FONT_HERSHEY_SIMPLEX,
                0.45, cv::Scalar(0, 0, 0), 1);
    for (int j = 0; j < limits.dof() && j < 6; ++j) {
      const double bounds[2] = {velocity ? -limits.velocity[j] : limits.lower[j],
                                velocity ? limits.velocity[j] : limits.upper[j]};
      for (double b : bounds) {
        for (int x = left; x < width - right; x += 12) {
          cv::line(img, {x, Y(b)}, {std::min(x + 6, width - right), Y(b)}, colours[j], 1);
        }
      }
      std::vector<cv::Point> pts;
      for (const auto& p : trajectory.points) pts.emplace_back(X(p.t), Y(velocity ? p.qd[j] : p.q[j]));
      cv::polylines(img, pts, false, colours[j], 2, cv::LINE_AA);
      cv::putText(img, "J" + std::to_string(j + 1), {left + 10 + 45 * j, top + h - 10},
                  cv::FONT_HERSHEY_SIMPLEX, 0.5, colours[j], 2);
    }
  };
  draw_panel(0, half, false);
  draw_panel(half, half, true);
  char buf[64];
  std::snprintf(buf, sizeof buf, "t = 0 .. %.2f s", T);
  cv::putText(img, buf, {width - 200, height - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1);
  return img;
}

}  // namespace chessarm::app
