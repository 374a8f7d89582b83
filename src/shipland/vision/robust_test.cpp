// The robust pass (robust.cpp): render scenes with hard shadows, dirt or an occluder, against the
// renderer's ground truth, and negatives with the same effects.
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "shipland/core/error.hpp"
#include "shipland/core/random.hpp"
#include "shipland/render/frame.hpp"
#include "shipland/render/helipad_renderer.hpp"
#include "shipland/vision/detector.hpp"
#include "shipland/vision/reconstruction.hpp"
#include "shipland/vision/testing/campaign_stream.hpp"
#include "shipland/vision/testing/truth_check.hpp"

namespace shipland::vision {
namespace {

using shipland::vision::testing::corner_error_px;
using shipland::vision::testing::random_view;
using shipland::vision::testing::random_view_in;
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
    render::FrameSpec spec = random_view_in(rng, 2.0, 8.0);
    spec.scene.helipad = false;
    spec.scene.decoys = 1 + static_cast<int>(rng.below(4));
    spec.scene.shadows = static_cast<int>(rng.below(3));
    spec.scene.dirt_blobs = static_cast<int>(rng.below(4));
    renderer.render(spec, img);
    fp += det.detect(img).detected;
  }
  EXPECT_EQ(fp, 0);
}

// The Huber loss of the pose fit (PoseObservations::robust_k_sigma): the 12 H edges and the 4
// square sides as line measurements of an exact pose, one H edge and one side displaced by 3 px
// (dirt along a mark, an occluder's edge taken for the pad's): least squares moves the pose,
// the robust fit much less; without outliers both give the same pose.
TEST(Robust, HuberLossBoundsThePullOfDisplacedEdgesOnThePose) {
  CameraModel cam = CameraModel::paper_default();
  cam.distortion = {0, 0, 0, 0, 0};
  const HelipadGeometry g;
  const Pose truth = Pose::from_xyz_rpy(Vec3(0.05, -0.03, 5.0 * g.size_m), Vec3(0.3, -0.2, 0.7));
  const auto h = g.h_corners_D();
  const auto sq = g.square_corners_D();
  Rng rng(41, 0);
  const auto make = [&](double shift_px) {
    PoseObservations obs;
    obs.sigmas_known = true;
    const auto add = [&](const Vec3& a, const Vec3& b, double shift) {
      Vec2 pa, pb;
      cam.project(truth * a, pa);
      cam.project(truth * b, pb);
      const Vec2 n = Vec2(pb.y() - pa.y(), pa.x() - pb.x()).normalized();
      LineObservation L;
      L.a_D = a;
      L.b_D = b;
      L.sigma_px = 0.1;
      const int m = 20;
      std::vector<Vec2> pts;
      for (int i = 0; i < m; ++i) pts.push_back(pa + (pb - pa) * ((i + 0.5) / m) + n * (shift + 0.1 * rng.normal()));
      for (const Vec2& p : pts) L.centroid_px += p / m;
      for (const Vec2& p : pts) L.scatter += (p - L.centroid_px) * (p - L.centroid_px).transpose();
      L.count = m;
      obs.lines.push_back(L);
    };
    for (std::size_t e = 0; e < 12; ++e) add(h[e], h[(e + 1) % 12], e == 3 ? shift_px : 0.0);
    for (std::size_t e = 0; e < 4; ++e) add(sq[e], sq[(e + 1) % 4], e == 1 ? shift_px : 0.0);
    return obs;
  };
  const auto error_m = [&](PoseObservations obs, double k) {
    obs.robust_k_sigma = k;
    Pose T = truth;
    T.t += Vec3(0.0005, -0.0003, 0.001);
    PoseFit fit;
    EXPECT_TRUE(refine_pose(cam, obs, T, fit));
    return (T.t - truth.t).norm();
  };
  const PoseObservations clean = make(0.0), dirty = make(3.0);
  const double ls_clean = error_m(clean, 0.0), hub_clean = error_m(clean, 3.0);
  const double ls_dirty = error_m(dirty, 0.0), hub_dirty = error_m(dirty, 3.0);
  EXPECT_NEAR(hub_clean, ls_clean, 0.05 * ls_clean);  // no line beyond 3 sigma at the end: the same fit
  EXPECT_GT(ls_dirty, 5.0 * ls_clean);              // the displaced edges pull least squares away
  EXPECT_LT(hub_dirty, 0.5 * ls_dirty) << "least squares " << ls_dirty << " m, Huber " << hub_dirty << " m";
}

