# Whole flows through the real `chessarm` binary: simulated games, faults, kill -9 + resume.
# The simulated arm runs faster than real time, so a host busy with other tests would stall the
# streamer by many simulated milliseconds: these games run alone (RUN_SERIAL).
chessarm_add_test(integration SERIAL SOURCES play_test.cpp
  DEPS chessarm::board nlohmann_json::nlohmann_json)
add_dependencies(test_integration chessarm)
target_compile_definitions(test_integration PRIVATE
  CHESSARM_EXE="$<TARGET_FILE:chessarm>")
