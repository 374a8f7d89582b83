#pragma once
// Run-time choice of the render stage's vector kernels. Its per-pixel loops (effects.cpp,
// jpeg_model.cpp) are each written once and compiled twice: for the x86-64 baseline (SSE2) and for
// AVX2, without FMA, so that both builds do the same IEEE operations in the same order on every
// value and give the same images bit for bit (tested); the AVX2 build is used when the CPU has it.
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__AVX2__)
#define SHIPLAND_RENDER_AVX2 1  // wide builds with __attribute__((target("avx2")))
#else
#define SHIPLAND_RENDER_AVX2 0  // not x86-64, or the whole build targets AVX2 already
#endif

namespace shipland::render {

/// True when the library has AVX2 builds of its kernels and the CPU (and OS) run AVX2.
inline bool cpu_has_avx2() {
#if SHIPLAND_RENDER_AVX2
  static const bool has = __builtin_cpu_supports("avx2");
  return has;
#else
  return false;
#endif
}

/// 8 floats, 8 int32, 8 bytes; unaligned and allowed to alias their element type (as the
/// intrinsics' __m256_u). The baseline build splits the operations into SSE2 halves.
typedef float V8f __attribute__((vector_size(32), aligned(4), may_alias));
typedef int V8i __attribute__((vector_size(32), aligned(4), may_alias));
typedef unsigned char V8u8 __attribute__((vector_size(8), aligned(1), may_alias));

}  // namespace shipland::render
