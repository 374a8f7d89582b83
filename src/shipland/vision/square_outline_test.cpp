// The square-outline hypothesis (square_outline.cpp, robust.cpp square_hypothesis): the quad of a
// traced outline with a corner cut off or a side broken, and render scenes with dirt or an
// occluder over the H found from the square's outline, against the renderer's ground truth; grey
// squares without an H refused.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "shipland/core/error.hpp"
#include "shipland/core/random.hpp"
#include "shipland/render/frame.hpp"
#include "shipland/render/helipad_renderer.hpp"
#include "shipland/render/scene_builder.hpp"
#include "shipland/core/pose.hpp"
#include "shipland/vision/detector.hpp"
#include "shipland/vision/reconstruction.hpp"
#include "shipland/vision/square_edges.hpp"
#include "shipland/vision/square_outline.hpp"
#include "shipland/vision/testing/campaign_stream.hpp"
#include "shipland/vision/testing/scene_counts.hpp"
#include "shipland/vision/testing/truth_check.hpp"

namespace shipland::vision {
namespace {

using shipland::vision::testing::angle_error_deg;
using shipland::vision::testing::corner_error_px;
using shipland::vision::testing::random_view_in;
using shipland::vision::testing::side_px;

// The outer border of the filled polygon (pixel centres), as the detector's tracer gives it.
std::vector<cv::Point> outline_of(const std::vector<cv::Point>& poly, cv::Size size) {
  cv::Mat m = cv::Mat::zeros(size, CV_8UC1);
  cv::fillPoly(m, std::vector<std::vector<cv::Point>>{poly}, cv::Scalar(255));
  std::vector<std::vector<cv::Point>> cs;
  cv::findContours(m, cs, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  EXPECT_EQ(cs.size(), 1u);
  return cs.empty() ? std::vector<cv::Point>{} : cs[0];
}

// The distance of each true corner to the nearest fitted corner, the largest.
double worst_corner_error(const std::array<Vec2, 4>& fitted, const std::vector<Vec2>& truth) {
  double worst = 0;
  for (const Vec2& t : truth) {
    double best = 1e300;
    for (const Vec2& f : fitted) best = std::min(best, (f - t).norm());
    worst = std::max(worst, best);
  }
  return worst;
}

// The quad among `quads[0, n)` nearest the truth: its index and its worst corner error.
std::pair<int, double> best_match(const std::array<detail::OutlineQuad, detail::kMaxOutlineQuads>& quads, int n, const std::vector<Vec2>& truth) {
  std::pair<int, double> best{-1, 1e300};
  for (int i = 0; i < n; ++i) {
    const double e = worst_corner_error(quads[static_cast<std::size_t>(i)].corners, truth);
    if (e < best.second) best = {i, e};
  }
  return best;
}

TEST(SquareOutline, AQuadWithACutCornerGivesTheMissingCornerFromItsTwoSides) {
  // A perspective-like quadrilateral; the corner at (230, 190) is cut off by a chord (an occluder's
  // straight edge) longer than the short part of one side it leaves.
  const std::vector<Vec2> truth = {{60, 50}, {250, 70}, {230, 190}, {40, 170}};
  const Vec2 cut_a = truth[1] + 0.35 * (truth[2] - truth[1]), cut_b = truth[2] + 0.3 * (truth[3] - truth[2]);
  const auto P = [](const Vec2& v) { return cv::Point(static_cast<int>(std::lround(v.x())), static_cast<int>(std::lround(v.y()))); };
  const std::vector<cv::Point> cut = {P(truth[0]), P(truth[1]), P(cut_a), P(cut_b), P(truth[3])};
  detail::OutlineScratch sc;
  detail::OutlineLimits lim;
  std::array<detail::OutlineQuad, detail::kMaxOutlineQuads> quads;
  // A pentagon has two readings here (the chord as a side, or the short run): both are returned,
  // and one of them has the missing corner where the two sides' lines meet. The traced border runs
  // on the pixel centres inside the region's edge: within ~1.5 px.
  const int n = detail::quads_from_outline(outline_of(cut, {320, 240}), {320, 240}, lim, sc, quads);
  ASSERT_GE(n, 2);
  const auto [i, err] = best_match(quads, n, truth);
  EXPECT_LT(err, 2.0);
  EXPECT_GT(quads[static_cast<std::size_t>(i)].support, 0.6);
  EXPECT_LT(quads[static_cast<std::size_t>(i)].support, 0.9);  // the cut's share of the perimeter is not on a side
  // The whole quad: one reading, the same corners, the whole perimeter supporting.
  const std::vector<cv::Point> whole = {P(truth[0]), P(truth[1]), P(truth[2]), P(truth[3])};
  const int n_whole = detail::quads_from_outline(outline_of(whole, {320, 240}), {320, 240}, lim, sc, quads);
  ASSERT_EQ(n_whole, 1);
  EXPECT_LT(worst_corner_error(quads[0].corners, truth), 2.0);
  EXPECT_GT(quads[0].support, 0.9);
}

TEST(SquareOutline, ASideBrokenByABrightBarAndNonQuadsAreHandled) {
  // The pad with a bright bar across it that reaches beyond the pad: the outline is a cross; the
  // best-supported quad's sides are the pad's sides, not the bar's edges.
  const std::vector<Vec2> truth = {{80, 60}, {240, 60}, {240, 200}, {80, 200}};
  cv::Mat m = cv::Mat::zeros(260, 320, CV_8UC1);
  cv::rectangle(m, cv::Point(80, 60), cv::Point(240, 200), cv::Scalar(255), cv::FILLED);
  cv::rectangle(m, cv::Point(0, 115), cv::Point(319, 140), cv::Scalar(255), cv::FILLED);  // to the image borders
  std::vector<std::vector<cv::Point>> cs;
  cv::findContours(m, cs, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  ASSERT_EQ(cs.size(), 1u);
  detail::OutlineScratch sc;
  detail::OutlineLimits lim;
  std::array<detail::OutlineQuad, detail::kMaxOutlineQuads> quads;
  const int n = detail::quads_from_outline(cs[0], m.size(), lim, sc, quads);
  ASSERT_GE(n, 1);
  EXPECT_LT(worst_corner_error(quads[0].corners, truth), 2.0);
  // A disc is no quad (its 4 best runs cover too little of any quad's perimeter).
  cv::Mat d = cv::Mat::zeros(240, 320, CV_8UC1);
  cv::circle(d, cv::Point(160, 120), 70, cv::Scalar(255), cv::FILLED);
  cv::findContours(d, cs, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  ASSERT_EQ(cs.size(), 1u);
  EXPECT_EQ(detail::quads_from_outline(cs[0], d.size(), lim, sc, quads), 0);
  // Too few points.
  EXPECT_EQ(detail::quads_from_outline({cv::Point(1, 1), cv::Point(5, 1), cv::Point(5, 5)}, d.size(), lim, sc, quads), 0);
}

using Counts = testing::SceneCounts;

DetectorParams without_square() {
  DetectorParams p;
  p.square_outline = false;
  return p;
}

TEST(SquareOutline, ContaminatedHelipadsAreFoundFromTheSquaresOutline) {
  const auto dirt = [](render::FrameSpec& s) { s.scene.dirt_blobs = 6; };
  const Counts before = testing::count_scenes(without_square(), 41, 40, dirt);
  const Counts after = testing::count_scenes(DetectorParams{}, 41, 40, dirt);
  EXPECT_GE(after.square, 10) << "of " << after.frames;
  EXPECT_GE(after.correct, before.correct + 10) << "before " << before.correct;
  EXPECT_EQ(after.wrong, 0);
  EXPECT_EQ(before.wrong, 0);
}

TEST(SquareOutline, OccludedHelipadsAreFoundFromTheSquaresOutline) {
  const auto occluder = [](render::FrameSpec& s) { s.effects.occlusion_fraction = 0.25; };
  const Counts before = testing::count_scenes(without_square(), 42, 40, occluder);
  const Counts after = testing::count_scenes(DetectorParams{}, 42, 40, occluder);
  EXPECT_GE(after.square, 2) << "of " << after.frames;
  EXPECT_GE(after.correct, before.correct + 2) << "before " << before.correct;
  EXPECT_EQ(after.wrong, 0);
}

// Grey squares with no H (bare, with a ring, with a letter in a ring) where the heliport would be,
// under dirt: the square's outline and the ring are there, the H is not.
TEST(SquareOutline, GreySquaresWithoutAnHAreRefused) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  Detector det(DetectorParams{}, camera, MlpClassifier::load(MlpClassifier::default_path()));
  Rng rng(43, 7);
  cv::Mat img;
  int found = 0;
  for (int n = 0; n < 60; ++n) {
    render::FrameSpec spec = random_view_in(rng, 2.0, 6.0);
    spec.scene.helipad = false;
    spec.scene.decoys = 1;
    spec.scene.decoy_kinds = {render::DecoyKind::kGreySquare, render::DecoyKind::kLoneRing, render::DecoyKind::kLetterInRing,
                              render::DecoyKind::kOddH};
    spec.scene.dirt_blobs = n % 2 == 0 ? 6 : 0;
    renderer.render(spec, img);
    found += det.detect(img).detected;
  }
  EXPECT_EQ(found, 0);
}

// vocc: the square completed from three of its sides: for views at 3-8 sizes, tilt 0-45 deg, any
// yaw, the projected square with one side pulled in along its neighbours (a strip hidden by an
// occluder) gives the true corners back from the other three sides and the camera matrix.
TEST(SquareOutline, ASquareIsCompletedFromThreeOfItsSides) {
  const CameraModel camera = CameraModel::paper_default();
  const Mat3 K = camera.K(), K_inv = K.inverse();
  const HelipadGeometry g;
  const auto sq = g.square_corners_D();
  Rng rng(45, 1);
  int checked = 0;
  for (int n = 0; n < 20; ++n) {
    const render::FrameSpec spec = random_view_in(rng, 3.0, 8.0);
    std::array<Vec2, 4> cr;
    for (std::size_t k = 0; k < 4; ++k) {
      const Vec3 q = K * (spec.T_C_D * sq[k]);
      cr[k] = q.head<2>() / q.z();
    }
    for (int j = 0; j < 4; ++j) {
      const auto J = [&](int k) { return static_cast<std::size_t>((j + k) % 4); };
      std::array<Vec2, 4> cut = cr;
      cut[J(0)] = cr[J(0)] + 0.35 * (cr[J(3)] - cr[J(0)]);
      cut[J(1)] = cr[J(1)] + 0.2 * (cr[J(2)] - cr[J(1)]);
      std::array<Vec2, 4> out;
      ASSERT_TRUE(detail::complete_square_from_three_sides(K, K_inv, g.size_m, cut, j, out)) << n << " " << j;
      for (std::size_t k = 0; k < 4; ++k) EXPECT_LT((out[k] - cr[k]).norm(), 1e-6) << n << " side " << j << " corner " << k;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 80);
  // Degenerate: the opposite side of zero length.
  std::array<Vec2, 4> bad = {Vec2(100, 100), Vec2(200, 100), Vec2(200, 200), Vec2(200, 200)};
  std::array<Vec2, 4> out;
  EXPECT_FALSE(detail::complete_square_from_three_sides(K, K_inv, g.size_m, bad, 0, out));
}

DetectorParams square_as_vsquare() {
  DetectorParams p;
  p.square_complete_sides = false;
  p.square_pad_band = false;
  p.square_merge_pieces = false;  // the hull of two pieces came later (and runs after these)
  p.square_edge_lines = false;    // vocc8: so did the edge lines
  return p;
}

// vocc: an occluded stream: the completed squares and the pad's band find more, none wrong
// (measured: 86 -> 91 of 120 when written; 98 -> 104 on 18 Dec, with the hull of two pieces,
// which came later, off in both).
TEST(SquareOutline, OccludedHelipadsAreFoundFromThreeSidesAndThePadsBand) {
  const auto occluder = [](render::FrameSpec& s) { s.effects.occlusion_fraction = 0.25; };
  DetectorParams no_hull;
  no_hull.square_merge_pieces = false;
  no_hull.square_edge_lines = false;  // vocc8: the edge lines came later (and run after these)
  const Counts before = testing::count_scenes(square_as_vsquare(), 44, 120, occluder);
  const Counts after = testing::count_scenes(no_hull, 44, 120, occluder);
  EXPECT_GE(after.correct, before.correct + 4) << "before " << before.correct;
  EXPECT_EQ(before.wrong, 0);
  EXPECT_EQ(after.wrong, 0);
}

// vocc: frame `index` of robust_eval's stream `seed` for case `case_index` (Rng(seed, 100 +
// case_index): 3-8 sizes, tilt 0-45 deg, any yaw), `effect` applied, rendered into img.
template <class Effect>
render::GroundTruth robust_eval_frame(render::FrameRenderer& renderer, std::uint64_t seed, int case_index, int index, Effect&& effect, cv::Mat& img) {
  Rng rng(seed, static_cast<std::uint64_t>(100 + case_index));
  render::FrameSpec spec;
  for (int n = 0; n <= index; ++n) spec = random_view_in(rng, 3.0, 8.0);
  effect(spec);
  return renderer.render(spec, img).truth;
}

// vocc: occluded frames of robust_eval --seed 7 (occlusion_25, case 6) that only the occluded-H
// rules find (occluded_edges_covered: an H edge under the occluder set aside, the pair test or
// the local 5d's H without contradictions), each to within 0.3 deg (vcont: frame 130 left out since
// the occluder-border rule, partial_pose.cpp: a ring-fallback partial pose finds it first, 0.023
// deg off as before, with its bar-bordered H edge set aside); and frame 93, whose square-outline pose with
// an edge set aside is 3.5 deg off (corner RMS 1.22 px): refused by occluded_max_corner_rms_px.
TEST(SquareOutline, OccludedHEdgesAreSetAsideWhereTheOccluderCoversThem) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  const auto occluder = [](render::FrameSpec& s) { s.effects.occlusion_fraction = 0.25; };
  // vocc4: the dense H test (verify_dense_h) finds 28, 50 and 154 without the occluded rules too;
  // it is off in `without` and `occluded_only`, so that these rules alone are tested (review12:
  // the default detector finding them no longer showed it), and `without_but_dense` checks that
  // it finds those three, right.
  DetectorParams occluded_only;
  occluded_only.verify_dense_h = false;
  DetectorParams off;
  off.occluded_edges_covered = false;
  off.verify_dense_h = false;
  DetectorParams off_but_dense = off;
  off_but_dense.verify_dense_h = true;
  DetectorParams no_gate;
  no_gate.occluded_max_corner_rms_px = 100.0;
  const auto mlp = MlpClassifier::load(MlpClassifier::default_path());
  Detector with(DetectorParams{}, camera, mlp), without(off, camera, mlp), ungated(no_gate, camera, mlp);
  Detector without_but_dense(off_but_dense, camera, mlp), with_occluded_only(occluded_only, camera, mlp);
  cv::Mat img;
  for (const int index : {28, 50, 94, 154}) {
    const auto truth = robust_eval_frame(renderer, 7, 6, index, occluder, img);
    const Detection d = with.detect(img);
    ASSERT_TRUE(d.detected) << "frame " << index;
    EXPECT_TRUE(d.square_outline) << "frame " << index;
    EXPECT_LE(corner_error_px(d, truth), 0.05 * side_px(truth)) << "frame " << index;
    EXPECT_LE(angle_error_deg(d, truth), 0.3) << "frame " << index;
    const Detection dr = with_occluded_only.detect(img);
    ASSERT_TRUE(dr.detected) << "frame " << index << ", the occluded rules alone";
    EXPECT_LE(corner_error_px(dr, truth), 0.05 * side_px(truth)) << "frame " << index << ", the occluded rules alone";
    EXPECT_LE(angle_error_deg(dr, truth), 0.3) << "frame " << index << ", the occluded rules alone";
    EXPECT_FALSE(without.detect(img).detected) << "frame " << index;
    if (index == 94) continue;  // the dense H test alone does not find 94
    const Detection dd = without_but_dense.detect(img);
    ASSERT_TRUE(dd.detected) << "frame " << index << ", the dense H test";
    EXPECT_LE(corner_error_px(dd, truth), 0.05 * side_px(truth)) << "frame " << index << ", the dense H test";
    EXPECT_LE(angle_error_deg(dd, truth), 0.3) << "frame " << index << ", the dense H test";
  }
  const auto truth = robust_eval_frame(renderer, 7, 6, 93, occluder, img);
  EXPECT_FALSE(with.detect(img).detected);
  const Detection d = ungated.detect(img);
  ASSERT_TRUE(d.detected);
  EXPECT_GT(angle_error_deg(d, truth), 1.0);
}

// vocc: a decoy that the occluded rule's corner-RMS gate alone refuses: robust_eval --seed 7
// --negative-effect contamination, negative 642 (a letter in a ring under dirt; with the gate off
// a square-outline pose with an H edge set aside, corner RMS 1.38 px).
TEST(SquareOutline, TheOccludedRuleStillRefusesALetterInARingUnderDirt) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  Rng rng(7, 99);
  render::FrameSpec spec;
  for (int n = 0; n <= 642; ++n) {
    spec = random_view_in(rng, 2.0, 10.0);
    spec.scene.helipad = false;
    spec.scene.decoys = 1 + static_cast<int>(rng.below(4));
    spec.scene.dirt_blobs = 6;
  }
  cv::Mat img;
  renderer.render(spec, img);
  const auto mlp = MlpClassifier::load(MlpClassifier::default_path());
  DetectorParams no_gate;
  no_gate.occluded_max_corner_rms_px = 100.0;
  no_gate.verify_notch_paint = false;  // vcont: the notch's paint refuses this decoy too
  EXPECT_FALSE(Detector(DetectorParams{}, camera, mlp).detect(img).detected);
  EXPECT_TRUE(Detector(no_gate, camera, mlp).detect(img).detected);  // the stream is the one meant
  DetectorParams gate_only;  // vcont: the corner-RMS gate refuses it without the notch's paint
  gate_only.verify_notch_paint = false;
  EXPECT_FALSE(Detector(gate_only, camera, mlp).detect(img).detected);
}

// vocc: occluded frames of robust_eval --seed 7 (occlusion_25) that only the foreign-colour rule
// finds (foreign_colour_covered: a light, coloured occluder over part of the H, which reads as mark
// paint on both sides of the H's edges and counted against the pose), each to within 0.1 deg. The
// same frames in grey (the occluder's colour gone, its levels kept) give the rule no evidence and
// are refused: it sets aside only what is affirmatively foreign, not more of what reads as paint.
TEST(SquareOutline, ColouredOccludersOverTheHAreCovered) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  const auto occluder = [](render::FrameSpec& s) { s.effects.occlusion_fraction = 0.25; };
  // vocc4: the dense H test (verify_dense_h) finds 114 without the colour rule too, and in grey:
  // it is off in `with_only` and `without`, so that the colour rule alone is tested; what the
  // default detector finds in grey must be right.
  DetectorParams only;
  only.verify_dense_h = false;
  DetectorParams off = only;
  off.foreign_colour_covered = false;
  const auto mlp = MlpClassifier::load(MlpClassifier::default_path());
  Detector with(DetectorParams{}, camera, mlp), with_only(only, camera, mlp), without(off, camera, mlp);
  cv::Mat img, grey, grey_bgr;
  for (const int index : {4, 114, 158, 166}) {
    const auto truth = robust_eval_frame(renderer, 7, 6, index, occluder, img);
    const Detection d = with.detect(img);
    ASSERT_TRUE(d.detected) << "frame " << index;
    EXPECT_LE(corner_error_px(d, truth), 0.05 * side_px(truth)) << "frame " << index;
    EXPECT_LE(angle_error_deg(d, truth), 0.1) << "frame " << index;
    EXPECT_TRUE(with_only.detect(img).detected) << "frame " << index;
    EXPECT_FALSE(without.detect(img).detected) << "frame " << index;
    cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY);
    cv::cvtColor(grey, grey_bgr, cv::COLOR_GRAY2BGR);
    EXPECT_FALSE(with_only.detect(grey_bgr).detected) << "frame " << index << " in grey";
    // review12: the comment's claim checked: the dense H test finds 114 in grey (and, right, any
    // other frame it finds there).
    const Detection dg = with.detect(grey_bgr);
    if (index == 114) {
      EXPECT_TRUE(dg.detected) << "frame 114 in grey, the dense H test";
    }
    if (dg.detected) {
      EXPECT_LE(corner_error_px(dg, truth), 0.05 * side_px(truth)) << "frame " << index << " in grey, the dense H test";
      EXPECT_LE(angle_error_deg(dg, truth), 0.3) << "frame " << index << " in grey, the dense H test";
    }
  }
}

// vocc: occluded frames of robust_eval --seed 3 (occlusion_25) that only the U quads find
// (square_open_quads: the pad's outline with 3 sides in a U, its fourth under a bar), each to
// within 0.1 deg. Both detectors run without the hull of the pad's two pieces (tried after the U
// quads), which finds 15 and 58 too, so that the U quads alone are tested.
TEST(SquareOutline, APadWithOneSideUnderABarIsCompletedFromItsUOfThreeSides) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  const auto occluder = [](render::FrameSpec& s) { s.effects.occlusion_fraction = 0.25; };
  DetectorParams on;
  on.square_merge_pieces = false;
  on.square_edge_lines = false;  // vocc8: nor the edge lines' quads (they find 15, 56 and 58 too)
  DetectorParams off = on;
  off.square_open_quads = false;
  const auto mlp = MlpClassifier::load(MlpClassifier::default_path());
  Detector with(on, camera, mlp), without(off, camera, mlp);
  cv::Mat img;
  for (const int index : {15, 56, 58}) {
    const auto truth = robust_eval_frame(renderer, 3, 6, index, occluder, img);
    const Detection d = with.detect(img);
    ASSERT_TRUE(d.detected) << "frame " << index;
    EXPECT_TRUE(d.square_outline) << "frame " << index;
    EXPECT_LE(corner_error_px(d, truth), 0.05 * side_px(truth)) << "frame " << index;
    EXPECT_LE(angle_error_deg(d, truth), 0.1) << "frame " << index;
    EXPECT_FALSE(without.detect(img).detected) << "frame " << index;
  }
}

