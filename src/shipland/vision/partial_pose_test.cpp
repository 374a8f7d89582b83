// The partial-helipad pose (partial_pose.cpp): render scenes with dirt over the H or an occluder,
// found from the ring, the square's sides and what remains of the H, against the renderer's ground
// truth; decoys of other H proportions that such a pose would fit, rejected by its edge test.
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "shipland/core/error.hpp"
#include "shipland/core/random.hpp"
#include "shipland/render/frame.hpp"
#include "shipland/render/helipad_renderer.hpp"
#include "shipland/render/rasterizer.hpp"
#include "shipland/render/scene.hpp"
#include "shipland/render/scene_builder.hpp"
#include "shipland/vision/detector.hpp"
#include "shipland/vision/reconstruction.hpp"
#include "shipland/vision/testing/campaign_stream.hpp"
#include "shipland/vision/testing/scene_counts.hpp"
#include "shipland/vision/testing/truth_check.hpp"

namespace shipland::vision {
namespace {

using shipland::vision::testing::angle_error_deg;
using shipland::vision::testing::corner_error_px;
using shipland::vision::testing::random_view_in;
using shipland::vision::testing::side_px;

DetectorParams without_partial() {
  DetectorParams p;
  p.partial_pose = false;
  p.verify_dark_is_covered = false;
  return p;
}

using Counts = testing::SceneCounts;

// vcont: contaminated frames gained by the verification under dirt in the stream of
// TheVerificationUnderDirtFindsMoreContaminatedHelipadsAndNoWrongPose (measured: see there).
constexpr int kDirtGain = 6;

TEST(PartialPose, ContaminatedHelipadsAreFoundFromTheRingTheSquareAndWhatRemainsOfTheH) {
  const auto dirt = [](render::FrameSpec& s) { s.scene.dirt_blobs = 6; };
  const Counts before = testing::count_scenes(without_partial(), 23, 60, dirt);
  const Counts after = testing::count_scenes(DetectorParams{}, 23, 60, dirt);
  // Dirt over the H leaves fewer than the 6 refined corners the 12-corner pose needs; the ring's
  // and the square's edges and the H's remaining edges still fix the pose.
  EXPECT_GE(after.partial, 4) << "of " << after.frames;
  EXPECT_GE(after.correct, before.correct + 4) << "before " << before.correct;
  EXPECT_EQ(after.wrong, 0);
  EXPECT_EQ(before.wrong, 0);
}

TEST(PartialPose, OccludedHelipadsWithHiddenHCornersAreFound) {
  const auto occluder = [](render::FrameSpec& s) { s.effects.occlusion_fraction = 0.25; };
  const Counts before = testing::count_scenes(without_partial(), 22, 60, occluder);
  const Counts after = testing::count_scenes(DetectorParams{}, 22, 60, occluder);
  EXPECT_GE(after.partial, 2) << "of " << after.frames;
  EXPECT_GE(after.correct, before.correct + 2) << "before " << before.correct;
  EXPECT_EQ(after.wrong, 0);
}

// Decoys of other H proportions in a ring on a grey square (render's odd_h): a fat-crossbar H
// shares the canonical H's outer edges, so a pose from 6 of the 12 edges fits it and the
// bar-centre samples of 5d support it; the edge test sees paint across the inner edges.
TEST(PartialPose, OddHDecoysThatFitHalfTheEdgesAreRejectedByTheEdgeTest) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  // The notch rules (verify_notch_*) refuse these decoys too since they hold for every partial
  // pose: off in both detectors below, so that the edge test alone is what is shown.
  DetectorParams edge_only;
  edge_only.verify_notch_min_lines = 0;
  edge_only.verify_notch_paint = false;
  DetectorParams loose = edge_only;
  loose.partial_edge_test = false;
  Detector det(DetectorParams{}, camera, MlpClassifier::load(MlpClassifier::default_path()));
  Detector det_edge(edge_only, camera, MlpClassifier::load(MlpClassifier::default_path()));
  Detector det_loose(loose, camera, MlpClassifier::load(MlpClassifier::default_path()));
  Rng rng(31, 7);
  cv::Mat img;
  int found = 0, found_edge = 0, found_loose = 0;
  for (int n = 0; n < 120; ++n) {
    render::FrameSpec spec = random_view_in(rng, 2.0, 6.0);
    spec.scene.helipad = false;
    spec.scene.decoys = 1;
    spec.scene.decoy_kinds = {render::DecoyKind::kOddH};
    renderer.render(spec, img);
    found += det.detect(img).detected;
    found_edge += det_edge.detect(img).detected;
    found_loose += det_loose.detect(img).detected;
  }
  EXPECT_GE(found_loose, 3);  // the decoys the test is about are in the stream
  EXPECT_EQ(found_edge, 0);
  EXPECT_EQ(found, 0);
}

// vcont: the verification under dirt (params.hpp, vcont block) off: the detector as before it.
DetectorParams without_dirt_verification() {
  DetectorParams p;
  p.partial_dirty_edges_covered = false;
  p.sparse_h_evidence = false;
  p.verify_max_chi2_per_dof = 0.0;
  // vpair1: the pairs' dirt rule covers the same dirt (with it on, 5 of the 8 views of
  // AVisiblePieceOfTheHUnderDirt... were found without the three rules above).
  p.pair_dirt_covered = false;
  return p;
}

TEST(PartialPose, TheVerificationUnderDirtFindsMoreContaminatedHelipadsAndNoWrongPose) {
  const auto dirt = [](render::FrameSpec& s) { s.scene.dirt_blobs = 6; };
  const Counts before = testing::count_scenes(without_dirt_verification(), 43, 50, dirt);
  const Counts after = testing::count_scenes(DetectorParams{}, 43, 50, dirt);
  // H edges partly under dirt are set aside instead of counted off the pose; a pose fixed by the
  // square's 4 sides and the ring may rest on a small visible piece of the H that nothing contradicts.
  EXPECT_GE(after.correct, before.correct + kDirtGain) << "before " << before.correct << " of " << before.frames;
  EXPECT_EQ(after.wrong, 0);
  EXPECT_EQ(before.wrong, 0);
}

// A canonical helipad whose H lies under dark dirt patches but for the middle of the crossbar and
// one end of a bar; the square and the ring are whole. The square fixes the pose up to the yaw
// (modulo 90 degrees); the visible piece of the H decides it. The same dirt over a decoy whose
// visible strokes do not match the H (an E in the ring) is rejected.
render::DeckScene dirt_scene(const HelipadGeometry& g, bool helipad) {
  const render::HelipadLook look = render::HelipadLook::paper();
  const double S = g.size_m;
  render::DeckScene scene;
  scene.background = look.deck;
  render::DeckLayer pad{"pad", look.pad, {}};
  pad.add(render::DeckShape::rectangle(Vec2::Zero(), 0.5 * S, 0.5 * S));
  scene.layers.push_back(pad);
  render::DeckLayer marks{"marks", look.h, {}};
  marks.add(render::DeckShape::annulus(Vec2::Zero(), g.ring_inner_frac * S, g.ring_outer_frac * S));
  const double yo = 0.15 * S, yi = 0.075 * S, xo = 0.2 * S, xc = 0.0375 * S;
  if (helipad) {
    marks.add(render::DeckShape::rectangle(Vec2(0, 0.5 * (yo + yi)), xo, 0.5 * (yo - yi)));
    marks.add(render::DeckShape::rectangle(Vec2(0, -0.5 * (yo + yi)), xo, 0.5 * (yo - yi)));
    marks.add(render::DeckShape::rectangle(Vec2::Zero(), xc, yi));
  } else {  // an E: a spine along y at x = -0.15 S and three arms along x
    marks.add(render::DeckShape::rectangle(Vec2(-0.15 * S, 0), 0.03 * S, 0.18 * S));
    for (const double y : {-0.15 * S, 0.0, 0.15 * S}) marks.add(render::DeckShape::rectangle(Vec2(0.02 * S, y), 0.15 * S, 0.03 * S));
  }
  scene.layers.push_back(marks);
  // Dark dirt (a brown-grey darker than the pad) over the H: octagons round the -y bar, and round
  // the +y bar but for its aft third; the middle of the crossbar between them stays visible.
  render::DeckLayer dirt{"dirt", render::Rgb{78, 72, 62}, {}};
  const auto blob = [&](double cx, double cy, double ax, double ay) {
    std::array<Vec2, 8> v;
    for (int k = 0; k < 8; ++k) {
      const double a = 2.0 * std::numbers::pi * (k + 0.5) / 8.0;
      v[static_cast<std::size_t>(k)] = Vec2(cx + ax * std::cos(a), cy + ay * std::sin(a)) * S;
    }
    dirt.add(render::DeckShape::polygon(v.data(), 8));
  };
  blob(-0.1, -0.112, 0.14, 0.065);
  blob(0.1, -0.112, 0.14, 0.065);
  blob(0.08, 0.112, 0.15, 0.065);
  scene.layers.push_back(dirt);
  return scene;
}

TEST(PartialPose, AVisiblePieceOfTheHUnderDirtDecidesTheYawAndADecoyUnderTheSameDirtIsRejected) {
  const CameraModel camera = CameraModel::paper_default();
  const HelipadGeometry g;
  render::Rasterizer raster(camera);
  Detector det(DetectorParams{}, camera, MlpClassifier::load(MlpClassifier::default_path()));
  Detector det_before(without_dirt_verification(), camera, MlpClassifier::load(MlpClassifier::default_path()));
  const render::DeckScene pad = dirt_scene(g, true), decoy = dirt_scene(g, false);
  cv::Mat img;
  int found = 0, found_before = 0, decoys = 0, n = 0;
  constexpr double kDeg = std::numbers::pi / 180.0;
  for (const double dist : {3.5, 5.0}) {
    for (int k = 0; k < 4; ++k) {
      const Pose T = render::look_at_pad(dist * g.size_m, (10.0 + 8.0 * k) * kDeg, 0.7 * k + 0.3, 1.1 * k);
      raster.render(T, pad, img);
      ++n;
      const Detection d = det.detect(img);
      // The yaw: the H's outer corners where the truth puts them (modulo 180 degrees).
      if (d.detected) {
        const auto deck = g.h_corners_D();
        double e0 = 0, e1 = 0;
        for (int c : HelipadGeometry::kHOuterCornerIndices) {
          Vec2 truth, est, est_turned;
          ASSERT_TRUE(camera.project(T * deck[static_cast<std::size_t>(c)], truth));
          ASSERT_TRUE(camera.project(d.T_C_D * deck[static_cast<std::size_t>(c)], est));
          ASSERT_TRUE(camera.project(rotated_180_about_deck_z(d.T_C_D) * deck[static_cast<std::size_t>(c)], est_turned));
          e0 = std::max(e0, (est - truth).norm());
          e1 = std::max(e1, (est_turned - truth).norm());
        }
        EXPECT_LT(std::min(e0, e1), 2.0) << "view " << n;
        found += std::min(e0, e1) < 2.0;
      }
      found_before += det_before.detect(img).detected;
      raster.render(T, decoy, img);
      decoys += det.detect(img).detected;
    }
  }
  EXPECT_GE(found, 6) << "of " << n;
  EXPECT_EQ(found_before, 0);  // the scene is the case the sparse evidence is for
  EXPECT_EQ(decoys, 0);
}

// vcont: the wrong pose of robust_eval --seed 3 --cases occlusion_25 (frame 5, also on main
// aa55460): the paper's path, 12 H corners at 0.78 px RMS, but an occluder along the square's sides
// pulls the tilt (corners 13 px off a 177 px square); its fit's chi2/dof is 6.6 (and its square
// edge bias 2.1 px: the lead's gate, off here, refuses it as well).
TEST(PartialPose, TheChi2LimitRejectsTheWrongPoseOfAnOccluderAlongTheSquaresSides) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  Rng rng(3, 106);  // robust_eval's stream of the occlusion case, seed 3
  render::FrameSpec spec;
  constexpr double kDeg = std::numbers::pi / 180.0;
  for (int n = 0; n <= 5; ++n) {
    spec = render::FrameSpec{};
    spec.T_C_D = render::look_at_pad(rng.uniform(3.0, 8.0) * spec.geometry.size_m, rng.uniform(0, 45) * kDeg,
                                     rng.uniform(0, 2 * std::numbers::pi), rng.uniform(0, 2 * std::numbers::pi));
    spec.seed = rng.next_u64();
  }
  spec.effects.occlusion_fraction = 0.25;
  cv::Mat img;
  const auto r = renderer.render(spec, img);
  DetectorParams no_limit;
  no_limit.verify_max_chi2_per_dof = 0.0;
  no_limit.max_square_edge_bias_px = 1e9;  // the lead's square-bias gate refuses this pose too (main ea71230)
  no_limit.verify_ring_shape = false;  // vcont: the ring's shape check refuses it too
  const Detection loose = Detector(no_limit, camera, MlpClassifier::load(MlpClassifier::default_path())).detect(img);
  ASSERT_TRUE(loose.detected);  // the case: a wrong pose without the limit
  EXPECT_GT(corner_error_px(loose, r.truth), 0.05 * side_px(r.truth));
  EXPECT_GT(loose.pose_chi2_per_dof, 5.0);
  const Detection d = Detector(DetectorParams{}, camera, MlpClassifier::load(MlpClassifier::default_path())).detect(img);
  EXPECT_TRUE(!d.detected || corner_error_px(d, r.truth) <= 0.05 * side_px(r.truth));
}

