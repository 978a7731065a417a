# A tiny outside project: proves that `cmake --install` produces a usable CMake package
# (.ci/run configures this against the install tree and runs it).
cmake_minimum_required(VERSION 3.25)
project(chessarm_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(chessarm REQUIRED)

add_executable(consumer main.cpp arm_generated.cpp)
target_link_libraries(consumer PRIVATE chessarm::board chessarm::arm_generated)
