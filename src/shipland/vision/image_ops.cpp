// Small image operations of the detector's steps: bilinear sampling, box decimation, the marks'
// threshold, edge location along a profile, line fits (declared in detector_impl.hpp).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>
#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define SHIPLAND_X86_SIMD 1
#endif

#include "shipland/vision/detector_impl.hpp"

namespace shipland::vision::detail {

// Bilinear intensity (0..255, marks bright) of a BGR image at a full-resolution pixel; < 0 outside.
double sample_intensity(const cv::Mat& bgr, const Vec2& uv, bool dark_marks) {
  const double x = uv.x(), y = uv.y();
  if (!(x >= 0.0 && y >= 0.0 && x <= bgr.cols - 1.001 && y <= bgr.rows - 1.001)) return -1.0;
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const double ax = x - x0, ay = y - y0;
  const auto grey = [&](int xx, int yy) {
    const cv::Vec3b& p = bgr.at<cv::Vec3b>(yy, xx);
    return 0.114 * p[0] + 0.587 * p[1] + 0.299 * p[2];
  };
  const double v = (1 - ay) * ((1 - ax) * grey(x0, y0) + ax * grey(x0 + 1, y0)) +
                  ay * ((1 - ax) * grey(x0, y0 + 1) + ax * grey(x0 + 1, y0 + 1));
  return dark_marks ? 255.0 - v : v;
}

// Bilinear B, G, R at a full-resolution pixel (detector_impl.hpp).
bool sample_bgr(const cv::Mat& bgr, const Vec2& uv, Vec3& bgr_out) {
  const double x = uv.x(), y = uv.y();
  if (!(x >= 0.0 && y >= 0.0 && x <= bgr.cols - 1.001 && y <= bgr.rows - 1.001)) return false;
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const double ax = x - x0, ay = y - y0;
  const cv::Vec3b &p00 = bgr.at<cv::Vec3b>(y0, x0), &p01 = bgr.at<cv::Vec3b>(y0, x0 + 1);
  const cv::Vec3b &p10 = bgr.at<cv::Vec3b>(y0 + 1, x0), &p11 = bgr.at<cv::Vec3b>(y0 + 1, x0 + 1);
  for (int c = 0; c < 3; ++c)
    bgr_out(c) = (1 - ay) * ((1 - ax) * p00[c] + ax * p01[c]) + ay * ((1 - ax) * p10[c] + ax * p11[c]);
  return true;
}

// vocc: max - min of the bilinear B, G, R at a full-resolution pixel (detector_impl.hpp).
double sample_chroma(const cv::Mat& bgr, const Vec2& uv) {
  Vec3 c;
  if (!sample_bgr(bgr, uv, c)) return -1.0;
  return c.maxCoeff() - c.minCoeff();
}

// vocc: the foreign-colour limit of both evidence paths (detector_impl.hpp).
double foreign_chroma_limit(double* mark, int n_mark, double* ground, int n_ground, double margin_dn) {
  if (n_mark <= 0 || n_ground <= 0) return std::numeric_limits<double>::infinity();
  std::nth_element(mark, mark + n_mark / 2, mark + n_mark);
  std::nth_element(ground, ground + n_ground / 2, ground + n_ground);
  return std::max(mark[n_mark / 2], ground[n_ground / 2]) + margin_dn;
}

// vspeed: the intensity profile along a segment, p_i = p0 + i dp for i < n (full-resolution
// pixels), as sample_intensity at each p_i. The image is convex, so when both ends are inside every
// sample is, and the per-sample bounds test and function call go.
bool profile_inside(const cv::Mat& bgr, const Vec2& p0, const Vec2& dp, int n) {
  if (n <= 0) return false;
  const Vec2 p1 = p0 + static_cast<double>(n - 1) * dp;
  const double xmax = bgr.cols - 1.001, ymax = bgr.rows - 1.001;
  const auto inside = [&](const Vec2& p) { return p.x() >= 0.0 && p.y() >= 0.0 && p.x() <= xmax && p.y() <= ymax; };
  return inside(p0) && inside(p1);
}

void sample_profile(const cv::Mat& bgr, const Vec2& p0, const Vec2& dp, int n, bool dark_marks, double* out) {
  if (n <= 0) return;
  if (!profile_inside(bgr, p0, dp, n)) {
    for (int i = 0; i < n; ++i) out[i] = sample_intensity(bgr, p0 + static_cast<double>(i) * dp, dark_marks);
    return;
  }
  sample_profile_part(bgr, p0, dp, 0, n, dark_marks, out);
}

#ifdef SHIPLAND_X86_SIMD
namespace {
void sample_profile_part_avx2(const cv::Mat& bgr, const Vec2& p0, const Vec2& dp, int i0, int i1, bool dark_marks,
                              double* out);
}  // namespace
#endif

// vspeed5: samples i0 <= i < i1 of a profile that profile_inside() accepted (sample_profile's
// inner loop: the same numbers for any part).
void sample_profile_part(const cv::Mat& bgr, const Vec2& p0, const Vec2& dp, int i0, int i1, bool dark_marks, double* out) {
#ifdef SHIPLAND_X86_SIMD
  if (simd_avx2_enabled()) {  // the same numbers, four samples at a time
    sample_profile_part_avx2(bgr, p0, dp, i0, i1, dark_marks, out);
    return;
  }
#endif
  // The luma in 14-bit fixed point (the Rec. 601 weights 0.114, 0.587, 0.299 as 1868, 9617, 4899
  // / 16384, COLOR_BGR2GRAY's), the bilinear weights in float: exact to ~1e-4 DN of the double form.
  const uchar* data = bgr.data;
  const std::size_t row = bgr.step[0];
  const auto luma = [](const uchar* p) { return static_cast<float>(p[0] * 1868 + p[1] * 9617 + p[2] * 4899); };
  constexpr float kScale = 1.0f / 16384.0f;
  // vspeed4: at 0.5 px spacing consecutive samples often fall in the same 2 x 2 cell: its four
  // lumas are kept from the previous sample (the same values, computed once).
  int cx = -1, cy = -1;
  float l00 = 0, l01 = 0, l10 = 0, l11 = 0;
  for (int i = i0; i < i1; ++i) {
    const double x = p0.x() + i * dp.x(), y = p0.y() + i * dp.y();
    const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
    const float ax = static_cast<float>(x - x0), ay = static_cast<float>(y - y0);
    if (x0 != cx || y0 != cy) {
      const uchar* a = data + static_cast<std::size_t>(y0) * row + 3 * static_cast<std::size_t>(x0);
      const uchar* b = a + row;
      l00 = luma(a);
      l01 = luma(a + 3);
      l10 = luma(b);
      l11 = luma(b + 3);
      cx = x0;
      cy = y0;
    }
    const float top = l00 + ax * (l01 - l00), bottom = l10 + ax * (l11 - l10);
    const double v = static_cast<double>((top + ay * (bottom - top)) * kScale);
    out[i] = dark_marks ? 255.0 - v : v;
  }
}

// vspeed: asks the memory system for the pixels sample_profile(p0, dp, n) will read (the rows of
// each sample's 2 x 2 neighbourhood). The frame is cold in the caches (a new camera frame), and a
// profile across a horizontal edge reads a new row, a new cache line, per sample; fetched ahead of
// use, several profiles' lines are on their way at once instead of one at a time.
void prefetch_profile(const cv::Mat& bgr, const Vec2& p0, const Vec2& dp, int n) {
  if (n <= 0) return;
  const double xmax = bgr.cols - 1.001, ymax = bgr.rows - 1.001;
  const std::size_t row = bgr.step[0];
  // vspeed4: with at most 0.5 px between samples, every other sample (and the last) meets every
  // row the profile reads (a 64-byte line holds 21 pixels of a row).
  // vspeed6: in general every k-th sample (and the last), k = the most samples that move at most
  // one row and 8 pixels along a row: each visited sample asks for its cell's two rows, so every
  // row in between is met, and a row's line (21 pixels) at least every 8 pixels. A profile across
  // a vertical edge (along a row) now takes 2-3 visits instead of 11 for 21 samples. The bounds
  // test per sample only where an end is outside the image (it is convex).
  const double ay = std::abs(dp.y()), ax = std::abs(dp.x());
  const double k_rows = ay > 0 ? 1.0 / ay : 1e9, k_cols = ax > 0 ? 8.0 / ax : 1e9;
  const int stride = static_cast<int>(std::clamp(std::min(k_rows, k_cols), 1.0, 64.0));
  const auto inside = [&](double x, double y) { return x >= 0.0 && y >= 0.0 && x <= xmax && y <= ymax; };
  const Vec2 p1 = p0 + static_cast<double>(n - 1) * dp;
  const bool all_inside = inside(p0.x(), p0.y()) && inside(p1.x(), p1.y());
  for (int i = 0; i < n; i = (i + stride < n || i == n - 1) ? i + stride : n - 1) {
    const double x = p0.x() + i * dp.x(), y = p0.y() + i * dp.y();
    if (!all_inside && !inside(x, y)) continue;
    const uchar* a = bgr.data + static_cast<std::size_t>(y) * row + 3 * static_cast<std::size_t>(x);
    __builtin_prefetch(a);
    __builtin_prefetch(a + row);
  }
}

// Decimation of an 8-bit BGR image by an integer factor d, each output pixel the mean of a d x d
// block (what cv::resize(INTER_AREA) computes for integer factors, without its per-call set-up).
// Two passes per output row, both over contiguous memory so the compiler vectorises them: the d
// source rows summed into 16-bit column sums (d <= 8: at most 8 x 255 per column), then d
// neighbouring pixels' column sums added per channel. No allocation once dst has its size.
namespace {

constexpr int kMaxRowBytes = 3 * 4096;  // widest source row (pixels x 3 channels) handled here

template <int D, int R>
void box_decimate_fixed(const cv::Mat& src, cv::Mat& dst) {
  const int w = src.cols / D, h = src.rows / D, n = 3 * w * D;
  dst.create(h, w, CV_8UC3);
  constexpr int kN = D * R, kHalf = kN / 2, kFirst = (D - R) / 2;  // the block's R central rows
  std::array<std::uint16_t, kMaxRowBytes> col{};
  for (int y = 0; y < h; ++y) {
    const uchar* r0 = src.ptr<uchar>(y * D + kFirst);
    for (int k = 0; k < n; ++k) col[static_cast<std::size_t>(k)] = r0[k];
    for (int j = 1; j < R; ++j) {
      const uchar* r = src.ptr<uchar>(y * D + kFirst + j);
      for (int k = 0; k < n; ++k) col[static_cast<std::size_t>(k)] = static_cast<std::uint16_t>(col[static_cast<std::size_t>(k)] + r[k]);
    }
    uchar* out = dst.ptr<uchar>(y);
    const std::uint16_t* c = col.data();
    for (int x = 0; x < w; ++x, c += 3 * D, out += 3) {
      int s0 = 0, s1 = 0, s2 = 0;
      for (int i = 0; i < D; ++i) {
        s0 += c[3 * i];
        s1 += c[3 * i + 1];
        s2 += c[3 * i + 2];
      }
      out[0] = static_cast<uchar>((s0 + kHalf) / kN);
      out[1] = static_cast<uchar>((s1 + kHalf) / kN);
      out[2] = static_cast<uchar>((s2 + kHalf) / kN);
    }
  }
}

}  // namespace

void box_decimate(const cv::Mat& src, int d, cv::Mat& dst) {
  const bool fits = 3 * src.cols <= kMaxRowBytes;
  if (d == 2 && fits) box_decimate_fixed<2, 2>(src, dst);
  else if (d == 4 && fits) box_decimate_fixed<4, 4>(src, dst);
  else if (d == 8 && fits) box_decimate_fixed<8, 8>(src, dst);
  else cv::resize(src, dst, cv::Size(src.cols / d, src.rows / d), 0, 0, cv::INTER_AREA);
}

// The same with only the two central rows of each d x d block (d = 8 or 16): 2d samples per output
// pixel, so 16 at d = 8 as a full 4 x 4 block has, for a quarter (eighth) of the memory traffic:
// whole rows are skipped, and reading the source is what the full decimation's time goes to.
void row_pair_decimate(const cv::Mat& src, int d, cv::Mat& dst) {
  const bool fits = 3 * src.cols <= kMaxRowBytes;
  if (d == 4 && fits) box_decimate_fixed<4, 2>(src, dst);
  else if (d == 8 && fits) box_decimate_fixed<8, 2>(src, dst);
  else if (d == 16 && fits) box_decimate_fixed<16, 2>(src, dst);
  else box_decimate(src, d, dst);
}

// 3 x 3 mean of an 8-bit BGR image, rounded to nearest, borders reflected without repeating the
// edge pixel (cv::blur's default BORDER_REFLECT_101). Vertical sums of three rows into 16-bit
// column sums, then three neighbouring columns per channel.
void mean3x3_bgr(const cv::Mat& src, cv::Mat& dst) {
  dst.create(src.size(), CV_8UC3);
  const int w = src.cols, h = src.rows, n = 3 * w;
  if (w < 2 || h < 2 || n > kMaxRowBytes) {
    cv::blur(src, dst, cv::Size(3, 3));
    return;
  }
  std::array<std::uint16_t, kMaxRowBytes + 6> col{};
  std::uint16_t* c = col.data() + 3;  // c[-3..-1] and c[n..n+2] hold the reflected columns
  for (int y = 0; y < h; ++y) {
    const uchar* a = src.ptr<uchar>(y == 0 ? 1 : y - 1);
    const uchar* b = src.ptr<uchar>(y);
    const uchar* e = src.ptr<uchar>(y == h - 1 ? h - 2 : y + 1);
    for (int k = 0; k < n; ++k) c[k] = static_cast<std::uint16_t>(a[k] + b[k] + e[k]);
    for (int ch = 0; ch < 3; ++ch) {
      c[ch - 3] = c[3 + ch];
      c[n + ch] = c[n - 6 + ch];
    }
    uchar* out = dst.ptr<uchar>(y);
    for (int k = 0; k < n; ++k) out[k] = static_cast<uchar>((c[k - 3] + c[k] + c[k + 3] + 4) / 9);
  }
}

// vspeed3: step 1 in one pass (declared in detector_impl.hpp). Per working row: the block's R
// central source rows summed into 16-bit column sums (vectorised), the D pixels of each block
// added by log2(D) in-place folds (c[k] += c[k + 3], then + 6, + 12, ...: contiguous, vectorised;
// a fold reads ahead of what it writes), the block means written as three planar rows; the 3 x 3
// mean of the last three such rows, per plane; then intensity and zone test per pixel (planar,
// vectorised). Only three decimated rows exist at a time, in the L1 cache.
namespace {

// vspeed5: the AVX2 path of step 1 (runtime-dispatched: the build targets SSE2 only). Whether the
// CPU has AVX2 (asked once), and whether the detector uses it (the default when it has; tests
// switch it off to compare both paths bit for bit).
bool cpu_has_avx2() {
#ifdef SHIPLAND_X86_SIMD
  static const bool has = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") != 0;
  }();
  return has;
#else
  return false;
#endif
}
bool g_use_avx2 = cpu_has_avx2();

}  // namespace