TEST(PartialPose, BadPartialPoseParametersAreInputErrors) {
  DetectorParams p;
  p.partial_min_h_lines = 1;
  EXPECT_THROW(p.check(), InputError);
  p = DetectorParams{};
  p.partial_edge_offset_frac = 0.0;
  EXPECT_THROW(p.check(), InputError);
  p = DetectorParams{};
  p.partial_edge_min_fraction = std::nan("");
  EXPECT_THROW(p.check(), InputError);
  p = DetectorParams{};  // vcont
  p.partial_dirty_edge_scatter_frac = 1.5;
  EXPECT_THROW(p.check(), InputError);
  p = DetectorParams{};
  p.verify_max_chi2_per_dof = -1.0;
  EXPECT_THROW(p.check(), InputError);
  p = DetectorParams{};
  p.sparse_h_min_support = 2;
  EXPECT_THROW(p.check(), InputError);
  p = DetectorParams{};
  p.sparse_pairs_min_support = 49;
  EXPECT_THROW(p.check(), InputError);
  p = DetectorParams{};
  p.sparse_max_contradictions = -1;
  EXPECT_THROW(p.check(), InputError);
  p = DetectorParams{};
  p.verify_ring_max_ellipticity = 0.0;
  EXPECT_THROW(p.check(), InputError);
  p = DetectorParams{};
  p.verify_ring_shape_min_probes = 40;
  EXPECT_THROW(p.check(), InputError);
  p = DetectorParams{};
  p.verify_ring_ellipticity_sigmas = std::nan("");
  EXPECT_THROW(p.check(), InputError);
  p = DetectorParams{};
  p.verify_notch_min_lines = 7;
  EXPECT_THROW(p.check(), InputError);
  p.verify_notch_min_lines = -1;
  EXPECT_THROW(p.check(), InputError);
  p = DetectorParams{};
  p.verify_notch_paint_grey_frac = 0.7;  // not below verify_notch_paint_white_frac
  EXPECT_THROW(p.check(), InputError);
  p = DetectorParams{};
  p.verify_notch_paint_min_points = 0;
  EXPECT_THROW(p.check(), InputError);
  p = DetectorParams{};
  p.verify_notch_paint_step_frac = std::nan("");
  EXPECT_THROW(p.check(), InputError);
  p = DetectorParams{};  // the occluder-border rule
  p.partial_border_min_pairs_ok = 9;
  EXPECT_THROW(p.check(), InputError);
  p = DetectorParams{};
  p.partial_border_min_over = 6;  // more than partial_border_places
  EXPECT_THROW(p.check(), InputError);
  p = DetectorParams{};
  p.partial_border_offset_px = std::nan("");
  EXPECT_THROW(p.check(), InputError);
}

