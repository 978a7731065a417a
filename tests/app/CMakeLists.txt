chessarm_add_test(app SOURCES
  record_test.cpp
  held_piece_test.cpp
  arm_link_test.cpp
  board_cli_test.cpp
  arm_model_cli_test.cpp
  render_cli_test.cpp
  charuco_cli_test.cpp
  hand_eye_test.cpp
  hand_eye_file_test.cpp
  hand_eye_flow_test.cpp
  hand_eye_mount_test.cpp
  config_test.cpp
  number_list_test.cpp
  vision_accuracy_cli_test.cpp
  play_events_test.cpp
  play_steps_test.cpp
  vision_locate_cli_test.cpp
  vision_reference_cli_test.cpp
  recorded_camera_test.cpp
  kit_test.cpp
  setup_check_test.cpp
  web_test.cpp
  web_cli_test.cpp
  arm_in_view_test.cpp
  DEPS chessarm_app)
