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
// A block is 8 rows of 8 floats. D B (the 1-D DCT of every column) is computed with the DCT's
// even/odd symmetry (D(u, 7 - x) = (-1)^u D(u, x)): sums and differences of mirrored rows, then 4
// products each. Transposing and applying D again gives D (D B)^T = (D B D^T)^T = F^T; the inverse
// D^T F D is the same with D^T, from F^T. The result is the exact DCT in float, as before, with
// another order of the sums (a coefficient that lands within ~1e-6 of a rounding boundary may round
// the other way).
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

/// out = D in (D(u, x) = d[8 u + x]): the 1-D DCT of each of the 8 columns of `in`.
[[gnu::always_inline]] inline void dct_columns(const v8f (&in)[8], v8f (&out)[8], const float* d) {
  v8f sum[4], dif[4];
  for (int x = 0; x < 4; ++x) {
    sum[x] = in[x] + in[7 - x];
    dif[x] = in[x] - in[7 - x];
  }
  for (int u = 0; u < 8; ++u) {
    const v8f(&h)[4] = u % 2 == 0 ? sum : dif;
    v8f a = d[8 * u] * h[0];
    for (int x = 1; x < 4; ++x) a += d[8 * u + x] * h[x];
    out[u] = a;
  }
}

/// out = D^T in: the inverse 1-D DCT of each column of `in` (coefficients in rows).
[[gnu::always_inline]] inline void idct_columns(const v8f (&in)[8], v8f (&out)[8], const float* d) {
  for (int x = 0; x < 4; ++x) {
    v8f even = d[x] * in[0], odd = d[8 + x] * in[1];
    for (int u = 2; u < 8; u += 2) {
      even += d[8 * u + x] * in[u];
      odd += d[8 * (u + 1) + x] * in[u + 1];
    }
    out[x] = even + odd;
    out[7 - x] = even - odd;
  }
}

/// The block at `p` (8 x 8 bytes, rows `stride` apart): level shift, DCT, quantisation to the
/// nearest level (halves away from zero, as libjpeg), dequantisation, inverse DCT, level shift,
/// rounding to 8 bits. `q_t`, `qinv_t`: the quantisation table and its reciprocals, transposed.
[[gnu::always_inline]] inline void block_body(std::uint8_t* p, std::ptrdiff_t stride, const float* d, const float* q_t,
                                              const float* qinv_t) {
  v8f b[8], t[8];
  for (int y = 0; y < 8; ++y)
    b[y] = __builtin_convertvector(*reinterpret_cast<const V8u8*>(p + y * stride), v8f) - 128.0f;
  dct_columns(b, t, d);  // t = D B
  transpose8(t);         // (D B)^T
  dct_columns(t, b, d);  // b = D (D B)^T = F^T
  for (int v = 0; v < 8; ++v) {
    const v8f f = b[v] * *reinterpret_cast<const v8f*>(qinv_t + 8 * v);
    const v8f half = reinterpret_cast<v8f>((reinterpret_cast<v8i>(f) & static_cast<int>(0x80000000u)) |
                                           reinterpret_cast<v8i>(v8f{} + 0.5f));  // copysign(1/2, f)
    b[v] = __builtin_convertvector(__builtin_convertvector(f + half, v8i), v8f) * *reinterpret_cast<const v8f*>(q_t + 8 * v);
  }
  idct_columns(b, t, d);  // t = D^T F^T = (F D)^T
  transpose8(t);          // F D
  idct_columns(t, b, d);  // b = D^T F D
  for (int y = 0; y < 8; ++y) {
    const v8f lo = v8f{}, hi = v8f{} + 255.0f;
    v8f v = b[y] + 128.0f;
    v = v > lo ? v : lo;  // to_u8(): clamp to 0 .. 255, round
    v = v < hi ? v : hi;
    *reinterpret_cast<V8u8*>(p + y * stride) =
        __builtin_convertvector(__builtin_convertvector(v + 0.5f, v8i), V8u8);
  }
}

void block_base(std::uint8_t* p, std::ptrdiff_t s, const float* d, const float* q, const float* qi) {
  block_body(p, s, d, q, qi);
}
#if SHIPLAND_RENDER_AVX2
__attribute__((target("avx2"))) void block_avx2(std::uint8_t* p, std::ptrdiff_t s, const float* d, const float* q,
                                                const float* qi) {
  block_body(p, s, d, q, qi);
}
#endif

}  // namespace

JpegModel::JpegModel(bool wide_vectors) : block_(block_base) {
#if SHIPLAND_RENDER_AVX2
  if (wide_vectors && cpu_has_avx2()) block_ = block_avx2;
#else
  (void)wide_vectors;
#endif
  for (int u = 0; u < 8; ++u)
    for (int x = 0; x < 8; ++x)
      dct_[static_cast<std::size_t>(8 * u + x)] =
          static_cast<float>((u == 0 ? std::sqrt(0.125) : 0.5) * std::cos((2 * x + 1) * u * std::numbers::pi / 16.0));
}

void JpegModel::blocks(cv::Mat& plane, const std::array<int, 64>& table) {
  // Each 8 x 8 block B of the component: level shift, F = D B D^T (JPEG's DCT), quantise to the
  // nearest level, dequantise, B = D^T F D, level shift back, round to 8 bits (the decoder's output).
  std::array<float, 64> q_t{}, qinv_t{};  // transposed: entry (v, u) is the table's (u, v)
  for (int u = 0; u < 8; ++u)
    for (int v = 0; v < 8; ++v) {
      const auto i = static_cast<std::size_t>(8 * v + u);
      q_t[i] = static_cast<float>(table[static_cast<std::size_t>(8 * u + v)]);
      qinv_t[i] = 1.0f / q_t[i];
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
      block_(p, stride, dct_.data(), q_t.data(), qinv_t.data());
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
