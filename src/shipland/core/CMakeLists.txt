shipland_add_library(core
  SOURCES rotation.cpp pose.cpp table.cpp error.cpp camera.cpp helipad.cpp
  DEPS Eigen3::Eigen)
# The data directory's default is compiled into error.cpp alone (PRIVATE): a checkout elsewhere then
# changes one object, not the command line of every target (ccache hits across worktrees).
target_compile_definitions(shipland_core PRIVATE SHIPLAND_DEFAULT_DATA_DIR="${SHIPLAND_DATA_DIR}")
shipland_add_test(core_test
  SOURCES rotation_test.cpp pose_test.cpp table_test.cpp camera_test.cpp helipad_test.cpp
  DEPS shipland::core)

# Test support: a counting global operator new / malloc for the "no allocation after warm-up"
# tests and bench_vision's allocs_per_frame counter (built with or without the tests).
add_library(shipland_allocation_counter STATIC testing/allocation_counter.cpp testing/malloc_counter.cpp)
target_include_directories(shipland_allocation_counter PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_compile_features(shipland_allocation_counter PUBLIC cxx_std_20)
target_link_libraries(shipland_allocation_counter PRIVATE shipland_warnings)
shipland_add_test(allocation_counter_test SOURCES testing/allocation_counter_test.cpp DEPS shipland_allocation_counter)
