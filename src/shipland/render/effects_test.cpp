// Effects: each changes the image, grows with its parameter, is seeded; the noise has the modelled
// statistics; occlusion reaches its target; frames are reproducible bit for bit.
#include <cmath>
#include <functional>
#include <numbers>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "shipland/render/camera_response.hpp"
#include "shipland/render/frame.hpp"
#include "shipland/render/helipad_renderer.hpp"
#include "shipland/render/scenario.hpp"

namespace shipland::render {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

cv::Mat base_image(Pose* T_out = nullptr) {
  HelipadRenderer r(CameraModel::paper_default());
  HelipadGeometry pad;
  cv::Mat img;
  const Pose T = look_at_pad(4 * pad.size_m, 20 * kDeg, 0.5, 0.2);
  r.render(T, pad, {}, img);
  if (T_out) *T_out = T;
  return img;
}

double mean_abs_diff(const cv::Mat& a, const cv::Mat& b) { return cv::norm(a, b, cv::NORM_L1) / a.total() / 3.0; }

struct Case {
  const char* name;
  std::function<void(EffectParams&, double)> set;  ///< strength in (0, 1]
};

TEST(Effects, EachEffectChangesTheImageMoreAsItsParameterGrows) {
  const cv::Mat base = base_image();
  const std::vector<Case> cases{
      {"illumination", [](EffectParams& p, double s) { p.illumination = 1.0 + s; }},
      {"gradient", [](EffectParams& p, double s) { p.gradient = 0.8 * s; }},
      {"glare", [](EffectParams& p, double s) { p.glare_dn = 200 * s; }},
      {"motion_blur", [](EffectParams& p, double s) { p.motion_blur_px = 10 * s; }},
      {"defocus", [](EffectParams& p, double s) { p.defocus_sigma_px = 3 * s; }},
      {"read_noise", [](EffectParams& p, double s) { p.read_noise_dn = 10 * s; }},
      {"shot_noise", [](EffectParams& p, double s) { p.shot_noise_dn = 10 * s; }},
      {"jpeg", [](EffectParams& p, double s) { p.jpeg_quality = static_cast<int>(std::lround(95 - 90 * s)); }},
      {"rain", [](EffectParams& p, double s) {
         p.rain_streaks = static_cast<int>(400 * s);
         p.rain_opacity = 0.6;
       }}};
  Effects fx;
  for (const auto& c : cases) {
    double previous = 0.0;
    for (double s : {0.25, 1.0}) {
      EffectParams p;
      c.set(p, s);
      cv::Mat img = base.clone();
      Rng rng(3, 7);
      fx.apply(p, img, rng);
      const double d = mean_abs_diff(img, base);
      EXPECT_GT(d, previous) << c.name << " at strength " << s;
      previous = d;
      EXPECT_FALSE(p.to_json().empty()) << c.name << ": the record must list it";
    }
  }
  // Neutral parameters leave the image untouched.
  cv::Mat img = base.clone();
  Rng rng(3, 7);
  fx.apply(EffectParams{}, img, rng);
  EXPECT_EQ(cv::norm(img, base, cv::NORM_INF), 0.0);
  EXPECT_TRUE(EffectParams{}.to_json().empty());
}

TEST(Effects, SameSeedSameImageOtherSeedOtherImage) {
  const cv::Mat base = base_image();
  EffectParams p;
  p.read_noise_dn = 3;
  p.shot_noise_dn = 4;
  p.rain_streaks = 50;
  p.motion_blur_px = 2.5;
  p.jpeg_quality = 60;
  Effects fx1, fx2;
  cv::Mat a = base.clone(), b = base.clone(), c = base.clone();
  Rng r1(11, 2), r2(11, 2), r3(12, 2);
  fx1.apply(p, a, r1);
  fx2.apply(p, b, r2);
  fx1.apply(p, c, r3);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_INF), 0.0);
}