// vocc: a U of three runs from an outline with no quad of four (a square whose fourth side runs
// under a bright bar to the image's edge): its open side is side 2, between the arms' far ends;
// without open_quads there is no quad.
TEST(SquareOutline, AnOutlineWithThreeSidesGivesAUQuad) {
  const cv::Size size(320, 240);
  // The square (60,40)-(200,40)-(200,180)-(60,180) with its bottom under a bar y 150-200 that
  // runs to both image edges: the union's outline has the square's top and the upper parts of its
  // sides, the rest the bar's edges and the image border.
  cv::Mat m = cv::Mat::zeros(size, CV_8UC1);
  cv::rectangle(m, cv::Point(60, 40), cv::Point(200, 180), cv::Scalar(255), cv::FILLED);
  cv::rectangle(m, cv::Point(0, 150), cv::Point(319, 200), cv::Scalar(255), cv::FILLED);
  std::vector<std::vector<cv::Point>> cs;
  cv::findContours(m, cs, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  ASSERT_EQ(cs.size(), 1u);
  detail::OutlineLimits lim;
  detail::OutlineScratch sc;
  std::array<detail::OutlineQuad, detail::kMaxOutlineQuads> quads;
  EXPECT_EQ(detail::quads_from_outline(cs[0], size, lim, sc, quads), 0);
  lim.open_quads = true;
  const int n = detail::quads_from_outline(cs[0], size, lim, sc, quads);
  ASSERT_GE(n, 1);
  // The U: corners 0 and 1 the square's top corners (in the chain's order), 2 and 3 the arms' ends
  // near the bar (other U's of the bar's edges may come too: the marks decide).
  bool found = false;
  for (int i = 0; i < n; ++i) {
    const auto& q = quads[static_cast<std::size_t>(i)];
    EXPECT_EQ(q.open_side, 2);
    const double top = worst_corner_error({q.corners[0], q.corners[1], q.corners[0], q.corners[1]}, {Vec2(60, 40), Vec2(200, 40)});
    // The arms' ends at the bar, less the run's trimmed eighth.
    const bool arms_end_at_bar = q.corners[2].y() > 120 && q.corners[2].y() < 152 && q.corners[3].y() > 120 && q.corners[3].y() < 152;
    found = found || (top < 2.0 && arms_end_at_bar);
  }
  EXPECT_TRUE(found);
}

TEST(SquareOutline, BadSquareParametersAreInputErrors) {
  DetectorParams p;
  p.square_max_outlines = -1;
  EXPECT_THROW(p.check(), InputError);
  p = DetectorParams{};
  p.square_min_support = 1.5;
  EXPECT_THROW(p.check(), InputError);
  p = DetectorParams{};
  p.square_max_corner_rms_px = std::nan("");
  EXPECT_THROW(p.check(), InputError);
  p = DetectorParams{};
  p.square_covered_min_fraction = -0.1;
  EXPECT_THROW(p.check(), InputError);
  p = DetectorParams{};  // vocc
  p.square_complete_min_frac = 0.95;  // above square_complete_max_frac
  EXPECT_THROW(p.check(), InputError);
  p = DetectorParams{};
  p.square_band_above_pad = 0;
  EXPECT_THROW(p.check(), InputError);
  p = DetectorParams{};
  p.occluded_edge_min_covered = 0;
  EXPECT_THROW(p.check(), InputError);
  p = DetectorParams{};
  p.occluded_pairs_min_support = 49;
  EXPECT_THROW(p.check(), InputError);
  p = DetectorParams{};
  p.occluded_max_corner_rms_px = -1;
  EXPECT_THROW(p.check(), InputError);
  p = DetectorParams{};
  p.occluded_h_min_support = 22;
  EXPECT_THROW(p.check(), InputError);
  p = DetectorParams{};  // lead: the hull of two pieces and the quarter test's limits
  p.square_merge_outlines = 5;  // more pairs than kMaxMergedHulls holds
  EXPECT_THROW(p.check(), InputError);
  p = DetectorParams{};
  p.square_merge_max_growth = 0.9;
  EXPECT_THROW(p.check(), InputError);
  p = DetectorParams{};
  p.square_quarter.step_frac = 0;
  EXPECT_THROW(p.check(), InputError);
  p.square_quarter.step_frac = 1e-4;  // a grid of ~1e9 points
  EXPECT_THROW(p.check(), InputError);
  p = DetectorParams{};
  p.square_quarter.band_in_coarse_frac = 0.5;
  EXPECT_THROW(p.check(), InputError);
  p = DetectorParams{};
  p.square_quarter.bare_max_frac = 0.7;  // not below paint_min_frac
  EXPECT_THROW(p.check(), InputError);
  p = DetectorParams{};
  p.square_quarter.min_other_area = std::nan("");
  EXPECT_THROW(p.check(), InputError);
  p = DetectorParams{};
  p.square_quarter.max_contradictions = -1;
  EXPECT_THROW(p.check(), InputError);
  p = DetectorParams{};
  p.square_open_min_depth_frac = 0;
  EXPECT_THROW(p.check(), InputError);
  p = DetectorParams{};  // vocc7: the occluder's colour in the quarter test
  p.square_quarter.occluder_margin_frac = 0;
  EXPECT_THROW(p.check(), InputError);
  p.square_quarter.occluder_margin_frac = 0.3;  // above colour_frac (0.25)
  EXPECT_THROW(p.check(), InputError);
  p = DetectorParams{};
  p.square_quarter.occluder_min_area = std::nan("");
  EXPECT_THROW(p.check(), InputError);
  p.square_quarter.occluder_min_area = 0;
  EXPECT_THROW(p.check(), InputError);
  p = DetectorParams{};
  p.foreign_chroma_margin_dn = std::nan("");
  EXPECT_THROW(p.check(), InputError);
}


// vocc7: a disc of radius r_S x S at deck (x, y) metres under the true pose, in colour `bgr`.
void colour_blot(cv::Mat& img, const CameraModel& camera, const render::GroundTruth& truth, double x, double y, double r_S, const cv::Vec3b& bgr) {
  const double S = HelipadGeometry{}.size_m;
  std::vector<cv::Point> poly;
  for (int j = 0; j < 32; ++j) {
    const double phi = 2.0 * std::numbers::pi * j / 32;
    Vec2 uv;
    ASSERT_TRUE(camera.project(truth.T_C_D * Vec3(x + r_S * S * std::cos(phi), y + r_S * S * std::sin(phi), 0), uv));
    poly.emplace_back(static_cast<int>(std::lround(uv.x())), static_cast<int>(std::lround(uv.y())));
  }
  cv::fillConvexPoly(img, poly, cv::Scalar(bgr[0], bgr[1], bgr[2]), cv::LINE_AA);
}

// vocc: the ring's paint colour in a frame under the true pose: the BGR at the 3/4 quantile (by
// the channels' sum) of 64 samples on the ring's centre line; false if fewer than 8 are in the image.
bool ring_paint_colour(const cv::Mat& img, const CameraModel& camera, const render::GroundTruth& truth, cv::Vec3b& paint) {
  const HelipadGeometry g;
  const double r_mid = 0.5 * (g.ring_outer_frac + g.ring_inner_frac) * g.size_m;
  std::vector<cv::Vec3b> ring;
  for (int j = 0; j < 64; ++j) {
    const double phi = 2.0 * std::numbers::pi * j / 64;
    Vec2 uv;
    if (!camera.project(truth.T_C_D * Vec3(r_mid * std::cos(phi), r_mid * std::sin(phi), 0), uv)) continue;
    const cv::Point p(static_cast<int>(std::lround(uv.x())), static_cast<int>(std::lround(uv.y())));
    if (p.x >= 0 && p.y >= 0 && p.x < img.cols && p.y < img.rows) ring.push_back(img.at<cv::Vec3b>(p));
  }
  if (ring.size() < 8u) return false;
  std::sort(ring.begin(), ring.end(), [](const cv::Vec3b& a, const cv::Vec3b& b) { return a[0] + a[1] + a[2] < b[0] + b[1] + b[2]; });
  paint = ring[3 * ring.size() / 4];
  return true;
}

// vocc: a paint-coloured blot of radius r_S x S drawn over a frame at deck (x, y) metres under the
// true pose, in the ring's paint colour (ring_paint_colour).
void paint_blot(cv::Mat& img, const CameraModel& camera, const render::GroundTruth& truth, double x, double y, double r_S) {
  cv::Vec3b paint;
  ASSERT_TRUE(ring_paint_colour(img, camera, truth, paint));
  colour_blot(img, camera, truth, x, y, r_S, paint);
}

// vocc: frames of robust_eval --seed 7 whose H is almost wholly hidden, with the square and the
// ring whole: occlusion_25 (case 6) 51, 83, 157 (a blob over the H, a bar's end seen) and
// contamination (case 7) 8, 29, 30 (the H under dirt). The quarter test (quarter_test.cpp) picks
// the square's quarter; each is found with fewer H lines than partial_min_h_lines (no other path
// takes such a pose), within 0.1 deg. A paint blot 0.08 S across inside the ring but outside the
// canonical H (beyond a bar's outer side, where neither quarter's H has paint, as a decoy's stray
// paint) makes each refused; a blot 0.05 S across on the pad's corner, outside the ring (where
// the quarter test does not look), does not.
TEST(SquareOutline, TheQuarterTestFindsAHiddenHsPoseAndRefusesPaintOutsideTheH) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  const auto mlp = MlpClassifier::load(MlpClassifier::default_path());
  const DetectorParams params;
  Detector detector(params, camera, mlp);
  DetectorParams off;
  off.square_quarter_test = false;
  Detector no_quarter(off, camera, mlp);
  const double S = HelipadGeometry{}.size_m;
  const auto occluder = [](render::FrameSpec& s) { s.effects.occlusion_fraction = 0.25; };
  const auto dirt = [](render::FrameSpec& s) { s.scene.dirt_blobs = 6; };
  cv::Mat img, blotted;
  // (vcont: occlusion frame 157 is found by the ordinary partial pose with 3 H lines since the
  // square's sides are measured again at the fitted pose / off H edges again, 18 Dec: left out.)
  for (const auto& [case_index, index] : std::vector<std::pair<int, int>>{{6, 51}, {6, 83}, {7, 8}, {7, 29}, {7, 30}}) {
    const auto truth = case_index == 6 ? robust_eval_frame(renderer, 7, 6, index, occluder, img) : robust_eval_frame(renderer, 7, 7, index, dirt, img);
    EXPECT_FALSE(no_quarter.detect(img).detected) << "case " << case_index << " frame " << index << ", square_quarter_test off";
    const Detection d = detector.detect(img);
    ASSERT_TRUE(d.detected) << "case " << case_index << " frame " << index;
    EXPECT_TRUE(d.square_outline && d.partial_pose) << "case " << case_index << " frame " << index;
    EXPECT_LT(d.h_lines_measured, params.partial_min_h_lines) << "case " << case_index << " frame " << index;
    EXPECT_LE(corner_error_px(d, truth), 0.05 * side_px(truth)) << "case " << case_index << " frame " << index;
    EXPECT_LE(angle_error_deg(d, truth), 0.1) << "case " << case_index << " frame " << index;
    blotted = img.clone();
    paint_blot(blotted, camera, truth, 0.0, 0.255 * S, 0.04);
    EXPECT_FALSE(detector.detect(blotted).detected) << "case " << case_index << " frame " << index << ", paint outside the H";
    blotted = img.clone();
    paint_blot(blotted, camera, truth, 0.44 * S, 0.44 * S, 0.025);
    EXPECT_TRUE(detector.detect(blotted).detected) << "case " << case_index << " frame " << index << ", paint on the pad's corner";
  }
}

