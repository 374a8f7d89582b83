# bench_vision counts malloc calls per frame with the project's malloc counter
# (src/shipland/core/testing/malloc_counter.cpp, shipland::testing::malloc_calls()).
target_link_libraries(bench_vision PRIVATE shipland_allocation_counter)
