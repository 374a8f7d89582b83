#pragma once
// A model of baseline JPEG's artefacts without the entropy coding (which is lossless, so it changes
// nothing in the decoded image): JFIF colour conversion to Y Cb Cr, 4:2:0 chroma subsampling (2 x 2
// means), 8 x 8 DCT of each component, quantisation by the standard tables of ITU-T T.81 Annex K
// (K.1 luminance, K.2 chrominance) scaled to the quality as libjpeg does, dequantisation, inverse
// DCT, rounding to 8 bits, the decoder's "fancy" (triangular) chroma upsampling and the colour
// conversion back (OpenCV's YCrCb conversions are JFIF's). This is what libjpeg (OpenCV's imencode + imdecode) does at its defaults, except
// that the DCTs are exact (float) rather than libjpeg's fixed-point ones: a few coefficients round to
// the other level, so the model and the codec differ by a fraction of a DN RMS (test in
// effects_test.cpp), much less than the artefacts themselves.
//
// The 8 x 8 DCTs run on 8-float vectors (even/odd butterflies, transposes in registers), built for
// the baseline and for AVX2 (simd.hpp). No allocation after the first frame of a given size.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace shipland::render {

class JpegModel {
 public:
  /// `wide_vectors`: use the AVX2 build of the block transform when the CPU has it (same result).
  explicit JpegModel(bool wide_vectors = true);
  /// Replaces `image_bgr` (CV_8UC3) by its JPEG round trip at `quality` 1..100 (IJG scale).
  void apply(cv::Mat& image_bgr, int quality);
  /// The quantisation table (natural order, row = vertical frequency) at `quality`: luminance if
  /// `chroma` is false. libjpeg's scaling: s = 5000 / q below 50, else 200 - 2 q; entries
  /// (base * s + 50) / 100 clamped to 1..255.
  static std::array<int, 64> quant_table(int quality, bool chroma);

 private:
  void blocks(cv::Mat& plane, const std::array<int, 64>& table);
  using BlockFn = void (*)(std::uint8_t*, std::ptrdiff_t, const float*, const float*, const float*);
  BlockFn block_;                ///< one block's round trip (baseline or AVX2 build)
  std::array<float, 64> dct_{};  ///< orthonormal DCT-II matrix D(u, x), row-major (JPEG's F = D B D^T)
  cv::Mat padded_, ycc_;
  std::array<cv::Mat, 3> planes_, half_;  ///< Y, Cr, Cb at full size; chroma at half size
  std::vector<std::int16_t> vrow_;         ///< upsampling: one row of vertically mixed chroma
};

}  // namespace shipland::render