bool simd_avx2_available() { return cpu_has_avx2(); }
bool simd_avx2_enabled() { return g_use_avx2; }
void set_simd_avx2_enabled(bool on) { g_use_avx2 = on && cpu_has_avx2(); }

#ifdef SHIPLAND_X86_SIMD
namespace {

// vspeed5: the lumas x 16384 (sample_profile_part's fixed point: B 1868 + G 9617 + R 4899) of the
// 2 x 2 cell whose top-left pixel is at `a` (the row below at a + row), before their last sum:
// [BG00 R00 BG01 R01 | BG10 R10 BG11 R11] (B 1868 + G 9617 and R 4899 + 0 per pixel, int32; the
// top row's two pixels in the low lane, the bottom row's in the high lane). Reads 8 bytes per row
// where that stays inside the image's last byte `end`, else copies the 6 it needs.
// (vspeed6: the pairs' last sum, the conversion to float and the transposition now happen for
// two and four cells at once in sample_profile_part_avx2.)
[[gnu::target("avx2"), gnu::always_inline]] inline __m256i cell_pairs_avx2(const uchar* a, std::size_t row,
                                                                          const uchar* end) {
  __m128i q;
  if (a + row + 8 <= end) {
    q = _mm_unpacklo_epi64(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(a)),
                           _mm_loadl_epi64(reinterpret_cast<const __m128i*>(a + row)));
  } else {
    alignas(16) uchar t[16] = {};
    std::memcpy(t, a, 6);
    std::memcpy(t + 8, a + row, 6);
    q = _mm_load_si128(reinterpret_cast<const __m128i*>(t));
  }
  // [B G R 0] per pixel (the top row's two, then the bottom row's), in 16 bits; the pairs' products
  // (B 1868 + G 9617, R 4899 + 0) in 32 bits.
  const __m128i sel = _mm_setr_epi8(0, 1, 2, -1, 3, 4, 5, -1, 8, 9, 10, -1, 11, 12, 13, -1);
  const __m256i bgr16 = _mm256_cvtepu8_epi16(_mm_shuffle_epi8(q, sel));
  const __m256i weights = _mm256_setr_epi16(1868, 9617, 4899, 0, 1868, 9617, 4899, 0, 1868, 9617, 4899, 0, 1868, 9617,
                                            4899, 0);
  return _mm256_madd_epi16(bgr16, weights);
}

