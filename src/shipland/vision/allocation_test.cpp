// The detector allocates nothing per frame after warm-up (issue 5): heap allocations are counted
// by the replaced global operator new (shipland_allocation_counter) and, because OpenCV's
// cv::fastMalloc and Eigen call malloc directly, by a counting malloc in this test binary too.
// Frames: helipads over the paper's range and frames without a helipad.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <vector>

#include <opencv2/core.hpp>

#include "shipland/core/testing/allocation_counter.hpp"
#include "shipland/core/random.hpp"
#include "shipland/render/frame.hpp"
#include "shipland/render/helipad_renderer.hpp"
#include "shipland/vision/detector.hpp"
#include "shipland/vision/detector_impl.hpp"
#include "shipland/vision/testing/campaign_stream.hpp"

namespace shipland::vision {
namespace {

long allocations() { return shipland::testing::malloc_calls() + shipland::testing::heap_allocations(); }

std::vector<cv::Mat> frames(const CameraModel& camera, bool negative, bool sequence) {
  render::HelipadRenderer renderer(camera);
  HelipadGeometry pad;
  render::HelipadLook look = render::HelipadLook::paper();
  if (negative) look.h = look.ring = look.pad;
  std::vector<cv::Mat> out;
  for (int k = 0; k < 16; ++k) {
    const double s = k / 16.0;
    const double dist = sequence ? 5.0 + 0.5 * std::sin(2 * std::numbers::pi * s) : 2.5 + 5.5 * std::fmod(k * 0.618, 1.0);
    const double tilt = sequence ? 0.3 : 0.785 * std::fmod(k * 0.382, 1.0);
    const double az = sequence ? 1.0 + 0.1 * s : 2 * std::numbers::pi * std::fmod(k * 0.271, 1.0);
    cv::Mat img;
    renderer.render(render::look_at_pad(dist * pad.size_m, tilt, az, sequence ? 0.2 * s : 1.3 * k), pad, look, img);
    out.push_back(img);
  }
  return out;
}

// The paper's path (steps 1-5 with the refined pose). The robust pass of robust.cpp (bar-test
// marks, ring fallback), which runs whenever the paper's path finds nothing, is switched off here:
// it still allocates per frame (cv::fitEllipse in ring_fallback; vspeed4: compute_bar_bits no
// longer does, see the bar-marks test below).
Detector make_detector(const CameraModel& camera) {
  DetectorParams p;
  p.bar_marks_fallback = false;
  p.ring_fallback = false;
  return Detector(p, camera, MlpClassifier::load(MlpClassifier::default_path()));
}

// Whole detect() calls on frames without a helipad: steps 1-4 (zones, marks, blobs, their shapes).
TEST(DetectorAllocation, FramesWithoutHelipadAllocateNothingAfterWarmUp) {
  const CameraModel camera = CameraModel::paper_default();
  const std::vector<cv::Mat> images = frames(camera, true, false);
  Detector det = make_detector(camera);
  for (int pass = 0; pass < 2; ++pass)
    for (const cv::Mat& img : images) det.detect(img);  // warm-up: every buffer at its largest size
  int found = 0;
  const long before = allocations();
  for (const cv::Mat& img : images) found += det.detect(img).detected;
  EXPECT_EQ(allocations() - before, 0);
  EXPECT_EQ(found, 0);
}

// The robust pass on frames without a helipad, after two warm-up passes: its allocations, the
// frames detected (none may be) and the frames where the robust pass ran (at least half must).
// Default frames: the bare grey pads of frames(camera, true, false).
void expect_robust_pass_allocates_nothing(const DetectorParams& p, std::vector<cv::Mat> images = {}) {
  const CameraModel camera = CameraModel::paper_default();
  if (images.empty()) images = frames(camera, true, false);
  Detector det(p, camera, MlpClassifier::load(MlpClassifier::default_path()));
  for (int pass = 0; pass < 2; ++pass)
    for (const cv::Mat& img : images) det.detect(img);  // warm-up
  int found = 0, robust = 0;
  const long before = allocations();
  for (const cv::Mat& img : images) {
    const Detection d = det.detect(img);
    found += d.detected;
    robust += d.times.fallback_ms > 0;  // the robust pass ran on this frame
  }
  EXPECT_EQ(allocations() - before, 0);
  EXPECT_EQ(found, 0);
  EXPECT_GE(2 * robust, static_cast<int>(images.size()));
}

// vspeed4: the robust pass's bar-test marks (three bands, each with steps 4-5) on frames without
// a helipad, the ring fallback (cv::fitEllipse, which allocates inside OpenCV) still off.
TEST(DetectorAllocation, TheRobustPassBarMarksOnFramesWithoutHelipadAllocateNothingAfterWarmUp) {
  DetectorParams p;
  p.ring_fallback = false;
  expect_robust_pass_allocates_nothing(p);
}

// lead: the whole robust pass (bar-test marks, the ring fallback with our own ellipse fits, the
// square-outline hypothesis, the second marks threshold) on frames without a helipad. With
// cv::fitEllipse (RingEllipseFit::kOpenCv) the same frames allocate 3053 times in all (checked).
TEST(DetectorAllocation, TheWholeRobustPassWithTheConicEllipseFitAllocatesNothingAfterWarmUp) {
  DetectorParams p;
  p.ring_ellipse_fit = RingEllipseFit::kConic;
  expect_robust_pass_allocates_nothing(p);
}

TEST(DetectorAllocation, TheWholeRobustPassWithTheDirectEllipseFitAllocatesNothingAfterWarmUp) {
  DetectorParams p;
  p.ring_ellipse_fit = RingEllipseFit::kDirect;
  expect_robust_pass_allocates_nothing(p);
}

// lead: robust_eval's negatives (decks with decoys, seed 7), whose attempts run the robust pass at
// several decimations in one frame: bar_bits and the square hypothesis' masks were plain Mats that
// reallocated at each size change (bench BM_NoHelipad640x480: 0.5 allocations per frame).
TEST(DetectorAllocation, TheRobustPassOnDecoyDecksAllocatesNothingAfterWarmUp) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  Rng rng(7, 99);
  std::vector<cv::Mat> images;
  for (int n = 0; n < 24; ++n) {
    render::FrameSpec spec = testing::random_view_in(rng, 2.0, 10.0);
    spec.scene.helipad = false;
    spec.scene.decoys = 1 + static_cast<int>(rng.below(4));
    cv::Mat img;
    renderer.render(spec, img);
    images.push_back(img);
  }
  expect_robust_pass_allocates_nothing(DetectorParams{}, images);
}

// Steps 1-3 on helipad frames (real mark blobs, with holes) at every decimation, the level the
// classifier trainer uses.
TEST(DetectorAllocation, StepsOneToThreeOnHelipadFramesAllocateNothingAfterWarmUp) {
  const CameraModel camera = CameraModel::paper_default();
  const std::vector<cv::Mat> images = frames(camera, false, false);
  Detector det = make_detector(camera);
  std::vector<MarkBlob> blobs;
  blobs.reserve(4096);
  for (int pass = 0; pass < 2; ++pass)
    for (int d : {4, 2, 1})
      for (const cv::Mat& img : images) det.collect_mark_blobs(img, d, blobs);
  long n_blobs = 0;
  const long before = allocations();
  for (int d : {4, 2, 1})
    for (const cv::Mat& img : images) {
      det.collect_mark_blobs(img, d, blobs);
      n_blobs += static_cast<long>(blobs.size());
    }
  EXPECT_EQ(allocations() - before, 0);
  EXPECT_GE(n_blobs, 2L * 3 * static_cast<long>(images.size()));  // at least the H and the ring each time
}

// vspeed: whole detect() calls on helipad frames (steps 1-5: the edges, IPPE, the LM, the model
// check) over the paper's range, and tracking mode on a moving sequence (the model-based path and,
// where it fails, the ROI search).
TEST(DetectorAllocation, DetectedFramesAllocateNothingAfterWarmUp) {
  const CameraModel camera = CameraModel::paper_default();
  const std::vector<cv::Mat> images = frames(camera, false, false);
  Detector det = make_detector(camera);
  for (int pass = 0; pass < 2; ++pass)
    for (const cv::Mat& img : images) det.detect(img);
  int found = 0;
  const long before = allocations();
  for (const cv::Mat& img : images) found += det.detect(img).detected;
  EXPECT_EQ(allocations() - before, 0);
  EXPECT_EQ(found, static_cast<int>(images.size()));
}

// review13: far helipads (6-11.75 sizes) whose H strokes the marks' median erases at decimation 4,
// where the quick try runs step 3 again without the median (DetectorParams::quick_unfiltered_marks,
// vspeed11): the unfiltered marks have more and longer contours than the filtered ones, so the
// contour, hole and blob buffers must be at their largest after the warm-up of these frames too.
TEST(DetectorAllocation, TheQuickTrysUnfilteredRetryAllocatesNothingAfterWarmUp) {
  const CameraModel camera = CameraModel::paper_default();
  render::HelipadRenderer renderer(camera);
  HelipadGeometry pad;
  std::vector<cv::Mat> images;
  for (int k = 0; k < 24; ++k) {  // the poses of DetectorQuickTry.ThinMarksWithoutTheMedianAreFoundByTheQuickTry
    const double dist = 6.0 + 0.25 * k, tilt = 0.6 * std::fmod(k * 0.382, 1.0);
    cv::Mat img;
    renderer.render(render::look_at_pad(dist * pad.size_m, tilt, 2 * std::numbers::pi * std::fmod(k * 0.271, 1.0), 0.7 * k), pad,
                    render::HelipadLook::paper(), img);
    images.push_back(img);
  }
  Detector det = make_detector(camera);
  DetectorParams off;
  off.bar_marks_fallback = false;
  off.ring_fallback = false;
  off.quick_unfiltered_marks = false;
  Detector without(off, camera, MlpClassifier::load(MlpClassifier::default_path()));
  int by_retry = 0;  // found by the quick try only with the retry: the retry ran and was kept
  for (const cv::Mat& img : images) by_retry += det.detect(img).quick_try && !without.detect(img).quick_try;
  for (const cv::Mat& img : images) det.detect(img);  // second warm-up pass
  int found = 0;
  const long before = allocations();
  for (const cv::Mat& img : images) found += det.detect(img).detected;
  EXPECT_EQ(allocations() - before, 0);
  EXPECT_EQ(found, static_cast<int>(images.size()));
  std::printf("found by the quick try's retry: %d of %zu frames\n", by_retry, images.size());
  EXPECT_GE(by_retry, 3);
}

TEST(DetectorAllocation, TrackingAllocatesNothingAfterWarmUp) {
  const CameraModel camera = CameraModel::paper_default();
  const std::vector<cv::Mat> images = frames(camera, false, true);
  DetectorParams p;
  p.bar_marks_fallback = false;
  p.ring_fallback = false;
  p.tracking = true;
  Detector det(p, camera, MlpClassifier::load(MlpClassifier::default_path()));
  for (int pass = 0; pass < 2; ++pass)
    for (const cv::Mat& img : images) det.detect(img);
  int found = 0, by_model = 0;
  const long before = allocations();
  for (const cv::Mat& img : images) {
    const Detection d = det.detect(img);
    found += d.detected;
    by_model += d.model_tracked;
  }
  EXPECT_EQ(allocations() - before, 0);
  EXPECT_EQ(found, static_cast<int>(images.size()));
  EXPECT_GE(by_model, static_cast<int>(images.size()) - 2);
}

// lead: step 2's convex zone fill (fill_convex_hull, DetectorParams::zone_fill_convex) first on a
// short blob, then on blobs up to the image's full height: its scratch is sized to the image's
// height at its first use, so the taller blobs allocate nothing (it grew with the blob before).
TEST(DetectorAllocation, TheConvexZoneFillAllocatesNothingOnTallerBlobsAfterItsFirstUse) {
  cv::Mat dst(480, 640, CV_8UC1, cv::Scalar(0));
  const auto diamond = [](int cx, int cy, int r) {
    std::vector<cv::Point> poly;
    for (int k = 0; k < 4 * r; ++k) {  // a closed border, one vertex per row step
      const int q = k / r, t = k % r;
      const int dx[4] = {t, r - t, -t, -(r - t)}, dy[4] = {-(r - t), t, r - t, -t};
      poly.emplace_back(cx + dx[q], cy + dy[q]);
    }
    return poly;
  };
  const std::vector<cv::Point> small = diamond(320, 240, 10);
  std::vector<std::vector<cv::Point>> tall;
  for (int r : {60, 150, 239}) tall.push_back(diamond(320, 240, r));
  detail::HullScratch scratch;
  detail::fill_convex_hull(small, dst, 255, scratch);
  const long before = allocations();
  for (const auto& poly : tall) detail::fill_convex_hull(poly, dst, 255, scratch);
  EXPECT_EQ(allocations() - before, 0);
  EXPECT_EQ(dst.at<uchar>(1, 320), 255);  // the tallest diamond's top vertex row was filled
  EXPECT_EQ(dst.at<uchar>(240, 100), 255);
  EXPECT_EQ(dst.at<uchar>(10, 10), 0);    // outside every diamond
}

TEST(DetectorAllocation, TheCounterSeesAllocations) {
  const long before = allocations();
  cv::Mat m(100, 100, CV_8UC1);
  std::vector<int>* v = new std::vector<int>(10);
  EXPECT_GE(allocations() - before, 3);
  delete v;
  EXPECT_EQ(m.rows, 100);
}

}  // namespace
}  // namespace shipland::vision
