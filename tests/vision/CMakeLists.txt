# vision tests (vision-render: camera/renderer cases; vision-perception: tags, pose, squares,
# inference, replay). Append sources to the list.
chessarm_add_test(vision
  SOURCES
    tags_test.cpp
    pose_test.cpp
    squares_test.cpp
    inference_test.cpp
    replay_test.cpp
    camera_test.cpp
    image_io_test.cpp
    camera_calibration_test.cpp
    render_test.cpp
    render_body_test.cpp
    perception_test.cpp
    board_accuracy_test.cpp
    squares_lying_test.cpp
    lying_rim_test.cpp
    piece_types_test.cpp
    real_types_test.cpp
    board_location_test.cpp
    grid_finder_test.cpp
    video_replay_test.cpp
    real_set_test.cpp
    real_moves_test.cpp
    set_model_tags_test.cpp
  DEPS chessarm::vision nlohmann_json::nlohmann_json
)
