#pragma once
/// The play loop's eyes: frames from a FrameSource through the vision module -- board pose
/// from the tags, the 64 squares, and the stability gate that makes the loop wait while a
/// hand is over the board.

#include <functional>
#include <optional>
#include <string>

#include "chessarm/board/geometry.hpp"
#include "chessarm/board/position.hpp"
#include "chessarm/vision/board_pose.hpp"
#include "chessarm/vision/camera_model.hpp"
#include "chessarm/vision/squares.hpp"
#include "chessarm/vision/stability.hpp"
#include "chessarm/vision/tags.hpp"
#include "play/camera_source.hpp"

namespace chessarm::app {

enum class EyesErrorCode {
  kCamera,     ///< no frame from the camera
  kNoBoard,    ///< the board could not be located (too few tags)
  kNotStable,  ///< no stable view within the frame budget (the reason says why)
};
using EyesError = Error<EyesErrorCode>;

/// One processed frame.
struct Sighting {
  cv::Mat image;
  vision::BoardPose pose;
  vision::TagDetections detections;
  vision::SquareObservations squares;
  bool pose_reused = false;  ///< too few tags in this frame: the last good pose was used
};

class Eyes {
 public:
  Eyes(FrameSource& source, vision::CameraModel camera, board::BoardGeometry geometry);

  /// Grabs and processes one frame. The board pose is re-fitted every frame; when too few
  /// tags are visible (covered) the last good pose is reused (the camera is fixed) and the
  /// sighting says so. kNoBoard only when no pose was ever found.
  Expected<Sighting, EyesError> look();

  /// Looks until the view is stable (StabilityFilter) for at most `max_frames` frames;
  /// `before_frame(i)` runs before each grab (the simulation moves its world there).
  Expected<Sighting, EyesError> wait_stable(int max_frames,
                                            const std::function<void(int)>& before_frame = {});

  /// Learns the board's appearance from a frame whose position is known.
  void learn(const Sighting& sighting, const board::Position& position);

  const std::optional<vision::BoardPose>& pose() const { return pose_; }
  const vision::CameraModel& camera() const { return camera_; }
  /// Why the last wait_stable() waited (for the person: "motion 4 % of the board area").
  const std::string& last_wait_reason() const { return last_reason_; }
  /// Frames processed so far.
  long frames() const { return frames_; }

 private:
  FrameSource& source_;
  vision::CameraModel camera_;
  board::BoardGeometry geometry_;
  vision::TagDetector detector_;
  std::optional<vision::BoardPose> pose_;
  std::optional<vision::SquareReference> reference_;
  std::string last_reason_;
  long frames_ = 0;
};

}  // namespace chessarm::app