// The H-edge consistency test of 5d (edge_consistency_ok): a pose whose corner RMS is above
// verify_max_rms_px is kept when at most one in ten of its measured H edges is off the pose's
// edges. A shadow's or an occluder's edge along one H edge moves two corners (the RMS) but not
// the Huber-fitted pose: those frames are found now, and were not with the RMS limit alone.
TEST(Robust, ShadowedAndOccludedPadsWithOneDisplacedHEdgeAreFound) {
  DetectorParams rms_only;  // the former rule: no pose above 0.8 px of corner RMS
  rms_only.verify_line_max_px = 1e-9;
  rms_only.verify_max_bad_line_fraction = 0.0;
  const auto hard = [](render::FrameSpec& s) {
    s.scene.shadows = 2;
    s.effects.occlusion_fraction = 0.15;
  };
  const Counts before = run_scenes(rms_only, 31, 80, hard);
  const Counts after = run_scenes(DetectorParams{}, 31, 80, hard);
  // Measured 58 -> 61 of 80 (the rest: a broken H or ring, fewer than 6 corners).
  EXPECT_GE(after.correct, before.correct + 2) << "before " << before.correct << ", after " << after.correct;
  EXPECT_EQ(after.wrong, 0);
}

// Decoys of other H proportions (render's odd-H decoys, frames 219 and 220 of robust_eval's
// negatives at seed 7): a corner RMS of 0.9 and 1.3 px, 2 and 12 of 12 H edges off the pose.
// Found without the edge test (corner RMS limit at max_reprojection_rms_px), not with it.
TEST(Robust, DecoysOfOtherHProportionsFailTheEdgeConsistencyTest) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  DetectorParams loose;
  loose.verify_max_rms_px = loose.max_reprojection_rms_px;
  loose.verify_max_bad_line_fraction = 1.0;
  // lead: the square-bias gate alone refuses frame 219 (bias > 1 px), the anisotropy gate alone both.
  loose.max_square_edge_bias_px = 1e9;
  loose.max_mark_dilation_anisotropy_px = 1e9;
  loose.verify_ring_shape = false;  // vcont: the ring's shape check refuses at least one of them too
  Detector det(DetectorParams{}, camera, MlpClassifier::load(MlpClassifier::default_path()));
  Detector det_loose(loose, camera, MlpClassifier::load(MlpClassifier::default_path()));
  Rng rng(7, 99);  // robust_eval's negatives stream
  cv::Mat img;
  int found = 0, found_loose = 0;
  for (int n = 0; n <= 220; ++n) {
    const render::FrameSpec spec = testing::next_robust_eval_negative(rng, testing::NegativeEffect::kNone);
    if (n < 219) continue;
    renderer.render(spec, img);
    found += det.detect(img).detected;
    found_loose += det_loose.detect(img).detected;
  }
  EXPECT_EQ(found_loose, 2);  // the frames are the decoys meant (the test would see a change of the stream)
  EXPECT_EQ(found, 0);
}

