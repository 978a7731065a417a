# A tiny outside project: proves that `cmake --install` produces a usable CMake package
# (.ci/run configures this against the install tree and runs it), including the dynamics
# generator for any serial arm (docs/arm_dynamics_library.md).
cmake_minimum_required(VERSION 3.25)
project(chessarm_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(chessarm REQUIRED)

# Two more arms, URDFs the project wrote from published DH data (assets/robots/).
set(robots ${CMAKE_CURRENT_SOURCE_DIR}/../../assets/robots)
chessarm_generate_dynamics(ur5e_dynamics NAMESPACE ur5e URDF ${robots}/ur5e_dh.urdf TIP flange)
chessarm_generate_dynamics(panda_dynamics NAMESPACE panda URDF ${robots}/panda_dh.urdf TIP flange)

# .ci/run configures once more with each URDF of bad/: the configure step must stop, naming the
# element and its line.
if(CHESSARM_CONSUMER_BAD_URDF)
  chessarm_generate_dynamics(bad_dynamics NAMESPACE bad URDF ${CHESSARM_CONSUMER_BAD_URDF})
endif()
# ... and with a bad PRUNE_INERTIA value: the configure step must stop, naming the option.
if(DEFINED CHESSARM_CONSUMER_BAD_PRUNE)
  chessarm_generate_dynamics(bad_prune NAMESPACE bad_prune URDF ${robots}/ur5e_dh.urdf TIP flange
                             PRUNE_INERTIA ${CHESSARM_CONSUMER_BAD_PRUNE})
endif()

add_executable(consumer main.cpp arm_generated.cpp other_arms.cpp)
target_link_libraries(consumer PRIVATE chessarm::board chessarm::arm chessarm::arm_generated
                                       ur5e_dynamics panda_dynamics)
target_compile_definitions(consumer PRIVATE CHESSARM_CONSUMER_ROBOTS="${robots}")
