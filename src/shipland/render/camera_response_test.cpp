// The camera response: identity below the knee, monotone C1 shoulder, saturation; exact 8-bit round
// trips (so frames at 1x are unchanged); 0.2x .. 2x illumination keeps the marks distinct from the pad.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "shipland/core/error.hpp"
#include "shipland/render/camera_response.hpp"
#include "shipland/render/effects.hpp"
#include "shipland/render/helipad_renderer.hpp"

namespace shipland::render {
namespace {

TEST(CameraResponse, IdentityBelowTheKneeMonotoneC1ShoulderAndSaturation) {
  for (const CameraResponseParams prm : {CameraResponseParams{}, CameraResponseParams{100.0, 1000.0},
                                         CameraResponseParams{200.0, 320.0}}) {
    const CameraResponse r(prm);
    const double k = prm.knee_dn, Es = prm.saturation_dn;
    for (double E = 0.0; E <= k; E += 0.25) EXPECT_DOUBLE_EQ(r.to_output(E), E);
    EXPECT_DOUBLE_EQ(r.to_output(-5.0), 0.0);
    EXPECT_NEAR(r.to_output(Es), 255.0, 1e-9);
    EXPECT_DOUBLE_EQ(r.to_output(2 * Es), 255.0);
    // Strictly increasing up to saturation; the slope is the numeric derivative, 1 at the knee.
    double prev = -1.0;
    for (double E = 0.0; E <= Es; E += Es / 4000.0) {
      const double v = r.to_output(E);
      EXPECT_GT(v, prev) << E;
      prev = v;
      if (E > 1e-3 && std::abs(E - k) > 1e-3 && E < Es - 1e-3) {
        const double h = 1e-4;
        EXPECT_NEAR(r.slope(E), (r.to_output(E + h) - r.to_output(E - h)) / (2 * h), 1e-6) << E;
      }
    }
    EXPECT_NEAR((r.to_output(k + 1e-6) - r.to_output(k)) / 1e-6, 1.0, 1e-4);  // C1 at the knee
    // The inverse, and the vectorisable float form.
    for (double v = 0.0; v < 255.0; v += 0.37) {
      EXPECT_NEAR(r.to_output(r.to_exposure(v)), v, 1e-9) << v;
      EXPECT_NEAR(r.to_output_f(static_cast<float>(r.to_exposure(v))), v, 2e-4) << v;
    }
  }
}

TEST(CameraResponse, EveryEightBitValueRoundTripsExactly) {
  // Output -> exposure (the table) -> output, rounded: the identity on all 256 values, so a frame at
  // 1x that passes through linear light (e.g. only noise on the dark parts) keeps its values.
  const CameraResponse& r = CameraResponse::standard();
  for (int v = 0; v < 256; ++v) {
    const float E = r.exposure_of_u8()[static_cast<std::size_t>(v)];
    EXPECT_EQ(static_cast<int>(r.to_output_f(E) + 0.5f), v);
  }
  // Through Effects: a 1x frame with a negligible glare still is byte for byte the same.
  HelipadRenderer renderer(CameraModel::paper_default());
  HelipadGeometry pad;
  cv::Mat img, out;
  renderer.render(look_at_pad(3 * pad.size_m, 0.4, 0.2, 0.5), pad, {}, img);
  img.copyTo(out);
  EffectParams p;
  p.glare_dn = 1e-6;
  Effects fx;
  Rng rng(1);
  fx.apply(p, out, rng);
  EXPECT_EQ(cv::norm(img, out, cv::NORM_INF), 0.0);
}

TEST(CameraResponse, RejectsImpossibleParameters) {
  EXPECT_THROW(CameraResponse(CameraResponseParams{5.0, 800.0}), InputError);
  EXPECT_THROW(CameraResponse(CameraResponseParams{128.0, 300.0}), InputError);  // no room for a shoulder
  EXPECT_THROW(CameraResponse(CameraResponseParams{std::nan(""), 800.0}), InputError);
}

struct Levels {
  double pad_mean, mark_mean, pad_sd, mark_sd;
};

/// Mean and sigma of the pixels wholly inside the pad's grey and wholly inside a mark, after `p`.
Levels measure(const cv::Mat& clean, const EffectParams& p, std::uint64_t seed) {
  Effects fx;
  cv::Mat img = clean.clone();
  Rng rng(seed, 3);
  fx.apply(p, img, rng);
  double s[2] = {0, 0}, s2[2] = {0, 0};
  int n[2] = {0, 0};
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const int c = clean.at<cv::Vec3b>(y, x)[1];
      const int k = c == 128 ? 0 : (c == 235 ? 1 : -1);
      if (k < 0) continue;
      const double v = img.at<cv::Vec3b>(y, x)[1];
      s[k] += v;
      s2[k] += v * v;
      ++n[k];
    }
  const auto mean = [&](int k) { return s[k] / n[k]; };
  const auto sd = [&](int k) { return std::sqrt(std::max(0.0, s2[k] / n[k] - mean(k) * mean(k))); };
  return {mean(0), mean(1), sd(0), sd(1)};
}

TEST(CameraResponse, MarksStayDistinctFromThePadFromPointTwoToTwoX) {
  // Fronto-parallel pad at 4 sizes; sensor noise read 3 + shot 4 DN. A saturating 8-bit gain (the
  // former model) made the pad 255 like the marks at 2x; now the contrast stays large, and as the
  // light falls the noise takes a larger share of the signal (shot + read noise on the exposure).
  HelipadRenderer renderer(CameraModel::paper_default());
  HelipadGeometry pad;
  cv::Mat clean;
  renderer.render(look_at_pad(4 * pad.size_m, 0.0, 0.0, 0.3), pad, {}, clean);
  double prev_rel_noise = 0.0, lowest_cnr = 1e9, cnr_02 = 0.0;
  for (const double gain : {2.0, 1.0, 0.5, 0.2}) {
    EffectParams p;
    p.illumination = gain;
    p.read_noise_dn = 3;
    p.shot_noise_dn = 4;
    const Levels l = measure(clean, p, static_cast<std::uint64_t>(gain * 10));
    const double contrast = l.mark_mean - l.pad_mean;
    const double cnr = contrast / std::max(l.pad_sd, l.mark_sd);
    EXPECT_GT(contrast, 40.0) << gain;
    EXPECT_GT(cnr, 5.0) << gain;
    EXPECT_LT(l.pad_mean, 235.0) << gain;  // never saturated like the marks
    const double rel_noise = l.pad_sd / l.pad_mean;  // grows as the light falls (shot + read noise)
    EXPECT_GT(rel_noise, prev_rel_noise) << gain;
    prev_rel_noise = rel_noise;
    lowest_cnr = std::min(lowest_cnr, cnr);
    cnr_02 = cnr;
  }
  EXPECT_EQ(cnr_02, lowest_cnr);  // the dimmest image is the noisiest relative to its contrast
  // At 2x: the pad at its exposure 256 through the shoulder (~198 DN), the marks saturated.
  EffectParams p;
  p.illumination = 2.0;
  const Levels l2 = measure(clean, p, 1);
  EXPECT_NEAR(l2.pad_mean, CameraResponse::standard().to_output(256.0), 0.5);
  EXPECT_GT(l2.mark_mean, 250.0);
  // At 0.2x the levels are a fifth of the exposures (all below the knee).
  p.illumination = 0.2;
  const Levels l02 = measure(clean, p, 1);
  EXPECT_NEAR(l02.pad_mean, 0.2 * 128, 0.5);
  EXPECT_NEAR(l02.mark_mean, 0.2 * CameraResponse::standard().to_exposure(235), 0.5);
}

}  // namespace
}  // namespace shipland::render
