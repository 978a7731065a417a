# Tests for engine-bridge: UCI parsing, strength mapping, the child-process layer, fault
# engines and the real Debian stockfish (/usr/games/stockfish).

# The misbehaving peer: one program, its misbehaviour chosen by argv[1] (see its header).
add_executable(chessarm_fault_engine fault_engine.cpp)
target_link_libraries(chessarm_fault_engine PRIVATE Threads::Threads)
chessarm_target_flags(chessarm_fault_engine)

chessarm_add_test(engine
  SOURCES
    uci_test.cpp
    strength_test.cpp
    process_test.cpp
    fault_test.cpp
    stockfish_test.cpp
    cli_test.cpp
  DEPS chessarm::engine chessarm::board
)
target_compile_definitions(test_engine PRIVATE
  CHESSARM_FAULT_ENGINE="$<TARGET_FILE:chessarm_fault_engine>"
  CHESSARM_CLI="$<TARGET_FILE:chessarm>")
# cli_test.cpp runs the chessarm binary: it is built by the normal full build; it is not a
# build dependency so that this module's tests can be built while the app is being worked on.
add_dependencies(test_engine chessarm_fault_engine)
