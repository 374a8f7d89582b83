#include "shipland/render/jpeg_model.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <opencv2/imgproc.hpp>

#include "shipland/render/simd.hpp"

namespace shipland::render {

namespace {
// ITU-T T.81 Annex K, tables K.1 and K.2, natural order.
constexpr std::array<int, 64> kLuma = {16, 11, 10, 16, 24,  40,  51,  61,  12, 12, 14, 19, 26,  58,  60,  55,
                                       14, 13, 16, 24, 40,  57,  69,  56,  14, 17, 22, 29, 51,  87,  80,  62,
                                       18, 22, 37, 56, 68,  109, 103, 77,  24, 35, 55, 64, 81,  104, 113, 92,
                                       49, 64, 78, 87, 103, 121, 120, 101, 72, 92, 95, 98, 112, 100, 103, 99};
constexpr std::array<int, 64> kChroma = {17, 18, 24, 47, 99, 99, 99, 99, 18, 21, 26, 66, 99, 99, 99, 99,
                                         24, 26, 56, 99, 99, 99, 99, 99, 47, 66, 99, 99, 99, 99, 99, 99,
                                         99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99,
                                         99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99};

// Rounding without SSE4.1's roundps (the build targets plain x86-64): truncation after adding
// +-1/2, i.e. halves away from zero, as libjpeg's quantiser does.
float round_away(float v) { return static_cast<float>(static_cast<int>(v + std::copysign(0.5f, v))); }
std::uint8_t to_u8(float v) { return static_cast<std::uint8_t>(static_cast<int>(std::min(255.0f, std::max(0.0f, v)) + 0.5f)); }
}  // namespace

std::array<int, 64> JpegModel::quant_table(int quality, bool chroma) {
  const int q = std::clamp(quality, 1, 100);
  const int scale = q < 50 ? 5000 / q : 200 - 2 * q;
  std::array<int, 64> t{};
  for (int i = 0; i < 64; ++i) t[i] = std::clamp(((chroma ? kChroma : kLuma)[i] * scale + 50) / 100, 1, 255);
  return t;
}

// ---- One block's round trip on 8-float vectors -------------------------------------------------
// A block is 8 rows of 8 floats; a 1-D transform across the 8 row vectors transforms the 8 columns
// at once. The 1-D transforms are Arai, Agui and Nakajima's scaled DCT and its inverse (5 and 5
// multiplies, 29 additions, as libjpeg's float DCT, jfdctflt.c / jidctflt.c): their outputs are the
// DCT's times a(u) a(v) 8, a(0) = 1, a(k) = sqrt 2 cos(k pi / 16), and those factors are folded into
// the quantisation and dequantisation tables. Transposing between the two passes gives the
// coefficients transposed (F^T), and the inverse takes them so. Exact in real arithmetic; in float
// it differs from the matrix form by ~1e-6 relative (a coefficient that lands that close to a
// rounding boundary may round the other way).
namespace {

using v8f = V8f;
using v8i = V8i;

[[gnu::always_inline]] inline void transpose8(v8f (&m)[8]) {
  v8f t[8], s[8];
  for (int k = 0; k < 8; k += 2) {  // interleave row pairs within each half
    t[k] = __builtin_shufflevector(m[k], m[k + 1], 0, 8, 1, 9, 4, 12, 5, 13);
    t[k + 1] = __builtin_shufflevector(m[k], m[k + 1], 2, 10, 3, 11, 6, 14, 7, 15);
  }
  for (int k = 0; k < 8; k += 4) {  // gather 4-element columns of each half
    s[k] = __builtin_shufflevector(t[k], t[k + 2], 0, 1, 8, 9, 4, 5, 12, 13);
    s[k + 1] = __builtin_shufflevector(t[k], t[k + 2], 2, 3, 10, 11, 6, 7, 14, 15);
    s[k + 2] = __builtin_shufflevector(t[k + 1], t[k + 3], 0, 1, 8, 9, 4, 5, 12, 13);
    s[k + 3] = __builtin_shufflevector(t[k + 1], t[k + 3], 2, 3, 10, 11, 6, 7, 14, 15);
  }
  for (int k = 0; k < 4; ++k) {  // join the halves of rows 0-3 and 4-7
    m[k] = __builtin_shufflevector(s[k], s[k + 4], 0, 1, 2, 3, 8, 9, 10, 11);
    m[k + 4] = __builtin_shufflevector(s[k], s[k + 4], 4, 5, 6, 7, 12, 13, 14, 15);
  }
}

/// Forward scaled DCT (AAN) of each column of d, in place; after both passes coefficient (u, v)
/// comes out times 8 a(u) a(v).
[[gnu::always_inline]] inline void fdct_columns(v8f (&d)[8]) {
  const v8f t0 = d[0] + d[7], t7 = d[0] - d[7], t1 = d[1] + d[6], t6 = d[1] - d[6];
  const v8f t2 = d[2] + d[5], t5 = d[2] - d[5], t3 = d[3] + d[4], t4 = d[3] - d[4];
  // Even part.
  const v8f e10 = t0 + t3, e13 = t0 - t3, e11 = t1 + t2, e12 = t1 - t2;
  d[0] = e10 + e11;
  d[4] = e10 - e11;
  const v8f z1 = (e12 + e13) * 0.707106781f;  // c4
  d[2] = e13 + z1;
  d[6] = e13 - z1;
  // Odd part.
  const v8f o10 = t4 + t5, o11 = t5 + t6, o12 = t6 + t7;
  const v8f z5 = (o10 - o12) * 0.382683433f;  // c6
  const v8f z2 = 0.541196100f * o10 + z5;      // c2 - c6
  const v8f z4 = 1.306562965f * o12 + z5;      // c2 + c6
  const v8f z3 = o11 * 0.707106781f;           // c4
  const v8f z11 = t7 + z3, z13 = t7 - z3;
  d[5] = z13 + z2;
  d[3] = z13 - z2;
  d[1] = z11 + z4;
  d[7] = z11 - z4;
}

/// Inverse of fdct_columns (up to the factor 8 a(u) a(v), folded into the dequantisation).
[[gnu::always_inline]] inline void idct_columns(v8f (&d)[8]) {
  // Even part.
  const v8f e10 = d[0] + d[4], e11 = d[0] - d[4];
  const v8f e13 = d[2] + d[6], e12 = (d[2] - d[6]) * 1.414213562f - e13;  // 2 c4
  const v8f t0 = e10 + e13, t3 = e10 - e13, t1 = e11 + e12, t2 = e11 - e12;
  // Odd part.
  const v8f z13 = d[5] + d[3], z10 = d[5] - d[3], z11 = d[1] + d[7], z12 = d[1] - d[7];
  const v8f t7 = z11 + z13;
  const v8f o11 = (z11 - z13) * 1.414213562f;  // 2 c4
  const v8f z5 = (z10 + z12) * 1.847759065f;   // 2 c2
  const v8f o10 = z5 - z12 * 1.082392200f;     // 2 (c2 - c6)
  const v8f o12 = z5 - z10 * 2.613125930f;     // 2 (c2 + c6)
  const v8f t6 = o12 - t7, t5 = o11 - t6, t4 = o10 - t5;
  d[0] = t0 + t7;
  d[7] = t0 - t7;
  d[1] = t1 + t6;
  d[6] = t1 - t6;
  d[2] = t2 + t5;
  d[5] = t2 - t5;
  d[3] = t3 + t4;
  d[4] = t3 - t4;
}

/// The block at `p` (8 x 8 bytes, rows `stride` apart): level shift, DCT, quantisation to the
/// nearest level (halves away from zero, as libjpeg), dequantisation, inverse DCT, level shift,
/// rounding to 8 bits. Tables transposed (entry 8 v + u for coefficient (u, v)): `fq_t` =
/// 1 / (q 8 a(u) a(v)), `dq_t` = q a(u) a(v) / 8.
[[gnu::always_inline]] inline void block_body(std::uint8_t* p, std::ptrdiff_t stride, const float* fq_t, const float* dq_t) {
  // Bytes <-> floats through plain loops, which the compiler widens well (8-byte vector
  // conversions it does lane by lane).
  alignas(32) float io[64];
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) io[8 * y + x] = static_cast<float>(p[y * stride + x]) - 128.0f;
  v8f b[8];
  for (int y = 0; y < 8; ++y) b[y] = *reinterpret_cast<const v8f*>(io + 8 * y);
  fdct_columns(b);
  transpose8(b);
  fdct_columns(b);  // F^T, scaled
  for (int v = 0; v < 8; ++v) {
    const v8f f = b[v] * *reinterpret_cast<const v8f*>(fq_t + 8 * v);  // F / q
    const v8f half = reinterpret_cast<v8f>((reinterpret_cast<v8i>(f) & static_cast<int>(0x80000000u)) |
                                           reinterpret_cast<v8i>(v8f{} + 0.5f));  // copysign(1/2, f)
    b[v] = __builtin_convertvector(__builtin_convertvector(f + half, v8i), v8f) * *reinterpret_cast<const v8f*>(dq_t + 8 * v);
  }
  idct_columns(b);
  transpose8(b);
  idct_columns(b);
  for (int y = 0; y < 8; ++y) *reinterpret_cast<v8f*>(io + 8 * y) = b[y];
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) p[y * stride + x] = to_u8(io[8 * y + x] + 128.0f);
}

