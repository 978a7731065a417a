# Header-only vocabulary shared by every module: Expected/Error and the always-on assert.
add_library(chessarm_common INTERFACE)
add_library(chessarm::common ALIAS chessarm_common)
set_target_properties(chessarm_common PROPERTIES EXPORT_NAME common)
target_include_directories(chessarm_common INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(chessarm_common INTERFACE cxx_std_20)
set_property(GLOBAL APPEND PROPERTY CHESSARM_EXPORTED_TARGETS chessarm_common)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
