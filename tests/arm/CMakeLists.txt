# (tests for arm)
chessarm_add_test(arm
  SOURCES
    driver_transport_test.cpp
    driver_params_test.cpp
    driver_ros_test.cpp
    driver_annin_test.cpp
    driver_gripper_test.cpp
  DEPS chessarm::arm
)