// sample_profile_part four samples at a time: the positions in double (p0 + i dp), their cells and
// float weights, the four cells' lumas (integers, then floats: the same values), the bilinear
// blend in float with the same operations in the same order (no FMA in this target), then to
// double. A last group of fewer than four repeats the last sample in its unused lanes (inside the
// image). vspeed6: two cells' pair sums added by one hadd (hadd(A, B) = [A00 A01 B00 B01 | A10 A11
// B10 B11]), converted to float together, and one shuffle per corner pair gives [l00 | l10] and
// [l01 | l11] of the four samples: the top and bottom rows blended in one 256-bit step. The cells'
// byte offsets y0 row + 3 x0 in 32-bit lanes (images under 2^31 bytes).
[[gnu::target("avx2")]] void sample_profile_part_avx2(const cv::Mat& bgr, const Vec2& p0, const Vec2& dp, int i0,
                                                      int i1, bool dark_marks, double* out) {
  const uchar* data = bgr.data;
  const std::size_t row = bgr.step[0];
  const uchar* end = data + static_cast<std::size_t>(bgr.rows - 1) * row + 3 * static_cast<std::size_t>(bgr.cols);
  const bool offsets32 = static_cast<std::size_t>(bgr.rows) * row < (std::size_t{1} << 31);
  const __m128i row32 = _mm_set1_epi32(static_cast<int>(offsets32 ? row : 0));
  const __m256d px = _mm256_set1_pd(p0.x()), py = _mm256_set1_pd(p0.y());
  const __m256d dx = _mm256_set1_pd(dp.x()), dy = _mm256_set1_pd(dp.y());
  const __m128 scale = _mm_set1_ps(1.0f / 16384.0f);
  const __m128i last = _mm_set1_epi32(i1 - 1), lanes = _mm_setr_epi32(0, 1, 2, 3);
  for (int i = i0; i < i1; i += 4) {
    const __m256d fi = _mm256_cvtepi32_pd(_mm_min_epi32(_mm_add_epi32(_mm_set1_epi32(i), lanes), last));
    const __m256d x = _mm256_add_pd(px, _mm256_mul_pd(fi, dx)), y = _mm256_add_pd(py, _mm256_mul_pd(fi, dy));
    const __m128i x0 = _mm256_cvttpd_epi32(x), y0 = _mm256_cvttpd_epi32(y);  // x, y >= 0: truncation = floor
    const __m128 ax = _mm256_cvtpd_ps(_mm256_sub_pd(x, _mm256_cvtepi32_pd(x0)));
    const __m128 ay = _mm256_cvtpd_ps(_mm256_sub_pd(y, _mm256_cvtepi32_pd(y0)));
    const uchar* a[4];  // (no lambda: it would not inherit this function's target)
    if (offsets32) {
      alignas(16) int off[4];
      _mm_store_si128(reinterpret_cast<__m128i*>(off),
                      _mm_add_epi32(_mm_mullo_epi32(y0, row32), _mm_add_epi32(x0, _mm_add_epi32(x0, x0))));
      for (int k = 0; k < 4; ++k) a[k] = data + off[k];
    } else {
      alignas(16) int xs[4], ys[4];
      _mm_store_si128(reinterpret_cast<__m128i*>(xs), x0);
      _mm_store_si128(reinterpret_cast<__m128i*>(ys), y0);
      for (int k = 0; k < 4; ++k) a[k] = data + static_cast<std::size_t>(ys[k]) * row + 3 * static_cast<std::size_t>(xs[k]);
    }
    const __m256 P = _mm256_cvtepi32_ps(_mm256_hadd_epi32(cell_pairs_avx2(a[0], row, end), cell_pairs_avx2(a[1], row, end)));
    const __m256 Q = _mm256_cvtepi32_ps(_mm256_hadd_epi32(cell_pairs_avx2(a[2], row, end), cell_pairs_avx2(a[3], row, end)));
    const __m256 c0 = _mm256_shuffle_ps(P, Q, _MM_SHUFFLE(2, 0, 2, 0));  // [l00 of the 4 | l10 of the 4]
    const __m256 c1 = _mm256_shuffle_ps(P, Q, _MM_SHUFFLE(3, 1, 3, 1));  // [l01 | l11]
    const __m256 ax2 = _mm256_set_m128(ax, ax);
    const __m256 tb = _mm256_add_ps(c0, _mm256_mul_ps(ax2, _mm256_sub_ps(c1, c0)));  // [top | bottom]
    const __m128 top = _mm256_castps256_ps128(tb), bottom = _mm256_extractf128_ps(tb, 1);
    const __m128 v = _mm_mul_ps(_mm_add_ps(top, _mm_mul_ps(ay, _mm_sub_ps(bottom, top))), scale);
    __m256d vd = _mm256_cvtps_pd(v);
    if (dark_marks) vd = _mm256_sub_pd(_mm256_set1_pd(255.0), vd);
    if (i + 4 <= i1) {
      _mm256_storeu_pd(out + i, vd);
    } else {
      alignas(32) double t[4];
      _mm256_store_pd(t, vd);
      for (int k = 0; k < i1 - i; ++k) out[i + k] = t[k];
    }
  }
}

}  // namespace
#endif

