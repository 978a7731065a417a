# (tests for arm)
# arm-dyn: the 7-joint test URDF's dynamics, generated at build time like the AR4's.
chessarm_generate_dynamics_sources(_dyn_arm7_cpp _dyn_arm7_hpp NAMESPACE dyn_arm7
  URDF ${CMAKE_CURRENT_SOURCE_DIR}/dynamics_arm7.urdf TIP flange
  OUTPUT_DIR ${PROJECT_BINARY_DIR}/generated)
# The UR5e-like and Panda-like arms the install consumer generates too (assets/robots/).
foreach(_arm ur5e panda)
  chessarm_generate_dynamics_sources(_dyn_${_arm}_cpp _dyn_${_arm}_hpp NAMESPACE dyn_${_arm}
    URDF ${PROJECT_SOURCE_DIR}/assets/robots/${_arm}_dh.urdf TIP flange
    OUTPUT_DIR ${PROJECT_BINARY_DIR}/generated)
endforeach()
# The AR4 MK3 with --prune-inertia 1e-6 (dynamics_prune_test.cpp).
chessarm_generate_dynamics_sources(_dyn_ar4_pruned_cpp _dyn_ar4_pruned_hpp NAMESPACE dyn_ar4_pruned
  ROBOT ar4-mk3 PRUNE_INERTIA 1e-6 OUTPUT_DIR ${PROJECT_BINARY_DIR}/generated)
chessarm_add_test(arm
  SOURCES
    driver_transport_test.cpp
    driver_params_test.cpp
    driver_ros_test.cpp
    driver_annin_test.cpp
    driver_gripper_test.cpp
    driver_sim_clock_test.cpp
    driver_plant_test.cpp
    dynamics_test.cpp
    dynamics_codegen_test.cpp
    dynamics_codegen_more_test.cpp
    dynamics_payload_test.cpp
    dynamics_prune_test.cpp
    dynamics_controller_test.cpp
    dynamics_kdl.cpp
    kinematics_model_test.cpp
    kinematics_fk_test.cpp
    kinematics_ik_test.cpp
    urdf_reader_test.cpp
    ${_dyn_arm7_cpp} ${_dyn_arm7_hpp}
    ${_dyn_ur5e_cpp} ${_dyn_ur5e_hpp} ${_dyn_panda_cpp} ${_dyn_panda_hpp}
    ${_dyn_ar4_pruned_cpp} ${_dyn_ar4_pruned_hpp}
  DEPS chessarm::arm chessarm::arm_emulator chessarm::arm_generated chessarm_arm_codegen orocos-kdl urdfdom::urdfdom_model
)
target_include_directories(test_arm PRIVATE ${PROJECT_BINARY_DIR}/generated)
# The emulator's test hooks (arm/src/driver/emulator_test_access.hpp, not installed).
target_include_directories(test_arm PRIVATE ${PROJECT_SOURCE_DIR}/arm/src)