TEST(Effects, WideAndPortableKernelsAgreeBitForBit) {
  // The AVX2 and the x86-64 baseline builds of the per-row kernels do the same IEEE operations in
  // the same order on every value, so they must give the same image, with every effect on (odd
  // widths exercise the kernels' tails), with blur alone and with defocus alone.
  if (!cpu_has_avx2()) GTEST_SKIP() << "no AVX2 on this CPU: only the baseline kernels run";
  const cv::Mat base = base_image();
  Effects wide(true), portable(false);
  for (int c = 0; c < 3; ++c)
    for (const int width : {640, 637}) {
      EffectParams p;
      p.illumination = 1.3;
      p.gradient = 0.4;
      p.glare_dn = 300;
      p.motion_blur_px = c != 2 ? 5.5 : 0.0;
      p.motion_blur_angle_rad = 0.9;
      p.defocus_sigma_px = c != 1 ? 1.7 : 0.0;
      p.read_noise_dn = 3;
      p.shot_noise_dn = 5;
      p.jpeg_quality = c == 0 ? 50 : 0;
      cv::Mat a = base(cv::Rect(0, 0, width, base.rows)).clone(), b = a.clone();
      Rng r1(21, 3), r2(21, 3);
      wide.apply(p, a, r1);
      portable.apply(p, b, r2);
      EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0) << "case " << c << " width " << width;
      EXPECT_GT(cv::norm(a, base(cv::Rect(0, 0, width, base.rows)), cv::NORM_L1), 0.0);
    }
}

/// Mean and sigma of round(T(E + sigma_E z)), z ~ N(0, 1), by quadrature on a fine grid of z.
std::pair<double, double> expected_output_moments(double level, double read, double shot) {
  const CameraResponse& resp = CameraResponse::standard();
  const double E = resp.to_exposure(level);
  const double s = std::sqrt(read * read + shot * shot * E / 128.0);
  double w_sum = 0, m1 = 0, m2 = 0;
  for (double z = -8.0; z <= 8.0; z += 1e-3) {
    const double w = std::exp(-0.5 * z * z);
    const double out = std::floor(resp.to_output(E + s * z) + 0.5);
    w_sum += w;
    m1 += w * out;
    m2 += w * out * out;
  }
  m1 /= w_sum;
  return {m1, std::sqrt(m2 / w_sum - m1 * m1)};
}

TEST(Effects, NoiseHasTheModelledMeanAndSigma) {
  // The noise acts on the exposure (sigma_E^2 = read^2 + shot^2 E / 128), then the response and
  // 8-bit rounding: below the knee sigma_out^2 = sigma_E^2 + 1/12; above it the shoulder compresses it.
  Effects fx;
  for (int level : {32, 100, 128, 200}) {
    cv::Mat img(480, 640, CV_8UC3, cv::Scalar(level, level, level));
    EffectParams p;
    p.read_noise_dn = 3;
    p.shot_noise_dn = 4;
    Rng rng(5, static_cast<std::uint64_t>(level));
    fx.apply(p, img, rng);
    cv::Scalar mean, sd;
    cv::meanStdDev(img.reshape(1), mean, sd);
    const auto [m, s] = expected_output_moments(level, 3.0, 4.0);
    EXPECT_NEAR(mean[0], m, 0.05) << level;
    EXPECT_NEAR(sd[0], s, 0.03) << level;
    if (level == 32) {  // the linear part
      EXPECT_NEAR(s, std::sqrt(9.0 + 16.0 * 32 / 128.0 + 1.0 / 12), 0.01);
    }
    if (level == 200) {  // the shoulder
      EXPECT_LT(s, 0.5 * std::sqrt(9.0 + 16.0 * 200 / 128.0));
    }
  }
}

TEST(Effects, IlluminationActsOnTheExposureAndMotionBlurConservesLight) {
  const CameraResponse& resp = CameraResponse::standard();
  Effects fx;
  cv::Mat img(100, 100, CV_8UC3, cv::Scalar(100, 60, 20));
  EffectParams p;
  p.illumination = 1.5;
  Rng rng(1);
  fx.apply(p, img, rng);
  // 60 and 20 stay below the knee (exact gain); 100 -> exposure 150 -> the shoulder.
  const auto expected_b = static_cast<std::uint8_t>(std::floor(resp.to_output(150.0) + 0.5));
  EXPECT_LT(expected_b, 150);
  EXPECT_EQ(img.at<cv::Vec3b>(50, 50), cv::Vec3b(expected_b, 90, 30));
  // A lone bright vertical line, blurred horizontally by 8 px: spread over ~9 columns. The blur
  // spreads the line's EXPOSURE (240 DN is exposure T^-1(240) = 521), which then lands in the
  // linear part of the response: the row's sum is that exposure.
  for (const int level : {120, 240}) {
    cv::Mat line(60, 60, CV_8UC3, cv::Scalar(0, 0, 0));
    line.col(30).setTo(cv::Scalar(level, level, level));
    EffectParams b;
    b.motion_blur_px = 8;
    b.motion_blur_angle_rad = 0.0;
    fx.apply(b, line, rng);
    double sum = 0;
    int lit = 0;
    for (int x = 0; x < 60; ++x) {
      const int v = line.at<cv::Vec3b>(30, x)[0];
      sum += v;
      lit += v > 0;
    }
    EXPECT_NEAR(sum, resp.to_exposure(level), 6.0) << level;  // rounding of ~9 pixels
    EXPECT_GE(lit, 8);
    EXPECT_LE(lit, 10);
  }
}