namespace {

#ifdef SHIPLAND_X86_SIMD
// vspeed5: one working row of the decimation by 4 (the block's R = 1 or 2 central rows), as
// decimate_row_planar<4, R>, 16 blocks (64 source pixels, 192 bytes per row) per iteration:
// the B, G, R bytes of 16 pixels gathered by byte shuffles (two 48-byte groups per 256-bit
// register, one per 128-bit lane), adjacent pairs summed (maddubs), then pairs of pairs (madd):
// each block's sum of 4 R samples per channel, rounded and shifted as the scalar code does.
// Returns the number of blocks done (a multiple of 16); the caller does the rest.
struct Deinterleave3 {
  alignas(16) std::array<std::array<std::array<std::uint8_t, 16>, 3>, 3> mask{};  // [channel][source vector][byte]
  constexpr Deinterleave3() {
    for (int ch = 0; ch < 3; ++ch)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 16; ++k) {
          const int src = 3 * k + ch - 16 * j;  // byte of pixel k, channel ch, in source vector j
          mask[static_cast<std::size_t>(ch)][static_cast<std::size_t>(j)][static_cast<std::size_t>(k)] =
              src >= 0 && src < 16 ? static_cast<std::uint8_t>(src) : std::uint8_t{0x80};
        }
  }
};
constexpr Deinterleave3 kDeinterleave3{};

// The deinterleave masks in both 128-bit lanes: m[ch][j] picks channel ch from register j.
[[gnu::target("avx2")]] inline void load_deinterleave_masks_avx2(__m256i (&m)[3][3]) {
  for (int ch = 0; ch < 3; ++ch)
    for (int j = 0; j < 3; ++j)
      m[ch][j] = _mm256_broadcastsi128_si256(_mm_load_si128(reinterpret_cast<const __m128i*>(kDeinterleave3.mask[static_cast<std::size_t>(ch)][static_cast<std::size_t>(j)].data())));
}

// The 96 bytes at p (8 blocks: 4 per 128-bit lane) as three registers.
struct Avx2Group {
  __m256i v0, v1, v2;
};
[[gnu::target("avx2"), gnu::always_inline]] inline __m256i load2_avx2(const uchar* lo, const uchar* hi) {
  return _mm256_inserti128_si256(_mm256_castsi128_si256(_mm_loadu_si128(reinterpret_cast<const __m128i*>(lo))),
                                 _mm_loadu_si128(reinterpret_cast<const __m128i*>(hi)), 1);
}
[[gnu::target("avx2"), gnu::always_inline]] inline Avx2Group load_group_avx2(const uchar* p) {
  return Avx2Group{load2_avx2(p, p + 48), load2_avx2(p + 16, p + 64), load2_avx2(p + 32, p + 80)};
}
// Channel ch's 16 bytes per lane (pixel order; masks m[0..2] of that channel), their adjacent
// pairs summed: 16 x u16 <= 510.
[[gnu::target("avx2"), gnu::always_inline]] inline __m256i pairs_avx2(const Avx2Group& q, const __m256i* m, __m256i ones8) {
  const __m256i c = _mm256_or_si256(_mm256_or_si256(_mm256_shuffle_epi8(q.v0, m[0]), _mm256_shuffle_epi8(q.v1, m[1])),
                                    _mm256_shuffle_epi8(q.v2, m[2]));
  return _mm256_maddubs_epi16(c, ones8);
}

template <int R>
[[gnu::target("avx2")]] int decimate_row4_avx2(const uchar* r0, const uchar* r1, int w, uchar* b, uchar* g, uchar* r) {
  static_assert(R == 1 || R == 2, "one or two rows per block");
  constexpr int kShift = R == 1 ? 2 : 3;
  const __m256i half = _mm256_set1_epi32(R == 1 ? 2 : 4);
  const __m256i ones8 = _mm256_set1_epi8(1), ones16 = _mm256_set1_epi16(1);
  __m256i m[3][3];
  load_deinterleave_masks_avx2(m);
  uchar* const out[3] = {b, g, r};
  int x = 0;
  for (; x + 16 <= w; x += 16) {
    const std::size_t off = 12 * static_cast<std::size_t>(x);
    const Avx2Group a0 = load_group_avx2(r0 + off), a1 = load_group_avx2(r0 + off + 96);  // blocks 0-7, 8-15
    Avx2Group b0 = a0, b1 = a1;
    if constexpr (R == 2) {
      b0 = load_group_avx2(r1 + off);
      b1 = load_group_avx2(r1 + off + 96);
    }
    for (int ch = 0; ch < 3; ++ch) {
      __m256i s0 = pairs_avx2(a0, m[ch], ones8), s1 = pairs_avx2(a1, m[ch], ones8);
      if constexpr (R == 2) {
        s0 = _mm256_add_epi16(s0, pairs_avx2(b0, m[ch], ones8));
        s1 = _mm256_add_epi16(s1, pairs_avx2(b1, m[ch], ones8));
      }
      const __m256i q0 = _mm256_srli_epi32(_mm256_add_epi32(_mm256_madd_epi16(s0, ones16), half), kShift);
      const __m256i q1 = _mm256_srli_epi32(_mm256_add_epi32(_mm256_madd_epi16(s1, ones16), half), kShift);
      // packs works per lane: [0-3, 8-11 | 4-7, 12-15] -> the 64-bit quarters reordered to 0-15.
      const __m256i p16 = _mm256_permute4x64_epi64(_mm256_packs_epi32(q0, q1), 0xD8);
      const __m128i p8 = _mm_packus_epi16(_mm256_castsi256_si128(p16), _mm256_extracti128_si256(p16, 1));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(out[ch] + x), p8);
    }
  }
  return x;
}

// vspeed7: one working row of the decimation by 2 (both rows of each 2 x 2 block), as
// decimate_row_planar<2, 2>, 32 blocks (64 source pixels, 192 bytes per row) per iteration: the
// same shuffles as decimate_row4_avx2 (16 pixels per 128-bit lane = 8 blocks), adjacent pairs
// summed (maddubs: one block row), the two rows added, then (sum + 2) >> 2 in 16-bit lanes, as the
// scalar code rounds. Returns the number of blocks done (a multiple of 32); the caller does the rest.
[[gnu::target("avx2")]] int decimate_row2_avx2(const uchar* r0, const uchar* r1, int w, uchar* b, uchar* g, uchar* r) {
  const __m256i ones8 = _mm256_set1_epi8(1), two = _mm256_set1_epi16(2);
  __m256i m[3][3];
  load_deinterleave_masks_avx2(m);
  uchar* const out[3] = {b, g, r};
  int x = 0;
  for (; x + 32 <= w; x += 32) {
    const std::size_t off = 6 * static_cast<std::size_t>(x);
    // Lanes: a0 = [blocks 0-7 | 8-15], a1 = [16-23 | 24-31] of row 0; b0, b1 of row 1.
    const Avx2Group a0 = load_group_avx2(r0 + off), a1 = load_group_avx2(r0 + off + 96);
    const Avx2Group b0 = load_group_avx2(r1 + off), b1 = load_group_avx2(r1 + off + 96);
    for (int ch = 0; ch < 3; ++ch) {
      const __m256i s0 = _mm256_add_epi16(pairs_avx2(a0, m[ch], ones8), pairs_avx2(b0, m[ch], ones8));
      const __m256i s1 = _mm256_add_epi16(pairs_avx2(a1, m[ch], ones8), pairs_avx2(b1, m[ch], ones8));
      const __m256i q0 = _mm256_srli_epi16(_mm256_add_epi16(s0, two), 2);
      const __m256i q1 = _mm256_srli_epi16(_mm256_add_epi16(s1, two), 2);
      // packus works per lane: [0-7, 16-23 | 8-15, 24-31] -> the 64-bit quarters reordered to 0-31.
      const __m256i p8 = _mm256_permute4x64_epi64(_mm256_packus_epi16(q0, q1), 0xD8);
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(out[ch] + x), p8);
    }
  }
  return x;
}
#endif

