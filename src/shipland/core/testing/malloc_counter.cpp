// The malloc counter of allocation_counter.hpp: replaces malloc in the binaries that call
// malloc_calls() (a static library's object is linked only when one of its symbols is used, so
// the binaries that count operator new alone keep libc's malloc untouched).
#include <atomic>
#include <cstddef>

#include "shipland/core/testing/allocation_counter.hpp"

namespace {
std::atomic<long> g_mallocs{0};
}

extern "C" void* __libc_malloc(std::size_t);
extern "C" void* malloc(std::size_t n) {
  g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}

namespace shipland::testing {

long malloc_calls() { return g_mallocs.load(std::memory_order_relaxed); }

}  // namespace shipland::testing
