# The command-line tool. Each subcommand is one cmd_<name>.cpp that registers itself (registry.hpp);
# they are compiled as an OBJECT library so no registration is dropped by the linker.
file(GLOB SHIPLAND_CMD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_library(shipland_cli OBJECT registry.cpp ${SHIPLAND_CMD_SOURCES})
target_include_directories(shipland_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(shipland_cli PUBLIC ${SHIPLAND_STAGE_TARGETS} CLI11::CLI11 fmt::fmt opencv_core PRIVATE shipland_warnings)

add_executable(shipland main.cpp)
target_link_libraries(shipland PRIVATE shipland_cli shipland_warnings)

# Tests of the tool itself (exit codes, messages, outputs): cli_*_test.cpp run the built binary.
file(GLOB SHIPLAND_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli_*_test.cpp)
if(BUILD_TESTING AND SHIPLAND_CLI_TESTS)
  shipland_add_test(cli_test SOURCES ${SHIPLAND_CLI_TESTS} DEPS shipland::io shipland_cli)  # shipland_cli: the helipad files' loader, tested in-process
  target_include_directories(cli_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(cli_test PRIVATE SHIPLAND_EXE="$<TARGET_FILE:shipland>")
  add_dependencies(cli_test shipland)
endif()