constexpr int kFusedMaxWidth = 4096;  // source pixels per row handled by fused_preprocess

template <int S>
inline void fold(std::uint16_t* c, int n) {
  for (int k = 0; k + S < n; ++k) c[k] = static_cast<std::uint16_t>(c[k] + c[k + S]);
}

// One working row (block row y) of the decimation, as box_decimate_fixed<D, R>, into planes b, g, r.
template <int D, int R, bool kSimd>
void decimate_row_planar(const cv::Mat& src, int y, int w, std::uint16_t* col, uchar* b, uchar* g, uchar* r) {
  constexpr int kN = D * R, kHalf = kN / 2, kFirst = (D - R) / 2;
  static_assert((kN & (kN - 1)) == 0, "the block's sample count is a power of two");
  constexpr int kShift = kN == 1 ? 0 : kN == 2 ? 1 : kN == 4 ? 2 : kN == 8 ? 3 : kN == 16 ? 4 : kN == 32 ? 5 : kN == 64 ? 6 : 7;
#ifdef SHIPLAND_X86_SIMD
  if constexpr (kSimd && D == 4 && (R == 1 || R == 2)) {  // vspeed5: the AVX2 path, then the rest
    const uchar* r0 = src.ptr<uchar>(y * D + kFirst);
    const uchar* r1 = src.ptr<uchar>(y * D + kFirst + R - 1);
    for (int x = decimate_row4_avx2<R>(r0, r1, w, b, g, r); x < w; ++x) {
      int s[3] = {0, 0, 0};
      for (int j = 0; j < R; ++j) {
        const uchar* p = (j == 0 ? r0 : r1) + 12 * x;
        for (int i = 0; i < 4; ++i)
          for (int ch = 0; ch < 3; ++ch) s[ch] += p[3 * i + ch];
      }
      b[x] = static_cast<uchar>((s[0] + kHalf) >> kShift);
      g[x] = static_cast<uchar>((s[1] + kHalf) >> kShift);
      r[x] = static_cast<uchar>((s[2] + kHalf) >> kShift);
    }
    return;
  }
  if constexpr (kSimd && D == 2 && R == 2) {  // vspeed7: the AVX2 path, then the rest
    const uchar* r0 = src.ptr<uchar>(y * 2);
    const uchar* r1 = src.ptr<uchar>(y * 2 + 1);
    for (int x = decimate_row2_avx2(r0, r1, w, b, g, r); x < w; ++x) {
      const uchar* p = r0 + 6 * x;
      const uchar* q = r1 + 6 * x;
      b[x] = static_cast<uchar>((p[0] + p[3] + q[0] + q[3] + kHalf) >> kShift);
      g[x] = static_cast<uchar>((p[1] + p[4] + q[1] + q[4] + kHalf) >> kShift);
      r[x] = static_cast<uchar>((p[2] + p[5] + q[2] + q[5] + kHalf) >> kShift);
    }
    return;
  }
#endif
  const int n = 3 * w * D;
  const uchar* r0 = src.ptr<uchar>(y * D + kFirst);
  for (int k = 0; k < n; ++k) col[k] = r0[k];
  for (int j = 1; j < R; ++j) {
    const uchar* rj = src.ptr<uchar>(y * D + kFirst + j);
    for (int k = 0; k < n; ++k) col[k] = static_cast<std::uint16_t>(col[k] + rj[k]);
  }
  if constexpr (D >= 2) fold<3>(col, n);
  if constexpr (D >= 4) fold<6>(col, n);
  if constexpr (D >= 8) fold<12>(col, n);
  if constexpr (D >= 16) fold<24>(col, n);
  for (int x = 0; x < w; ++x) {
    const std::uint16_t* c = col + 3 * D * x;
    b[x] = static_cast<uchar>((c[0] + kHalf) >> kShift);
    g[x] = static_cast<uchar>((c[1] + kHalf) >> kShift);
    r[x] = static_cast<uchar>((c[2] + kHalf) >> kShift);
  }
}

// Asks for the cache lines of block row y's R central source rows.
template <int D, int R>
void prefetch_block(const cv::Mat& src, int y, int w) {
  constexpr int kFirst = (D - R) / 2;
  const int bytes = 3 * w * D;
  for (int j = 0; j < R; ++j) {
    const uchar* p = src.ptr<uchar>(y * D + kFirst + j);
    for (int k = 0; k < bytes; k += 64) __builtin_prefetch(p + k);
    __builtin_prefetch(p + bytes - 1);
  }
}

// (vspeed5: always inlined into its two dispatch wrappers below, so that its loops are compiled for
// the wrapper's instruction set: SSE2, or AVX2 with kSimd.)
template <int D, int R, bool kSimd>
[[gnu::always_inline]] inline void fused_preprocess_fixed(const cv::Mat& src, bool dark, const ZoneColourTest& t, cv::Mat& gray,
                                                          cv::Mat& zone) {
  const int w = src.cols / D, h = src.rows / D;
  std::array<std::uint16_t, 3 * kFusedMaxWidth> col;  // column sums of one block row (no init needed)
  std::array<std::array<uchar, 3 * kFusedMaxWidth / D>, 3> ring;  // three decimated rows, planes B | G | R
  std::array<std::uint16_t, kFusedMaxWidth / D + 2> cs;           // one plane's vertical 3-sums, reflected ends
  std::array<uchar, 3 * kFusedMaxWidth / D> mean;                 // the 3 x 3 mean of one row, planes B | G | R
  const auto plane = [&](int row, int ch) { return ring[static_cast<std::size_t>(row % 3)].data() + ch * w; };
  const auto produce = [&](int row) {
    if (row + 2 < h) prefetch_block<D, R>(src, row + 2, w);
    decimate_row_planar<D, R, kSimd>(src, row, w, col.data(), plane(row, 0), plane(row, 1), plane(row, 2));
  };
  prefetch_block<D, R>(src, 0, w);
  prefetch_block<D, R>(src, 1, w);
  produce(0);
  produce(1);
  const int gray_xor = dark ? 255 : 0;  // 255 - v == v ^ 255 for 0 <= v <= 255
  const auto u16 = [](int v) { return static_cast<std::uint16_t>(std::clamp(v, 0, 255)); };
  const std::uint16_t v_lo = u16(t.v_lo), v_hi = u16(t.v_hi), s_lo = u16(t.s_lo), s_hi = u16(t.s_hi);
  for (int y = 0; y < h; ++y) {
    if (y >= 1 && y + 1 < h) produce(y + 1);
    const int ya = y == 0 ? 1 : y - 1, ye = y == h - 1 ? h - 2 : y + 1;  // BORDER_REFLECT_101
    for (int ch = 0; ch < 3; ++ch) {
      const uchar* a = plane(ya, ch);
      const uchar* b = plane(y, ch);
      const uchar* e = plane(ye, ch);
      std::uint16_t* c = cs.data() + 1;
      for (int x = 0; x < w; ++x) c[x] = static_cast<std::uint16_t>(a[x] + b[x] + e[x]);
      c[-1] = c[1];
      c[w] = c[w - 2];
      uchar* m = mean.data() + ch * w;
      // (s + 4) / 9 for s + 4 <= 9 x 255 + 4 = 2299 as ((s + 4) x 7282) >> 16: 7282 / 65536 exceeds
      // 1/9 by 1/(9 x 32768), which adds < 0.008 to a quotient whose fraction is at most 8/9.
      // In 16-bit lanes (the high half of a 16 x 16 product), so that it vectorises.
      for (int x = 0; x < w; ++x) {
        const std::uint16_t s9 = static_cast<std::uint16_t>(c[x - 1] + c[x] + c[x + 1] + 4);
        m[x] = static_cast<uchar>((static_cast<std::uint32_t>(s9) * 7282u) >> 16);
      }
    }
    const uchar* mb = mean.data();
    const uchar* mg = mb + w;
    const uchar* mr = mg + w;
    uchar* gr = gray.ptr<uchar>(y);
    uchar* zr = zone.ptr<uchar>(y);
    for (int x = 0; x < w; ++x) {
      const int gv = (mb[x] * 1868 + mg[x] * 9617 + mr[x] * 4899 + 8192) >> 14;  // Rec. 601 luma, as COLOR_BGR2GRAY
      gr[x] = static_cast<uchar>(gv ^ gray_xor);
    }
    // The zone test in 8- and 16-bit lanes: V = max, S in 0..255 is 255 (V - min) / V, compared
    // without dividing (255 x 255 fits in 16 bits).
    for (int x = 0; x < w; ++x) {
      const uchar v8 = std::max(mb[x], std::max(mg[x], mr[x])), mn8 = std::min(mb[x], std::min(mg[x], mr[x]));
      const std::uint16_t v = v8, sn = static_cast<std::uint16_t>(255 * static_cast<std::uint16_t>(v8 - mn8));
      const bool in = v >= v_lo && v <= v_hi && sn >= static_cast<std::uint16_t>(s_lo * v) && sn <= static_cast<std::uint16_t>(s_hi * v);
      zr[x] = in ? 255 : 0;
    }
    if (!t.any_hue) {
      for (int x = 0; x < w; ++x) {
        if (!zr[x]) continue;
        const int B = mb[x], G = mg[x], R8 = mr[x];
        const int v = std::max(B, std::max(G, R8)), d = v - std::min(B, std::min(G, R8));
        double hue = 0;
        if (d > 0) {
          if (v == R8) hue = 60.0 * (G - B) / d;
          else if (v == G) hue = 120.0 + 60.0 * (B - R8) / d;
          else hue = 240.0 + 60.0 * (R8 - G) / d;
          if (hue < 0) hue += 360.0;
        }
        const bool in = t.hue_wraps ? (hue >= t.hue_min_deg || hue <= t.hue_max_deg)
                                    : (hue >= t.hue_min_deg && hue <= t.hue_max_deg);
        zr[x] = in ? 255 : 0;
      }
    }
  }
}

