# The chessarm CLI: chessarm_app holds everything testable, the executable only main().
# The config reader is its own small library so fuzz/fuzz_config.cpp builds without the app.
add_library(chessarm_app_config STATIC src/config/yaml_reader.cpp src/config/app_config.cpp
  src/cli/number_list.cpp)
target_include_directories(chessarm_app_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(chessarm_app_config PUBLIC chessarm::planner chessarm_sim_config yaml-cpp)
target_compile_definitions(chessarm_app_config PRIVATE CHESSARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  CHESSARM_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/chessarm")
chessarm_target_flags(chessarm_app_config)

add_library(chessarm_app STATIC
  src/cli/args.cpp
  src/commands/commands.cpp
  src/commands/arm.cpp
  src/commands/arm_driver.cpp
  src/commands/arm_id.cpp
  src/commands/arm_model.cpp
  src/commands/firmware_sim.cpp
  src/commands/perft.cpp
  src/commands/pgn.cpp
  src/commands/vision.cpp
  src/commands/vision_location.cpp
  src/commands/vision_reference.cpp
  src/commands/vision_accuracy.cpp
  src/commands/vision_types.cpp
  src/commands/vision_accuracy_real.cpp
  src/commands/replay.cpp
  src/commands/engine.cpp
  src/commands/plan.cpp
  src/commands/render.cpp
  src/commands/calibrate.cpp
  src/game/record.cpp
  src/calib/hand_eye.cpp
  src/calib/hand_eye_refine.cpp
  src/play/arm_link.cpp
  src/play/camera_source.cpp
  src/play/arm_scene.cpp
  src/play/arm_in_view.cpp
  src/play/clear_view.cpp
  src/play/eyes.cpp
  src/play/opponent.cpp
  src/play/hand_eye_view.cpp
  src/play/hand_eye_flow.cpp
  src/play/show.cpp
  src/play/events.cpp
  src/play/subscribers.cpp
  src/play/startup.cpp
  src/play/seeing.cpp
  src/play/person_turn.cpp
  src/play/engine_turn.cpp
  src/play/arm_turn.cpp
  src/play/motion.cpp
  src/play/held_piece.cpp
  src/play/record_ply.cpp
  src/play/game.cpp
  src/commands/play.cpp
  src/commands/view.cpp
  src/web/scene_json.cpp
  src/web/live_state.cpp
  src/web/replay.cpp
  src/web/server.cpp
  src/commands/soak.cpp
  src/soak/assess.cpp
  src/soak/motion_log.cpp
  src/soak/checks.cpp
  src/soak/process.cpp
  src/soak/soak.cpp
  src/commands/calibrate_hand_eye.cpp
  src/kit/drawing.cpp
  src/kit/frame_tiles.cpp
  src/kit/layout.cpp
  src/kit/kit.cpp
  src/setup/corners_check.cpp
  src/setup/reach.cpp
  src/setup/tag_size.cpp
  src/setup/setup_check.cpp
  src/setup/next_step.cpp
  src/commands/kit.cpp
  src/commands/setup_check.cpp
)
target_include_directories(chessarm_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
# The web view's server: Debian's cpp-httplib 0.11 (a shared library; its pkg-config flags
# select the same TLS/compression build as the library's).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
target_link_libraries(chessarm_app PUBLIC PkgConfig::HTTPLIB)
target_link_libraries(chessarm_app PUBLIC chessarm::planner opencv_core opencv_imgproc opencv_imgcodecs)
target_link_libraries(chessarm_app PUBLIC chessarm::common chessarm::board chessarm::engine
  chessarm::arm chessarm::arm_emulator chessarm::arm_generated chessarm::vision chessarm::planner chessarm::sim
  chessarm_app_config nlohmann_json::nlohmann_json yaml-cpp)
target_compile_definitions(chessarm_app PRIVATE CHESSARM_VERSION="${PROJECT_VERSION}"
  CHESSARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  CHESSARM_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/chessarm")
chessarm_target_flags(chessarm_app)

add_executable(chessarm src/main.cpp)
target_link_libraries(chessarm PRIVATE chessarm_app)
chessarm_target_flags(chessarm)
