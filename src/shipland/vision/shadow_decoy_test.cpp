// vshad6: the last false positives of robust_eval's decoy streams under cast shadows
// (`robust_eval --per-case 0 --negatives 5000 --seed S --negative-effect shadows [--look L]`), each
// refused by a rule that follows from a shadow's photometry (it scales the light of paint and pad
// alike) or from the H's geometry, and each let through again with that rule alone turned off.
#include <cstdint>

#include <gtest/gtest.h>

#include "shipland/core/error.hpp"
#include "shipland/render/frame.hpp"
#include "shipland/render/helipad_renderer.hpp"
#include "shipland/render/scene.hpp"
#include "shipland/vision/detector.hpp"
#include "shipland/vision/testing/campaign_stream.hpp"
#include "shipland/vision/testing/looks.hpp"

namespace shipland::vision {
namespace {

struct ShadowDecoy {
  render::HelipadLook look;
  std::uint64_t seed;
  int index;
  void (*rule_off)(DetectorParams&);
  const char* what;
};

// - helideck seed 7 negative 0: an odd H on a square-outline partial pose; 10 of its H-edge pairs
//   show paint on both sides at the shaded paint's level (94 DN, pad 14 DN), off the marks' median
//   (182 DN): covered without marks_level_any_light, against the pose with it.
// - canonical seed 11 negative 4546: the fat odd H (stroke 0.11, crossbar 0.16, the canonical
//   outer box) on the bar-marks path, 6 refined corners; its paint fills the canonical notch:
//   refused by the notch test on every robust pose (verify_notch_paint_robust).
// - helideck seed 13 negative 775: an odd H on the ring fallback; 5 bar samples on the lit green
//   beside the shaded green of the medians read as foreign by the absolute colour limit
//   (covered); on the pad's ray they are bare pad (pad_ray_not_foreign).
TEST(ShadowDecoys, EachIsRefusedByItsRuleAndPassesWithThatRuleOff) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  const auto mlp = MlpClassifier::load(MlpClassifier::default_path());
  const ShadowDecoy decoys[] = {
      {render::HelipadLook::helideck_green(), 7, 0, [](DetectorParams& p) { p.marks_level_any_light = false; }, "marks_level_any_light"},
      {render::HelipadLook::paper(), 11, 4546, [](DetectorParams& p) { p.verify_notch_paint_robust = false; }, "verify_notch_paint_robust"},
      {render::HelipadLook::helideck_green(), 13, 775, [](DetectorParams& p) { p.pad_ray_not_foreign = false; }, "pad_ray_not_foreign"},
  };
  cv::Mat img;
  for (const ShadowDecoy& d : decoys) {
    const DetectorParams on = testing::params_for(d.look);
    ASSERT_TRUE(on.marks_level_any_light && on.verify_notch_paint_robust && on.pad_ray_not_foreign);
    DetectorParams off = on;
    d.rule_off(off);
    Detector with(on, camera, mlp), without(off, camera, mlp);
    render::FrameSpec spec = testing::robust_eval_negative(d.seed, d.index, testing::NegativeEffect::kShadows);
    spec.scene.look = d.look;
    renderer.render(spec, img);
    EXPECT_FALSE(with.detect(img).detected) << "seed " << d.seed << " negative " << d.index;
    EXPECT_TRUE(without.detect(img).detected) << "control (" << d.what << " off): seed " << d.seed << " negative " << d.index;
  }
}

// The printed pad's file turns the notch test on every robust pose off (a dark occluder reads as
// its ink, i.e. as paint in the notch); the other looks keep the default.
TEST(ShadowDecoys, TheNotchTestOnEveryRobustPoseIsOffOnThePrintedPadOnly) {
  EXPECT_TRUE(testing::params_for(render::HelipadLook::paper()).verify_notch_paint_robust);
  EXPECT_TRUE(testing::params_for(render::HelipadLook::helideck_green()).verify_notch_paint_robust);
  EXPECT_FALSE(testing::params_for(render::HelipadLook::dark_on_light()).verify_notch_paint_robust);
}

// vshad7 (verify_notch_paint_local_light): the notch's references (the bare pad halfway between
// the H's box and the ring) count within the range of the ring's ground partners only. Printed
// pad seed 7 contamination negative 642 is a letter in the ring, partly under dirt: its letter's
// ink lies on the references, which without that range made its ink in the notch "bare in another
// light" (accepted: notch points 85, paint 0). It stays refused, with the rule on (the range) as
// with it off (the ring's ground for every point).
TEST(ShadowDecoys, ALettersInkOnTheNotchsReferencesIsNoOtherLight) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  const auto mlp = MlpClassifier::load(MlpClassifier::default_path());
  const render::HelipadLook look = render::HelipadLook::dark_on_light();
  const DetectorParams on = testing::params_for(look);
  ASSERT_TRUE(on.verify_notch_paint_local_light);
  DetectorParams off = on;
  off.verify_notch_paint_local_light = false;
  Detector with(on, camera, mlp), without(off, camera, mlp);
  render::FrameSpec spec = testing::robust_eval_negative(7, 642, testing::NegativeEffect::kContamination);
  spec.scene.look = look;
  cv::Mat img;
  renderer.render(spec, img);
  EXPECT_FALSE(with.detect(img).detected);
  EXPECT_FALSE(without.detect(img).detected);
}

TEST(ShadowDecoys, TheMarksLevelsMinimumOutsideItsDomainIsAnInputError) {
  DetectorParams p;
  for (const int bad : {-1, 0, 1, 65}) {
    p.marks_level_min_samples = bad;
    EXPECT_THROW(p.check(), InputError) << bad;
  }
  for (const int good : {2, 3, 64}) {
    p.marks_level_min_samples = good;
    EXPECT_NO_THROW(p.check()) << good;
  }
}

}  // namespace
}  // namespace shipland::vision