template <int D, int R>
void fused_sse2(const cv::Mat& src, bool dark, const ZoneColourTest& t, cv::Mat& gray, cv::Mat& zone) {
  fused_preprocess_fixed<D, R, false>(src, dark, t, gray, zone);
}

template <int D, int R>
#ifdef SHIPLAND_X86_SIMD
[[gnu::target("avx2")]]
#endif
void fused_avx2(const cv::Mat& src, bool dark, const ZoneColourTest& t, cv::Mat& gray, cv::Mat& zone) {
  fused_preprocess_fixed<D, R, true>(src, dark, t, gray, zone);
}

// The wrapper of one (D, R): AVX2 when enabled, at decimation 4 (640 x 480 frames: step 1
// 0.149 -> 0.068 ms) and 2 x 2 blocks (vspeed7: with decimate_row2_avx2; the peer views found at
// decimation 2, 9 and 15, 0.332 / 0.366 -> 0.314 / 0.343 ms CPU); at decimation 8, 1920 x 1080, the
// AVX2 instance measured ~20% slower than the SSE2 one, bench_vision
// BM_Detect1920x1080SquarePixels 0.82-0.87 -> 1.00-1.05 ms CPU.
template <int D, int R>
void fused_dispatch(const cv::Mat& src, bool dark, const ZoneColourTest& t, cv::Mat& gray, cv::Mat& zone) {
  if ((D == 4 || (D == 2 && R == 2)) && g_use_avx2) fused_avx2<D, R>(src, dark, t, gray, zone);
  else fused_sse2<D, R>(src, dark, t, gray, zone);
}

}  // namespace

bool fused_preprocess(const cv::Mat& src, int d, int rows, bool dark_marks, const ZoneColourTest& test, cv::Mat& gray,
                      cv::Mat& zone) {
  if (src.type() != CV_8UC3 || src.cols > kFusedMaxWidth || d < 1 || src.cols / d < 2 || src.rows / d < 2) return false;
  const auto run = [&](auto fn) {
    fn(src, dark_marks, test, gray, zone);
    return true;
  };
  if (d == 1 && rows == 1) return run(fused_dispatch<1, 1>);
  if (d == 2 && rows == 2) return run(fused_dispatch<2, 2>);
  if (d == 4 && rows == 4) return run(fused_dispatch<4, 4>);
  if (d == 4 && rows == 2) return run(fused_dispatch<4, 2>);
  if (d == 8 && rows == 8) return run(fused_dispatch<8, 8>);
  if (d == 8 && rows == 2) return run(fused_dispatch<8, 2>);
  if (d == 16 && rows == 2) return run(fused_dispatch<16, 2>);
  if (d == 4 && rows == 1) return run(fused_dispatch<4, 1>);  // vspeed4: rows_per_block 1
  if (d == 8 && rows == 1) return run(fused_dispatch<8, 1>);
  if (d == 16 && rows == 1) return run(fused_dispatch<16, 1>);
  return false;
}

