# arm: robot model, kinematics, dynamics + code generator, controller (model part) and
# serial drivers, trajectory streamer, firmware emulator (driver part).
set(ARM_MODEL_SOURCES
  src/trajectory.cpp
  src/robot_model.cpp
  src/urdf.cpp
  src/kinematics.cpp
  src/ik_analytic.cpp
  src/ik_numeric.cpp
)
set(ARM_DRIVER_SOURCES
)
chessarm_add_module(arm
  SOURCES ${ARM_MODEL_SOURCES} ${ARM_DRIVER_SOURCES}
  PUBLIC_DEPS chessarm::common Eigen3::Eigen Threads::Threads
  PRIVATE_DEPS urdfdom::urdfdom_model
)