// lead: an odd-H decoy in a ring on a grey square (robust_eval's negative 903 at seed 11) passed
// every check on the paper's path: corner RMS 0.765 px, 12 of 12 H edges on the pose, because the
// LM gave the marks an anisotropic dilation (0.64 px) that made its strokes the canonical H's.
// The anisotropy gate refuses it; with the gate off (checked here) it is detected.
TEST(Robust, AnOddHDecoyIsRefusedByTheMarksDilationAnisotropy) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  DetectorParams no_gate;
  no_gate.max_mark_dilation_anisotropy_px = 1e9;
  no_gate.verify_ring_shape = false;  // vcont: the ring's shape check refuses this decoy too
  Detector det(DetectorParams{}, camera, MlpClassifier::load(MlpClassifier::default_path()));
  Detector det_no_gate(no_gate, camera, MlpClassifier::load(MlpClassifier::default_path()));
  const render::FrameSpec spec = testing::robust_eval_negative(11, 903, testing::NegativeEffect::kNone);
  cv::Mat img;
  const auto r = renderer.render(spec, img);
  ASSERT_EQ(r.decoys, std::vector<std::string>{"odd_h"});
  const Detection without = det_no_gate.detect(img);
  EXPECT_TRUE(without.detected);
  EXPECT_GT(without.mark_dilation_anisotropy_px, DetectorParams{}.max_mark_dilation_anisotropy_px);
  EXPECT_FALSE(det.detect(img).detected);
}

// A ring around another letter (render's letter_in_ring decoy: detect_eval's negative 794 at seed 1,
// an F): the ring fallback finds the ring and a yaw at which the F's strokes support half the H;
// the H's missing half is flat bare pad. Counted as covered (dirt) it passed the local check; as
// bare pad it counts against the pose. The stream below repeats detect_eval's draws exactly.
TEST(Robust, BarePadWhereTheHShouldBeIsNotCountedAsCovered) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  DetectorParams old_rule;
  old_rule.verify_covered_not_bare = false;
  // vshad6: its rules refuse this decoy as well (the control failed with them on).
  old_rule.marks_level_any_light = false;
  old_rule.verify_notch_paint_robust = false;
  old_rule.pad_ray_not_foreign = false;
  Detector det(DetectorParams{}, camera, MlpClassifier::load(MlpClassifier::default_path()));
  Detector det_old(old_rule, camera, MlpClassifier::load(MlpClassifier::default_path()));
  Rng rng(1, 0);  // detect_eval --seed 1
  const auto random_spec = [&](double dist_sizes) { return random_view(rng, dist_sizes); };
  for (int n = 0; n < 12 * 100; ++n) random_spec(5.0);                   // detect_eval's distances, --per-case 100
  for (int n = 0; n < 8 * 100; ++n) random_spec(rng.uniform(3.0, 8.0));  // its effects
  cv::Mat img;
  int found = 0, found_old = 0;
  for (int n = 0; n < 800; ++n) {
    auto spec = random_spec(rng.uniform(2.0, 10.0));
    spec.scene.helipad = false;
    spec.scene.decoys = 1 + static_cast<int>(rng.below(4));
    if (n < 790) continue;
    renderer.render(spec, img);
    found += det.detect(img).detected;
    found_old += det_old.detect(img).detected;
  }
  EXPECT_EQ(found_old, 1);  // the decoy meant is in the stream (a change of the stream shows here)
  EXPECT_EQ(found, 0);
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
  p = DetectorParams{};
  p.pose_robust_k_sigma = -1.0;
  EXPECT_THROW(p.check(), InputError);
  p = DetectorParams{};
  p.pose_line_systematic_px = -0.1;  // lead: the lines' shared offset floor, px >= 0
  EXPECT_THROW(p.check(), InputError);
  p.pose_line_systematic_px = std::nan("");
  EXPECT_THROW(p.check(), InputError);
  p.pose_line_systematic_px = 0.05;
  EXPECT_NO_THROW(p.check());
  p = DetectorParams{};
  p.verify_max_bad_line_fraction = 1.5;
  EXPECT_THROW(p.check(), InputError);
}

}  // namespace
}  // namespace shipland::vision