// vcont: the ring's shape against the pose (robust.cpp ring_shape_ok). robust_eval's negative 2785
// at seed 3 with the first decoy under dirt (--negative-effect contamination): a thin-stroked H
// (0.44 x 0.26, stroke 0.04 of the square) in a round ring, not under the dirt, 52 px of square,
// found on the paper's path with 12 corners at a corner RMS of 0.793 px (limit 0.8), 12 lines 1
// off, mark dilation -0.23 px (anisotropy 0.35 px): the tilt that fits its H makes the pose's
// ring an ellipse. Measured ellipticity 0.0190 +- 0.0004 on 32 probes; the check refuses it, and
// without the check it is detected (so the frame is the one meant).
TEST(RingShape, TheOddHDecoyOfRobustEvalsSeed3NegativesUnderDirtIsRefusedByItsRingsShape) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  // With the square's share of the marks' anisotropy (square_edge_bias_anisotropic, lead; on only
  // in printed_dark.yaml) this decoy is refused before the ring's shape is checked; the check is
  // tested here with the scalar bias it was made against (the default), and the share's refusal
  // without the check asserted at the end.
  DetectorParams scalar;
  scalar.square_edge_bias_anisotropic = false;
  DetectorParams no_check = scalar;
  no_check.verify_ring_shape = false;
  Detector det(scalar, camera, MlpClassifier::load(MlpClassifier::default_path()));
  Detector det_no_check(no_check, camera, MlpClassifier::load(MlpClassifier::default_path()));
  const render::FrameSpec spec = testing::robust_eval_negative(3, 2785, testing::NegativeEffect::kContamination);
  cv::Mat img;
  const auto r = renderer.render(spec, img);
  ASSERT_EQ(r.decoys.size(), 3u);
  EXPECT_EQ(r.decoys[1], "odd_h");
  const Detection without = det_no_check.detect(img);
  EXPECT_TRUE(without.detected);
  EXPECT_FALSE(det.detect(img).detected);
  DetectorParams share_no_check;
  share_no_check.verify_ring_shape = false;
  share_no_check.square_edge_bias_anisotropic = true;
  const Detection d_share = Detector(share_no_check, camera, MlpClassifier::load(MlpClassifier::default_path())).detect(img);
  EXPECT_FALSE(d_share.detected);  // its corners fit badly (the pose level)
  EXPECT_NE(std::string(d_share.reason).find("fits the corners badly"), std::string::npos) << d_share.reason;
  // The same frame through the check with the limit out of reach: its figures.
  DetectorParams loose = scalar;
  loose.verify_ring_max_ellipticity = 1.0;
  Detector det_loose(loose, camera, MlpClassifier::load(MlpClassifier::default_path()));
  const Detection d = det_loose.detect(img);
  ASSERT_TRUE(d.detected);
  EXPECT_GE(d.ring_shape_probes, 24);
  EXPECT_GT(d.ring_ellipticity - loose.verify_ring_ellipticity_sigmas * d.ring_ellipticity_sigma,
            DetectorParams{}.verify_ring_max_ellipticity);
}

// vcont: on true helipads the ring lies where the pose puts it: clean views at 2-10 sizes and
// under motion blur (its anisotropic dilation moves both edges, not the ring's centre line) give
// an ellipticity far below the limit (measured <= 0.0009 in robust_eval's clean, 0.3x, 2x, noise
// and blur cases at seeds 3, 7, 11, 200 frames each).
TEST(RingShape, TrueHelipadsRingsLieWhereTheirPosesPutThem) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  Detector det(DetectorParams{}, camera, MlpClassifier::load(MlpClassifier::default_path()));
  Rng rng(17, 5);
  cv::Mat img;
  int found = 0, measured = 0;
  double max_ell = 0;
  for (int n = 0; n < 16; ++n) {
    render::FrameSpec spec = random_view_in(rng, 2.0, 10.0);
    if (n % 2 == 1) spec.effects.motion_blur_px = 3.0;
    renderer.render(spec, img);
    const Detection d = det.detect(img);
    if (!d.detected) continue;
    ++found;
    if (d.ring_shape_probes < 24) continue;
    ++measured;
    max_ell = std::max(max_ell, d.ring_ellipticity);
  }
  EXPECT_GE(found, 15);
  EXPECT_GE(measured, 14);
  EXPECT_LT(max_ell, 0.2 * DetectorParams{}.verify_ring_max_ellipticity);
}

