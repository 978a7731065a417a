# (tests for planner)