// 3 x 3 erosion (minimum) or dilation (maximum) of an 8-bit single-channel image, pixels outside
// the image ignored (what cv::erode / cv::dilate do with their default border), in place allowed
// for dst != tmp. Separable: the row pass into tmp, the column pass into dst.
namespace {

template <bool kMax>
inline uchar pick(uchar a, uchar b) {
  return kMax ? std::max(a, b) : std::min(a, b);
}

template <bool kMax>
[[gnu::always_inline]] inline void morph3x3(const cv::Mat& src, cv::Mat& dst, cv::Mat& tmp) {
  const int w = src.cols, h = src.rows;
  tmp.create(src.size(), CV_8UC1);
  for (int y = 0; y < h; ++y) {
    const uchar* s = src.ptr<uchar>(y);
    uchar* t = tmp.ptr<uchar>(y);
    if (w == 1) {
      t[0] = s[0];
      continue;
    }
    t[0] = pick<kMax>(s[0], s[1]);
    for (int x = 1; x + 1 < w; ++x) t[x] = pick<kMax>(pick<kMax>(s[x - 1], s[x]), s[x + 1]);
    t[w - 1] = pick<kMax>(s[w - 2], s[w - 1]);
  }
  dst.create(src.size(), CV_8UC1);
  for (int y = 0; y < h; ++y) {
    const uchar* a = tmp.ptr<uchar>(y == 0 ? 0 : y - 1);
    const uchar* b = tmp.ptr<uchar>(y);
    const uchar* c = tmp.ptr<uchar>(y == h - 1 ? h - 1 : y + 1);
    uchar* d = dst.ptr<uchar>(y);
    for (int x = 0; x < w; ++x) d[x] = pick<kMax>(pick<kMax>(a[x], b[x]), c[x]);
  }
}

void open3x3_sse2(const cv::Mat& src, cv::Mat& dst, cv::Mat& tmp, cv::Mat& tmp2) {
  morph3x3<false>(src, tmp2, tmp);
  morph3x3<true>(tmp2, dst, tmp);
}

#ifdef SHIPLAND_X86_SIMD
// vspeed6: morph3x3 in 32-byte vectors over whole rows: rows of 160 or 320 working pixels (640 x
// 480 at decimation 4 or 2) left 30 of 158 pixels of the row pass and the loops' set-up to scalar
// code. A row's last vector overlaps the one before it (the same minima or maxima written twice):
// the same pixels. Rows narrower than a vector (+ 2) take the scalar loops.
[[gnu::target("avx2"), gnu::always_inline]] inline __m256i ld32(const uchar* q) {
  return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(q));
}
template <bool kMax>
[[gnu::target("avx2"), gnu::always_inline]] inline __m256i pick32(__m256i a, __m256i b) {
  return kMax ? _mm256_max_epu8(a, b) : _mm256_min_epu8(a, b);
}
template <bool kMax>
[[gnu::target("avx2"), gnu::always_inline]] inline __m256i load_pick3(const uchar* p) {  // p[-1], p[0], p[1]
  return pick32<kMax>(pick32<kMax>(ld32(p - 1), ld32(p)), ld32(p + 1));
}
template <bool kMax>
[[gnu::target("avx2")]] void morph3x3_avx2(const cv::Mat& src, cv::Mat& dst, cv::Mat& tmp) {
  const int w = src.cols, h = src.rows;
  if (w < 34) {
    morph3x3<kMax>(src, dst, tmp);
    return;
  }
  tmp.create(src.size(), CV_8UC1);
  for (int y = 0; y < h; ++y) {
    const uchar* s = src.ptr<uchar>(y);
    uchar* t = tmp.ptr<uchar>(y);
    const uchar first = pick<kMax>(s[0], s[1]), last = pick<kMax>(s[w - 2], s[w - 1]);
    // Interior pixels 1 .. w - 2: vectors at 1, 33, ..., then the one ending at w - 2.
    for (int x = 1;; x += 32) {
      const int xs = std::min(x, w - 33);
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(t + xs), load_pick3<kMax>(s + xs));
      if (xs == w - 33) break;
    }
    t[0] = first;
    t[w - 1] = last;
  }
  dst.create(src.size(), CV_8UC1);
  for (int y = 0; y < h; ++y) {
    const uchar* a = tmp.ptr<uchar>(y == 0 ? 0 : y - 1);
    const uchar* b = tmp.ptr<uchar>(y);
    const uchar* c = tmp.ptr<uchar>(y == h - 1 ? h - 1 : y + 1);
    uchar* d = dst.ptr<uchar>(y);
    for (int x = 0;; x += 32) {
      const int xs = std::min(x, w - 32);
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(d + xs),
                          pick32<kMax>(pick32<kMax>(ld32(a + xs), ld32(b + xs)), ld32(c + xs)));
      if (xs == w - 32) break;
    }
  }
}
#endif

#ifdef SHIPLAND_X86_SIMD
[[gnu::target("avx2")]]
#endif
void open3x3_avx2(const cv::Mat& src, cv::Mat& dst, cv::Mat& tmp, cv::Mat& tmp2) {
#ifdef SHIPLAND_X86_SIMD
  morph3x3_avx2<false>(src, tmp2, tmp);
  morph3x3_avx2<true>(tmp2, dst, tmp);
#else
  morph3x3<false>(src, tmp2, tmp);
  morph3x3<true>(tmp2, dst, tmp);
#endif
}

}  // namespace

// (vspeed5: the same loops compiled for SSE2 and for AVX2, chosen at run time.)
void open3x3(const cv::Mat& src, cv::Mat& dst, cv::Mat& tmp, cv::Mat& tmp2) {
  if (g_use_avx2) open3x3_avx2(src, dst, tmp, tmp2);
  else open3x3_sse2(src, dst, tmp, tmp2);
}

// 3 x 3 median of a binary (0 / 255) mask: 255 where at least 5 of the 9 neighbours are set,
// borders replicated (cv::medianBlur's border). Column counts of three rows, then three columns.
// (vspeed5: compiled for SSE2 and for AVX2, chosen at run time.)
namespace {

[[gnu::always_inline]] inline void median3x3_binary_impl(const cv::Mat& src, cv::Mat& dst) {
  const int w = src.cols, h = src.rows;
  dst.create(src.size(), CV_8UC1);
  if (w > 4094) {
    cv::medianBlur(src, dst, 3);
    return;
  }
  std::array<uchar, 4096> col{};
  uchar* c = col.data() + 1;  // c[-1] and c[w] replicate the edge columns
  for (int y = 0; y < h; ++y) {
    const uchar* a = src.ptr<uchar>(y == 0 ? 0 : y - 1);
    const uchar* b = src.ptr<uchar>(y);
    const uchar* e = src.ptr<uchar>(y == h - 1 ? h - 1 : y + 1);
    for (int x = 0; x < w; ++x) c[x] = static_cast<uchar>((a[x] >> 7) + (b[x] >> 7) + (e[x] >> 7));
    c[-1] = c[0];
    c[w] = c[w - 1];
    uchar* d = dst.ptr<uchar>(y);
    for (int x = 0; x < w; ++x) d[x] = c[x - 1] + c[x] + c[x + 1] >= 5 ? 255 : 0;
  }
}

void median3x3_sse2(const cv::Mat& src, cv::Mat& dst) { median3x3_binary_impl(src, dst); }

#ifdef SHIPLAND_X86_SIMD
// vspeed6: median3x3_binary_impl in 32-byte vectors over whole rows (the last vector of a row
// overlapping the one before): each pixel's bit 7 (v >> 7) summed over the three rows, then over
// three columns, compared with 5: the same pixels. Rows narrower than a vector take the loops above.
[[gnu::target("avx2")]] void median3x3_avx2(const cv::Mat& src, cv::Mat& dst) {
  const int w = src.cols, h = src.rows;
  if (w < 32 || w > 4094) {
    median3x3_binary_impl(src, dst);
    return;
  }
  dst.create(src.size(), CV_8UC1);
  alignas(32) std::array<uchar, 4096 + 64> col{};
  uchar* c = col.data() + 32;  // c[-1] and c[w] replicate the edge columns
  const __m256i one = _mm256_set1_epi8(1), four = _mm256_set1_epi8(4);
  for (int y = 0; y < h; ++y) {
    const uchar* a = src.ptr<uchar>(y == 0 ? 0 : y - 1);
    const uchar* b = src.ptr<uchar>(y);
    const uchar* e = src.ptr<uchar>(y == h - 1 ? h - 1 : y + 1);
    for (int x = 0;; x += 32) {
      const int xs = std::min(x, w - 32);
      const __m256i sum = _mm256_add_epi8(_mm256_add_epi8(_mm256_and_si256(_mm256_srli_epi16(ld32(a + xs), 7), one),
                                                          _mm256_and_si256(_mm256_srli_epi16(ld32(b + xs), 7), one)),
                                          _mm256_and_si256(_mm256_srli_epi16(ld32(e + xs), 7), one));
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(c + xs), sum);
      if (xs == w - 32) break;
    }
    c[-1] = c[0];
    c[w] = c[w - 1];
    uchar* d = dst.ptr<uchar>(y);
    for (int x = 0;; x += 32) {
      const int xs = std::min(x, w - 32);
      const __m256i n = _mm256_add_epi8(_mm256_add_epi8(ld32(c + xs - 1), ld32(c + xs)), ld32(c + xs + 1));  // 0 .. 9
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(d + xs), _mm256_cmpgt_epi8(n, four));  // >= 5: 255
      if (xs == w - 32) break;
    }
  }
}
#else
void median3x3_avx2(const cv::Mat& src, cv::Mat& dst) { median3x3_binary_impl(src, dst); }
#endif

}  // namespace

void median3x3_binary(const cv::Mat& src, cv::Mat& dst) {
  if (g_use_avx2) median3x3_avx2(src, dst);
  else median3x3_sse2(src, dst);
}

