// The detector on frames of the foreign generator (foreign_render.hpp: OpenCV's anti-aliased
// texture + warpPerspective + another camera model, not the render stage). The limits below are
// set from tools/vision/foreign_eval (docs/vision.md "Measured figures") with a margin; a detector
// tuned to the render stage's quirks fails them.
#include "foreign_render.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <utility>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "shipland/vision/detector.hpp"
#include "shipland/vision/reconstruction.hpp"

namespace shipland::foreign {
namespace {

struct Tally {
  int frames = 0, found = 0, wrong = 0;
  double pos2 = 0, max_pos = 0;
  double rate() const { return frames ? static_cast<double>(found) / frames : 0.0; }
  double pos_rms_pct() const { return found ? 100 * std::sqrt(pos2 / found) : 1e9; }
};

// `n` frames at `min_sizes`-`max_sizes`; `real`: random look and camera, else the canonical look
// and a linear camera without effects.
// texture_px: 2048 = 512 texels per S, as foreign_eval; 1024 (256 per S) for CI time where the
// generator's own error does not matter. vbias: at 256 texels per S the bilinear sampling of the
// H's and the ring's partly covered texels (their edges fall inside texels, the square's on texel
// boundaries) makes the H and ring look 0.04% larger than the square (measured on the canonical
// frames below: H + ring alone -0.044% range RMS, the square's fitted edge bias -0.03..-0.07 px;
// at 512 per S 0.010%, the bias -0.01..+0.01 px). The painted masks themselves are exact to
// 0.03 texel. With the square's edge bias fitted the pose no longer takes its scale from the
// square alone, so the canonical accuracy test needs the finer texture.
// lead: `hard`: the foreign generator's hard effects on the real frames (ForeignEffects, as
// foreign_eval's "occluded", "dirty" and "shadowed").
// The largest of the square's 4 corner errors (px) against the truth, allowing the H's half turn
// (corner k may be the truth's k + 2); side_px gets the true square's mean side in the image.
template <typename Corners>
double worst_corner_error_px(const vision::Detection& d, const Corners& truth, double& side_px) {
  side_px = 0;
  for (int k = 0; k < 4; ++k) side_px += 0.25 * (truth[static_cast<std::size_t>(k)] - truth[static_cast<std::size_t>((k + 1) % 4)]).norm();
  double worst = 1e30;
  for (int shift : {0, 2}) {
    double w = 0;
    for (int k = 0; k < 4; ++k) w = std::max(w, (d.corners_px[static_cast<std::size_t>((k + shift) % 4)] - truth[static_cast<std::size_t>(k)]).norm());
    worst = std::min(worst, w);
  }
  return worst;
}

enum class Hard { kNone, kOccluded, kDirty, kShadowed };
Tally run(bool real, int n, double min_sizes, double max_sizes, std::uint64_t stream, int texture_px = 1024, Hard hard = Hard::kNone) {
  const CameraModel camera = CameraModel::paper_default();
  const HelipadGeometry pad;
  ForeignRenderer renderer(camera, pad, texture_px);
  vision::Detector det(vision::DetectorParams{}, camera, vision::MlpClassifier::load(vision::MlpClassifier::default_path()));
  Rng rng(17, stream);
  cv::Mat img;
  Tally t;
  for (int i = 0; i < n; ++i) {
    const Pose T = sample_pose(rng, camera, pad, min_sizes, max_sizes, 45.0, 0.5);
    const ForeignLook look = real ? ForeignLook::random(rng) : ForeignLook::canonical();
    const ForeignCamera cam = real ? ForeignCamera::random(rng) : ForeignCamera{};
    ForeignEffects fx;
    if (hard == Hard::kOccluded) fx.occlusion_fraction = 0.25;
    if (hard == Hard::kDirty) fx.stains = 4 + static_cast<int>(rng.below(5));
    if (hard == Hard::kShadowed) fx.shadow = true;
    renderer.render(T, look, cam, fx, rng, img);
    const vision::Detection d = det.detect(img);
    ++t.frames;
    if (!d.detected) continue;
    const auto truth = renderer.square_corners_px(T);
    double side = 0;
    const double worst = worst_corner_error_px(d, truth, side);
    if (worst > 0.05 * side) {
      ++t.wrong;
      continue;
    }
    ++t.found;
    const Pose alt = vision::rotated_180_about_deck_z(T);
    const double e = std::min(pose_difference(d.T_C_D, T).rotation_rad, pose_difference(d.T_C_D, alt).rotation_rad) ==
                             pose_difference(d.T_C_D, T).rotation_rad
                         ? pose_difference(d.T_C_D, T).translation_m
                         : pose_difference(d.T_C_D, alt).translation_m;
    t.pos2 += std::pow(e / T.t.norm(), 2);
    t.max_pos = std::max(t.max_pos, 100 * e / T.t.norm());
  }
  std::printf("foreign %s (hard effect %d): %d frames, %d found, %d wrong, position RMS %.4f%%, max %.4f%%\n", real ? "real" : "canonical",
              static_cast<int>(hard), t.frames, t.found, t.wrong, t.pos_rms_pct(), t.max_pos);
  return t;
}

TEST(ForeignRender, SameSeedSameImageAndTheSquareWhereThePoseSaysItIs) {
  const CameraModel camera = CameraModel::paper_default();
  const HelipadGeometry pad;
  ForeignRenderer renderer(camera, pad, 1024);
  cv::Mat a, b;
  Rng r1(5, 1), r2(5, 1);
  const Pose T = sample_pose(r1, camera, pad, 4.0, 4.0, 20.0, 0.0);
  sample_pose(r2, camera, pad, 4.0, 4.0, 20.0, 0.0);
  const ForeignLook l1 = ForeignLook::random(r1), l2 = ForeignLook::random(r2);
  const ForeignCamera c1 = ForeignCamera::random(r1), c2 = ForeignCamera::random(r2);
  renderer.render(T, l1, c1, r1, a);
  renderer.render(T, l2, c2, r2, b);
  ASSERT_EQ(a.size(), cv::Size(camera.width_px, camera.height_px));
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  // The pad is brighter than the deck just inside its corners and darker than the deck is
  // bright just outside them (canonical look, linear camera): the geometry is the pose's.
  renderer.render(T, ForeignLook::canonical(), ForeignCamera{}, r1, a);
  const auto corners = renderer.square_corners_px(T);
  Vec2 centre = Vec2::Zero();
  for (const Vec2& c : corners) centre += 0.25 * c;
  for (const Vec2& c : corners) {
    const Vec2 in = c + 4.0 * (centre - c).normalized(), out = c - 4.0 * (centre - c).normalized();
    const auto v_in = a.at<cv::Vec3b>(static_cast<int>(std::lround(in.y())), static_cast<int>(std::lround(in.x())));
    const auto v_out = a.at<cv::Vec3b>(static_cast<int>(std::lround(out.y())), static_cast<int>(std::lround(out.x())));
    EXPECT_NEAR(v_in[1], 128, 3);
    EXPECT_NEAR(v_out[1], 98, 3);
  }
}

TEST(ForeignRender, CanonicalLookIsFoundAccuratelyWithoutTheRenderStage) {
  const Tally t = run(false, 24, 2.0, 8.0, 1, 2048);
  EXPECT_EQ(t.found, t.frames);
  EXPECT_EQ(t.wrong, 0);
  EXPECT_LT(t.pos_rms_pct(), 0.03);
}

TEST(ForeignRender, RealLookAndCameraAreFoundWithoutWrongPoses) {
  const Tally t = run(true, 30, 2.0, 8.0, 2);
  EXPECT_GE(t.rate(), 0.85);
  EXPECT_EQ(t.wrong, 0);
  EXPECT_LT(t.pos_rms_pct(), 0.08);
}

// lead: the foreign generator's hard effects do what they say. The object hides the requested
// fraction of the square's image (its hard mask, to 0.01); stains only darken the pad and its
// marks, and some by more than 20 DN; a cast shadow lowers the light to 0.25-0.6 of the lit in its
// core and never raises it (canonical look, linear camera without noise: the only draws are the
// effect's own, so the renders with and without it see the same frame).
TEST(ForeignRender, HardEffectsHideDarkenAndShadeAsAsked) {
  const CameraModel camera = CameraModel::paper_default();
  const HelipadGeometry pad;
  ForeignRenderer renderer(camera, pad, 1024);
  Rng poses(9, 1);
  cv::Mat clean, hard;
  for (int i = 0; i < 6; ++i) {
    const Pose T = sample_pose(poses, camera, pad, 3.0, 6.0, 40.0, 0.3);
    Rng r0(9, 100 + i), r1(9, 100 + i), r2(9, 200 + i), r3(9, 300 + i);
    renderer.render(T, ForeignLook::canonical(), ForeignCamera{}, ForeignEffects{}, r0, clean);
    ForeignEffects occ;
    occ.occlusion_fraction = 0.25;
    const ForeignEffectsReport rep = renderer.render(T, ForeignLook::canonical(), ForeignCamera{}, occ, r1, hard);
    EXPECT_NEAR(rep.occlusion_reached, 0.25, 0.01) << "frame " << i;
    EXPECT_GT(cv::norm(clean, hard, cv::NORM_L1), 0.0);
    // The pad's inner 80 % (around its centre, in the image): stained <= clean everywhere there.
    const auto corners = renderer.square_corners_px(T);
    Vec2 centre = Vec2::Zero();
    for (const Vec2& c : corners) centre += 0.25 * c;
    cv::Mat inner = cv::Mat::zeros(clean.size(), CV_8UC1);
    std::vector<cv::Point> quad;
    for (const Vec2& c : corners) {
      const Vec2 q = centre + 0.8 * (c - centre);
      quad.emplace_back(static_cast<int>(std::lround(q.x())), static_cast<int>(std::lround(q.y())));
    }
    cv::fillConvexPoly(inner, quad, cv::Scalar(255));
    ForeignEffects dirt;
    dirt.stains = 6;
    renderer.render(T, ForeignLook::canonical(), ForeignCamera{}, dirt, r2, hard);
    int brighter = 0, darker = 0;
    for (int y = 0; y < clean.rows; ++y)
      for (int x = 0; x < clean.cols; ++x) {
        if (!inner.at<uchar>(y, x)) continue;
        const int d = static_cast<int>(hard.at<cv::Vec3b>(y, x)[1]) - static_cast<int>(clean.at<cv::Vec3b>(y, x)[1]);
        brighter += d > 1;
        darker += d < -20;
      }
    EXPECT_EQ(brighter, 0) << "frame " << i;
    EXPECT_GT(darker, 50) << "frame " << i;
    ForeignEffects shade;
    shade.shadow = true;
    renderer.render(T, ForeignLook::canonical(), ForeignCamera{}, shade, r3, hard);
    double min_ratio = 1.0, max_ratio = 0.0;
    for (int y = 0; y < clean.rows; ++y)
      for (int x = 0; x < clean.cols; ++x) {
        const double c = clean.at<cv::Vec3b>(y, x)[1], h = hard.at<cv::Vec3b>(y, x)[1];
        if (c < 60) continue;  // the ratio of small values is quantisation
        min_ratio = std::min(min_ratio, h / c);
        max_ratio = std::max(max_ratio, h / c);
      }
    EXPECT_LE(max_ratio, 1.0 + 1.0 / 60) << "frame " << i;
    EXPECT_GE(min_ratio, 0.25 - 0.02) << "frame " << i;
    EXPECT_LE(min_ratio, 0.6 + 0.02) << "frame " << i << ": the shadow's core is on the pad";
  }
}

// lead: the detector on the foreign generator's hard effects (foreign_eval --conditions
// occluded,dirty,shadowed): damage it was not developed on. No wrong pose is the requirement; the
// rates are floors under this test's own measurement (seed 17 streams 11-13, 30 frames each at
// 1024 texels; main d4d6514: 9, 18 and 24 of 30; with vocc4's and vcont4's rules (c966540): 13,
// 23 and 26; with square_pad_by_border off on the canonical pad (the session's end): 9, 18 and
// 24 again, that vote was the gain; 0 wrong in all) to catch a regression, far below issue 5's 97 %.
TEST(ForeignRender, HardEffectsGiveNoWrongPoses) {
  const Tally occluded = run(true, 30, 2.0, 8.0, 11, 1024, Hard::kOccluded);
  const Tally dirty = run(true, 30, 2.0, 8.0, 12, 1024, Hard::kDirty);
  const Tally shadowed = run(true, 30, 2.0, 8.0, 13, 1024, Hard::kShadowed);
  EXPECT_EQ(occluded.wrong, 0);
  EXPECT_EQ(dirty.wrong, 0);
  EXPECT_EQ(shadowed.wrong, 0);
  EXPECT_GE(occluded.rate(), 0.25);
  EXPECT_GE(dirty.rate(), 0.5);
  EXPECT_GE(shadowed.rate(), 0.7);
}

// vocc5: the occluded-H rules on a partial pose that measured the square's 4 sides, whatever
// started it (DetectorParams::occluded_rules_on_measured_square). foreign_eval --per-band 40
// --conditions occluded (real base, seed 1) bands 2 and 3 (4-5 and 5-6 sizes), frames 12 and 0:
// a rod over 57-61 % of the H; the ring fallback's partial pose (5 H lines, the square's 4 sides,
// the ring; 0.07 and 0.37 deg from the truth, measured) had 21 and 23 of its 48 H-edge pairs
// supporting, the rest covered, none against: refused by the pair test's minimum of all pairs
// before, which square-outline poses are spared under an occluder. Found with the rule, within 5 %
// of the square's side and 0.5 deg; refused with it off.
TEST(ForeignRender, OccludedRingFallbackPosesWithTheSquaresFourSidesTakeTheOccludedRules) {
  const CameraModel camera = CameraModel::paper_default();
  const HelipadGeometry pad;
  ForeignRenderer renderer(camera, pad);  // 2048 px: foreign_eval's texture
  const auto mlp = vision::MlpClassifier::load(vision::MlpClassifier::default_path());
  vision::DetectorParams off;
  off.occluded_rules_on_measured_square = false;
  off.square_edge_lines = false;  // vocc8: the rule alone (the square from its edge lines, tried after, finds both frames too)
  vision::Detector det(vision::DetectorParams{}, camera, mlp), det_off(off, camera, mlp);
  const std::pair<double, double> bands[] = {{2, 3}, {3, 4}, {4, 5}, {5, 6}, {6, 8}};
  cv::Mat img;
  for (const auto& [band, frame] : {std::pair{2, 12}, std::pair{3, 0}}) {
    Rng rng(1, 1000 * 3 + static_cast<std::uint64_t>(band));  // foreign_eval's stream of "occluded" (condition 3), this band
    Pose T;
    for (int n = 0; n <= frame; ++n) {
      T = sample_pose(rng, camera, pad, bands[band].first, bands[band].second, 45.0, 0.5);
      const ForeignLook look = ForeignLook::random(rng);
      const ForeignCamera cam = ForeignCamera::random(rng);
      ForeignEffects fx;
      fx.occlusion_fraction = 0.25;
      renderer.render(T, look, cam, fx, rng, img);
    }
    EXPECT_FALSE(det_off.detect(img).detected) << "band " << band << " frame " << frame << ", rule off";
    const vision::Detection d = det.detect(img);
    ASSERT_TRUE(d.detected) << "band " << band << " frame " << frame << ": " << d.reason;
    EXPECT_TRUE(d.partial_pose && !d.square_outline) << band;
    const auto truth = renderer.square_corners_px(T);
    double side = 0;
    const double worst = worst_corner_error_px(d, truth, side);
    EXPECT_LE(worst, 0.05 * side) << band;
    const double angle = std::min(pose_difference(d.T_C_D, T).rotation_rad, pose_difference(d.T_C_D, vision::rotated_180_about_deck_z(T)).rotation_rad);
    EXPECT_LT(angle * 180.0 / std::numbers::pi, 0.5) << band;
  }
}

// vshad7: foreign_eval --conditions shadowed (real base), band 1 (3-4 sizes) frame 8: a cast
// shadow's edge crosses the notch; the ring's medians are shaded (ground 81, paint 113 DN), the
// notch's lit bare pad is brighter (130 DN) and its penumbra between reads as the ring's paint (9
// of 72 points). With the bare pad at each point's own light (verify_notch_paint_local_light)
// it is found; with the ring's ground it is refused by the notch test on every robust pose.
TEST(ForeignRender, AShadowEdgeAcrossTheNotchIsNoPaintAtTheNotchsOwnLight) {
  const CameraModel camera = CameraModel::paper_default();
  const HelipadGeometry pad;
  ForeignRenderer renderer(camera, pad);  // 2048 px: foreign_eval's texture
  const auto mlp = vision::MlpClassifier::load(vision::MlpClassifier::default_path());
  vision::DetectorParams off;
  off.verify_notch_paint_local_light = false;
  ASSERT_TRUE(vision::DetectorParams{}.verify_notch_paint_local_light && off.verify_notch_paint_robust);
  vision::Detector det(vision::DetectorParams{}, camera, mlp), det_off(off, camera, mlp);
  const int band = 1, frame = 8;
  Rng rng(1, 1000 * 5 + band);  // foreign_eval's stream of "shadowed" (condition 5), this band
  Pose T;
  cv::Mat img;
  for (int n = 0; n <= frame; ++n) {
    T = sample_pose(rng, camera, pad, 3.0, 4.0, 45.0, 0.5);
    const ForeignLook look = ForeignLook::random(rng);
    const ForeignCamera cam = ForeignCamera::random(rng);
    ForeignEffects fx;
    fx.shadow = true;
    renderer.render(T, look, cam, fx, rng, img);
  }
  EXPECT_FALSE(det_off.detect(img).detected) << "rule off";
  const vision::Detection d = det.detect(img);
  ASSERT_TRUE(d.detected) << d.reason;
  const auto truth = renderer.square_corners_px(T);
  double side = 0;
  const double worst = worst_corner_error_px(d, truth, side);
  EXPECT_LE(worst, 0.05 * side);
}

}  // namespace
}  // namespace shipland::foreign
