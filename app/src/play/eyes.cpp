#include "play/eyes.hpp"

namespace chessarm::app {

Eyes::Eyes(FrameSource& source, vision::CameraModel camera, board::BoardGeometry geometry)
    : source_(source), camera_(std::move(camera)), geometry_(std::move(geometry)) {}

Expected<Sighting, EyesError> Eyes::look() {
  auto frame = source_.grab();
  if (!frame) return fail(EyesErrorCode::kCamera, frame.error().message);
  ++frames_;
  Sighting s;
  s.image = std::move(*frame);
  const cv::Mat K(camera_.K());
  auto det = detector_.detect(s.image, vision::layout_ids(geometry_), K, camera_.dist_coeffs());
  if (!det) return fail(EyesErrorCode::kCamera, det.error().message);
  s.detections = std::move(*det);
  auto pose = vision::pose_from_tags(s.detections, camera_, geometry_);
  if (pose) {
    s.pose = *pose;
    pose_ = *pose;
  } else if (pose_) {
    s.pose = *pose_;
    s.pose_reused = true;
  } else {
    return fail(EyesErrorCode::kNoBoard, "board not found: " + pose.error().message);
  }
  s.squares = vision::observe_squares(s.image, camera_, s.pose.X_CB, geometry_,
                                      reference_ ? &*reference_ : nullptr);
  return s;
}

Expected<Sighting, EyesError> Eyes::wait_stable(int max_frames,
                                                const std::function<void(int)>& before_frame) {
  vision::StabilityFilter filter;
  std::optional<Sighting> previous;
  last_reason_.clear();
  for (int i = 0; i < max_frames; ++i) {
    if (before_frame) before_frame(i);
    auto s = look();
    if (!s) return s;
    const double motion =
        previous ? vision::board_motion(previous->image, s->image, camera_, s->pose.X_CB,
                                        geometry_)
                 : 1.0;
    const vision::StabilityState state = filter.push(s->squares, motion);
    if (state == vision::StabilityState::kStable) {
      s->squares = *filter.stable();
      return s;
    }
    last_reason_ = filter.reason();
    previous = std::move(*s);
  }
  return fail(EyesErrorCode::kNotStable, "no stable view of the board in " +
                                             std::to_string(max_frames) + " frames: " +
                                             last_reason_);
}

void Eyes::learn(const Sighting& sighting, const board::Position& position) {
  reference_ = vision::make_reference(sighting.image, camera_, sighting.pose.X_CB, geometry_,
                                      position);
}

}  // namespace chessarm::app