// vocc7: the occluder's colour in the quarter test (QuarterLimits::occluder_colour) and the
// quarter test on completed squares (square_quarter_completions). robust_eval --seed 7
// occlusion_25 (case 6) frame 145: a light bar (not the paint's colour, but within the paint
// test's colour tolerance) across the pad hides one side and the H's centre; only the completion
// of the other three sides gives the square, and the bar's pixels read as paint outside the H at
// both quarters. Found within 5 % and 0.5 deg with both rules, refused with either off. Frame 24
// (the bar over the H, the square whole) and seed 11 frame 48: the dense H test (verify_dense_h)
// confirms them only with the occluder's colour. Decoy checks on 145: a disc in the ring's paint
// colour beyond a bar's outer side (inside the ring, outside the H at either quarter, off the
// bar) is still refused: paint of the paint's colour is paint whatever the occluder; the same
// disc in the bar's own colour is read as the occluder and the frame is found.
TEST(SquareOutline, TheQuarterTestReadsALightOccludersOwnColourAsNoVerdict) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  const auto mlp = MlpClassifier::load(MlpClassifier::default_path());
  DetectorParams p_on;
  p_on.square_edge_lines = false;  // vocc8: the quarter test's rules alone (the edge lines' quads find 145 and 24 too)
  Detector detector(p_on, camera, mlp);
  DetectorParams p_no_colour = p_on, p_no_completions = p_on;
  p_no_colour.square_quarter.occluder_colour = false;
  p_no_completions.square_quarter_completions = false;
  Detector no_colour(p_no_colour, camera, mlp), no_completions(p_no_completions, camera, mlp);
  const auto occluder = [](render::FrameSpec& s) { s.effects.occlusion_fraction = 0.25; };
  cv::Mat img;
  for (const auto& [seed, index] : std::vector<std::pair<int, int>>{{7, 145}, {7, 24}, {11, 48}}) {
    const auto truth = robust_eval_frame(renderer, static_cast<std::uint64_t>(seed), 6, index, occluder, img);
    const Detection d = detector.detect(img);
    ASSERT_TRUE(d.detected) << "seed " << seed << " frame " << index;
    EXPECT_TRUE(d.square_outline && d.partial_pose) << "seed " << seed << " frame " << index;
    EXPECT_LE(corner_error_px(d, truth), 0.05 * side_px(truth)) << "seed " << seed << " frame " << index;
    EXPECT_LE(angle_error_deg(d, truth), 0.5) << "seed " << seed << " frame " << index;
    EXPECT_FALSE(no_colour.detect(img).detected) << "seed " << seed << " frame " << index << ", occluder_colour off";
    if (index == 145) {
      EXPECT_FALSE(no_completions.detect(img).detected) << "frame 145, square_quarter_completions off";
    }
  }
  // The decoy checks on 145: the bar's colour from its own pixels (the occluder mask's median
  // within the ring's radius of the pad's centre), the disc where the mask shows none of the bar.
  const auto truth = robust_eval_frame(renderer, 7, 6, 145, occluder, img);
  const cv::Mat& mask = renderer.occluder_mask();
  ASSERT_EQ(mask.size(), img.size());
  const HelipadGeometry g;
  const double S = g.size_m;
  Vec2 c_uv, e_uv;
  ASSERT_TRUE(camera.project(truth.T_C_D * Vec3(0, 0, 0), c_uv));
  ASSERT_TRUE(camera.project(truth.T_C_D * Vec3(g.ring_inner_frac * S, 0, 0), e_uv));
  const double r_px = (e_uv - c_uv).norm();
  std::vector<int> ch[3];
  for (int v = 0; v < img.rows; ++v)
    for (int u = 0; u < img.cols; ++u)
      if (mask.at<std::uint8_t>(v, u) != 0 && std::hypot(u - c_uv.x(), v - c_uv.y()) < r_px)
        for (int k = 0; k < 3; ++k) ch[k].push_back(img.at<cv::Vec3b>(v, u)[k]);
  ASSERT_GE(ch[0].size(), 100u);
  cv::Vec3b bar;
  for (int k = 0; k < 3; ++k) {
    std::nth_element(ch[k].begin(), ch[k].begin() + static_cast<std::ptrdiff_t>(ch[k].size() / 2), ch[k].end());
    bar[k] = static_cast<std::uint8_t>(ch[k][ch[k].size() / 2]);
  }
  // Beyond a bar's outer side or end, 0.255 S from the centre, the disc 0.08 S across: the first
  // of the four such places the bar does not touch (no mask pixel within the disc's radius + 2 px).
  int tried = 0;
  for (const Vec2& at : {Vec2(0, 0.255 * S), Vec2(0, -0.255 * S), Vec2(0.255 * S, 0), Vec2(-0.255 * S, 0)}) {
    Vec2 a_uv, b_uv;
    ASSERT_TRUE(camera.project(truth.T_C_D * Vec3(at.x(), at.y(), 0), a_uv));
    ASSERT_TRUE(camera.project(truth.T_C_D * Vec3(at.x() + 0.04 * S, at.y(), 0), b_uv));
    const double rad = (b_uv - a_uv).norm() * 1.5 + 2.0;
    bool touched = false;
    for (int v = std::max(0, static_cast<int>(a_uv.y() - rad)); v <= std::min(img.rows - 1, static_cast<int>(a_uv.y() + rad)); ++v)
      for (int u = std::max(0, static_cast<int>(a_uv.x() - rad)); u <= std::min(img.cols - 1, static_cast<int>(a_uv.x() + rad)); ++u)
        touched = touched || (mask.at<std::uint8_t>(v, u) != 0 && std::hypot(u - a_uv.x(), v - a_uv.y()) <= rad);
    if (touched) continue;
    ++tried;
    cv::Mat blotted = img.clone();
    paint_blot(blotted, camera, truth, at.x(), at.y(), 0.04);
    EXPECT_FALSE(detector.detect(blotted).detected) << "paint-coloured disc at " << at.transpose() / S << " S";
    {
      // review15 M3: with the defaults (the edge lines' quads on) the same decoy frame may be found
      // by another path, whose H evidence decides; it is the real pad, so a pose is no false
      // positive, but it must be the right one.
      Detector defaults(DetectorParams{}, camera, mlp);
      const Detection dd = defaults.detect(blotted);
      std::printf("paint-coloured disc, defaults: %s (angle %.3f deg)\n", dd.detected ? "found" : "refused",
                  dd.detected ? angle_error_deg(dd, truth) : 0.0);
      if (dd.detected) {
        EXPECT_LE(corner_error_px(dd, truth), 0.05 * side_px(truth));
        EXPECT_LE(angle_error_deg(dd, truth), 0.5);
      }
    }
    blotted = img.clone();
    colour_blot(blotted, camera, truth, at.x(), at.y(), 0.04, bar);
    EXPECT_TRUE(detector.detect(blotted).detected) << "bar-coloured disc at " << at.transpose() / S << " S";
    // review14 S5: the paint in another light (0.9x and 1.1x its brightness; clamped at 255) is
    // still nearer the paint than the bar, so it still counts as paint outside the H and the
    // frame is refused. (At 0.85x and darker the disc leaves the paint test's colour tolerance and
    // reads as no verdict, which is the paint test's and not the occluder rule's doing: measured
    // found, and not asserted.)
    cv::Vec3b paint;
    ASSERT_TRUE(ring_paint_colour(img, camera, truth, paint));
    for (const double scale : {0.9, 1.1}) {
      cv::Vec3b lit;
      for (int k = 0; k < 3; ++k) lit[k] = cv::saturate_cast<std::uint8_t>(scale * paint[k]);
      blotted = img.clone();
      colour_blot(blotted, camera, truth, at.x(), at.y(), 0.04, lit);
      EXPECT_FALSE(detector.detect(blotted).detected) << "disc in the paint's colour x " << scale << " at " << at.transpose() / S << " S";
    }
    break;
  }
  EXPECT_EQ(tried, 1) << "no place beside the H clear of the bar";
}

