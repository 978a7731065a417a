# The dynamics code generator of the arm module (docs/arm_dynamics.md).
#   chessarm_arm_codegen  internal static library: expression graph, emitter, tracer
#   chessarm_codegen      the build-time program (one run per robot description)
#   chessarm::arm_generated  the generated AR4 MK3, MK2 and MK1 functions; their headers
#                         chessarm/arm/generated/ar4_mk{3,2,1}.hpp are generated too (into
#                         <build>/generated/) and installed
add_library(chessarm_arm_codegen STATIC
  ${CMAKE_CURRENT_LIST_DIR}/../src/codegen/expr.cpp
  ${CMAKE_CURRENT_LIST_DIR}/../src/codegen/emit.cpp
  ${CMAKE_CURRENT_LIST_DIR}/../src/codegen/generate.cpp
  ${CMAKE_CURRENT_LIST_DIR}/../src/codegen/prune_inertia.cpp
  ${CMAKE_CURRENT_LIST_DIR}/../src/codegen/trig_source.cpp)
target_include_directories(chessarm_arm_codegen PUBLIC ${CMAKE_CURRENT_LIST_DIR}/../src)
target_link_libraries(chessarm_arm_codegen PUBLIC chessarm::arm)
chessarm_target_flags(chessarm_arm_codegen)

add_executable(chessarm_codegen ${CMAKE_CURRENT_LIST_DIR}/chessarm_codegen.cpp)
target_link_libraries(chessarm_codegen PRIVATE chessarm_arm_codegen)
chessarm_target_flags(chessarm_codegen)

# chessarm_generate_dynamics(<target> ...) and chessarm_generate_dynamics_sources(...): the
# same functions find_package(chessarm) installs (cmake/ChessarmGenerateDynamics.cmake).
include(${PROJECT_SOURCE_DIR}/cmake/ChessarmGenerateDynamics.cmake)
install(TARGETS chessarm_codegen EXPORT chessarmTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
set_target_properties(chessarm_codegen PROPERTIES EXPORT_NAME codegen)

set(_chessarm_mk12_note
  "MK1 and MK2 share one geometry (d6 = 36.25 mm, shared/research/ar4.md) and inertia model,"
  "so ar4_mk1 and ar4_mk2 compute the same values (both exist so callers can name their variant).")
set(_gen_dir ${PROJECT_BINARY_DIR}/generated)
chessarm_generate_dynamics_sources(_chessarm_ar4_mk3_cpp _chessarm_ar4_mk3_hpp NAMESPACE ar4_mk3
  ROBOT ar4-mk3 OUTPUT_DIR ${_gen_dir})
chessarm_generate_dynamics_sources(_chessarm_ar4_mk2_cpp _chessarm_ar4_mk2_hpp NAMESPACE ar4_mk2
  ROBOT ar4-mk2 OUTPUT_DIR ${_gen_dir} NOTES ${_chessarm_mk12_note})
chessarm_generate_dynamics_sources(_chessarm_ar4_mk1_cpp _chessarm_ar4_mk1_hpp NAMESPACE ar4_mk1
  ROBOT ar4-mk1 OUTPUT_DIR ${_gen_dir} NOTES ${_chessarm_mk12_note})
chessarm_add_module(arm_generated
  SOURCES ${_chessarm_ar4_mk3_cpp} ${_chessarm_ar4_mk2_cpp} ${_chessarm_ar4_mk1_cpp}
          ${_chessarm_ar4_mk3_hpp} ${_chessarm_ar4_mk2_hpp} ${_chessarm_ar4_mk1_hpp})
target_include_directories(chessarm_arm_generated PUBLIC
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>)
install(FILES ${_chessarm_ar4_mk3_hpp} ${_chessarm_ar4_mk2_hpp} ${_chessarm_ar4_mk1_hpp}
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/chessarm/arm/generated)

# chessarm_ginac_stats (with CHESSARM_BENCH, when GiNaC is installed): operation count of the
# GiNaC-expanded inverse dynamics, for comparison with the generated code (docs/arm_dynamics.md).
if(CHESSARM_BENCH)
  find_path(CHESSARM_GINAC_INCLUDE ginac/ginac.h)
  find_library(CHESSARM_GINAC_LIB ginac)
  find_library(CHESSARM_CLN_LIB cln)
  if(CHESSARM_GINAC_INCLUDE AND CHESSARM_GINAC_LIB AND CHESSARM_CLN_LIB)
    add_executable(chessarm_ginac_stats ${CMAKE_CURRENT_LIST_DIR}/ginac_expand_stats.cpp)
    target_include_directories(chessarm_ginac_stats PRIVATE ${CMAKE_CURRENT_LIST_DIR}/../src
                                                            ${CHESSARM_GINAC_INCLUDE})
    target_link_libraries(chessarm_ginac_stats PRIVATE chessarm::arm ${CHESSARM_GINAC_LIB}
                                                       ${CHESSARM_CLN_LIB})
    chessarm_target_flags(chessarm_ginac_stats)
  endif()
endif()