// vcont: the partial pose takes reconstruct's plausibility gates (detector_pose.cpp): the square's
// edge bias where its sides are in the fit, the marks' dilation anisotropy. On a contaminated
// stream (most of its finds partial poses from the square's outline) the gates at 1e9 px let its
// poses through; the anisotropy gate at 1e-6 px refuses every one, the bias gate at 1e-6 px those
// with the square's sides in the fit.
TEST(PartialPose, ItsPosesTakeTheSquareBiasAndAnisotropyGatesOfReconstruct) {
  const auto dirt = [](render::FrameSpec& s) { s.scene.dirt_blobs = 6; };
  DetectorParams open;
  open.max_square_edge_bias_px = 1e9;
  open.max_mark_dilation_anisotropy_px = 1e9;
  DetectorParams tight_aniso = open, tight_bias = open;
  tight_aniso.max_mark_dilation_anisotropy_px = 1e-6;
  tight_bias.max_square_edge_bias_px = 1e-6;
  const Counts o = testing::count_scenes(open, 43, 40, dirt);
  const Counts a = testing::count_scenes(tight_aniso, 43, 40, dirt);
  const Counts b = testing::count_scenes(tight_bias, 43, 40, dirt);
  EXPECT_GE(o.partial, 4) << "of " << o.frames;
  EXPECT_EQ(a.partial, 0);
  EXPECT_LT(b.partial, o.partial);
  EXPECT_EQ(o.wrong, 0);
}

// vcont: the notch rule (verify_notch_min_lines). robust_eval --per-case 0 --negatives 5000
// --seed 5 --negative-effect contamination, negative 3136: an odd-H decoy (a fat-stroked H, whose
// outline is the canonical H's) mostly under dirt, found by a square-outline partial pose from 1
// refined corner and 3 H lines, none of them a notch edge. Refused by the rule; with it off, taken
// for the helipad.
TEST(NotchRule, TheFatStrokedDecoyUnderDirtOfRobustEvalsSeed5IsRefusedForWantOfANotchEdge) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  DetectorParams off;
  off.verify_notch_min_lines = 0;
  const auto mlp = MlpClassifier::load(MlpClassifier::default_path());
  Detector det(DetectorParams{}, camera, mlp), det_off(off, camera, mlp);
  const render::FrameSpec spec = testing::robust_eval_negative(5, 3136, testing::NegativeEffect::kContamination);
  cv::Mat img;
  const auto r = renderer.render(spec, img);
  ASSERT_EQ(r.decoys.size(), 1u);
  EXPECT_EQ(r.decoys[0], "odd_h");
  const Detection without = det_off.detect(img);
  ASSERT_TRUE(without.detected);
  EXPECT_TRUE(without.square_outline);
  EXPECT_TRUE(without.partial_pose);
  EXPECT_EQ(without.h_notch_lines, 0);
  EXPECT_FALSE(det.detect(img).detected);
}

// lead: the notch rule holds for every partial pose, not only square-outline ones. robust_eval
// --per-case 0 --negatives 5000 --seed 23 --negative-effect contamination, negative 3615: a
// fat-stroked odd-H decoy under dirt found by a partial pose from the H's corners and the ring (not
// the square's outline), with no notch edge of the H measured. Refused by the rule; with it off,
// taken for the helipad (the notch's paint check, which now also sees it, off in both).
TEST(NotchRule, ADecoyUnderDirtFoundWithoutTheSquaresOutlineIsRefusedForWantOfANotchEdge) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  DetectorParams lines_only;
  lines_only.verify_notch_paint = false;
  DetectorParams off = lines_only;
  off.verify_notch_min_lines = 0;
  const auto mlp = MlpClassifier::load(MlpClassifier::default_path());
  Detector det(DetectorParams{}, camera, mlp), det_lines(lines_only, camera, mlp), det_off(off, camera, mlp);
  const render::FrameSpec spec = testing::robust_eval_negative(23, 3615, testing::NegativeEffect::kContamination);
  cv::Mat img;
  const auto r = renderer.render(spec, img);
  ASSERT_EQ(r.decoys.size(), 1u);
  EXPECT_EQ(r.decoys[0], "odd_h");
  const Detection without = det_off.detect(img);
  ASSERT_TRUE(without.detected);
  EXPECT_TRUE(without.partial_pose);
  EXPECT_FALSE(without.square_outline);
  EXPECT_EQ(without.h_notch_lines, 0);
  EXPECT_FALSE(det_lines.detect(img).detected);
  EXPECT_FALSE(det.detect(img).detected);
}

// vcont: a true helipad under dirt that the rule keeps: robust_eval --seed 7 contamination (case
// 7) frame 20, a square-outline partial pose from 1 refined corner whose one measured notch edge
// passes it; asking for 2 refuses it (the rule is what decides this frame).
TEST(NotchRule, AContaminatedHelipadWithOneNotchEdgeSeenIsStillFound) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  DetectorParams two;
  two.verify_notch_min_lines = 2;
  const auto mlp = MlpClassifier::load(MlpClassifier::default_path());
  Detector det(DetectorParams{}, camera, mlp), det_two(two, camera, mlp);
  Rng rng(7, 100 + 7);  // robust_eval's contamination case: 3-8 sizes
  render::FrameSpec spec;
  for (int n = 0; n <= 20; ++n) spec = random_view_in(rng, 3.0, 8.0);
  spec.scene.dirt_blobs = 6;
  cv::Mat img;
  const auto truth = renderer.render(spec, img).truth;
  const Detection d = det.detect(img);
  ASSERT_TRUE(d.detected);
  EXPECT_TRUE(d.square_outline);
  EXPECT_TRUE(d.partial_pose);
  EXPECT_LE(d.h_corners_refined, 3);
  EXPECT_EQ(d.h_notch_lines, 1);
  EXPECT_EQ(d.h_notch_paint, 0);
  EXPECT_GE(d.h_notch_points, 10);
  EXPECT_LE(corner_error_px(d, truth), 0.05 * side_px(truth));
  EXPECT_FALSE(det_two.detect(img).detected);
}

