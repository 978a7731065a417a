#include "chessarm/vision/stability.hpp"

#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "chessarm/vision/board_pose.hpp"

namespace chessarm::vision {

double board_motion(const cv::Mat& previous, const cv::Mat& current, const CameraModel& camera,
                    const Eigen::Isometry3d& X_CB, const board::BoardGeometry& geometry,
                    int threshold) {
  if (previous.size() != current.size() || previous.type() != current.type()) {
    throw std::invalid_argument("board_motion: frames differ in size or type");
  }
  const double L = geometry.outer_size_m();
  std::vector<cv::Point3d> outline;
  const int n = 16;  // points per side: follows lens distortion along the edges
  outline.reserve(std::size_t{4} * n);
  for (int i = 0; i < n; ++i) outline.emplace_back(L * i / n, 0, 0);
  for (int i = 0; i < n; ++i) outline.emplace_back(L, L * i / n, 0);
  for (int i = 0; i < n; ++i) outline.emplace_back(L - L * i / n, L, 0);
  for (int i = 0; i < n; ++i) outline.emplace_back(0, L - L * i / n, 0);
  const auto px = project_B(outline, X_CB, camera);
  std::vector<cv::Point> poly;
  poly.reserve(px.size());
  for (const auto& p : px) poly.emplace_back(cvRound(p.x), cvRound(p.y));
  cv::Mat mask = cv::Mat::zeros(current.size(), CV_8U);
  cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{poly}, 255);
  cv::Mat a, b;
  if (current.channels() == 3) {
    cv::cvtColor(previous, a, cv::COLOR_BGR2GRAY);
    cv::cvtColor(current, b, cv::COLOR_BGR2GRAY);
  } else {
    a = previous;
    b = current;
  }
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  const int area = cv::countNonZero(mask);
  if (area == 0) return 0.0;
  cv::Mat moving = (diff > threshold) & mask;
  return static_cast<double>(cv::countNonZero(moving)) / area;
}

void StabilityOptions::validate() const {
  if (window < 2) {
    throw std::invalid_argument("stability.window = " + std::to_string(window) +
                                ": must be >= 2");
  }
  if (!(max_motion >= 0 && max_motion <= 1)) {
    throw std::invalid_argument("stability.max_motion = " + std::to_string(max_motion) +
                                ": must be in [0, 1]");
  }
  if (max_unreadable < 0 || max_unreadable > 64) {
    throw std::invalid_argument("stability.max_unreadable = " + std::to_string(max_unreadable) +
                                ": must be in [0, 64]");
  }
  if (!(misfit_distance > 0)) {
    throw std::invalid_argument("stability.misfit_distance = " + std::to_string(misfit_distance) +
                                ": must be > 0");
  }
  if (max_misfit_squares < 0 || max_misfit_squares > 64) {
    throw std::invalid_argument("stability.max_misfit_squares = " +
                                std::to_string(max_misfit_squares) + ": must be in [0, 64]");
  }
  if (!(min_confidence >= 0 && min_confidence <= 1)) {
    throw std::invalid_argument("stability.min_confidence = " + std::to_string(min_confidence) +
                                ": must be in [0, 1]");
  }
}

StabilityFilter::StabilityFilter(StabilityOptions options) : options_(options) {
  options_.validate();
}

void StabilityFilter::reset() {
  frames_.clear();
  motion_.clear();
  state_ = StabilityState::kSettling;
  reason_ = "no frames yet";
}

StabilityState StabilityFilter::push(const SquareObservations& obs, double motion) {
  frames_.push_back(obs);
  motion_.push_back(motion);
  const auto window = static_cast<size_t>(options_.window);
  while (frames_.size() > window) {
    frames_.pop_front();
    motion_.pop_front();
  }
  // The oldest frame's motion was measured against a frame outside the window: skip it, so
  // `window` frames with no motion between any two of them are enough.
  for (size_t k = frames_.size() < window ? 0 : 1; k < motion_.size(); ++k) {
    const double m = motion_[k];
    if (m > options_.max_motion) {
      state_ = StabilityState::kMotion;
      char buf[96];
      std::snprintf(buf, sizeof buf, "motion in %.1f %% of the board area (limit %.1f %%)",
                    100 * m, 100 * options_.max_motion);
      reason_ = buf;
      return state_;
    }
  }
  if (options_.max_misfit_squares > 0) {
    for (const auto& f : frames_) {
      int misfit = 0;
      std::string which;
      for (int i = 0; i < 64; ++i) {
        if (f.squares[static_cast<size_t>(i)].fit_distance > options_.misfit_distance) {
          if (++misfit <= 4) which += " " + board::Square(i).to_string();
        }
      }
      if (misfit >= options_.max_misfit_squares) {
        state_ = StabilityState::kOccluded;
        reason_ = "hand in view, waiting: " + std::to_string(misfit) +
                  " squares look like neither an empty square nor a piece (" + which.substr(1) +
                  (misfit > 4 ? ", ..." : "") + ")";
        return state_;
      }
    }
  }
  if (frames_.size() < window) {
    state_ = StabilityState::kSettling;
    reason_ = std::to_string(frames_.size()) + " of " + std::to_string(window) +
              " frames so far";
    return state_;
  }
  for (const auto& f : frames_) {
    int unreadable = 0;
    std::string which;
    for (int i = 0; i < 64; ++i) {
      if (f.squares[static_cast<size_t>(i)].confidence < options_.min_confidence) {
        ++unreadable;
        if (unreadable <= 4) which += " " + board::Square(i).to_string();
      }
    }
    if (unreadable > options_.max_unreadable) {
      state_ = StabilityState::kUnreadable;
      reason_ = std::to_string(unreadable) + " squares unreadable (" + which.substr(1) +
                (unreadable > 4 ? ", ..." : "") + "): is something covering the board?";
      return state_;
    }
  }
  for (int i = 0; i < 64; ++i) {
    const auto& first = frames_.front().squares[static_cast<size_t>(i)];
    for (const auto& f : frames_) {
      const auto& o = f.squares[static_cast<size_t>(i)];
      if (o.confidence < options_.min_confidence || first.confidence < options_.min_confidence) {
        continue;
      }
      if (o.state != first.state) {
        state_ = StabilityState::kSettling;
        reason_ = "the last " + std::to_string(window) + " frames disagree (square " +
                  board::Square(i).to_string() + ")";
        return state_;
      }
    }
  }
  state_ = StabilityState::kStable;
  reason_.clear();
  return state_;
}

std::optional<SquareObservations> StabilityFilter::stable() const {
  if (state_ != StabilityState::kStable) return std::nullopt;
  // Conservative: the least confident reading of each square over the window.
  SquareObservations out = frames_.back();
  for (const auto& f : frames_) {
    for (size_t i = 0; i < 64; ++i) {
      if (f.squares[i].confidence < out.squares[i].confidence) out.squares[i] = f.squares[i];
    }
  }
  return out;
}

}  // namespace chessarm::vision
