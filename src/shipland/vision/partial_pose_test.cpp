// The partial-helipad pose (partial_pose.cpp): render scenes with dirt over the H or an occluder,
// found from the ring, the square's sides and what remains of the H, against the renderer's ground
// truth; decoys of other H proportions that such a pose would fit, rejected by its edge test.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "shipland/core/error.hpp"
#include "shipland/core/random.hpp"
#include "shipland/render/frame.hpp"
#include "shipland/render/helipad_renderer.hpp"
#include "shipland/render/scene_builder.hpp"
#include "shipland/vision/detector.hpp"
#include "shipland/vision/testing/campaign_stream.hpp"
#include "shipland/vision/testing/scene_counts.hpp"
#include "shipland/vision/testing/truth_check.hpp"

namespace shipland::vision {
namespace {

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
  DetectorParams loose;
  loose.partial_edge_test = false;
  Detector det(DetectorParams{}, camera, MlpClassifier::load(MlpClassifier::default_path()));
  Detector det_loose(loose, camera, MlpClassifier::load(MlpClassifier::default_path()));
  Rng rng(31, 7);
  cv::Mat img;
  int found = 0, found_loose = 0;
  for (int n = 0; n < 120; ++n) {
    render::FrameSpec spec = random_view_in(rng, 2.0, 6.0);
    spec.scene.helipad = false;
    spec.scene.decoys = 1;
    spec.scene.decoy_kinds = {render::DecoyKind::kOddH};
    renderer.render(spec, img);
    found += det.detect(img).detected;
    found_loose += det_loose.detect(img).detected;
  }
  EXPECT_GE(found_loose, 3);  // the decoys the test is about are in the stream
  EXPECT_EQ(found, 0);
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
}

}  // namespace
}  // namespace shipland::vision