// vocc: the hull of a square's two pieces, cut by a diagonal strip through the middle, is the
// square: its 4 corners, and the two pieces' broken sides one hull edge each (the quad of the
// hull's outline has the square's corners).
TEST(SquareOutline, TheHullOfASquaresTwoPiecesIsTheSquare) {
  const cv::Size size(320, 240);
  const std::vector<cv::Point> square{{60, 40}, {200, 40}, {200, 180}, {60, 180}};
  // The strip between the lines x + y = 200 and x + y = 240 (30 px wide) removed.
  const auto a = outline_of({{60, 40}, {160, 40}, {60, 140}}, size);
  const auto b = outline_of({{200, 40}, {200, 180}, {60, 180}}, size);
  detail::OutlineScratch sc;
  const std::vector<cv::Point> hull = detail::convex_hull_of_two(a, b, sc);
  ASSERT_GE(hull.size(), 4u);
  for (const cv::Point& c : square) {
    bool on_hull = false;
    for (const cv::Point& h : hull) on_hull = on_hull || std::abs(h.x - c.x) + std::abs(h.y - c.y) <= 1;
    EXPECT_TRUE(on_hull) << c;
  }
  // Convex: every vertex turns the same way.
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const cv::Point p = hull[i], q = hull[(i + 1) % hull.size()], r = hull[(i + 2) % hull.size()];
    EXPECT_GT(static_cast<long long>(q.x - p.x) * (r.y - p.y) - static_cast<long long>(q.y - p.y) * (r.x - p.x), 0);
  }
  detail::OutlineLimits lim;
  std::array<detail::OutlineQuad, detail::kMaxOutlineQuads> quads;
  const int n = detail::quads_from_outline(hull, size, lim, sc, quads);
  ASSERT_GE(n, 1);
  std::vector<Vec2> truth;
  for (const cv::Point& c : square) truth.emplace_back(c.x, c.y);
  EXPECT_LT(best_match(quads, n, truth).second, 1.5);
  // The pieces alone have no such quad of the whole square.
  const int na = detail::quads_from_outline(a, size, lim, sc, quads);
  EXPECT_TRUE(na == 0 || best_match(quads, na, truth).second > 20.0);
}

