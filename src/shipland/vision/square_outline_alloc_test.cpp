// vsquare: the square-outline hypothesis (robust.cpp square_hypothesis) adds no heap allocation per
// frame after warm-up. The robust pass around it still allocates (allocation_test.cpp switches it
// off), so the hypothesis is measured as a difference: the same frames, the detector with and
// without it, every other setting equal. On frames where it runs and finds nothing (grey squares
// with a ring or an odd H under dirt, where the heliport would be) the rest of the detector does
// the same work either way, so the counts must be equal. Allocations are counted by the replaced
// global operator new and, for OpenCV's and Eigen's direct malloc calls, a counting malloc.
#include <gtest/gtest.h>

#include <cstdlib>
#include <vector>

#include <opencv2/core.hpp>

#include "shipland/core/random.hpp"
#include "shipland/core/testing/allocation_counter.hpp"
#include "shipland/render/frame.hpp"
#include "shipland/vision/detector.hpp"
#include "shipland/vision/testing/campaign_stream.hpp"

namespace shipland::vision {
namespace {

long allocations() { return shipland::testing::malloc_calls() + shipland::testing::heap_allocations(); }

struct Pass {
  long allocations = 0;
  long rejections = 0;  // candidates rejected at any level (the hypothesis's partial poses add to them)
  int found = 0;
};

Pass third_pass(bool square, const std::vector<cv::Mat>& images) {
  const CameraModel camera = CameraModel::paper_default();
  DetectorParams p;
  p.square_outline = square;
  Detector det(p, camera, MlpClassifier::load(MlpClassifier::default_path()));
  for (int pass = 0; pass < 2; ++pass)
    for (const cv::Mat& img : images) det.detect(img);  // warm-up: every buffer at its largest size
  Pass out;
  const long before = allocations();
  for (const cv::Mat& img : images) {
    const Detection d = det.detect(img);
    out.found += d.detected;
    for (const int r : d.rejections) out.rejections += r;
  }
  out.allocations = allocations() - before;
  return out;
}

TEST(SquareOutlineAllocation, TheHypothesisAllocatesNothingAfterWarmUp) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  Rng rng(44, 7);
  std::vector<cv::Mat> images;
  for (int n = 0; n < 16; ++n) {
    render::FrameSpec spec = testing::random_view_in(rng, 3.0, 6.0);
    spec.scene.helipad = false;
    spec.scene.decoys = 1;
    spec.scene.decoy_kinds = {render::DecoyKind::kLoneRing, render::DecoyKind::kLetterInRing, render::DecoyKind::kOddH};
    spec.scene.dirt_blobs = 6;
    cv::Mat img;
    renderer.render(spec, img);
    images.push_back(img);
  }
  const Pass off = third_pass(false, images), on = third_pass(true, images);
  EXPECT_EQ(on.found, 0);
  EXPECT_EQ(off.found, 0);
  EXPECT_GT(on.rejections, off.rejections);  // the hypothesis ran and tried poses
  EXPECT_EQ(on.allocations, off.allocations);
}

}  // namespace
}  // namespace shipland::vision
