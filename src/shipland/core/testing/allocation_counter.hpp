#pragma once
// Counts heap allocations, for the tests that check a hot path allocates nothing after warm-up.
// Linking the `shipland_allocation_counter` library into a test binary replaces the global
// operator new/delete of that binary with counting versions (OpenCV's cv::fastMalloc is not seen).
namespace shipland::testing {

/// Number of calls to the global operator new (scalar and array) since the program started.
long heap_allocations();

/// Number of calls to malloc since the program started (OpenCV's cv::fastMalloc included; operator
/// new's own calls too). Using it replaces malloc in that binary (malloc_counter.cpp).
long malloc_calls();

}  // namespace shipland::testing
