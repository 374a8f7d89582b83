// The JPEG artefact model against OpenCV's real JPEG round trip (libjpeg, default settings).
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "shipland/render/effects.hpp"
#include "shipland/render/frame.hpp"
#include "shipland/render/helipad_renderer.hpp"
#include "shipland/render/jpeg_model.hpp"

namespace shipland::render {
namespace {

double rms(const cv::Mat& a, const cv::Mat& b) { return cv::norm(a, b, cv::NORM_L2) / std::sqrt(3.0 * a.total()); }

TEST(JpegModel, QuantTablesFollowTheIjgScaling) {
  EXPECT_EQ(JpegModel::quant_table(50, false)[0], 16);  // quality 50 = the Annex K table itself
  EXPECT_EQ(JpegModel::quant_table(50, true)[63], 99);
  EXPECT_EQ(JpegModel::quant_table(100, false)[10], 1);  // scale 0 -> all ones
  EXPECT_EQ(JpegModel::quant_table(80, false)[0], 6);    // (16 * 40 + 50) / 100
  EXPECT_EQ(JpegModel::quant_table(10, false)[0], 80);   // (16 * 500 + 50) / 100
  EXPECT_EQ(JpegModel::quant_table(1, true)[63], 255);   // clamped for baseline
}

TEST(JpegModel, AgreesWithTheRealCodecToAFractionOfItsArtefacts) {
  // Complete frames (scene, decoys, noise, colours of all three looks), odd sizes (partial MCUs).
  FrameRenderer fr(CameraModel::paper_default().resized(630, 470));
  JpegModel model;
  std::vector<unsigned char> buf;
  for (int i = 0; i < 3; ++i) {
    FrameSpec spec;
    spec.T_C_D = look_at_pad((3.0 + i) * spec.geometry.size_m, (15.0 + 10 * i) * std::numbers::pi / 180, 0.3 * i, 1.0 - i);
    spec.scene.decoys = 2;
    spec.scene.look = i == 0 ? HelipadLook::paper() : (i == 1 ? HelipadLook::helideck_green() : HelipadLook::dark_on_light());
    spec.effects.read_noise_dn = 2;
    spec.effects.shot_noise_dn = 2;
    spec.seed = 5 + static_cast<std::uint64_t>(i);
    cv::Mat img;
    fr.render(spec, img);
    for (int q : {8, 30, 60, 80, 95}) {
      cv::imencode(".jpg", img, buf, {cv::IMWRITE_JPEG_QUALITY, q});
      const cv::Mat real = cv::imdecode(buf, cv::IMREAD_COLOR);
      cv::Mat ours = img.clone();
      model.apply(ours, q);
      const double artefacts = rms(real, img), diff = rms(ours, real), ours_art = rms(ours, img);
      std::printf("frame %d q %2d: real JPEG vs original %.3f DN RMS; model vs real %.3f; model vs original %.3f\n", i, q,
                  artefacts, diff, ours_art);
      EXPECT_LT(diff, 0.35 * artefacts + 0.3) << "frame " << i << " q " << q;
      EXPECT_NEAR(ours_art, artefacts, 0.15 * artefacts + 0.2) << "frame " << i << " q " << q;
    }
  }
}

TEST(JpegModel, EffectsUseTheModelByDefaultAndTheCodecOnRequest) {
  FrameRenderer fr(CameraModel::paper_default());
  FrameSpec spec;
  cv::Mat img;
  fr.render(spec, img);
  EffectParams p;
  p.jpeg_quality = 40;
  Effects fx;
  Rng rng(1);
  cv::Mat a = img.clone(), b = img.clone(), ref = img.clone();
  fx.apply(p, a, rng);
  JpegModel().apply(ref, 40);
  EXPECT_EQ(cv::norm(a, ref, cv::NORM_INF), 0.0);
  p.jpeg_codec = true;
  fx.apply(p, b, rng);
  std::vector<unsigned char> buf;
  cv::imencode(".jpg", img, buf, {cv::IMWRITE_JPEG_QUALITY, 40});
  EXPECT_EQ(cv::norm(b, cv::imdecode(buf, cv::IMREAD_COLOR), cv::NORM_INF), 0.0);
  EXPECT_EQ(p.to_json()["jpeg"]["method"], "codec");
}

}  // namespace
}  // namespace shipland::render
