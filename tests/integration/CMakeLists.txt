# Whole flows through the real `chessarm` binary: simulated games, faults, kill -9 + resume.
# The simulated arm runs faster than real time, so a host busy with other tests would stall the
# streamer by many simulated milliseconds: these games run alone (RUN_SERIAL).
chessarm_add_test(integration SERIAL SOURCES play_test.cpp arm_moves_test.cpp hand_eye_test.cpp
  play_recorded_test.cpp play_plant_test.cpp play_slip_test.cpp
  web_browser_test.cpp
  DEPS chessarm::board chessarm_app nlohmann_json::nlohmann_json)
# The scripted UCI engine peer of arm_moves_test.cpp (plays a fixed list of moves).
add_executable(scripted_uci scripted_uci.cpp)
add_dependencies(test_integration chessarm scripted_uci)
target_compile_definitions(test_integration PRIVATE
  CHESSARM_EXE="$<TARGET_FILE:chessarm>" SCRIPTED_UCI_EXE="$<TARGET_FILE:scripted_uci>")
# chessarm soak: schedule and process bookkeeping, a short soak (1 game, kill -9 + resume) and
# the checks on tampered records; the longer soak is labelled slow.
chessarm_add_test(soak SERIAL SOURCES soak_test.cpp
  DEPS chessarm_app nlohmann_json::nlohmann_json)
add_dependencies(test_soak chessarm)
target_compile_definitions(test_soak PRIVATE CHESSARM_EXE="$<TARGET_FILE:chessarm>")