// vcont: paint in the notch (verify_notch_paint). robust_eval --per-case 0 --negatives 5000 --seed
// 17 --negative-effect contamination, negative 1030: an odd-H decoy of fat strokes under dirt whose
// square-outline partial pose has one notch edge measured (the notch rule passes it) but the
// ring's paint, in the ring's colour, where the canonical notch is bare pad. Refused by the check;
// with it off, taken for the helipad.
TEST(NotchRule, AFatStrokedDecoyWithANotchEdgeIsRefusedForThePaintInItsNotch) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  DetectorParams off;
  off.verify_notch_paint = false;
  DetectorParams measured;  // the check's counts, never refusing
  measured.verify_notch_paint_min_points = 1000000;
  const auto mlp = MlpClassifier::load(MlpClassifier::default_path());
  Detector det(DetectorParams{}, camera, mlp), det_off(off, camera, mlp), det_measured(measured, camera, mlp);
  const render::FrameSpec spec = testing::robust_eval_negative(17, 1030, testing::NegativeEffect::kContamination);
  cv::Mat img;
  const auto r = renderer.render(spec, img);
  ASSERT_EQ(r.decoys.size(), 1u);
  EXPECT_EQ(r.decoys[0], "odd_h");
  EXPECT_TRUE(det_off.detect(img).detected);
  const Detection d = det_measured.detect(img);
  ASSERT_TRUE(d.detected);
  EXPECT_TRUE(d.square_outline);
  EXPECT_GE(d.h_notch_lines, 1);
  EXPECT_GE(d.h_notch_paint, 4 * DetectorParams{}.verify_notch_paint_min_points);
  EXPECT_FALSE(det.detect(img).detected);
}

// vcont: the off H edges measured again (verify_remeasure_off_edges). robust_eval --seed 7
// contamination (case 7) frame 168: a square-outline pose with its 4 sides measured, 0.002 deg
// off, whose H edges 7 and 9 were fitted partly along a dirt blob's border (1.39 and 1.58 px RMS
// off the pose, their pairs all supporting it): refused by the H-edge test before; measured again
// on the pose's edge they lie on it (0.24 and 0.83 px) and the frame is found. (Since the
// occluder-border rule it is found without the re-measure too, with fewer H lines: see below.)
TEST(Remeasure, AContaminatedHelipadWhoseHEdgesFollowADirtBorderIsFound) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  DetectorParams off;
  off.verify_remeasure_off_edges = false;
  const auto mlp = MlpClassifier::load(MlpClassifier::default_path());
  Detector det(DetectorParams{}, camera, mlp), det_off(off, camera, mlp);
  Rng rng(7, 100 + 7);  // robust_eval's contamination case: 3-8 sizes
  render::FrameSpec spec;
  for (int n = 0; n <= 168; ++n) spec = random_view_in(rng, 3.0, 8.0);
  spec.scene.dirt_blobs = 6;
  cv::Mat img;
  const auto truth = renderer.render(spec, img).truth;
  const Detection d_off = det_off.detect(img);
  const Detection d = det.detect(img);
  ASSERT_TRUE(d.detected);
  // Without the re-measure the occluder-border rule sets one of the two edges aside (the dirt is
  // darker than the pad) and the pose passes with 6 H lines, 1 off (measured); with it both edges
  // are measured on the pose: 7 lines, none off.
  EXPECT_TRUE(!d_off.detected || d_off.h_lines_measured < d.h_lines_measured);
  EXPECT_EQ(d.h_lines_inconsistent, 0);
  EXPECT_TRUE(d.partial_pose);
  EXPECT_EQ(d.square_edges_used, 4);
  EXPECT_LE(corner_error_px(d, truth), 0.01 * side_px(truth));
  EXPECT_LT(angle_error_deg(d, truth), 0.05);
}

// vcont: a decoy whose off H edge is measured again stays refused. robust_eval --per-case 0
// --negatives 5000 --seed 5 --negative-effect contamination, negative 1548 (an odd H and a letter
// in a ring, under dirt): a square-outline pose with its 4 sides whose H edge lies 1.41 px (RMS)
// off it with no pair against; measured again narrowly on the pose's edge it is still 1.36 px off
// (the odd H's edge is elsewhere), so the H-edge test refuses the pose as before.
TEST(Remeasure, AnOddHDecoyUnderDirtWhoseOffEdgeIsMeasuredAgainIsStillRefused) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  const auto mlp = MlpClassifier::load(MlpClassifier::default_path());
  Detector det(DetectorParams{}, camera, mlp);
  const render::FrameSpec spec = testing::robust_eval_negative(5, 1548, testing::NegativeEffect::kContamination);
  cv::Mat img;
  const auto r = renderer.render(spec, img);
  ASSERT_GE(r.decoys.size(), 1u);
  EXPECT_EQ(r.decoys[0], "odd_h");
  EXPECT_FALSE(det.detect(img).detected);
}

// Frame n of robust_eval --seed S's case k (its stream Rng(S, 100 + k): 3-8 sizes), with the case's
// effect set by `effect`, rendered into img.
template <class Effect>
render::GroundTruth robust_case_frame(render::FrameRenderer& renderer, std::uint64_t seed, int k, int n, Effect&& effect, cv::Mat& img) {
  Rng rng(seed, static_cast<std::uint64_t>(100 + k));
  render::FrameSpec spec;
  for (int i = 0; i <= n; ++i) spec = random_view_in(rng, 3.0, 8.0);
  effect(spec);
  return renderer.render(spec, img).truth;
}

// Frame n of robust_eval --seed S's occlusion_25 case (case 6), 25 % occluded.
render::GroundTruth occlusion_frame(render::FrameRenderer& renderer, std::uint64_t seed, int n, cv::Mat& img) {
  return robust_case_frame(renderer, seed, 6, n, [](render::FrameSpec& s) { s.effects.occlusion_fraction = 0.25; }, img);
}

// The same at seed 7 (robust_eval's default seed).
render::GroundTruth seed7_occlusion_frame(render::FrameRenderer& renderer, int n, cv::Mat& img) { return occlusion_frame(renderer, 7, n, img); }

