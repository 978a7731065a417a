# vision: camera model, renderer (simulated camera), calibration; AprilTag board pose, square
# observation and move inference (vision-perception adds its sources to this list).
chessarm_add_module(vision
  SOURCES
    src/camera_model.cpp
    src/opencv_yaml.cpp
    src/image_io.cpp
    src/scene.cpp
    src/solids.cpp
    src/renderer.cpp
    src/render_rays.cpp
    src/render_scene.cpp
    src/render_sensor.cpp
    src/render_targets.cpp
    src/tag36h11.cpp
    src/camera_calibration.cpp
    src/tags.cpp
    src/board_pose.cpp
    src/board_location.cpp
    src/grid_lattice.cpp
    src/grid_finder.cpp
    src/squares.cpp
    src/square_colour.cpp
    src/lying.cpp
    src/piece_types.cpp
    src/real_types.cpp
    src/home_rank_sweep.cpp
    src/stability.cpp
    src/move_inference.cpp
    src/game_reader.cpp
    src/game_reader_set.cpp
    src/replay.cpp
    src/replay_loop.cpp
    src/video_replay.cpp
    src/accuracy.cpp
    src/set_model.cpp
    src/board_map.cpp
    src/set_model_read.cpp
    src/set_model_ml.cpp
    src/set_model_frame.cpp
    src/real_dataset.cpp
    src/real_accuracy.cpp
    src/real_moves.cpp
    src/board_change.cpp
    src/move_by_change.cpp
  PUBLIC_DEPS chessarm::board chessarm::common Eigen3::Eigen ${OpenCV_LIBS}
  PRIVATE_DEPS apriltag::apriltag apriltag::apriltag-utils yaml-cpp nlohmann_json::nlohmann_json
)