void block_base(std::uint8_t* p, std::ptrdiff_t s, const float* fq, const float* dq) { block_body(p, s, fq, dq); }
#if SHIPLAND_RENDER_AVX2
__attribute__((target("avx2"))) void block_avx2(std::uint8_t* p, std::ptrdiff_t s, const float* fq, const float* dq) {
  block_body(p, s, fq, dq);
}
#endif

}  // namespace

JpegModel::JpegModel(bool wide_vectors) : block_(block_base) {
#if SHIPLAND_RENDER_AVX2
  if (wide_vectors && cpu_has_avx2()) block_ = block_avx2;
#else
  (void)wide_vectors;
#endif
}

void JpegModel::blocks(cv::Mat& plane, const std::array<int, 64>& table) {
  // Each 8 x 8 block B of the component: level shift, F = D B D^T (JPEG's DCT), quantise to the
  // nearest level, dequantise, B = D^T F D, level shift back, round to 8 bits (the decoder's output).
  // AAN's scale factors a(0) = 1, a(k) = sqrt 2 cos(k pi / 16), folded into the tables.
  std::array<double, 8> a{};
  for (int k = 0; k < 8; ++k) a[static_cast<std::size_t>(k)] = k == 0 ? 1.0 : std::sqrt(2.0) * std::cos(k * std::numbers::pi / 16.0);
  std::array<float, 64> q_t{}, qinv_t{}, fq_t{}, dq_t{};  // transposed: entry (v, u) is coefficient (u, v)
  for (int u = 0; u < 8; ++u)
    for (int v = 0; v < 8; ++v) {
      const auto i = static_cast<std::size_t>(8 * v + u);
      const double q = table[static_cast<std::size_t>(8 * u + v)], s = a[static_cast<std::size_t>(u)] * a[static_cast<std::size_t>(v)];
      q_t[i] = static_cast<float>(q);
      qinv_t[i] = 1.0f / q_t[i];
      fq_t[i] = static_cast<float>(1.0 / (q * 8.0 * s));
      dq_t[i] = static_cast<float>(q * s / 8.0);
    }
  const std::ptrdiff_t stride = static_cast<std::ptrdiff_t>(plane.step[0]);
  for (int by = 0; by < plane.rows; by += 8)
    for (int bx = 0; bx < plane.cols; bx += 8) {
      std::uint8_t* p = plane.ptr<std::uint8_t>(by) + bx;
      const std::uint8_t v0 = p[0];
      bool flat = true;
      for (int y = 0; y < 8 && flat; ++y)
        for (int x = 0; x < 8; ++x) flat = flat && p[y * stride + x] == v0;
      if (flat) {  // only the DC term: F00 = 8 (v - 128)
        const float dc = round_away(8.0f * (v0 - 128.0f) * qinv_t[0]) * q_t[0];
        const std::uint8_t out = to_u8(dc / 8.0f + 128.0f);
        for (int y = 0; y < 8; ++y) std::fill_n(p + y * stride, 8, out);
        continue;
      }
      block_(p, stride, fq_t.data(), dq_t.data());
    }
}