// vcont: the occluder-border rule (partial_pose.cpp, set_aside_border_edges). robust_eval --seed 7
// occlusion_25 frames 47 (a pale green bar along the H's bars) and 57 (a dark disc against the
// H): partial poses 0.02 and 0.07 deg from the truth whose H edges all agree with them but one,
// fitted along the occluder's border 2.85 and 2.30 px off (its 8 pairs at the pose all show the H's
// step); refused by the H-edge test before (main 19486fc), found with that edge set aside.
TEST(OccluderBorder, OccludedHelipadsWithAnHEdgeFittedAlongTheOccludersBorderAreFound) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  const auto mlp = MlpClassifier::load(MlpClassifier::default_path());
  DetectorParams off;
  off.partial_border_edges = false;
  Detector det(DetectorParams{}, camera, mlp), det_off(off, camera, mlp);
  cv::Mat img;
  int found = 0;
  for (const int n : {47, 57}) {
    const auto truth = seed7_occlusion_frame(renderer, n, img);
    EXPECT_FALSE(det_off.detect(img).detected) << "frame " << n << ", partial_border_edges off";
    const Detection d = det.detect(img);
    EXPECT_TRUE(d.detected) << "frame " << n << ": " << d.reason;
    if (!d.detected) continue;
    ++found;
    EXPECT_TRUE(d.partial_pose) << n;
    EXPECT_LE(corner_error_px(d, truth), 0.01 * side_px(truth)) << n;
    EXPECT_LT(angle_error_deg(d, truth), 0.1) << n;
  }
  EXPECT_EQ(found, 2);
}

// vcont: the rule's first condition (the pose's own edge shows the H's step at >= 6 of its 8
// pairs). robust_eval --seed 7 occlusion_25 frame 93: a partial pose 3.5 deg from the truth (2.3 px
// at the square's corners) whose off H edge has a dark disc on one side of its measured line but
// only 4 pairs supporting the pose (4 covered); with the condition at 4 pairs that edge was set
// aside and the pose accepted (measured), with it at 6 the frame gives no pose this far off.
TEST(OccluderBorder, APose3DegreesOffWhoseOffEdgeLiesBesideAnOccluderIsNotAccepted) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  Detector det(DetectorParams{}, camera, MlpClassifier::load(MlpClassifier::default_path()));
  cv::Mat img;
  const auto truth = seed7_occlusion_frame(renderer, 93, img);
  const Detection d = det.detect(img);
  if (d.detected) {
    EXPECT_LT(angle_error_deg(d, truth), 0.5);
  }
}


// vocc9: the occluder-border rule's condition (2) by the line's angle (partial_border_tilt_deg).
// robust_eval --cases occlusion_25 at seed 11 frames 46 and 67, seed 3 frame 139, seed 7 frame 77:
// light occluders (pale discs and bars, as bright as the paint, their colour too near it for (2)'s
// places) whose straight border crosses an H edge; that edge's line is measured along the border,
// 10.2-27 deg off the pose's edge, 1.1-3.1 px off it, with 6-8 of its 8 pairs supporting the pose
// (the light occluder reads as paint). Partial poses 0.03-0.40 deg from the truth (measured),
// refused by the H-edge test with the rule at 0; found with it (frame 46 also with a corner at the
// occluder left out, vcont3).
TEST(OccluderBorder, AnHLineAtAClearAngleToItsEdgeIsSetAsideAsAnOccludersBorder) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  const auto mlp = MlpClassifier::load(MlpClassifier::default_path());
  DetectorParams off;
  off.partial_border_tilt_deg = 0.0;
  Detector det(DetectorParams{}, camera, mlp), det_off(off, camera, mlp);
  cv::Mat img;
  int found = 0;
  const std::array<std::pair<std::uint64_t, int>, 4> frames{{{11, 46}, {11, 67}, {3, 139}, {7, 77}}};
  for (const auto& [seed, n] : frames) {
    const auto truth = occlusion_frame(renderer, seed, n, img);
    EXPECT_FALSE(det_off.detect(img).detected) << "seed " << seed << " frame " << n << ", partial_border_tilt_deg 0";
    const Detection d = det.detect(img);
    EXPECT_TRUE(d.detected) << "seed " << seed << " frame " << n << ": " << d.reason;
    if (!d.detected) continue;
    ++found;
    EXPECT_TRUE(d.partial_pose) << n;
    EXPECT_LE(corner_error_px(d, truth), 0.05 * side_px(truth)) << n;
    EXPECT_LT(angle_error_deg(d, truth), 0.5) << n;
  }
  EXPECT_EQ(found, 4);
  DetectorParams bad;
  bad.partial_border_tilt_deg = 1.0;  // below 2 deg: within a pose's own error
  EXPECT_THROW(bad.check(), InputError);
  bad.partial_border_tilt_deg = 60.0;
  EXPECT_THROW(bad.check(), InputError);
  bad.partial_border_tilt_deg = std::nan("");
  EXPECT_THROW(bad.check(), InputError);
  bad.partial_border_tilt_deg = -8.0;
  EXPECT_THROW(bad.check(), InputError);
}

// vcont: a decoy on which the occluder-border rule acts stays refused, by the local 5d. robust_eval
// --per-case 0 --negatives 5000 --seed 5 --negative-effect contamination, negative 1222: a lone H
// (no ring) under dirt whose partial pose has 8 H lines, one 1.45 px off along a dirt blob's border
// (7 of its 8 pairs support the pose); the rule sets that edge aside and the edge test passes
// (measured), and the local 5d refuses the pose: none of the ring's samples seen supports it. With
// the 5d's ring and covered fractions at 0 the decoy is accepted with the rule on (so the rule
// did act on it) and refused with the pair rules off (partial_dirty_edges_covered: the edge test).
TEST(OccluderBorder, ALoneHDecoyUnderDirtWhoseEdgeTheRuleSetsAsideIsRefusedByTheRingsEvidence) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  const auto mlp = MlpClassifier::load(MlpClassifier::default_path());
  DetectorParams no_ring_evidence;
  no_ring_evidence.verify_local_ring_fraction = 0;
  no_ring_evidence.verify_local_ring_fraction_h_only = 0;
  no_ring_evidence.verify_covered_min_fraction = 0;
  no_ring_evidence.square_covered_min_fraction = 0;
  DetectorParams no_ring_evidence_no_rule = no_ring_evidence;
  no_ring_evidence_no_rule.partial_dirty_edges_covered = false;
  Detector det(DetectorParams{}, camera, mlp), det_weak(no_ring_evidence, camera, mlp), det_weak_no_rule(no_ring_evidence_no_rule, camera, mlp);
  const render::FrameSpec spec = testing::robust_eval_negative(5, 1222, testing::NegativeEffect::kContamination);
  cv::Mat img;
  const auto r = renderer.render(spec, img);
  ASSERT_GE(r.decoys.size(), 1u);
  EXPECT_EQ(r.decoys[0], "lone_h");
  EXPECT_FALSE(det.detect(img).detected);
  EXPECT_TRUE(det_weak.detect(img).detected);
  EXPECT_FALSE(det_weak_no_rule.detect(img).detected);
}