// vocc3: the merge stage hulls each piece once and a pair from the two pieces' hulls
// (robust.cpp square_hypothesis): that is the hull of the two pieces' points, vertex for vertex and
// in the same order (random point clouds with collinear and repeated points, on a coarse grid).
TEST(SquareOutline, TheHullOfTwoPiecesHullsIsTheHullOfTheirPoints) {
  Rng rng(47, 3);
  detail::OutlineScratch sc;
  std::vector<cv::Point> a, b, ha, hb;
  int compared = 0;
  for (int trial = 0; trial < 200; ++trial) {
    a.clear();
    b.clear();
    const int na = 1 + static_cast<int>(rng.below(40)), nb = 1 + static_cast<int>(rng.below(40));
    const int step = 1 + static_cast<int>(rng.below(3));  // coarse grids give collinear and equal points
    for (int i = 0; i < na; ++i) a.emplace_back(step * static_cast<int>(rng.below(30)), step * static_cast<int>(rng.below(30)));
    for (int i = 0; i < nb; ++i) b.emplace_back(40 + step * static_cast<int>(rng.below(30)), step * static_cast<int>(rng.below(30)));
    detail::convex_hull_of_one(a, sc, ha);
    detail::convex_hull_of_one(b, sc, hb);
    const std::vector<cv::Point> direct = detail::convex_hull_of_two(a, b, sc);
    const std::vector<cv::Point> of_hulls = detail::convex_hull_of_two(ha, hb, sc);
    EXPECT_EQ(direct, of_hulls) << "trial " << trial;
    // One piece's hull: strict turns only, and every point inside or on it.
    for (std::size_t i = 0; ha.size() >= 3 && i < ha.size(); ++i) {
      const cv::Point p = ha[i], q = ha[(i + 1) % ha.size()];
      for (const cv::Point& r : a)
        EXPECT_GE(static_cast<long long>(q.x - p.x) * (r.y - p.y) - static_cast<long long>(q.y - p.y) * (r.x - p.x), 0) << "trial " << trial;
    }
    compared += direct.size() >= 4 ? 1 : 0;
  }
  EXPECT_GT(compared, 150);  // most trials have a hull of 4 or more vertices
}