TEST(Effects, OcclusionReachesItsTargetAndTheTruthAgrees) {
  const CameraModel cam = CameraModel::paper_default();
  FrameRenderer renderer(cam);
  Rng pick(17);
  int tried = 0;
  for (int k = 0; k < 30; ++k) {
    FrameSpec spec;
    spec.T_C_D = look_at_pad(5 * spec.geometry.size_m, pick.uniform(0, 40) * kDeg, pick.uniform(-3, 3), pick.uniform(-3, 3));
    spec.scene.hangar = false;  // nothing else hides the pad
    spec.effects.occlusion_fraction = pick.uniform(0.05, 0.5);
    spec.seed = 100 + static_cast<std::uint64_t>(k);
    cv::Mat img;
    const auto r = renderer.render(spec, img);
    ASSERT_TRUE(r.truth.positive);
    ++tried;
    // The order statistic hits the target to one grid point, rounding of the mask adds a few.
    EXPECT_NEAR(r.truth.occluded_fraction, spec.effects.occlusion_fraction, 0.01) << k;
    EXPECT_NEAR(r.truth.visible_fraction + r.truth.occluded_fraction, 1.0, 1e-12) << k;
  }
  EXPECT_EQ(tried, 30);
}

TEST(Frames, ScenarioSamplesAndFramesAreReproducible) {
  ScenarioParams sc;
  sc.decoys = {1, 3};
  sc.dirt_blobs = {0, 3};
  sc.shadows = {0, 1};
  sc.illumination = {0.3, 2.0};
  sc.read_noise_dn = {3, 3};
  sc.occlusion_fraction = {0, 0.25};
  FrameRenderer r1(sc.camera), r2(sc.camera);
  for (std::uint64_t i = 0; i < 5; ++i) {
    const FrameSpec a = sc.sample(42, i), b = sc.sample(42, i);
    cv::Mat ia, ib;
    r1.render(a, ia);
    r2.render(b, ib);
    EXPECT_EQ(cv::norm(ia, ib, cv::NORM_INF), 0.0) << i;
    const FrameSpec c = sc.sample(43, i);
    cv::Mat ic;
    r1.render(c, ic);
    EXPECT_GT(cv::norm(ia, ic, cv::NORM_INF), 0.0) << i;
  }
}

TEST(Frames, SampledPosesStayInTheirRangesAndInView) {
  ScenarioParams sc;  // the paper's range: 2-8 sizes, tilt <= 45 deg, full view
  for (std::uint64_t i = 0; i < 200; ++i) {
    const FrameSpec f = sc.sample(7, i);
    const GroundTruth t = helipad_truth(sc.camera, f.T_C_D, f.geometry);
    EXPECT_LE(t.tilt_deg(), 45.0 + 1e-6) << i;
    EXPECT_GE(t.distance_sizes, 2.0 - 1e-9) << i;
    EXPECT_LE(t.distance_sizes, 8.0 + 1e-9) << i;
    EXPECT_TRUE(t.all_corners_in_image(sc.camera)) << i;
  }
  // Border cuts put the requested fraction out of view (to the 1/64 grid resolution and the search).
  sc.border_cut = {0.3, 0.5};
  for (std::uint64_t i = 0; i < 40; ++i) {
    const FrameSpec f = sc.sample(7, i);
    const GroundTruth t = helipad_truth(sc.camera, f.T_C_D, f.geometry);
    EXPECT_NEAR(t.visible_fraction, 1.0 - f.border_cut, 0.02) << i;
  }
}

