# The robot-specific dynamics generator as CMake functions, in the chessarm build and installed
# with find_package(chessarm) (docs/arm_dynamics_library.md). The generator is the executable
# chessarm_codegen (target chessarm::codegen after find_package).
#
# chessarm_generate_dynamics(<target> NAMESPACE <ns> (URDF <file> [BASE <link>] [TIP <link>] |
#     ROBOT <ar4-mk1|ar4-mk2|ar4-mk3>) [NOTES <line>...] [LIBM_TRIG] [NO_CLONES]
#     [PRUNE_INERTIA <eps>])
#   Adds the static library <target> holding the generated functions of one serial arm:
#   chessarm::arm::generated::<ns>::inverse_dynamics, inverse_dynamics_wrench,
#   inverse_dynamics_payload, gravity_torques, coriolis, mass_matrix, fk, declared in
#   <chessarm/arm/generated/<ns>.hpp> (written next to the source under
#   <current binary dir>/chessarm_generated/). A URDF the generator cannot handle (not a serial
#   chain, a floating or planar joint, a missing inertial, ...) stops the configure step with the
#   generator's message naming the element and its line -- when the generator already exists
#   (after find_package); inside the chessarm build it is built first and the check runs at
#   build time.
#   PRUNE_INERTIA <eps> (off by default: every inertial term as given): treats as exact zero each
#   product of inertia below eps times its link's largest principal moment and each centre of
#   mass coordinate below eps times its link's |c|, eps in (0, 1e-3]; the generator prints the
#   terms it dropped and lists them in the header (docs/arm_dynamics.md "Pruning negligible
#   inertial terms"). A bad eps is refused like a bad URDF.
#
# chessarm_generate_dynamics_sources(<cpp_var> <hpp_var> NAMESPACE <ns> ... [OUTPUT_DIR <dir>])
#   The same custom command without the library: returns the generated .cpp and header paths
#   (the header under <dir>/chessarm/arm/generated/), for targets that compile several robots.
#
# The generated .cpp is compiled with -ffp-contract=fast (ISO C++ builds do not contract): only
# the x86-64-v3 clones have fused multiply-adds to contract into; the baseline clone is unchanged.
# No -march flag is used or needed (runtime dispatch between the clones).

function(_chessarm_codegen_program out_var)
  if(TARGET chessarm::codegen)
    set(${out_var} chessarm::codegen PARENT_SCOPE)
  elseif(TARGET chessarm_codegen)
    set(${out_var} chessarm_codegen PARENT_SCOPE)
  else()
    message(FATAL_ERROR "chessarm_generate_dynamics: no generator (chessarm::codegen); "
                        "call find_package(chessarm) first")
  endif()
endfunction()

function(chessarm_generate_dynamics_sources cpp_var hpp_var)
  cmake_parse_arguments(ARG "LIBM_TRIG;NO_CLONES" "NAMESPACE;ROBOT;URDF;BASE;TIP;OUTPUT_DIR;PRUNE_INERTIA"
                        "NOTES" ${ARGN})
  if(NOT ARG_NAMESPACE)
    message(FATAL_ERROR "chessarm_generate_dynamics: NAMESPACE is required")
  endif()
  if((ARG_ROBOT AND ARG_URDF) OR (NOT ARG_ROBOT AND NOT ARG_URDF))
    message(FATAL_ERROR "chessarm_generate_dynamics(${ARG_NAMESPACE}): give exactly one of "
                        "URDF <file> or ROBOT <ar4-mkN>")
  endif()
  if(NOT ARG_OUTPUT_DIR)
    set(ARG_OUTPUT_DIR ${CMAKE_CURRENT_BINARY_DIR}/chessarm_generated)
  endif()
  _chessarm_codegen_program(gen)
  set(dir ${ARG_OUTPUT_DIR}/chessarm/arm/generated)
  set(cpp ${dir}/${ARG_NAMESPACE}.cpp)
  set(hpp ${dir}/${ARG_NAMESPACE}.hpp)
  set(model_args)
  set(depends)
  if(ARG_ROBOT)
    list(APPEND model_args --robot ${ARG_ROBOT})
  else()
    get_filename_component(urdf ${ARG_URDF} ABSOLUTE)
    list(APPEND model_args --urdf ${urdf})
    list(APPEND depends ${urdf})
    if(ARG_BASE)
      list(APPEND model_args --base ${ARG_BASE})
    endif()
    if(ARG_TIP)
      list(APPEND model_args --tip ${ARG_TIP})
    endif()
  endif()
  if(DEFINED ARG_PRUNE_INERTIA)
    list(APPEND model_args --prune-inertia "${ARG_PRUNE_INERTIA}")
  elseif("PRUNE_INERTIA" IN_LIST ARG_KEYWORDS_MISSING_VALUES)
    message(FATAL_ERROR "chessarm_generate_dynamics(${ARG_NAMESPACE}): PRUNE_INERTIA needs a "
                        "value (the relative threshold, e.g. 1e-6)")
  endif()
  # Configure-time check of the description, when the generator exists already.
  get_target_property(imported ${gen} IMPORTED)
  if(imported)
    get_target_property(gen_path ${gen} LOCATION)
    execute_process(COMMAND ${gen_path} --check ${model_args}
                    RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
    if(NOT rc EQUAL 0)
      string(STRIP "${err}" err)
      message(FATAL_ERROR "chessarm_generate_dynamics(${ARG_NAMESPACE}): ${err}")
    endif()
  else()
    list(APPEND depends ${gen})
  endif()
  set(args --namespace ${ARG_NAMESPACE} --out-cpp ${cpp} --out-hpp ${hpp} ${model_args})
  foreach(note IN LISTS ARG_NOTES)
    list(APPEND args --header-note ${note})
  endforeach()
  if(ARG_LIBM_TRIG)
    list(APPEND args --libm-trig)
  endif()
  if(ARG_NO_CLONES)
    list(APPEND args --no-clones)
  endif()
  add_custom_command(OUTPUT ${cpp} ${hpp}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${dir}
    COMMAND ${gen} ${args}
    DEPENDS ${depends}
    COMMENT "chessarm_codegen: generating ${ARG_NAMESPACE} dynamics"
    VERBATIM)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    set_source_files_properties(${cpp} PROPERTIES COMPILE_OPTIONS -ffp-contract=fast)
  endif()
  set(${cpp_var} ${cpp} PARENT_SCOPE)
  set(${hpp_var} ${hpp} PARENT_SCOPE)
endfunction()

function(chessarm_generate_dynamics target)
  cmake_parse_arguments(ARG "" "OUTPUT_DIR" "" ${ARGN})
  set(out ${CMAKE_CURRENT_BINARY_DIR}/chessarm_generated/${target})
  chessarm_generate_dynamics_sources(cpp hpp ${ARG_UNPARSED_ARGUMENTS} OUTPUT_DIR ${out})
  add_library(${target} STATIC ${cpp} ${hpp})
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${out}>)
  target_compile_features(${target} PUBLIC cxx_std_20)
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()
