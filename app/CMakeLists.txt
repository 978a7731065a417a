# The chessarm CLI: chessarm_app holds everything testable, the executable only main().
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
  src/commands/replay.cpp
  src/commands/engine.cpp
  src/commands/plan.cpp
  src/commands/render.cpp
  src/commands/calibrate.cpp
  src/game/record.cpp
)
target_include_directories(chessarm_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(chessarm_app PUBLIC chessarm::planner opencv_core opencv_imgproc opencv_imgcodecs)
target_link_libraries(chessarm_app PUBLIC chessarm::common chessarm::board chessarm::engine chessarm::vision chessarm::arm
  chessarm::arm_generated nlohmann_json::nlohmann_json)
target_compile_definitions(chessarm_app PRIVATE CHESSARM_VERSION="${PROJECT_VERSION}"
  CHESSARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
chessarm_target_flags(chessarm_app)

add_executable(chessarm src/main.cpp)
target_link_libraries(chessarm PRIVATE chessarm_app)
chessarm_target_flags(chessarm)