// vcont3: the partial pose's corner limit without the corners at an occluder
// (occluder_corners_set_aside). robust_eval --seed 7 occlusion_25 frames 111 (a dark triangle over
// a corner of the H) and 156 (a pink bar across the H): one refined corner each lands on the
// occluder's corner (7.4 and 4.6 px off), and the corner RMS (1.57, 1.59 px) was above the 1.5 px
// limit, though the poses were 0.001 and 0.38 deg from the truth (measured). Without that corner
// the RMS is 0.41 and 0.73 px: found, and refused with the switch off.
TEST(OccluderCorners, PartialPosesWhoseCornerLandsOnAnOccludersCornerAreFound) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  const auto mlp = MlpClassifier::load(MlpClassifier::default_path());
  DetectorParams off;
  off.occluder_corners_set_aside = false;
  Detector det(DetectorParams{}, camera, mlp), det_off(off, camera, mlp);
  cv::Mat img;
  int found = 0;
  for (const int n : {111, 156}) {
    const auto truth = seed7_occlusion_frame(renderer, n, img);
    EXPECT_FALSE(det_off.detect(img).detected) << "frame " << n;
    const Detection d = det.detect(img);
    EXPECT_TRUE(d.detected) << "frame " << n << ": " << d.reason;
    if (!d.detected) continue;
    ++found;
    EXPECT_TRUE(d.partial_pose) << n;
    EXPECT_GT(d.reprojection_rms_px, DetectorParams{}.max_reprojection_rms_px) << n;  // the RMS of all corners is reported
    EXPECT_LE(corner_error_px(d, truth), 0.05 * side_px(truth)) << n;  // robust_eval's "correct"
    EXPECT_LT(angle_error_deg(d, truth), 0.5) << n;
  }
  EXPECT_EQ(found, 2);
}

// vcont3: the guard of the rule above. detect_eval --paper-frames 300 (seed 1) occlusion_25 frame
// 59: a dark disc over half the H; with the corners left held to the partial pose's 1.5 px a pose
// 4.9 deg off was accepted (1.40 px over 8 corners, one left out, and an H edge set aside by the
// occluder-border rule), and without that rule on such poses one 3.4 deg off (1.17 px); with
// verify_max_rms_px (0.8 px) no pose this far off is accepted (measured).
TEST(OccluderCorners, APoseDegreesOffBesideADiscIsNotAcceptedWithoutTheCornersAtTheDisc) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  Detector det(DetectorParams{}, camera, MlpClassifier::load(MlpClassifier::default_path()));
  Rng rng(1, 0);  // detect_eval's stream: 12 distances x 100 frames, then the effects, 100 each
  for (int n = 0; n < 12 * 100; ++n) testing::random_view(rng, 5.0);  // the distance only scales the view: the draws are the same
  render::FrameSpec spec;
  for (int n = 0; n < 6 * 100 + 60; ++n) {
    const double dist = rng.uniform(3.0, 8.0);
    spec = testing::random_view(rng, dist);
  }
  spec.effects.occlusion_fraction = 0.25;  // case 6 (occlusion_25), frame 59
  cv::Mat img;
  const auto truth = renderer.render(spec, img).truth;
  const Detection d = det.detect(img);
  if (d.detected) {
    EXPECT_LT(angle_error_deg(d, truth), 0.5);
  }
}

// vocc4: the dense H test confirms a square-outline partial pose (verify_dense_h). robust_eval
// --seed 7 occlusion_25 frames 90, 122 and 199: an occluder over most of the H; partial poses from
// 4-6 H lines, 2-3 square sides and the ring (0.005-0.036 deg from the truth) whose local 5d saw 7
// of its 21 H samples support them, 14 covered, none against (8 needed), refused before; the
// quarter test at the final pose reads 182-245 paint points inside the canonical H and none against
// it (measured). Found with the rule, refused with it off. Each frame with two paint discs added on
// the bare pad beside the H's bars (outside the canonical H at both quarters, away from the local
// samples' partners and the edge pairs; an H of other proportions shows paint there) is refused,
// and found when the quarter test tolerates contradictions (so the discs are refused by it alone).
TEST(DenseH, OccludedHelipadsWithFewHSamplesSeenAreConfirmedByTheQuarterTest) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  const auto mlp = MlpClassifier::load(MlpClassifier::default_path());
  DetectorParams off;
  off.verify_dense_h = false;
  DetectorParams tolerant;  // the control: the quarter test tolerates the discs' paint outside the H
  tolerant.square_quarter.max_contradictions = 100000;
  Detector det(DetectorParams{}, camera, mlp), det_off(off, camera, mlp), det_tolerant(tolerant, camera, mlp);
  const HelipadGeometry g;
  const double S = g.size_m, st = g.h_stroke_frac * S;
  cv::Mat img;
  int found = 0;
  for (const int n : {90, 122, 199}) {
    const auto truth = seed7_occlusion_frame(renderer, n, img);
    EXPECT_FALSE(det_off.detect(img).detected) << "frame " << n << ", verify_dense_h off";
    const Detection d = det.detect(img);
    EXPECT_TRUE(d.detected) << "frame " << n << ": " << d.reason;
    if (!d.detected) continue;
    ++found;
    EXPECT_TRUE(d.partial_pose && d.square_outline) << n;
    EXPECT_LE(corner_error_px(d, truth), 0.05 * side_px(truth)) << n;
    EXPECT_LT(angle_error_deg(d, truth), 0.5) << n;
    // The deck point under a pixel (the ray's intersection with the deck plane).
    const auto deck_of = [&](int x, int y, Vec2& P) {
      const Vec3 ray = camera.ray_from_pixel(Vec2(x, y));
      const Vec3 ray_D = truth.T_C_D.R.transpose() * ray, o_D = -(truth.T_C_D.R.transpose() * truth.T_C_D.t);
      if (std::abs(ray_D.z()) < 1e-12) return false;
      const double s = -o_D.z() / ray_D.z();
      P = (o_D + s * ray_D).head<2>();
      return s > 0;
    };
    // The ring's paint colour: the median (by sum) of its unoccluded pixels at mid radius.
    const cv::Mat& hidden = renderer.occluder_mask();
    std::vector<cv::Vec3b> ring;
    const double r_mid = 0.5 * (g.ring_inner_frac + g.ring_outer_frac) * S;
    for (int j = 0; j < 128; ++j) {
      const double phi = 2.0 * std::numbers::pi * j / 128;
      Vec2 uv;
      if (!camera.project(truth.T_C_D * Vec3(r_mid * std::cos(phi), r_mid * std::sin(phi), 0), uv)) continue;
      const cv::Point p(static_cast<int>(std::lround(uv.x())), static_cast<int>(std::lround(uv.y())));
      if (p.x >= 0 && p.y >= 0 && p.x < img.cols && p.y < img.rows && !hidden.at<uchar>(p)) ring.push_back(img.at<cv::Vec3b>(p));
    }
    ASSERT_GE(ring.size(), 32u) << n;
    std::nth_element(ring.begin(), ring.begin() + static_cast<std::ptrdiff_t>(ring.size() / 2), ring.end(),
                     [](const cv::Vec3b& a, const cv::Vec3b& b) { return a[0] + a[1] + a[2] < b[0] + b[1] + b[2]; });
    const cv::Vec3b paint = ring[ring.size() / 2];
    // Discs of radius 0.6 stroke centred 1.5 strokes beyond a bar's outer side (|y| = 0.2625 S), at
    // x = -0.12, 0, 0.12 S, painted where the occluder does not hide them; the two with the most
    // pixels seen are kept.
    std::array<std::pair<int, int>, 6> seen{};
    const std::array<Vec2, 6> centres = {Vec2(-0.12 * S, 0.2625 * S), Vec2(0, 0.2625 * S), Vec2(0.12 * S, 0.2625 * S),
                                         Vec2(-0.12 * S, -0.2625 * S), Vec2(0, -0.2625 * S), Vec2(0.12 * S, -0.2625 * S)};
    for (int y = 0; y < img.rows; ++y)
      for (int x = 0; x < img.cols; ++x) {
        Vec2 P;
        if (hidden.at<uchar>(y, x) || !deck_of(x, y, P)) continue;
        for (std::size_t k = 0; k < centres.size(); ++k)
          if ((P - centres[k]).norm() < 0.6 * st) ++seen[k].first;
      }
    for (std::size_t k = 0; k < seen.size(); ++k) seen[k].second = static_cast<int>(k);
    std::sort(seen.begin(), seen.end(), std::greater<>());
    ASSERT_GT(seen[1].first, 20) << "frame " << n << ": two discs mostly seen";
    cv::Mat odd = img.clone();
    for (int y = 0; y < img.rows; ++y)
      for (int x = 0; x < img.cols; ++x) {
        Vec2 P;
        if (hidden.at<uchar>(y, x) || !deck_of(x, y, P)) continue;
        for (int k = 0; k < 2; ++k)
          if ((P - centres[static_cast<std::size_t>(seen[static_cast<std::size_t>(k)].second)]).norm() < 0.6 * st) odd.at<cv::Vec3b>(y, x) = paint;
      }
    EXPECT_FALSE(det.detect(odd).detected) << "frame " << n << " with paint beside the H";
    EXPECT_TRUE(det_tolerant.detect(odd).detected) << "frame " << n << " with paint beside the H, its contradictions tolerated";
  }
  EXPECT_EQ(found, 3);
}