TEST(Scenes, DecoysNeverTouchTheHeliportAndNegativesHaveNone) {
  SceneParams prm;
  prm.decoys = 6;
  prm.deck_forward_sizes = prm.deck_aft_sizes = prm.deck_half_width_sizes = 3.0;
  HelipadGeometry g;
  for (std::uint64_t seed = 0; seed < 30; ++seed) {
    Rng rng(seed);
    const BuiltScene s = build_scene(prm, g, rng);
    ASSERT_GE(s.deck.pad_layer, 0);
    for (std::size_t l = 0; l < s.deck.layers.size(); ++l) {
      const auto& layer = s.deck.layers[l];
      if (layer.name.rfind("decoy", 0) != 0 && layer.name.rfind("letter", 0) != 0 && layer.name.rfind("digit", 0) != 0)
        continue;
      // The layer's bounding box stays outside the square's circumscribed circle.
      const Vec2 nearest = Vec2::Zero().cwiseMax(layer.bbox_min).cwiseMin(layer.bbox_max);
      EXPECT_GT(nearest.norm(), 0.5 * g.size_m) << layer.name << " seed " << seed;
    }
  }
  prm.helipad = false;
  Rng rng(1);
  const BuiltScene neg = build_scene(prm, g, rng);
  EXPECT_EQ(neg.deck.pad_layer, -1);
  EXPECT_FALSE(neg.decoys.empty());
}

TEST(Scenes, ShadowLayerDarkensTheLightByItsFactorExactly) {
  // A shadow over the whole heliport at factor 0.5, fronto-parallel. Below the knee (the pad, 128)
  // the output halves; every pixel is T(0.5 T^-1(lit)) to within the 8-bit rounding of `lit`.
  const CameraResponse& resp = CameraResponse::standard();
  const CameraModel cam = CameraModel::paper_default();
  Rasterizer raster(cam);
  HelipadGeometry g;
  HelipadLook look;
  look.deck = {0, 0, 0};
  DeckScene sc = helipad_scene(g, look);
  const Pose T = look_at_pad(5 * g.size_m, 0.0, 0.0, 0.3);
  cv::Mat lit, dark;
  raster.render(T, sc, lit);
  DeckLayer shadow{"shadow", Rgb{}, {}};
  shadow.multiply = 0.5;
  shadow.add(DeckShape::rectangle(Vec2::Zero(), g.size_m, g.size_m));
  sc.layers.push_back(shadow);
  raster.render(T, sc, dark);
  int pad_px = 0, mark_px = 0;
  double worst = 0.0;
  for (int y = 0; y < lit.rows; ++y)
    for (int x = 0; x < lit.cols; ++x) {
      const int l = lit.at<cv::Vec3b>(y, x)[1], d = dark.at<cv::Vec3b>(y, x)[1];
      const double expected = resp.shade(l, 0.5);
      // Rounding: 0.5 DN of `dark`, plus 0.5 DN of `lit` times d T(0.5 T^-1(v)) / dv.
      const double tol = 0.5 + 0.25 * resp.slope(0.5 * resp.to_exposure(l)) / resp.slope(resp.to_exposure(l)) + 1e-9;
      worst = std::max(worst, std::abs(d - expected) - tol);
      if (l == 128) {
        ++pad_px;
        EXPECT_EQ(d, 64);
      }
      const bool inside = y > 0 && x > 0 && y + 1 < lit.rows && x + 1 < lit.cols && lit.at<cv::Vec3b>(y - 1, x)[1] == l &&
                          lit.at<cv::Vec3b>(y + 1, x)[1] == l && lit.at<cv::Vec3b>(y, x - 1)[1] == l &&
                          lit.at<cv::Vec3b>(y, x + 1)[1] == l;  // not an edge pixel that rounds to 235
      if (l == 235 && inside) {
        ++mark_px;
        EXPECT_EQ(d, static_cast<int>(std::floor(resp.shade(235, 0.5) + 0.5)));
      }
    }
  EXPECT_LE(worst, 0.0);
  EXPECT_GT(pad_px, 1000);
  EXPECT_GT(mark_px, 1000);
  // In linear light the marks (exposure 466) in a half shadow read T(233) = 191, not the DN-space 117.
  EXPECT_GT(resp.shade(235, 0.5), 170.0);
}

}  // namespace
}  // namespace shipland::render
