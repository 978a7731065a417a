# libFuzzer harnesses (issue 9; docs/fuzzing.md). Configure with clang and
# -DCHESSARM_FUZZ=ON; scripts/fuzz does that in build-fuzz/ with the libraries instrumented
# (-fsanitize=fuzzer-no-link,address,undefined via CMAKE_CXX_FLAGS).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "CHESSARM_FUZZ needs clang (libFuzzer); use scripts/fuzz")
endif()

# chessarm_add_fuzzer(<name> SOURCES <src>... DEPS <target>... [PRIVATE_INCLUDES <dir>...])
function(chessarm_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_INCLUDES" ${ARGN})
  add_executable(fuzz_${name} ${ARG_SOURCES})
  target_link_libraries(fuzz_${name} PRIVATE ${ARG_DEPS})
  target_include_directories(fuzz_${name} PRIVATE ${ARG_PRIVATE_INCLUDES})
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined
                                              -fno-omit-frame-pointer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  chessarm_target_flags(fuzz_${name})
  set_property(GLOBAL APPEND PROPERTY CHESSARM_FUZZERS fuzz_${name})
endfunction()

chessarm_add_fuzzer(fen SOURCES fuzz_fen.cpp DEPS chessarm::board)
chessarm_add_fuzzer(move SOURCES fuzz_move.cpp DEPS chessarm::board)
chessarm_add_fuzzer(pgn SOURCES fuzz_pgn.cpp DEPS chessarm::board)
chessarm_add_fuzzer(uci_engine SOURCES fuzz_uci_engine.cpp DEPS chessarm::engine)
chessarm_add_fuzzer(firmware SOURCES fuzz_firmware.cpp DEPS chessarm::arm
                    PRIVATE_INCLUDES ${PROJECT_SOURCE_DIR}/arm/src)
chessarm_add_fuzzer(urdf SOURCES fuzz_urdf.cpp DEPS chessarm::arm)
chessarm_add_fuzzer(camera SOURCES fuzz_camera.cpp DEPS chessarm::vision)
chessarm_add_fuzzer(manifest SOURCES fuzz_manifest.cpp DEPS chessarm::vision)
chessarm_add_fuzzer(image SOURCES fuzz_image.cpp DEPS chessarm::vision)
chessarm_add_fuzzer(config SOURCES fuzz_config.cpp DEPS chessarm_app_config)

get_property(_fuzzers GLOBAL PROPERTY CHESSARM_FUZZERS)
add_custom_target(fuzzers DEPENDS ${_fuzzers})
