# arm: robot model, kinematics, dynamics + code generator, controller (model part) and
# serial drivers, trajectory streamer, firmware emulator (driver part).
set(ARM_MODEL_SOURCES
  src/trajectory.cpp
)
set(ARM_DRIVER_SOURCES
)
chessarm_add_module(arm
  SOURCES ${ARM_MODEL_SOURCES} ${ARM_DRIVER_SOURCES}
  PUBLIC_DEPS chessarm::common Eigen3::Eigen Threads::Threads
)
