// The robust pass (robust.cpp): render scenes with hard shadows, dirt or an occluder, against the
// renderer's ground truth, and negatives with the same effects.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "shipland/core/error.hpp"
#include "shipland/core/random.hpp"
#include "shipland/render/frame.hpp"
#include "shipland/render/helipad_renderer.hpp"
#include "shipland/vision/detector.hpp"
#include "shipland/vision/testing/truth_check.hpp"

namespace shipland::vision {
namespace {

using shipland::vision::testing::corner_error_px;
using shipland::vision::testing::side_px;

constexpr double kDeg = std::numbers::pi / 180.0;

DetectorParams paper_marks_only() {
  DetectorParams p;
  p.bar_marks_fallback = false;
  p.local_model_check = false;
  return p;
}

struct Counts {
  int frames = 0, correct = 0, wrong = 0;
};

// Seeded render scenes at 3-6 sizes, tilt 0-40 deg, any yaw, with `effect` applied.
template <class Effect>
Counts run_scenes(const DetectorParams& params, std::uint64_t seed, int n, Effect&& effect) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  Detector det(params, camera, MlpClassifier::load(MlpClassifier::default_path()));
  Rng rng(seed, 3);
  cv::Mat img;
  Counts c;
  for (int i = 0; i < n; ++i) {
    render::FrameSpec spec;
    spec.T_C_D = render::look_at_pad(rng.uniform(3.0, 6.0) * spec.geometry.size_m, rng.uniform(0, 40) * kDeg,
                                     rng.uniform(0, 2 * std::numbers::pi), rng.uniform(0, 2 * std::numbers::pi));
    spec.seed = rng.next_u64();
    effect(spec);
    const auto r = renderer.render(spec, img);
    const Detection d = det.detect(img);
    ++c.frames;
    if (!d.detected) continue;
    if (corner_error_px(d, r.truth) <= 0.05 * side_px(r.truth)) ++c.correct;
    else ++c.wrong;
  }
  return c;
}

TEST(Robust, HardShadowsAreFoundByTheRobustPassWithCorrectCorners) {
  const auto shadows = [](render::FrameSpec& s) { s.scene.shadows = 2; };
  const Counts before = run_scenes(paper_marks_only(), 11, 40, shadows);
  const Counts after = run_scenes(DetectorParams{}, 11, 40, shadows);
  // The paper's per-zone threshold breaks the marks at a shadow edge (a shadowed mark is darker
  // than the lit ground); the bar test and the ring fallback do not need one level.
  EXPECT_GE(after.correct, 24) << "of " << after.frames;
  EXPECT_GE(after.correct, before.correct + 12) << "before " << before.correct;
  EXPECT_EQ(after.wrong, 0);
}

TEST(Robust, CleanIlluminationAndNoiseCasesStayFoundByThePapersPath) {
  // The robust pass runs only where the paper's path failed: on these it must change nothing.
  for (int kind = 0; kind < 3; ++kind) {
    const auto effect = [kind](render::FrameSpec& s) {
      if (kind == 1) s.effects.illumination = 0.5;
      if (kind == 2) s.effects.read_noise_dn = 5.0;
    };
    const Counts c = run_scenes(DetectorParams{}, 21 + static_cast<std::uint64_t>(kind), 15, effect);
    EXPECT_EQ(c.correct, c.frames) << "kind " << kind;
  }
}

TEST(Robust, NoFalsePositivesOnShadowedAndDirtyNegativesWithDecoys) {
  // Frames without a helipad but with decoys, shadows, dirt and an occluder: every robust path
  // runs on them, and none may report a helipad.
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  Detector det(DetectorParams{}, camera, MlpClassifier::load(MlpClassifier::default_path()));
  Rng rng(5, 9);
  cv::Mat img;
  int fp = 0;
  for (int i = 0; i < 120; ++i) {
    render::FrameSpec spec;
    spec.T_C_D = render::look_at_pad(rng.uniform(2.0, 8.0) * spec.geometry.size_m, rng.uniform(0, 45) * kDeg,
                                     rng.uniform(0, 2 * std::numbers::pi), rng.uniform(0, 2 * std::numbers::pi));
    spec.seed = rng.next_u64();
    spec.scene.helipad = false;
    spec.scene.decoys = 1 + static_cast<int>(rng.below(4));
    spec.scene.shadows = static_cast<int>(rng.below(3));
    spec.scene.dirt_blobs = static_cast<int>(rng.below(4));
    renderer.render(spec, img);
    fp += det.detect(img).detected;
  }
  EXPECT_EQ(fp, 0);
}

TEST(Robust, BadRobustnessParametersAreInputErrorsNamingTheField) {
  DetectorParams p;
  p.bar_mark_ratio = -0.1;
  try {
    p.check();
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bar_mark_ratio"), std::string::npos) << e.what();
  }
  p = DetectorParams{};
  p.verify_local_h_fraction = std::nan("");
  EXPECT_THROW(p.check(), InputError);
  p = DetectorParams{};
  p.bar_mark_min_contrast = 1.5;
  EXPECT_THROW(p.check(), InputError);
}

}  // namespace
}  // namespace shipland::vision