// vocc (review14 duplicates): the H gone from a frame. The ring's inside, where the occluder
// (hidden: the renderer's occluder mask) does not cover it, painted in the pad's colour: the
// median (by sum) of the unoccluded pixels on a square path 0.46 S out. painted: pixels changed.
void ring_inside_in_pad_colour(const cv::Mat& img, const cv::Mat& hidden, const CameraModel& camera, const render::GroundTruth& truth,
                               cv::Mat& no_h, int& painted) {
  const HelipadGeometry g;
  const double S = g.size_m;
  std::vector<cv::Vec3b> pad;
  for (int j = 0; j < 64; ++j) {
    const double t = -0.46 + 0.92 * j / 64;
    for (const Vec2& xy : {Vec2(t, -0.46), Vec2(0.46, t), Vec2(-t, 0.46), Vec2(-0.46, -t)}) {
      Vec2 uv;
      if (!camera.project(truth.T_C_D * Vec3(xy.x() * S, xy.y() * S, 0), uv)) continue;
      const cv::Point p(static_cast<int>(std::lround(uv.x())), static_cast<int>(std::lround(uv.y())));
      if (p.x >= 0 && p.y >= 0 && p.x < img.cols && p.y < img.rows && !hidden.at<uchar>(p)) pad.push_back(img.at<cv::Vec3b>(p));
    }
  }
  ASSERT_GE(pad.size(), 32u);
  std::nth_element(pad.begin(), pad.begin() + static_cast<std::ptrdiff_t>(pad.size() / 2), pad.end(),
                   [](const cv::Vec3b& a, const cv::Vec3b& b) { return a[0] + a[1] + a[2] < b[0] + b[1] + b[2]; });
  const cv::Vec3b pad_bgr = pad[pad.size() / 2];
  no_h = img.clone();
  const double r_in = 0.98 * g.ring_inner_frac * S;
  painted = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      if (hidden.at<uchar>(y, x)) continue;
      // The deck point under pixel (x, y): the ray's intersection with the deck plane.
      const Vec3 ray = camera.ray_from_pixel(Vec2(x, y));
      const Vec3 ray_D = truth.T_C_D.R.transpose() * ray, o_D = -(truth.T_C_D.R.transpose() * truth.T_C_D.t);
      if (std::abs(ray_D.z()) < 1e-12) continue;
      const double s = -o_D.z() / ray_D.z();
      const Vec3 P = o_D + s * ray_D;
      if (s > 0 && P.head<2>().norm() < r_in) {
        no_h.at<cv::Vec3b>(y, x) = pad_bgr;
        ++painted;
      }
    }
}

