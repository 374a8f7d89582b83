// The clean renderer and the per-pixel effects allocate nothing per frame after warm-up: heap
// allocations are counted with a replaced global operator new (this test binary only), and OpenCV
// buffers (cv::fastMalloc, not counted by it) are checked to stay in place.
#include <gtest/gtest.h>

#include "shipland/core/testing/allocation_counter.hpp"

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <numbers>

#include <opencv2/core.hpp>

#include "shipland/core/random.hpp"
#include "shipland/render/effects.hpp"
#include "shipland/render/frame.hpp"
#include "shipland/render/helipad_renderer.hpp"


namespace shipland::render {
namespace {

// The counter sees every operator new of the process. The JPEG model's colour conversion
// (cv::cvtColor) runs on OpenCV's thread pool, whose workers allocate their own state when they
// first get work; on a loaded machine that can fall after the warm-up (a clean-clone CI run once
// counted 3 such allocations in the complete-frame test, not reproduced in 15 reruns). The renderer
// is specified and benchmarked on one core, so the tests run OpenCV on one thread, as bench/ does.
class OneThread : public ::testing::Environment {
 public:
  void SetUp() override { cv::setNumThreads(1); }
};
const auto* const kOneThread = ::testing::AddGlobalTestEnvironment(new OneThread);

TEST(Allocation, CleanFramesAllocateNothingAfterTheFirst) {
  for (bool distorted : {false, true}) {
    CameraModel cam = CameraModel::paper_default();
    if (distorted) cam.distortion = {-0.2, 0.05, 0.001, -0.001, 0.0};
    HelipadRenderer renderer(cam);
    HelipadGeometry pad;
    cv::Mat img;
    Rng rng(4);
    renderer.render(look_at_pad(0.8, 0.3, 0.1, 0.2), pad, HelipadLook::paper(), img);  // warm-up
    const auto* data = img.data;
    const long before = shipland::testing::heap_allocations();
    for (int i = 0; i < 40; ++i) {
      const Pose T = look_at_pad(rng.uniform(2, 8) * pad.size_m, rng.uniform(0, 0.78), rng.uniform(-3, 3),
                                 rng.uniform(-3, 3));
      renderer.render(T, pad, HelipadLook::paper(), img);
    }
    EXPECT_EQ(shipland::testing::heap_allocations(), before) << (distorted ? "distorted" : "pinhole");
    EXPECT_EQ(img.data, data);
  }
}

TEST(Allocation, PerPixelEffectsAllocateNothingAfterTheFirst) {
  HelipadRenderer renderer(CameraModel::paper_default());
  HelipadGeometry pad;
  cv::Mat clean, img;
  renderer.render(look_at_pad(0.8, 0.3, 0.1, 0.2), pad, {}, clean);
  EffectParams p;  // the hand-written loops: lighting, glare, noise, rain
  p.illumination = 1.3;
  p.gradient = 0.3;
  p.glare_dn = 60;
  p.read_noise_dn = 3;
  p.shot_noise_dn = 4;
  p.rain_streaks = 40;
  Effects fx;
  clean.copyTo(img);
  Rng rng(1, 1);
  fx.apply(p, img, rng);  // warm-up
  const long before = shipland::testing::heap_allocations();
  for (int i = 0; i < 20; ++i) {
    clean.copyTo(img);
    fx.apply(p, img, rng);
  }
  EXPECT_EQ(shipland::testing::heap_allocations(), before);
}

TEST(Allocation, CompleteFramesAllocateNothingAfterWarmUp) {
  // The full-frame path: scene rebuilt from a new seed each frame (deck, grey regions, lines,
  // decoys, dirt, scratches, shadows), the hangar drawn over it (exact-area polygon filler), span
  // rasteriser, ground truth, all image effects with the JPEG model.
  FrameRenderer fr(CameraModel::paper_default());
  FrameSpec spec;
  spec.scene.decoys = 3;
  spec.scene.dirt_blobs = 2;
  spec.scene.scratches = 2;
  spec.scene.shadows = 2;
  spec.scene.hangar = true;
  spec.effects.illumination = 1.4;
  spec.effects.gradient = 0.3;
  spec.effects.glare_dn = 80;
  spec.effects.motion_blur_px = 3;
  spec.effects.defocus_sigma_px = 1;
  spec.effects.read_noise_dn = 3;
  spec.effects.shot_noise_dn = 4;
  spec.effects.jpeg_quality = 70;
  spec.effects.rain_streaks = 50;
  cv::Mat img;
  FrameResult res;
  Rng rng(9);
  const auto pose = [&] {
    return look_at_pad(rng.uniform(2, 8) * spec.geometry.size_m, rng.uniform(0, 0.7), rng.uniform(-3, 3),
                       rng.uniform(-3, 3));
  };
  for (int i = 0; i < 30; ++i) {  // warm-up: the scene's buffers grow to the largest scene drawn
    spec.T_C_D = pose();
    spec.seed = 1000 + static_cast<std::uint64_t>(i);
    fr.render(spec, img, res);
  }
  const auto* data = img.data;
  int hangar_frames = 0;
  const long before = shipland::testing::heap_allocations();
  for (int i = 0; i < 30; ++i) {
    spec.T_C_D = pose();
    spec.seed = 2000 + static_cast<std::uint64_t>(i);
    fr.render(spec, img, res);
    hangar_frames += cv::countNonZero(fr.occluder_mask()) > 0;
  }
  EXPECT_EQ(shipland::testing::heap_allocations(), before);
  EXPECT_EQ(img.data, data);
  EXPECT_GT(hangar_frames, 0) << "the hangar was never in view: the test would not cover its drawing";
  // With an occluder (Effects::occlude, still OpenCV's fillPoly): what it allocates per frame.
  spec.effects.occlusion_fraction = 0.2;
  for (int i = 0; i < 10; ++i) fr.render(spec, img, res);
  const long b2 = shipland::testing::heap_allocations();
  fr.render(spec, img, res);
  std::printf("complete frame with an occluder: %ld heap allocations (inside cv::fillPoly, effects.cpp)\n",
              shipland::testing::heap_allocations() - b2);
}

}  // namespace
}  // namespace shipland::render
