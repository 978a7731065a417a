chessarm_add_test(sim SOURCES
  world_physics_test.cpp
  physics_config_test.cpp
  grip_creep_test.cpp
  DEPS chessarm::sim)
