# (tests for planner)
chessarm_add_test(planner
  SOURCES
    timing_test.cpp
  DEPS chessarm::planner
)
