# planner: time parameterization, FCL scene, OMPL fallback, chess move -> pick/place plan.
# OMPL and FCL stay private (DESIGN.md: third-party types never cross a public API).
chessarm_add_module(planner
  SOURCES
    src/timing.cpp
  PUBLIC_DEPS chessarm::arm
  PRIVATE_DEPS chessarm_ompl fcl
)
