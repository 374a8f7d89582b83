#include "shipland/render/jpeg_model.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <opencv2/imgproc.hpp>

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

JpegModel::JpegModel() {
  for (int u = 0; u < 8; ++u)
    for (int x = 0; x < 8; ++x)
      dct_(u, x) = static_cast<float>((u == 0 ? std::sqrt(0.125) : 0.5) * std::cos((2 * x + 1) * u * std::numbers::pi / 16.0));
  dct_t_ = dct_.transpose();
}

void JpegModel::blocks(cv::Mat& plane, const std::array<int, 64>& table) {
  // Each 8 x 8 block B of the component: level shift, F = D B D^T (JPEG's DCT), quantise to the
  // nearest level, dequantise, B = D^T F D, level shift back, round to 8 bits (the decoder's output).
  Block q, qinv;
  for (int i = 0; i < 64; ++i) {
    q(i / 8, i % 8) = static_cast<float>(table[static_cast<std::size_t>(i)]);
    qinv(i / 8, i % 8) = 1.0f / q(i / 8, i % 8);
  }
  Block b, f, t;
  for (int by = 0; by < plane.rows; by += 8)
    for (int bx = 0; bx < plane.cols; bx += 8) {
      bool flat = true;
      const std::uint8_t v0 = plane.ptr<std::uint8_t>(by)[bx];
      for (int y = 0; y < 8; ++y) {
        const std::uint8_t* row = plane.ptr<std::uint8_t>(by + y) + bx;
        for (int x = 0; x < 8; ++x) {
          b(y, x) = static_cast<float>(row[x]) - 128.0f;
          flat = flat && row[x] == v0;
        }
      }
      if (flat) {  // only the DC term: F00 = 8 (v - 128)
        const float dc = round_away(8.0f * (v0 - 128.0f) * qinv(0, 0)) * q(0, 0);
        const std::uint8_t out = to_u8(dc / 8.0f + 128.0f);
        for (int y = 0; y < 8; ++y) std::fill_n(plane.ptr<std::uint8_t>(by + y) + bx, 8, out);
        continue;
      }
      t.noalias() = dct_.lazyProduct(b);  // coefficient-based products: unrolled, no GEMM machinery
      f.noalias() = t.lazyProduct(dct_t_);
      for (int i = 0; i < 64; ++i) f.data()[i] = round_away(f.data()[i] * qinv.data()[i]) * q.data()[i];
      t.noalias() = dct_t_.lazyProduct(f);
      b.noalias() = t.lazyProduct(dct_);
      for (int y = 0; y < 8; ++y) {
        std::uint8_t* row = plane.ptr<std::uint8_t>(by + y) + bx;
        for (int x = 0; x < 8; ++x) row[x] = to_u8(b(y, x) + 128.0f);
      }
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
  vrow_.resize(static_cast<std::size_t>(w2));
  for (int c = 1; c < 3; ++c)
    for (int y = 0; y < H16; ++y) {
      const int hy = y / 2, ny = std::clamp(y % 2 == 0 ? hy - 1 : hy + 1, 0, h2 - 1);
      const std::uint8_t* r0 = half_[c].ptr<std::uint8_t>(hy);
      const std::uint8_t* r1 = half_[c].ptr<std::uint8_t>(ny);
      for (int x = 0; x < w2; ++x) vrow_[static_cast<std::size_t>(x)] = 3 * r0[x] + r1[x];  // 4 x vertical
      std::uint8_t* out = planes_[c].ptr<std::uint8_t>(y);
      for (int x = 0; x < w2; ++x) {
        const int v = vrow_[static_cast<std::size_t>(x)];
        const int left = vrow_[static_cast<std::size_t>(std::max(x - 1, 0))];
        const int right = vrow_[static_cast<std::size_t>(std::min(x + 1, w2 - 1))];
        out[2 * x] = static_cast<std::uint8_t>((3 * v + left + 8) >> 4);
        out[2 * x + 1] = static_cast<std::uint8_t>((3 * v + right + 7) >> 4);
      }
    }
  cv::merge(planes_.data(), 3, ycc_);
  cv::cvtColor(ycc_, padded_, cv::COLOR_YCrCb2BGR);
  padded_(cv::Rect(0, 0, W, H)).copyTo(img);
}

}  // namespace shipland::render
