# The dynamics code generator of the arm module (docs/arm_dynamics.md).
#   chessarm_arm_codegen  internal static library: expression graph, emitter, tracer
#   chessarm_codegen      the build-time program (one run per robot description)
#   chessarm::arm_generated  the generated AR4 MK3, MK2 and MK1 functions; their headers
#                         chessarm/arm/generated/ar4_mk{3,2,1}.hpp are generated too (into
#                         <build>/generated/) and installed
add_library(chessarm_arm_codegen STATIC
  ${CMAKE_CURRENT_LIST_DIR}/../src/codegen/expr.cpp
  ${CMAKE_CURRENT_LIST_DIR}/../src/codegen/emit.cpp
  ${CMAKE_CURRENT_LIST_DIR}/../src/codegen/generate.cpp)
target_include_directories(chessarm_arm_codegen PUBLIC ${CMAKE_CURRENT_LIST_DIR}/../src)
target_link_libraries(chessarm_arm_codegen PUBLIC chessarm::arm)
chessarm_target_flags(chessarm_arm_codegen)

add_executable(chessarm_codegen ${CMAKE_CURRENT_LIST_DIR}/chessarm_codegen.cpp)
target_link_libraries(chessarm_codegen PRIVATE chessarm_arm_codegen)
chessarm_target_flags(chessarm_codegen)

# chessarm_generate_dynamics(<out_cpp_var> NAMESPACE <ns> (ROBOT <ar4-mkN> | URDF <file>
#     [BASE <link>] [TIP <link>]) OUT_HPP_VAR <var> [NOTES <line>...] [LIBM_TRIG] [NO_CLONES])
# Adds the custom command that runs chessarm_codegen at build time and returns the generated
# .cpp and header (chessarm/arm/generated/<ns>.hpp under <build>/generated/; NOTES are extra
# lines for the header's file comment). Call it in the
# directory of the target that compiles the result (CMake's rule for custom-command outputs).
# The generated .cpp is compiled with -ffp-contract=fast (the project builds ISO C++, where GCC
# does not contract): only the x86-64-v3 clones have FMA instructions to contract into, the
# baseline code is unchanged; the 1e-12 tests against the recursive code cover both.
function(chessarm_generate_dynamics out_var)
  cmake_parse_arguments(ARG "LIBM_TRIG;NO_CLONES" "NAMESPACE;ROBOT;URDF;BASE;TIP;OUT_HPP_VAR" "NOTES"
                        ${ARGN})
  if(NOT ARG_OUT_HPP_VAR)
    message(FATAL_ERROR "chessarm_generate_dynamics(${ARG_NAMESPACE}): OUT_HPP_VAR is required")
  endif()
  set(dir ${PROJECT_BINARY_DIR}/generated/chessarm/arm/generated)
  set(cpp ${dir}/${ARG_NAMESPACE}.cpp)
  set(hpp ${dir}/${ARG_NAMESPACE}.hpp)
  set(args --namespace ${ARG_NAMESPACE} --out-cpp ${cpp} --out-hpp ${hpp})
  foreach(note IN LISTS ARG_NOTES)
    list(APPEND args --header-note ${note})
  endforeach()
  set(depends chessarm_codegen)
  if(ARG_ROBOT)
    list(APPEND args --robot ${ARG_ROBOT})
  else()
    list(APPEND args --urdf ${ARG_URDF})
    list(APPEND depends ${ARG_URDF})
    if(ARG_BASE)
      list(APPEND args --base ${ARG_BASE})
    endif()
    if(ARG_TIP)
      list(APPEND args --tip ${ARG_TIP})
    endif()
  endif()
  if(ARG_LIBM_TRIG)
    list(APPEND args --libm-trig)
  endif()
  if(ARG_NO_CLONES)
    list(APPEND args --no-clones)
  endif()
  set(${ARG_OUT_HPP_VAR} ${hpp} PARENT_SCOPE)
  add_custom_command(OUTPUT ${cpp} ${hpp}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${dir}
    COMMAND chessarm_codegen ${args}
    DEPENDS ${depends}
    COMMENT "chessarm_codegen: generating ${ARG_NAMESPACE} dynamics"
    VERBATIM)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    set_source_files_properties(${cpp} PROPERTIES COMPILE_OPTIONS -ffp-contract=fast)
  endif()
  set(${out_var} ${cpp} PARENT_SCOPE)
endfunction()

set(_chessarm_mk12_note
  "MK1 and MK2 share one geometry (d6 = 36.25 mm, shared/research/ar4.md) and inertia model,"
  "so ar4_mk1 and ar4_mk2 compute the same values (both exist so callers can name their variant).")
chessarm_generate_dynamics(_chessarm_ar4_mk3_cpp NAMESPACE ar4_mk3 ROBOT ar4-mk3
  OUT_HPP_VAR _chessarm_ar4_mk3_hpp)
chessarm_generate_dynamics(_chessarm_ar4_mk2_cpp NAMESPACE ar4_mk2 ROBOT ar4-mk2
  OUT_HPP_VAR _chessarm_ar4_mk2_hpp NOTES ${_chessarm_mk12_note})
chessarm_generate_dynamics(_chessarm_ar4_mk1_cpp NAMESPACE ar4_mk1 ROBOT ar4-mk1
  OUT_HPP_VAR _chessarm_ar4_mk1_hpp NOTES ${_chessarm_mk12_note})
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
