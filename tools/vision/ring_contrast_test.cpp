// The global model check (5d, detector_pose.cpp model_check) on a ring darker than the H
// (DetectorParams::verify_ring_contrast_ratio): a ring 0.85 of the H's brightness on a bright pad
// ground is a helipad (a yellow helideck ring beside a white H); a ring barely brighter than the
// ground, or none, is not. Frames of the foreign generator (foreign_render.hpp), linear camera.
#include <cstdio>

#include <gtest/gtest.h>

#include "foreign_render.hpp"
#include "shipland/core/error.hpp"
#include "shipland/vision/detector.hpp"

namespace shipland::foreign {
namespace {

// Pad ground 170 DN, H 230 DN: the former threshold (H + ground) / 2 = 200 DN.
constexpr double kPad = 170.0, kH = 230.0;

// Detections of `n` frames at 2-4 helipad sizes (seeded poses, the same for every call) whose
// ring is painted at `ring_dn`.
int found(double ring_dn, const vision::DetectorParams& params, int n) {
  const CameraModel camera = CameraModel::paper_default();
  const HelipadGeometry pad;
  ForeignRenderer renderer(camera, pad, 1024);
  vision::Detector det(params, camera, vision::MlpClassifier::load(vision::MlpClassifier::default_path()));
  ForeignLook look;
  look.pad_bgr = cv::Scalar(kPad, kPad, kPad);
  look.h_bgr = cv::Scalar(kH, kH, kH);
  look.ring_bgr = cv::Scalar(ring_dn, ring_dn, ring_dn);
  Rng rng(23, 0);
  cv::Mat img;
  int hits = 0;
  for (int i = 0; i < n; ++i) {
    const Pose T = sample_pose(rng, camera, pad, 2.0, 4.0, 30.0, 0.4);
    renderer.render(T, look, ForeignCamera{}, rng, img);
    hits += det.detect(img).detected;
  }
  std::printf("ring %.0f DN (pad %.0f, H %.0f), ring ratio %.2f: %d of %d found\n", ring_dn, kPad, kH,
              params.verify_ring_contrast_ratio, hits, n);
  return hits;
}

constexpr int kFrames = 8;

TEST(RingContrast, RingAt085OfTheHIsFoundAndWasRejectedByTheHalfwayThreshold) {
  const double ring = 0.85 * kH;  // 195.5 DN: below (H + ground) / 2, 25 DN above the ground
  vision::DetectorParams params;
  EXPECT_EQ(found(ring, params, kFrames), kFrames);
  params.verify_ring_contrast_ratio = 0.5;  // the former rule: the ring against the H's threshold
  EXPECT_EQ(found(ring, params, kFrames), 0);
}

TEST(RingContrast, RingBarelyBrighterThanTheGroundOrNoRingIsRejected) {
  const vision::DetectorParams params;
  EXPECT_EQ(found(kPad + 0.1 * (kH - kPad), params, kFrames), 0);  // 6 DN above the ground
  EXPECT_EQ(found(kPad, params, kFrames), 0);                      // an H on the pad, no ring
}

TEST(RingContrast, RatioIsValidated) {
  vision::DetectorParams params;
  params.verify_ring_contrast_ratio = 1.5;
  EXPECT_THROW(params.check(), InputError);
  params.verify_ring_contrast_ratio = -0.1;
  EXPECT_THROW(params.check(), InputError);
  params.verify_ring_contrast_ratio = 0.25;
  EXPECT_NO_THROW(params.check());
}

}  // namespace
}  // namespace shipland::foreign