// vocc4: the occluded edge rule's corner limit (occluded_max_corner_rms_px) judged without the
// corners at an occluder too (occluder_corners_set_aside). robust_eval --seed 7 occlusion_25 frame
// 194: an H edge set aside as occluded, the corner RMS 1.23 px over all corners (0.8 allowed), the
// pose 0.075 deg from the truth (measured). Found, and refused with the switch off.
TEST(OccluderCorners, TheOccludedEdgesCornerLimitLeavesOutTheCornersAtTheOccluder) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  const auto mlp = MlpClassifier::load(MlpClassifier::default_path());
  DetectorParams off;
  off.occluder_corners_set_aside = false;
  Detector det(DetectorParams{}, camera, mlp), det_off(off, camera, mlp);
  cv::Mat img;
  const auto truth = seed7_occlusion_frame(renderer, 194, img);
  EXPECT_FALSE(det_off.detect(img).detected) << "occluder_corners_set_aside off";
  const Detection d = det.detect(img);
  ASSERT_TRUE(d.detected) << d.reason;
  EXPECT_TRUE(d.partial_pose && d.square_outline);
  EXPECT_GT(d.reprojection_rms_px, DetectorParams{}.occluded_max_corner_rms_px);  // the RMS of all corners is reported
  EXPECT_LE(corner_error_px(d, truth), 0.05 * side_px(truth));
  EXPECT_LT(angle_error_deg(d, truth), 0.5);
}

// vpair1: dirt where the H should be is not bare pad (pair_dirt_covered). robust_eval --seed 3
// --cases contamination frame 135 (stream Rng(3, 100 + 7)): a quarter-mode partial pose refused by
// its H-edge pairs for 3 pairs whose insides read 110 DN, colour 10.7 DN, on the grey pad (128 DN,
// colour 0): dirt within the level tolerance (19.2 DN) and under the colour limit (12 DN), read as
// bare pad. robust_eval --seed 11 --cases contamination frame 146 likewise. Both found with the
// rule (measured 0.003 and 0.016 deg from the truth), refused without it.
TEST(PairDirt, DirtDarkerThanThePadAndOffItsColourIsCoveredNotBarePad) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  const auto mlp = MlpClassifier::load(MlpClassifier::default_path());
  DetectorParams off;
  off.pair_dirt_covered = false;
  Detector det(DetectorParams{}, camera, mlp), det_off(off, camera, mlp);
  cv::Mat img;
  for (const auto& [seed, n] : std::array<std::pair<std::uint64_t, int>, 2>{{{3, 135}, {11, 146}}}) {
    // robust_eval's contamination case (case 7).
    const auto truth = robust_case_frame(renderer, seed, 7, n, [](render::FrameSpec& s) { s.scene.dirt_blobs = 6; }, img);
    EXPECT_FALSE(det_off.detect(img).detected) << "seed " << seed << " frame " << n << ", pair_dirt_covered off";
    const Detection d = det.detect(img);
    EXPECT_TRUE(d.detected) << "seed " << seed << " frame " << n << ": " << d.reason;
    if (!d.detected) continue;
    EXPECT_TRUE(d.partial_pose) << n;
    EXPECT_LE(corner_error_px(d, truth), 0.05 * side_px(truth)) << n;
    EXPECT_LT(angle_error_deg(d, truth), 0.5) << n;
  }
  DetectorParams bad;
  bad.pair_dirt_min_dark_dn = 0.0;
  EXPECT_THROW(bad.check(), InputError);
  bad = DetectorParams{};
  bad.pair_dirt_min_dark_dn = std::nan("");
  EXPECT_THROW(bad.check(), InputError);
  bad = DetectorParams{};
  bad.pair_dirt_min_chroma_dn = bad.foreign_chroma_margin_dn + 1.0;  // above the margin: pad_colour's test
  EXPECT_THROW(bad.check(), InputError);
  bad = DetectorParams{};
  bad.pair_dirt_min_chroma_dn = -1.0;
  EXPECT_THROW(bad.check(), InputError);
}

}  // namespace
}  // namespace shipland::vision