// vocc: occluded frames of robust_eval --seed 7 (occlusion_25, case 6) whose pad a bar cuts in
// two pieces, missed by main 19486fc and found from the convex hull of the two pieces (robust.cpp
// square_hypothesis, its merge stage; 137, 149 and 180 a dark bar across the pad and the H, 169 a
// light disc over the pad's side and the ring): each within 5 % of the side and 0.5 deg. Each frame with the ring's
// inside painted in the pad's colour where the occluder does not cover it (the H gone: a ring on a
// pad cut by a bar) is refused.
TEST(SquareOutline, APadCutInTwoByABarIsFoundFromItsPiecesHull) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  const auto occluder = [](render::FrameSpec& s) { s.effects.occlusion_fraction = 0.25; };
  const auto mlp = MlpClassifier::load(MlpClassifier::default_path());
  Detector detector(DetectorParams{}, camera, mlp);
  DetectorParams off;
  off.square_merge_pieces = false;
  off.square_ramp_cut_px = 0;  // vocc6: the hull rule alone (the ramp cut's band readings also find 169)
  off.square_edge_lines = false;  // vocc8: and without the edge lines' quads (they find 137, 149 and 180 too)
  Detector no_hull(off, camera, mlp);
  cv::Mat img;
  for (const int index : {137, 149, 169, 180}) {
    const auto truth = robust_eval_frame(renderer, 7, 6, index, occluder, img);
    EXPECT_FALSE(no_hull.detect(img).detected) << "frame " << index << ", square_merge_pieces off";
    const Detection d = detector.detect(img);
    ASSERT_TRUE(d.detected) << "frame " << index;
    EXPECT_TRUE(d.square_outline) << "frame " << index;
    EXPECT_LE(corner_error_px(d, truth), 0.05 * side_px(truth)) << "frame " << index;
    EXPECT_LE(angle_error_deg(d, truth), 0.5) << "frame " << index;
    // The pad's colour over the ring's inside (ring_inside_in_pad_colour).
    cv::Mat no_h;
    int painted = 0;
    ring_inside_in_pad_colour(img, renderer.occluder_mask(), camera, truth, no_h, painted);
    ASSERT_GT(painted, 100) << "frame " << index;
    EXPECT_FALSE(detector.detect(no_h).detected) << "frame " << index << " with the H painted over";
  }
}

// vocc6: seed 7 occlusion frame 100 (robust_eval --seed 7, occlusion_25, case 6), a light bar
// across the pad and the ring on the deck: in the pad's band readings the bar's blurred borders
// (a ramp from the bar's level to the deck's) draw lines of band pixels that join the pad's pieces
// to the hangar, and main 0fb4415 missed it. Traced again without the ramps' pixels
// (square_ramp_cut_px) the pad's piece gives the square: found within 5 % and 0.5 deg, refused with
// the cut off. The same frame with the ring's inside painted in the pad's colour (the H gone) is
// refused with the cut on. Frame 169 with the hulls of two pieces off is found by the cut alone.
// Bad values of the setting are input errors.
TEST(SquareOutline, ALightBarsBorderRampsAreCutFromThePadsBand) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  const auto occluder = [](render::FrameSpec& s) { s.effects.occlusion_fraction = 0.25; };
  const auto mlp = MlpClassifier::load(MlpClassifier::default_path());
  DetectorParams on;
  on.square_ramp_cut_px = 2;  // off by default (review14 S3)
  on.square_edge_lines = false;  // vocc8: the cut alone (the edge lines' quads, tried before it, find 100 and 169 too)
  Detector detector(on, camera, mlp);
  DetectorParams off = on;
  off.square_ramp_cut_px = 0;
  Detector no_cut(off, camera, mlp);
  cv::Mat img;
  const int index = 100;
  const auto truth = robust_eval_frame(renderer, 7, 6, index, occluder, img);
  EXPECT_FALSE(no_cut.detect(img).detected) << "square_ramp_cut_px 0";
  const Detection d = detector.detect(img);
  ASSERT_TRUE(d.detected);
  EXPECT_TRUE(d.square_outline);
  EXPECT_LE(corner_error_px(d, truth), 0.05 * side_px(truth));
  EXPECT_LE(angle_error_deg(d, truth), 0.5);
  // The H gone: the ring's inside in the pad's colour (ring_inside_in_pad_colour).
  cv::Mat no_h;
  int painted = 0;
  ring_inside_in_pad_colour(img, renderer.occluder_mask(), camera, truth, no_h, painted);
  ASSERT_GT(painted, 100);
  EXPECT_FALSE(detector.detect(no_h).detected) << "with the H painted over";
  // Frame 169 (a light disc over the pad's side and the ring), found by the hull of two pieces, is
  // also found by the cut band readings alone (the hulls off), and not with both off.
  {
    DetectorParams no_merge;
    no_merge.square_merge_pieces = false;
    no_merge.square_ramp_cut_px = 2;
    no_merge.square_edge_lines = false;
    const auto truth169 = robust_eval_frame(renderer, 7, 6, 169, occluder, img);
    const Detection d169 = Detector(no_merge, camera, mlp).detect(img);
    ASSERT_TRUE(d169.detected) << "frame 169, the hulls off";
    EXPECT_TRUE(d169.square_outline);
    EXPECT_LE(corner_error_px(d169, truth169), 0.05 * side_px(truth169));
    EXPECT_LE(angle_error_deg(d169, truth169), 0.5);
    no_merge.square_ramp_cut_px = 0;
    EXPECT_FALSE(Detector(no_merge, camera, mlp).detect(img).detected) << "frame 169, the hulls and the cut off";
  }
  for (const int bad : {-1, 5}) {
    DetectorParams p;
    p.square_ramp_cut_px = bad;
    EXPECT_THROW(p.check(), InputError) << bad;
  }
}