void JpegModel::apply(cv::Mat& img, int quality) {
  const int W = img.cols, H = img.rows;
  // Padded to whole 16 x 16 MCUs by repeating the last column and row, as the encoder does.
  const int W16 = (W + 15) / 16 * 16, H16 = (H + 15) / 16 * 16;
  cv::copyMakeBorder(img, padded_, 0, H16 - H, 0, W16 - W, cv::BORDER_REPLICATE);
  cv::cvtColor(padded_, ycc_, cv::COLOR_BGR2YCrCb);  // JFIF's conversion, rounded to 8 bits
  cv::split(ycc_, planes_.data());
  // 4:2:0: chroma as 2 x 2 means, rounded.
  const int w2 = W16 / 2, h2 = H16 / 2;
  for (int c = 1; c < 3; ++c) {
    half_[c].create(h2, w2, CV_8UC1);
    for (int y = 0; y < h2; ++y) {
      const std::uint8_t* r0 = planes_[c].ptr<std::uint8_t>(2 * y);
      const std::uint8_t* r1 = planes_[c].ptr<std::uint8_t>(2 * y + 1);
      std::uint8_t* out = half_[c].ptr<std::uint8_t>(y);
      for (int x = 0; x < w2; ++x) out[x] = static_cast<std::uint8_t>((r0[2 * x] + r0[2 * x + 1] + r1[2 * x] + r1[2 * x + 1] + 2) >> 2);
    }
  }
  blocks(planes_[0], quant_table(quality, false));
  for (int c = 1; c < 3; ++c) blocks(half_[c], quant_table(quality, true));
  // Decoder: libjpeg's "fancy" upsampling, the triangular filter: each output sample is 3/4 of its
  // own half-size sample and 1/4 of the neighbour toward it, in each direction (9/16, 3/16, 3/16,
  // 1/16), edges replicated; rounded as libjpeg does (+8 >> 4).
  vrow_.resize(static_cast<std::size_t>(w2) + 2);  // with one replicated sample at each end
  for (int c = 1; c < 3; ++c)
    for (int y = 0; y < H16; ++y) {
      const int hy = y / 2, ny = std::clamp(y % 2 == 0 ? hy - 1 : hy + 1, 0, h2 - 1);
      const std::uint8_t* r0 = half_[c].ptr<std::uint8_t>(hy);
      const std::uint8_t* r1 = half_[c].ptr<std::uint8_t>(ny);
      std::int16_t* v = vrow_.data() + 1;  // 4 x the vertical mix, <= 1020
      for (int x = 0; x < w2; ++x) v[x] = static_cast<std::int16_t>(3 * r0[x] + r1[x]);
      v[-1] = v[0];
      v[w2] = v[w2 - 1];
      std::uint8_t* out = planes_[c].ptr<std::uint8_t>(y);
      for (int x = 0; x < w2; ++x) {
        const int m = 3 * v[x];
        out[2 * x] = static_cast<std::uint8_t>((m + v[x - 1] + 8) >> 4);
        out[2 * x + 1] = static_cast<std::uint8_t>((m + v[x + 1] + 7) >> 4);
      }
    }
  cv::merge(planes_.data(), 3, ycc_);
  cv::cvtColor(ycc_, padded_, cv::COLOR_YCrCb2BGR);
  padded_(cv::Rect(0, 0, W, H)).copyTo(img);
}

}  // namespace shipland::render