// The marks' threshold of one zone's 256-bin intensity histogram. A zone may hold two grey
// populations (the pad's ground and its marks) or three (a darker deck around the pad as well,
// when both have the zone's colour). Otsu's three-class thresholds t1 < t2 are found; the upper
// one separates the marks unless the middle class is within `min_step` of the upper class (then
// it is part of the marks, and t1 is the threshold). Never below the zone's median + min_step.
int marks_threshold(const int* hist, int min_step) {
  std::array<double, 257> w{}, mu{};  // prefix sums of counts and of value x count
  for (int i = 0; i < 256; ++i) {
    w[static_cast<std::size_t>(i + 1)] = w[static_cast<std::size_t>(i)] + hist[i];
    mu[static_cast<std::size_t>(i + 1)] = mu[static_cast<std::size_t>(i)] + static_cast<double>(i) * hist[i];
  }
  const double total = w[256];
  if (total <= 0) return 255;
  // Class [a, b): between-class term mu^2 / w (the total mean's term is constant).
  const auto term = [&](int a, int b) {
    const double ww = w[static_cast<std::size_t>(b)] - w[static_cast<std::size_t>(a)];
    const double mm = mu[static_cast<std::size_t>(b)] - mu[static_cast<std::size_t>(a)];
    return ww > 0 ? mm * mm / ww : 0.0;
  };
  const auto mean = [&](int a, int b) {
    const double ww = w[static_cast<std::size_t>(b)] - w[static_cast<std::size_t>(a)];
    return ww > 0 ? (mu[static_cast<std::size_t>(b)] - mu[static_cast<std::size_t>(a)]) / ww : 0.5 * (a + b);
  };
  // Coarse search on 8-level steps, then the exact optimum within +-8 levels of the coarse one
  // (the criterion is smooth in the thresholds; 1/30 of the exhaustive search's cost).
  double best = -1;
  int t1 = 0, t2 = 0;
  for (int a = 1; a <= 254; a += 8) {
    const double ta = term(0, a);
    for (int b = a + 1; b <= 255; b += 8) {
      const double v = ta + term(a, b) + term(b, 256);
      if (v > best) {
        best = v;
        t1 = a;
        t2 = b;
      }
    }
  }
  const int c1 = t1, c2 = t2;
  for (int a = std::max(1, c1 - 8); a <= std::min(254, c1 + 8); ++a) {
    const double ta = term(0, a);
    for (int b = std::max(a + 1, c2 - 8); b <= std::min(255, c2 + 8); ++b) {
      const double v = ta + term(a, b) + term(b, 256);
      if (v > best) {
        best = v;
        t1 = a;
        t2 = b;
      }
    }
  }
  const bool middle_is_marks = mean(t2, 256) - mean(t1, t2) < min_step;
  int t = middle_is_marks ? t1 : t2;
  // Median + min_step floor: a zone without marks gives no mark pixels.
  double acc = 0;
  int median = 255;
  for (int i = 0; i < 256; ++i) {
    acc += hist[i];
    if (2 * acc >= total) {
      median = i;
      break;
    }
  }
  return std::max(t - 1, median + min_step);  // pixels > threshold are marks; t is the class's first value
}

// villum: the second marks threshold of a zone (the "upper split"). When the brightest class of
// marks_threshold() holds two populations (the pad's ground AND its marks: four grey levels in the
// zone, e.g. deck, grey patches or a hangar, pad, marks; seen at 2x illumination, where the
// camera's shoulder brings the pad to 198 DN and the marks' smoothed values at decimation 4 to
// 215-235), Otsu's two-class split of the values above `threshold` separates them. Returned only
// when its two classes differ by at least `min_step` in mean, else -1. (No condition on the two
// classes' sizes: a bright hangar in the zone can be as large as the pad and fall in the upper
// class with the marks; the tree rejects what is not an H or a ring.) Pixels > the returned
// value are marks.
int marks_upper_split(const int* hist, int threshold, int min_step) {
  const int a = std::clamp(threshold + 1, 0, 255);
  double w_all = 0, s_all = 0;
  for (int i = a; i < 256; ++i) {
    w_all += hist[i];
    s_all += static_cast<double>(i) * hist[i];
  }
  if (w_all <= 0) return -1;
  double best = -1, w_lo = 0, s_lo = 0, best_w_lo = 0, best_s_lo = 0;
  int split = -1;
  for (int t = a + 1; t < 256; ++t) {  // lower class [a, t), upper [t, 256)
    w_lo += hist[t - 1];
    s_lo += static_cast<double>(t - 1) * hist[t - 1];
    const double w_hi = w_all - w_lo;
    if (w_lo <= 0 || w_hi <= 0) continue;
    const double s_hi = s_all - s_lo;
    const double v = s_lo * s_lo / w_lo + s_hi * s_hi / w_hi;
    if (v > best) {
      best = v;
      split = t;
      best_w_lo = w_lo;
      best_s_lo = s_lo;
    }
  }
  if (split < 0) return -1;
  const double w_hi = w_all - best_w_lo;
  const double mean_lo = best_s_lo / best_w_lo, mean_hi = (s_all - best_s_lo) / w_hi;
  if (mean_hi - mean_lo < min_step) return -1;
  return split - 1;
}

// Edge location along a profile: the sub-pixel position of the steepest descent of `profile`
// (samples at spacing `step` from -half to +half); returns false if the step is below `min_step`.
bool steepest_descent(const double* profile, int n, double step, double half, double min_step, double& offset) {
  int best = -1;
  double best_g = 0;
  for (int i = 1; i + 1 < n; ++i) {
    if (profile[i - 1] < 0 || profile[i + 1] < 0) return false;
    const double g = profile[i - 1] - profile[i + 1];
    if (g > best_g) {
      best_g = g;
      best = i;
    }
  }
  if (best < 2 || best > n - 3) return false;
  const double hi = *std::max_element(profile, profile + best), lo = *std::min_element(profile + best, profile + n);
  if (hi - lo < min_step) return false;
  const double gm = profile[best - 2] - profile[best];
  const double g0 = best_g;
  const double gp = profile[best] - profile[best + 2];
  const double den = gm - 2 * g0 + gp;
  const double frac = std::abs(den) > 1e-9 ? std::clamp(0.5 * (gm - gp) / den, -0.5, 0.5) : 0.0;
  offset = -half + (best + frac) * step;
  return true;
}

// Total-least-squares line through points: centre c and unit direction d. Drops outliers once.
bool fit_line(Vec2* pts, int n, Vec2& c, Vec2& d) {
  for (int pass = 0; pass < 2; ++pass) {
    if (n < 3) return false;
    c = Vec2::Zero();
    for (int i = 0; i < n; ++i) c += pts[i];
    c /= n;
    Eigen::Matrix2d S = Eigen::Matrix2d::Zero();
    for (int i = 0; i < n; ++i) S += (pts[i] - c) * (pts[i] - c).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(S);
    d = es.eigenvectors().col(1);
    if (pass == 1) break;
    const Vec2 nrm(-d.y(), d.x());
    int k = 0;
    for (int i = 0; i < n; ++i)
      if (std::abs(nrm.dot(pts[i] - c)) <= 0.75) pts[k++] = pts[i];
    if (k == n) break;
    n = k;
  }
  return true;
}

bool intersect_lines(const Vec2& c1, const Vec2& d1, const Vec2& c2, const Vec2& d2, Vec2& p) {
  const double den = d1.x() * d2.y() - d1.y() * d2.x();
  if (std::abs(den) < 0.2) return false;  // nearly parallel (< ~12 degrees)
  const Vec2 w = c2 - c1;
  const double s = (w.x() * d2.y() - w.y() * d2.x()) / den;
  p = c1 + s * d1;
  return true;
}

}  // namespace shipland::vision::detail