// vocc8: the square from its sides' edge lines (square_edges.hpp). A grey square (130 DN) on a
// darker deck (60 DN), a dark bar (20 DN) across it from edge to edge, blurred: the bar cuts two
// sides in two and its own borders are steps from a level that is neither the pad's nor the
// deck's. edge_lines gives the square's 4 sides (each side's two pieces one line, through the
// side's corners within 2 px: a first guess, which refine_quad measures again on the full image),
// and quads_from_edge_lines a quad of 4 lines whose corners are the square's within 2 px. Without
// the deck's level (an empty deck range) no line is read.
TEST(SquareEdges, ASquaresSidesCutByADarkBarAreFourLinesAndItsQuad) {
  cv::Mat img(200, 220, CV_8UC1, cv::Scalar(60));
  const std::vector<cv::Point> square{{50, 40}, {160, 55}, {148, 160}, {40, 146}};
  cv::fillConvexPoly(img, square, cv::Scalar(130));
  cv::line(img, cv::Point(100, 5), cv::Point(92, 195), cv::Scalar(20), 18);
  cv::GaussianBlur(img, img, cv::Size(5, 5), 1.0);
  const cv::Mat labels(img.size(), CV_8UC1, cv::Scalar(1));
  detail::EdgeScratch sc;
  detail::EdgeLevels& lv = sc.levels;
  lv.pad_lo[0][1] = 95, lv.pad_hi[0][1] = 200, lv.deck_lo[0][1] = 40, lv.deck_hi[0][1] = 95;
  std::array<detail::EdgeLine, detail::kMaxEdgeLines> lines;
  const int n = detail::edge_lines(img, labels, lv, 4.0, 16, 16, sc, lines);
  ASSERT_GE(n, 4);
  // Each of the square's sides is one line through both of its pieces, its normal inwards.
  Vec2 centre = Vec2::Zero();
  for (const cv::Point& p : square) centre += 0.25 * Vec2(p.x, p.y);
  for (int k = 0; k < 4; ++k) {
    const Vec2 a(square[static_cast<std::size_t>(k)].x, square[static_cast<std::size_t>(k)].y);
    const Vec2 b(square[static_cast<std::size_t>((k + 1) % 4)].x, square[static_cast<std::size_t>((k + 1) % 4)].y);
    bool found = false;
    for (int i = 0; i < n && !found; ++i) {
      const detail::EdgeLine& l = lines[static_cast<std::size_t>(i)];
      found = std::abs((a - l.c).dot(l.n)) < 2.0 && std::abs((b - l.c).dot(l.n)) < 2.0 && l.n.dot(centre - l.c) > 0 &&
              l.t1 - l.t0 > 0.8 * (b - a).norm();
    }
    EXPECT_TRUE(found) << "side " << k;
  }
  std::array<detail::EdgeQuad, detail::kMaxEdgeQuads> quads;
  const int nq = detail::quads_from_edge_lines(lines, n, quads);
  ASSERT_GE(nq, 1);
  double best = 1e9;
  for (int q = 0; q < nq; ++q) {
    if (quads[static_cast<std::size_t>(q)].open_side >= 0) continue;
    double worst = 0;  // each true corner to its nearest quad corner
    for (const cv::Point& p : square) {
      double d = 1e9;
      for (const Vec2& c : quads[static_cast<std::size_t>(q)].corners) d = std::min(d, (c - Vec2(p.x, p.y)).norm());
      worst = std::max(worst, d);
    }
    best = std::min(best, worst);
  }
  EXPECT_LE(best, 2.0);
  lv.deck_hi[0][1] = lv.deck_lo[0][1];
  EXPECT_EQ(detail::edge_lines(img, labels, lv, 4.0, 16, 16, sc, lines), 0) << "no deck level";
}

// vocc8: seed 7 occlusion frames 059 (a light bar through the H) and 102 (a dark bar through the
// H; robust_eval --seed 7, occlusion_25, case 6), missed by main f4176aa: the bar joins or splits
// the pad's pieces so that no outline, U or hull gives the square. From the sides' edge lines
// (square_edge_lines) each is found within 5 % and 0.5 deg, and refused with them off; with the H
// painted over (the ring's inside in the pad's colour) each is refused with them on. Bad values of
// the settings are input errors.
TEST(SquareOutline, ABarAcrossThePadIsFoundFromTheSidesEdgeLines) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  const auto occluder = [](render::FrameSpec& s) { s.effects.occlusion_fraction = 0.25; };
  const auto mlp = MlpClassifier::load(MlpClassifier::default_path());
  const DetectorParams on;
  ASSERT_TRUE(on.square_edge_lines);
  Detector detector(on, camera, mlp);
  DetectorParams off;
  off.square_edge_lines = false;
  Detector no_lines(off, camera, mlp);
  for (const int index : {59, 102}) {
    cv::Mat img;
    const auto truth = robust_eval_frame(renderer, 7, 6, index, occluder, img);
    EXPECT_FALSE(no_lines.detect(img).detected) << "frame " << index << ", square_edge_lines off";
    const Detection d = detector.detect(img);
    ASSERT_TRUE(d.detected) << "frame " << index;
    EXPECT_TRUE(d.square_outline) << "frame " << index;
    EXPECT_LE(corner_error_px(d, truth), 0.05 * side_px(truth)) << "frame " << index;
    EXPECT_LE(angle_error_deg(d, truth), 0.5) << "frame " << index;
    cv::Mat no_h;
    int painted = 0;
    ring_inside_in_pad_colour(img, renderer.occluder_mask(), camera, truth, no_h, painted);
    ASSERT_GT(painted, 100) << "frame " << index;
    EXPECT_FALSE(detector.detect(no_h).detected) << "frame " << index << ", the H painted over";
  }
  for (const int bad : {3, 17}) {
    DetectorParams p;
    p.square_edge_max_lines = bad;
    EXPECT_THROW(p.check(), InputError) << "square_edge_max_lines " << bad;
  }
  for (const int bad : {3, 1001}) {
    DetectorParams p;
    p.square_edge_min_votes = bad;
    EXPECT_THROW(p.check(), InputError) << "square_edge_min_votes " << bad;
  }
}

}  // namespace
}  // namespace shipland::vision
