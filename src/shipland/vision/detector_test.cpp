// Render-then-detect tests: the detector against the renderer's ground truth.
#include "shipland/vision/detector.hpp"
#include "shipland/vision/reconstruction.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "shipland/core/error.hpp"
#include "shipland/core/random.hpp"
#include "shipland/render/effects.hpp"
#include "shipland/render/helipad_renderer.hpp"
#include "shipland/render/frame.hpp"
#include "shipland/render/rasterizer.hpp"
#include "shipland/vision/detector_impl.hpp"
#include "shipland/vision/testing/campaign_stream.hpp"
#include "shipland/vision/testing/looks.hpp"
#include "shipland/vision/testing/scene_counts.hpp"
#include "shipland/vision/testing/truth_check.hpp"

namespace shipland::vision {
namespace {

using shipland::vision::testing::corner_error_px;

constexpr double kDeg = std::numbers::pi / 180.0;

struct Fixture {
  CameraModel camera = CameraModel::paper_default();
  HelipadGeometry pad;
  render::HelipadRenderer renderer{camera};
  MlpClassifier classifier = MlpClassifier::load(MlpClassifier::default_path());
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

PoseDifference pose_error_mod_180(const Pose& est, const Pose& truth) {
  const PoseDifference a = pose_difference(est, truth), b = pose_difference(rotated_180_about_deck_z(est), truth);
  return a.rotation_rad <= b.rotation_rad ? a : b;
}

struct GridStats {
  int total = 0, detected = 0;
  double max_corner_px = 0, max_pos_rel = 0, max_rot_deg = 0;
};

GridStats run_grid(const DetectorParams& params, const std::vector<double>& distances, const std::vector<double>& tilts_deg,
                   int yaws) {
  Fixture& f = fixture();
  Detector det(params, f.camera, f.classifier);
  cv::Mat img;
  GridStats s;
  for (double dist : distances)
    for (double tilt : tilts_deg)
      for (int k = 0; k < yaws; ++k) {
        const double az = 2 * std::numbers::pi * (k + 0.37) / yaws, roll = 2 * std::numbers::pi * (k * 0.61 + 0.13);
        const Pose T = render::look_at_pad(dist * f.pad.size_m, tilt * kDeg, az, roll);
        const auto truth = f.renderer.render(T, f.pad, render::HelipadLook::paper(), img);
        const Detection d = det.detect(img);
        ++s.total;
        if (!d.detected) {
          ADD_FAILURE() << "missed at " << dist << " sizes, tilt " << tilt << ", yaw step " << k << ": " << d.reason;
          continue;
        }
        ++s.detected;
        const PoseDifference e = pose_error_mod_180(d.T_C_D, truth.T_C_D);
        s.max_corner_px = std::max(s.max_corner_px, corner_error_px(d, truth));
        s.max_pos_rel = std::max(s.max_pos_rel, e.translation_m / truth.T_C_D.t.norm());
        s.max_rot_deg = std::max(s.max_rot_deg, e.rotation_rad / kDeg);
      }
  return s;
}

TEST(Detector, FindsTheHelipadOverThePapersRangeWithAccurateCornersAndPose) {
  // The paper's range: 2-8 helipad sizes, tilt 0-45 degrees, the yaw all around (clean renders).
  const GridStats s = run_grid(DetectorParams{}, {2.2, 3, 4, 5.5, 8}, {0, 15, 30, 45}, 8);
  EXPECT_GE(s.detected, static_cast<int>(std::ceil(0.995 * s.total)));
  EXPECT_LT(s.max_corner_px, 1.0);
  EXPECT_LT(s.max_pos_rel, 0.005);
  EXPECT_LT(s.max_rot_deg, 1.0);
  std::printf("grid: %d/%d detected, max corner error %.3f px, max position error %.3f%% of range, max angle error %.3f deg\n",
              s.detected, s.total, s.max_corner_px, 100 * s.max_pos_rel, s.max_rot_deg);
}

}  // namespace
}  // namespace shipland::vision

namespace shipland::vision {
namespace {

using testing::params_for;  // the looks' helipad files' settings (testing/looks.hpp)

TEST(Detector, OtherLooksAndPolaritiesFromTheirHelipadSettings) {
  Fixture& f = fixture();
  for (const auto& look : {render::HelipadLook::dark_on_light(), render::HelipadLook::helideck_green()}) {
    Detector det(params_for(look), f.camera, f.classifier);
    cv::Mat img;
    int found = 0, total = 0;
    for (double dist : {2.5, 4.0, 7.0})
      for (double tilt : {0.0, 20.0, 40.0})
        for (int k = 0; k < 4; ++k) {
          const Pose T = render::look_at_pad(dist * f.pad.size_m, tilt * kDeg, 1.1 + 1.6 * k, 0.7 * k);
          const auto truth = f.renderer.render(T, f.pad, look, img);
          const Detection d = det.detect(img);
          ++total;
          if (!d.detected) {
            ADD_FAILURE() << "missed at " << dist << " sizes, tilt " << tilt << ", k " << k << ": " << d.reason;
            continue;
          }
          ++found;
          EXPECT_LT(corner_error_px(d, truth), 1.0);
        }
    EXPECT_EQ(found, total);
  }
}

// lead: a helideck (its zone colour is not the deck's) with an occluder over a quarter of it: where
// the occluder reaches the pad's border, the marks beside it lie in a bay of the zone, which the
// paper's hole fill leaves out and the convex fill (zone_fill_convex, helideck_green.yaml) keeps.
TEST(Detector, AHelidecksConvexZoneFillKeepsTheMarksBesideAnOccluderOnItsBorder) {
  const render::HelipadLook look = render::HelipadLook::helideck_green();
  DetectorParams holes = params_for(look);
  holes.zone_fill_convex = false;
  DetectorParams hull = holes;
  hull.zone_fill_convex = true;
  const auto occluded = [&](render::FrameSpec& s) {
    s.scene.look = look;
    s.effects.occlusion_fraction = 0.25;
  };
  const auto before = testing::count_scenes(holes, 31, 60, occluded);
  const auto after = testing::count_scenes(hull, 31, 60, occluded);
  EXPECT_EQ(before.wrong, 0);
  EXPECT_EQ(after.wrong, 0);
  EXPECT_GE(after.correct, before.correct + 12) << before.correct << " -> " << after.correct;
}

// lead: a printed pad's ring is the H's ink (printed_dark.yaml: ring_contrast_ratio 0.5). Its deck
// is darker than its sheet, i.e. between sheet and ink: at the default 0.25 the global model check
// counted deck samples as ring, and a square odd H in a ring on a printed sheet at the image's
// border (robust_eval --look dark_on_light --seed 7, negative 251) was taken for the helipad with
// a pose tilted to make it the canonical H's shape. The file's settings refuse it; the default
// ratio without the ring's local ground (verify_ring_local_ground, below) is the control that the
// frame still exercises the rule; the default ratio with it refuses it too (measured).
TEST(Detector, APrintedPadsDeckDoesNotPassForItsRing) {
  Fixture& f = fixture();
  const render::HelipadLook look = render::HelipadLook::dark_on_light();
  render::FrameSpec spec = testing::robust_eval_negative(7, 251, testing::NegativeEffect::kNone);
  spec.scene.look = look;
  render::FrameRenderer renderer(f.camera);
  cv::Mat img;
  const auto r = renderer.render(spec, img);
  ASSERT_FALSE(r.decoys.empty());
  const DetectorParams file = params_for(look);
  DetectorParams default_ratio = file;
  default_ratio.verify_ring_contrast_ratio = 0.25;
  DetectorParams loose = default_ratio;
  loose.verify_ring_local_ground = false;
  const Detection d = Detector(file, f.camera, f.classifier).detect(img);
  EXPECT_FALSE(d.detected);
  EXPECT_FALSE(Detector(default_ratio, f.camera, f.classifier).detect(img).detected);
  EXPECT_TRUE(Detector(loose, f.camera, f.classifier).detect(img).detected)
      << "the control no longer reaches the ring threshold: pick another printed decoy frame";
}

// lead: a ring is a band brighter than the pad on both its sides (verify_ring_local_ground, the
// global model check). robust_eval --look helideck_green --seed 3, negative 1317: an odd H in a
// white ring on a green decoy pad beside grey deck patches, taken for the helipad with a tilted pose
// whose ring lies half over the patches: above the global ring threshold (0.26-0.33 of the H's
// contrast against 0.25; measured) but flat. Refused with the rule; accepted without it (the
// control). And seed 7's shadows frame 177: a shadow over the ring and the pad but not the H (the
// ring at 0.44 of the H's contrast; measured) is found with the rule, and refused by a global
// threshold of 0.5 instead (why the helideck keeps 0.25).
TEST(Detector, AGreyPatchBesideADecoyIsNotRingButAShadowedRingIs) {
  Fixture& f = fixture();
  const render::HelipadLook look = render::HelipadLook::helideck_green();
  const DetectorParams file = params_for(look);
  DetectorParams global_only = file;
  global_only.verify_ring_local_ground = false;
  DetectorParams half = global_only;  // the global threshold alone, at 0.5
  half.verify_ring_contrast_ratio = 0.5;
  render::FrameRenderer renderer(f.camera);
  cv::Mat img;
  render::FrameSpec spec = testing::robust_eval_negative(3, 1317, testing::NegativeEffect::kNone);
  spec.scene.look = look;
  ASSERT_FALSE(renderer.render(spec, img).decoys.empty());
  EXPECT_FALSE(Detector(file, f.camera, f.classifier).detect(img).detected);
  EXPECT_TRUE(Detector(global_only, f.camera, f.classifier).detect(img).detected)
      << "the control no longer reaches the ring's test: pick another helideck decoy frame";
  Rng rng(7, 100 + 3);  // robust_eval's shadows case
  for (int n = 0; n <= 177; ++n) spec = testing::random_view_in(rng, 3.0, 8.0);
  spec.scene.look = look;
  spec.scene.shadows = 2;
  const auto truth = renderer.render(spec, img).truth;
  const Detection d = Detector(file, f.camera, f.classifier).detect(img);
  ASSERT_TRUE(d.detected) << d.reason;
  EXPECT_LE(corner_error_px(d, truth), 0.05 * testing::side_px(truth));
  EXPECT_FALSE(Detector(half, f.camera, f.classifier).detect(img).detected) << "the shadow no longer dims the ring: pick another frame";
}

TEST(Detector, LensDistortionFromTheCalibrationIsModelled) {
  CameraModel cam = CameraModel::paper_default();
  cam.distortion = {-0.25, 0.12, 0.0005, -0.0004, 0.0};
  render::HelipadRenderer renderer(cam);
  const HelipadGeometry pad;
  Detector det(DetectorParams{}, cam, fixture().classifier);
  cv::Mat img;
  int found = 0;
  double worst = 0;
  for (int k = 0; k < 12; ++k) {
    // Off-centre views, where the distortion is largest.
    const Pose T0 = render::look_at_pad((3.0 + 0.3 * k) * pad.size_m, (10 + 3 * k) * kDeg, 0.5 * k, 0.3 * k);
    Pose T = T0;
    T.t += Vec3(0.06 * std::cos(k), 0.04 * std::sin(k), 0.0);
    const auto truth = renderer.render(T, pad, render::HelipadLook::paper(), img);
    const Detection d = det.detect(img);
    if (!d.detected) continue;
    ++found;
    worst = std::max(worst, corner_error_px(d, truth));
    EXPECT_LT(pose_error_mod_180(d.T_C_D, T).translation_m, 0.003 * T.t.norm()) << k;
  }
  EXPECT_EQ(found, 12);
  EXPECT_LT(worst, 1.0);
}

// A rendered deck scene without a helipad, or with a damaged/decoy one: any detection is false.
TEST(Detector, NoFalsePositivesOnNegativesAndDecoys) {
  Fixture& f = fixture();
  render::Rasterizer raster(f.camera);
  Detector det(DetectorParams{}, f.camera, f.classifier);
  Rng rng(77, 0);
  cv::Mat img;
  int false_positives = 0, total = 0;
  const render::HelipadLook look = render::HelipadLook::paper();
  for (int n = 0; n < 160; ++n) {
    render::DeckScene scene;
    scene.background = look.deck;
    render::DeckLayer grey{"pad", look.pad, {}};
    grey.add(render::DeckShape::rectangle(Vec2::Zero(), 0.5 * f.pad.size_m, 0.5 * f.pad.size_m));
    scene.layers.push_back(grey);
    render::DeckLayer marks{"marks", look.h, {}};
    const double S = f.pad.size_m;
    const int kind = n % 5;
    if (kind == 0) {  // an H without its ring
      const double yo = 0.15 * S, yi = 0.075 * S, xo = 0.2 * S, xc = 0.0375 * S;
      marks.add(render::DeckShape::rectangle(Vec2(0, 0.5 * (yo + yi)), xo, 0.5 * (yo - yi)));
      marks.add(render::DeckShape::rectangle(Vec2(0, -0.5 * (yo + yi)), xo, 0.5 * (yo - yi)));
      marks.add(render::DeckShape::rectangle(Vec2::Zero(), xc, yi));
    } else if (kind == 1) {  // a ring without its H
      marks.add(render::DeckShape::annulus(Vec2::Zero(), 0.36 * S, 0.42 * S));
    } else if (kind == 2) {  // a ring around a plus sign
      marks.add(render::DeckShape::annulus(Vec2::Zero(), 0.36 * S, 0.42 * S));
      marks.add(render::DeckShape::rectangle(Vec2::Zero(), 0.2 * S, 0.04 * S));
      marks.add(render::DeckShape::rectangle(Vec2(0, 0.12 * S), 0.04 * S, 0.08 * S));
      marks.add(render::DeckShape::rectangle(Vec2(0, -0.12 * S), 0.04 * S, 0.08 * S));
    } else if (kind == 3) {  // a ring around a square frame
      marks.add(render::DeckShape::annulus(Vec2::Zero(), 0.36 * S, 0.42 * S));
      marks.add(render::DeckShape::rectangle(Vec2(0, 0.17 * S), 0.2 * S, 0.03 * S));
      marks.add(render::DeckShape::rectangle(Vec2(0, -0.17 * S), 0.2 * S, 0.03 * S));
      marks.add(render::DeckShape::rectangle(Vec2(0.17 * S, 0), 0.03 * S, 0.14 * S));
      marks.add(render::DeckShape::rectangle(Vec2(-0.17 * S, 0), 0.03 * S, 0.14 * S));
    } else {  // random bars
      for (int k = 0; k < 4; ++k)
        marks.add(render::DeckShape::rectangle(Vec2((k % 2 ? 1 : -1) * 0.22 * S, (k / 2 ? 1 : -1) * 0.22 * S),
                                               rng.uniform(0.03, 0.2) * S, rng.uniform(0.02, 0.06) * S, rng.uniform(0, 3)));
    }
    scene.layers.push_back(marks);
    const Pose T = render::look_at_pad(rng.uniform(2.5, 8.0) * S, rng.uniform(0, 45) * kDeg, rng.uniform(0, 6.3), rng.uniform(0, 6.3));
    raster.render(T, scene, img);
    ++total;
    false_positives += det.detect(img).detected;
  }
  // Random pixels: no crash, no detection.
  cv::RNG noise(5);
  for (int n = 0; n < 20; ++n) {
    img.create(480, 640, CV_8UC3);
    noise.fill(img, cv::RNG::UNIFORM, 0, 256);
    if (n % 2) cv::GaussianBlur(img, img, cv::Size(0, 0), 1.0 + n * 0.3);
    ++total;
    false_positives += det.detect(img).detected;
  }
  EXPECT_EQ(false_positives, 0) << "of " << total;
}

TEST(Detector, TrackingKeepsYawContinuousWithoutMirrorFlipsNearFrontoParallel) {
  // The helipad turning through a full circle 5 sizes below a camera tilted only 2-4 degrees, where
  // both the tilt mirror and the 180-degree symmetry are ambiguous.
  Fixture& f = fixture();
  DetectorParams p;
  p.tracking = true;
  Detector det(p, f.camera, f.classifier);
  cv::Mat img;
  Pose previous;
  bool have_previous = false;
  int found = 0, flips = 0;
  double worst_deg = 0;
  for (int k = 0; k < 90; ++k) {
    const double yaw = 2 * std::numbers::pi * k / 90;
    const Pose T = render::look_at_pad(5.0 * f.pad.size_m, (3.0 + std::sin(0.3 * k)) * kDeg, 0.4, yaw);
    f.renderer.render(T, f.pad, render::HelipadLook::paper(), img);
    const Detection d = det.detect(img);
    if (!d.detected) continue;
    ++found;
    worst_deg = std::max(worst_deg, pose_error_mod_180(d.T_C_D, T).rotation_rad / kDeg);
    if (have_previous) flips += pose_difference(d.T_C_D, previous).rotation_rad > 15 * kDeg;
    previous = d.T_C_D;
    have_previous = true;
  }
  EXPECT_EQ(found, 90);
  EXPECT_EQ(flips, 0);
  EXPECT_LT(worst_deg, 2.0);
}

TEST(Detector, ImageOfTheWrongSizeOrTypeIsAnInputError) {
  Fixture& f = fixture();
  Detector det(DetectorParams{}, f.camera, f.classifier);
  EXPECT_THROW(det.detect(cv::Mat(240, 320, CV_8UC3, cv::Scalar::all(0))), InputError);
  EXPECT_THROW(det.detect(cv::Mat(480, 640, CV_8UC1, cv::Scalar::all(0))), InputError);
  EXPECT_THROW(det.detect(cv::Mat()), InputError);
  DetectorParams bad;
  bad.opening_kernel_px = 4;
  EXPECT_THROW(Detector(bad, f.camera, f.classifier), InputError);
}

TEST(Detector, ThePapersReconstructionIsCoarserThanTheRefinedPose) {
  Fixture& f = fixture();
  DetectorParams paper;
  paper.pose_method = PoseMethod::kPaper;
  const GridStats refined = run_grid(DetectorParams{}, {3, 5}, {10, 35}, 4);
  const GridStats coarse = run_grid(paper, {3, 5}, {10, 35}, 4);
  EXPECT_EQ(coarse.detected, coarse.total);
  EXPECT_LT(coarse.max_pos_rel, 0.1);  // the paper's method still finds the helipad roughly
  EXPECT_LT(refined.max_rot_deg, coarse.max_rot_deg);
  (void)f;
}

}  // namespace
}  // namespace shipland::vision

// ---- Pose accuracy (vpose): the covariance against Monte Carlo and against the truth ----
namespace shipland::vision {
namespace {

// The pose error as the covariance's perturbation (t_C_D + dt, R <- Exp(dtheta) R), modulo the H's
// 180-degree turn.
Eigen::Matrix<double, 6, 1> pose_error_vector(const Pose& est, const Pose& truth) {
  const Pose e180 = rotated_180_about_deck_z(est);
  const Pose& e = pose_difference(est, truth).rotation_rad <= pose_difference(e180, truth).rotation_rad ? est : e180;
  Eigen::Matrix<double, 6, 1> v;
  v.head<3>() = e.t - truth.t;
  const Eigen::AngleAxisd aa(e.R * truth.R.transpose());
  v.tail<3>() = aa.angle() * aa.axis();
  return v;
}

render::EffectParams sensor_noise(double read_dn, double shot_dn) {
  render::EffectParams p;
  p.read_noise_dn = read_dn;
  p.shot_noise_dn = shot_dn;
  return p;
}

TEST(DetectorPose, CovarianceMatchesTheScatterOverNoiseDrawsOfOneView) {
  // One view, many sensor-noise draws: the sample covariance of the estimates against the mean
  // predicted covariance, per degree of freedom (the edges' sigma comes from the fit's own scatter).
  Fixture& f = fixture();
  Detector det(DetectorParams{}, f.camera, f.classifier);
  render::Effects fx;
  cv::Mat clean, img;
  for (const double tilt_deg : {10.0, 35.0}) {
    const Pose T = render::look_at_pad(5.0 * f.pad.size_m, tilt_deg * kDeg, 0.8, 0.4);
    f.renderer.render(T, f.pad, render::HelipadLook::paper(), clean);
    const int trials = 120;
    Eigen::Matrix<double, 6, Eigen::Dynamic> err(6, trials);
    Mat6 predicted = Mat6::Zero();
    int n = 0;
    Rng rng(51, static_cast<std::uint64_t>(tilt_deg));
    for (int i = 0; i < trials; ++i) {
      clean.copyTo(img);
      fx.apply(sensor_noise(4.0, 4.0), img, rng);
      const Detection d = det.detect(img);
      if (!d.detected) continue;
      err.col(n++) = pose_error_vector(d.T_C_D, T);
      predicted += d.covariance;
    }
    ASSERT_GE(n, trials - 2);
    predicted /= n;
    const Eigen::Matrix<double, 6, 1> mean = err.leftCols(n).rowwise().mean();
    const Eigen::MatrixXd centred = err.leftCols(n).colwise() - mean;
    const Mat6 sample = centred * centred.transpose() / (n - 1);
    for (int k = 0; k < 6; ++k) {
      const double ratio = std::sqrt(sample(k, k) / predicted(k, k));
      std::printf("tilt %.0f deg, dof %d: sample sd %.3g, predicted %.3g, ratio %.2f\n", tilt_deg, k,
                  std::sqrt(sample(k, k)), std::sqrt(predicted(k, k)), ratio);
      EXPECT_GT(ratio, 0.6) << "tilt " << tilt_deg << " dof " << k;
      EXPECT_LT(ratio, 1.5) << "tilt " << tilt_deg << " dof " << k;
    }
  }
}

TEST(DetectorPose, NormalisedErrorAgainstTheTruthIsConsistentOverManyViews) {
  // NEES e^T P^-1 e of detections against the truth over random views with sensor noise: chi-square
  // with 6 degrees of freedom if the covariance is honest (mean 6; 5% above 12.59). (With motion
  // blur the covariance is about 2x optimistic: docs/vision.md "Pose accuracy".)
  Fixture& f = fixture();
  Detector det(DetectorParams{}, f.camera, f.classifier);
  render::Effects fx;
  cv::Mat img;
  Rng rng(52, 0);
  double sum = 0;
  int n = 0, above = 0, views = 0;
  for (int i = 0; i < 150; ++i) {
    const double dist = rng.uniform(3.0, 8.0), tilt = rng.uniform(0.0, 45.0) * kDeg;
    const Pose T = render::look_at_pad(dist * f.pad.size_m, tilt, rng.uniform(0, 2 * std::numbers::pi),
                                       rng.uniform(0, 2 * std::numbers::pi));
    f.renderer.render(T, f.pad, render::HelipadLook::paper(), img);
    fx.apply(sensor_noise(rng.uniform(1.0, 5.0), rng.uniform(1.0, 5.0)), img, rng);
    ++views;
    const Detection d = det.detect(img);
    if (!d.detected) continue;
    const Eigen::Matrix<double, 6, 1> e = pose_error_vector(d.T_C_D, T);
    const double nees = e.dot(d.covariance.ldlt().solve(e));
    sum += nees;
    above += nees > 12.59;
    ++n;
  }
  ASSERT_GE(n, static_cast<int>(0.95 * views));
  const double mean = sum / n;
  std::printf("NEES over %d views: mean %.2f (6 expected), %.1f%% above the 95%% quantile\n", n, mean, 100.0 * above / n);
  EXPECT_GT(mean, 3.0);
  EXPECT_LT(mean, 9.0);
  EXPECT_LT(static_cast<double>(above) / n, 0.15);
}

}  // namespace
}  // namespace shipland::vision

namespace shipland::vision {
namespace {

// vfast: the zone-first search (params.zone_first) finds the helipad inside the zone's box and
// gives the corners the whole-image search gives (same decimation, aligned boxes), up to sub-pixel
// differences where the box cuts the filters' borders.
TEST(Detector, ZoneFirstSearchFindsWhatTheWholeImageSearchFinds) {
  Fixture& f = fixture();
  DetectorParams pz;
  pz.zone_first = true;
  Detector whole(DetectorParams{}, f.camera, f.classifier), zoned(pz, f.camera, f.classifier);
  cv::Mat img;
  int n = 0, by_zone = 0;
  double max_diff_px = 0;
  for (double dist : {3.0, 6.0, 12.0})
    for (double tilt : {0.0, 30.0})
      for (int k = 0; k < 6; ++k) {
        const Pose T = render::look_at_pad(dist * f.pad.size_m, tilt * kDeg, 2 * std::numbers::pi * (k + 0.2) / 6, 1.1 * k);
        const auto truth = f.renderer.render(T, f.pad, render::HelipadLook::paper(), img);
        const Detection a = whole.detect(img), b = zoned.detect(img);
        ASSERT_TRUE(a.detected && b.detected) << dist << " sizes, tilt " << tilt << ", k " << k << ": " << b.reason;
        ++n;
        by_zone += b.zone_first;
        EXPECT_LT(corner_error_px(b, truth), 1.0);
        for (int c = 0; c < 4; ++c)
          max_diff_px = std::max(max_diff_px, (a.corners_px[static_cast<std::size_t>(c)] - b.corners_px[static_cast<std::size_t>(c)]).norm());
      }
  EXPECT_EQ(by_zone, n);  // every frame found inside a zone box, none by the fallback
  EXPECT_LT(max_diff_px, 0.5);
}

}  // namespace
}  // namespace shipland::vision

// ---- vspeed: the model-based tracking (params.track_by_model) ----
namespace shipland::vision {
namespace {

// A moving approach from the render stage with known truth: the helipad drifts, turns and comes
// closer (7 -> 3 sizes, tilt 10-35 degrees, 1.5 degrees of yaw per frame). Tracking mode must find
// every frame, almost all by the model-based path, with the accuracy of a fresh search on the same
// frame, no tilt-mirror flip and a continuous yaw.
TEST(DetectorTracking, ModelBasedTrackingFollowsAMovingApproachWithTheAccuracyOfAFullSearch) {
  Fixture& f = fixture();
  DetectorParams pt;
  pt.tracking = true;
  Detector tracker(pt, f.camera, f.classifier), fresh(DetectorParams{}, f.camera, f.classifier);
  cv::Mat img;
  Pose previous;
  const int n = 80;
  int found = 0, by_model = 0, flips = 0;
  double worst_corner_px = 0, worst_fresh_px = 0, worst_yaw_step_deg = 0;
  for (int k = 0; k < n; ++k) {
    const double s = static_cast<double>(k) / n;
    const Pose T = render::look_at_pad((7.0 - 4.0 * s) * f.pad.size_m, (10.0 + 25.0 * s) * kDeg, 0.5 + 0.6 * s,
                                       1.5 * kDeg * k);
    const auto truth = f.renderer.render(T, f.pad, render::HelipadLook::paper(), img);
    const Detection d = tracker.detect(img);
    ASSERT_TRUE(d.detected) << "frame " << k << ": " << d.reason;
    ++found;
    by_model += d.model_tracked;
    EXPECT_EQ(d.model_tracked, d.decimation == 0);
    worst_corner_px = std::max(worst_corner_px, corner_error_px(d, truth));
    const Detection e = fresh.detect(img);
    ASSERT_TRUE(e.detected);
    worst_fresh_px = std::max(worst_fresh_px, corner_error_px(e, truth));
    if (k > 0) {
      const double step = pose_difference(d.T_C_D, previous).rotation_rad / kDeg;
      flips += step > 15.0;
      worst_yaw_step_deg = std::max(worst_yaw_step_deg, step);
    }
    previous = d.T_C_D;
  }
  EXPECT_EQ(found, n);
  EXPECT_GE(by_model, n - 2);  // the first frame is a full search
  EXPECT_EQ(flips, 0);
  EXPECT_LT(worst_yaw_step_deg, 4.0);
  EXPECT_LT(worst_corner_px, std::max(0.3, 1.5 * worst_fresh_px));
}

// The model-based path must not keep a helipad that is gone: after a tracked sequence, frames
// without it (a plain pad, then the deck scene without a pad) give no detection.
TEST(DetectorTracking, ModelBasedTrackingLetsGoWhenTheHelipadIsGone) {
  Fixture& f = fixture();
  DetectorParams pt;
  pt.tracking = true;
  Detector tracker(pt, f.camera, f.classifier);
  cv::Mat img;
  render::HelipadLook blank = render::HelipadLook::paper();
  blank.h = blank.ring = blank.pad;
  int tracked = 0, false_positives = 0;
  for (int k = 0; k < 30; ++k) {
    const Pose T = render::look_at_pad(5.0 * f.pad.size_m, 20.0 * kDeg, 0.3, 0.02 * k);
    const bool gone = k >= 10 && k % 2 == 0;  // the marks vanish on every second frame after the tenth
    f.renderer.render(T, f.pad, gone ? blank : render::HelipadLook::paper(), img);
    const Detection d = tracker.detect(img);
    if (gone) false_positives += d.detected;
    else tracked += d.detected;
  }
  EXPECT_EQ(false_positives, 0);
  EXPECT_EQ(tracked, 20);
}

// ---- villum: the marks' second threshold (params.marks_upper_split) ----

// A zone of four grey levels (deck 128, patches 160, pad 198, marks 230: what decimation 4 sees of
// a pad at 2x illumination): Otsu's three classes put the threshold below the pad; the upper
// split separates the pad from the marks. A marks class that is one population is not split.
TEST(MarksThreshold, UpperSplitSeparatesThePadFromTheMarksInAFourLevelZone) {
  std::array<int, 256> h{};
  const auto bump = [&](int centre, int count) {
    for (int d = -2; d <= 2; ++d) h[static_cast<std::size_t>(centre + d)] += count / 5;
  };
  bump(128, 6000);
  bump(160, 900);
  bump(198, 1800);
  bump(230, 450);
  const int t = detail::marks_threshold(h.data(), 15);
  EXPECT_LT(t, 196);  // the failure: the pad's ground would be a mark
  const int s = detail::marks_upper_split(h.data(), t, 15);
  EXPECT_GE(s, 200);  // pixels > s are marks: the pad spans 196-200, the marks 228-232
  EXPECT_LT(s, 228);
  // Ground and marks alone: the threshold is already right, the class above it one population.
  std::array<int, 256> g{};
  for (int d = -2; d <= 2; ++d) {
    g[static_cast<std::size_t>(128 + d)] += 1600;
    g[static_cast<std::size_t>(235 + d)] += 400;
  }
  const int tg = detail::marks_threshold(g.data(), 15);
  EXPECT_GT(tg, 135);
  EXPECT_LT(tg, 230);
  EXPECT_EQ(detail::marks_upper_split(g.data(), tg, 15), -1);
}

// Render scenes at 1.5x and 2x illumination (the frames of tools/vision/illumination_sweep, seed 7:
// the same draws): without the second threshold the detector misses some of the first 40
// (the camera's shoulder brings the pad to 173-198 DN, a fourth grey level in the zone), with it
// it finds all, each with its corners within 5% of the square.
TEST(MarksThreshold, BrightIlluminationFramesAreFoundWithTheSecondThreshold) {
  Fixture& f = fixture();
  render::FrameRenderer renderer(f.camera);
  DetectorParams without;
  without.marks_upper_split = false;
  without.square_outline = false;  // vsquare: the square-outline hypothesis finds these frames too (by the pad's outline)
  Detector with_split(DetectorParams{}, f.camera, f.classifier), no_split(without, f.camera, f.classifier);
  cv::Mat img;
  for (double gain : {1.5, 2.0}) {
    Rng rng(7, 300);
    int found = 0, found_without = 0;
    constexpr int kFrames = 40;
    for (int n = 0; n < kFrames; ++n) {
      render::FrameSpec spec = testing::random_view_between(rng, 3.0, 8.0);
      spec.effects.illumination = gain;
      const auto r = renderer.render(spec, img);
      const Detection d = with_split.detect(img);
      if (d.detected) {
        EXPECT_LE(corner_error_px(d, r.truth), 0.05 * testing::side_px(r.truth)) << "gain " << gain << " frame " << n;
        ++found;
      }
      found_without += no_split.detect(img).detected;
    }
    EXPECT_EQ(found, kFrames) << "gain " << gain;
    EXPECT_LE(found_without, kFrames - 2) << "gain " << gain;
  }
}

}  // namespace
}  // namespace shipland::vision

// ---- vspeed3: the ladder's finer level searches the coarse level's marks box first ----
namespace shipland::vision {
namespace {

// Far, tilted helipads whose H the coarsest level (4 at 640 x 480) cannot resolve: the next level
// finds most of them in the box of the coarse level's mark blobs (two attempts, not three; measured
// 25 of 28), with corners as accurate as elsewhere.
TEST(DetectorLadder, AFarHelipadIsFoundInTheCoarseLevelsMarksBox) {
  Fixture& f = fixture();
  Detector det(DetectorParams{}, f.camera, f.classifier);
  cv::Mat img;
  int frames = 0, finer = 0, in_box = 0;
  for (double dist : {8.0, 10.0, 12.0})
    for (double tilt : {35.0, 45.0})
      for (int k = 0; k < 6; ++k) {
        const Pose T = render::look_at_pad(dist * f.pad.size_m, tilt * kDeg, 2 * std::numbers::pi * (k + 0.3) / 6, 0.9 * k);
        const auto truth = f.renderer.render(T, f.pad, render::HelipadLook::paper(), img);
        const Detection d = det.detect(img);
        ++frames;
        ASSERT_TRUE(d.detected) << dist << " sizes, tilt " << tilt << ", k " << k << ": " << d.reason;
        EXPECT_LT(corner_error_px(d, truth), 1.0);
        if (d.decimation < 4) {
          ++finer;
          in_box += d.attempts == 2;
        }
      }
  std::printf("ladder: %d frames, %d found finer than the coarsest level, %d of them in the marks box\n", frames, finer, in_box);
  EXPECT_GE(finer, 12);
  EXPECT_GE(4 * in_box, 3 * finer);  // most in the box (the rest by the whole level, as before)
}

}  // namespace
}  // namespace shipland::vision

// ---- vspeed4: the quick first try (one row per block, the paper's path, clean poses only) ----
namespace shipland::vision {
namespace {

// Over the paper's range, most frames are found by the quick try, with corners as accurate as
// without it; a frame the quick try does not keep gets exactly the result it gets without it.
TEST(DetectorQuickTry, MostFramesAreFoundQuicklyTheRestAsWithoutIt) {
  Fixture& f = fixture();
  DetectorParams off;
  off.quick_first_try = false;
  Detector with(DetectorParams{}, f.camera, f.classifier), without(off, f.camera, f.classifier);
  cv::Mat img;
  int frames = 0, quick = 0;
  for (int k = 0; k < 24; ++k) {
    const double dist = 2.5 + 5.5 * std::fmod(k * 0.618, 1.0), tilt = 0.785 * std::fmod(k * 0.382, 1.0);
    const Pose T = render::look_at_pad(dist * f.pad.size_m, tilt, 2 * std::numbers::pi * std::fmod(k * 0.271, 1.0), 1.3 * k);
    const auto truth = f.renderer.render(T, f.pad, render::HelipadLook::paper(), img);
    const Detection a = with.detect(img), b = without.detect(img);
    ++frames;
    ASSERT_TRUE(a.detected && b.detected) << "frame " << k << ": " << a.reason << " / " << b.reason;
    EXPECT_FALSE(b.quick_try);
    EXPECT_LT(corner_error_px(a, truth), 0.5) << "frame " << k;
    if (a.quick_try) {
      ++quick;
      EXPECT_EQ(a.decimation, 4);
      EXPECT_LE(a.reprojection_rms_px, DetectorParams{}.quick_max_corner_rms_px);
    } else {
      EXPECT_EQ(a.T_C_D.t, b.T_C_D.t) << "frame " << k;
      EXPECT_EQ(a.decimation, b.decimation);
    }
  }
  std::printf("quick try: %d of %d frames\n", quick, frames);
  EXPECT_GE(4 * quick, 3 * frames);
}

// vspeed5: far helipads whose marks the quick try at decimation 4 sees too small skip the full run
// there (DetectorParams::quick_skip_when_too_small): found at decimation 2 with one attempt less,
// as accurately as without the skip.
// (vspeed11: without quick_unfiltered_marks, which finds some of these frames at decimation 4.)
TEST(DetectorQuickTry, MarksTooSmallForTheQuickTrySkipTheFullRunAtThatDecimation) {
  Fixture& f = fixture();
  DetectorParams on;
  on.quick_unfiltered_marks = false;
  DetectorParams off = on;
  off.quick_skip_when_too_small = false;
  Detector with(on, f.camera, f.classifier), without(off, f.camera, f.classifier);
  cv::Mat img;
  int skipped = 0;
  for (int k = 0; k < 12; ++k) {  // H diagonals ~40-70 px at 640 x 480
    const double dist = 9.0 + 0.5 * k, tilt = 0.6 * std::fmod(k * 0.382, 1.0);
    const Pose T = render::look_at_pad(dist * f.pad.size_m, tilt, 2 * std::numbers::pi * std::fmod(k * 0.271, 1.0), 0.7 * k);
    const auto truth = f.renderer.render(T, f.pad, render::HelipadLook::paper(), img);
    const Detection a = with.detect(img), b = without.detect(img);
    ASSERT_TRUE(a.detected && b.detected) << "frame " << k << ": " << a.reason << " / " << b.reason;
    EXPECT_FALSE(b.quick_skipped);
    EXPECT_LT(corner_error_px(a, truth), 0.5) << "frame " << k;
    EXPECT_LT(corner_error_px(b, truth), 0.5) << "frame " << k;
    if (a.quick_skipped) {
      ++skipped;
      EXPECT_FALSE(a.quick_try);
      EXPECT_EQ(a.decimation, 2) << "frame " << k;  // the next finer level, not the skipped one
    } else {
      EXPECT_EQ(a.T_C_D.t, b.T_C_D.t) << "frame " << k;
    }
  }
  std::printf("full run skipped after the quick try: %d of 12 frames\n", skipped);
  EXPECT_GE(skipped, 6);
}

// review13: with the defaults (quick_unfiltered_marks on), the skip still happens where the
// quick try's unfiltered retry finds nothing either, and such frames are found as accurately.
TEST(DetectorQuickTry, MarksTooSmallForTheQuickTryAndItsRetryStillSkipTheFullRun) {
  Fixture& f = fixture();
  Detector with(DetectorParams{}, f.camera, f.classifier);
  cv::Mat img;
  int skipped = 0;
  for (int k = 0; k < 12; ++k) {  // the frames of the test above
    const double dist = 9.0 + 0.5 * k, tilt = 0.6 * std::fmod(k * 0.382, 1.0);
    const Pose T = render::look_at_pad(dist * f.pad.size_m, tilt, 2 * std::numbers::pi * std::fmod(k * 0.271, 1.0), 0.7 * k);
    const auto truth = f.renderer.render(T, f.pad, render::HelipadLook::paper(), img);
    const Detection a = with.detect(img);
    ASSERT_TRUE(a.detected) << "frame " << k << ": " << a.reason;
    EXPECT_LT(corner_error_px(a, truth), 0.5) << "frame " << k;
    if (a.quick_skipped) {
      ++skipped;
      EXPECT_EQ(a.decimation, 2) << "frame " << k;
    }
  }
  std::printf("full run skipped after the quick try and its retry: %d of 12 frames\n", skipped);
  EXPECT_GE(skipped, 6);  // 7 of 12 when written (review14 S5: not merely one)
}

// vspeed11: far helipads (6-11.75 sizes, H diagonals ~52-103 px at 640 x 480) where the marks'
// 3 x 3 median erases parts of the H's strokes (2-3 working px at decimation 4): the quick try's
// second step 3 without the median (DetectorParams::quick_unfiltered_marks) finds them at
// decimation 4 (5 of these 24 frames when written; without it they are found at decimation 2 in
// the marks' box), as accurately; every other frame gets exactly the result it gets without it.
TEST(DetectorQuickTry, ThinMarksWithoutTheMedianAreFoundByTheQuickTry) {
  Fixture& f = fixture();
  DetectorParams off;
  off.quick_unfiltered_marks = false;
  Detector with(DetectorParams{}, f.camera, f.classifier), without(off, f.camera, f.classifier);
  cv::Mat img;
  int gained = 0, frames = 0;
  for (int k = 0; k < 24; ++k) {
    const double dist = 6.0 + 0.25 * k, tilt = 0.6 * std::fmod(k * 0.382, 1.0);
    const Pose T = render::look_at_pad(dist * f.pad.size_m, tilt, 2 * std::numbers::pi * std::fmod(k * 0.271, 1.0), 0.7 * k);
    const auto truth = f.renderer.render(T, f.pad, render::HelipadLook::paper(), img);
    const Detection a = with.detect(img), b = without.detect(img);
    ++frames;
    ASSERT_TRUE(a.detected && b.detected) << "frame " << k << ": " << a.reason << " / " << b.reason;
    EXPECT_LT(corner_error_px(a, truth), 0.5) << "frame " << k;
    EXPECT_LT(corner_error_px(b, truth), 0.5) << "frame " << k;
    if (a.quick_try && !b.quick_try) {
      ++gained;
      EXPECT_EQ(a.decimation, 4) << "frame " << k;
      EXPECT_EQ(b.decimation, 2) << "frame " << k;  // without it: the marks' box at decimation 2
      EXPECT_LT(a.attempts, b.attempts) << "frame " << k;  // one attempt instead of two
    } else {
      EXPECT_EQ(a.quick_try, b.quick_try) << "frame " << k;
      EXPECT_EQ(a.T_C_D.t, b.T_C_D.t) << "frame " << k;
      EXPECT_EQ(a.decimation, b.decimation) << "frame " << k;
    }
  }
  std::printf("thin marks found by the quick try without the median: %d of %d frames\n", gained, frames);
  EXPECT_GE(gained, 3);
}

}  // namespace
}  // namespace shipland::vision

// ---- vbias: range bias under a non-linear camera response (the ring's dilation sign, the
// square's edge bias) ----
namespace shipland::vision {
namespace {

struct RangeBias {
  double mean_range_error_pct = 0;  // mean signed (|t_est| - |t_true|) / |t_true|, %
  double mean_square_bias_px = 0;   // mean Detection::square_edge_bias_px
  int found = 0;
};

// The first kFrames views of tools/vision/illumination_sweep (seed 7: render scenes at 3-8 sizes,
// tilt 0-45 deg, any yaw) at one gain.
RangeBias range_bias_at(double gain, const DetectorParams& params, int frames) {
  Fixture& f = fixture();
  render::FrameRenderer renderer(f.camera);
  Detector det(params, f.camera, f.classifier);
  Rng rng(7, 300);
  cv::Mat img;
  RangeBias out;
  for (int n = 0; n < frames; ++n) {
    render::FrameSpec spec = testing::random_view_between(rng, 3.0, 8.0);
    spec.effects.illumination = gain;
    const auto r = renderer.render(spec, img);
    const Detection d = det.detect(img);
    if (!d.detected || corner_error_px(d, r.truth) > 0.05 * testing::side_px(r.truth)) continue;
    ++out.found;
    out.mean_range_error_pct += 100.0 * (d.T_C_D.t.norm() - r.truth.T_C_D.t.norm()) / r.truth.T_C_D.t.norm();
    out.mean_square_bias_px += d.square_edge_bias_px;
  }
  if (out.found > 0) {
    out.mean_range_error_pct /= out.found;
    out.mean_square_bias_px /= out.found;
  }
  return out;
}

// The H and the ring alone (no square sides): the marks' fitted dilation (-0.18 px at 0.3x, the
// marks look thinner; +0.05 px at 2x) must not change the ring's mean radius. With the inner
// circle's dilation of the wrong sign the range was off by -0.07% at 0.3x and +0.03% at 2x
// (illumination_sweep --no-square-edges, 200 frames); now +0.002% at both.
TEST(RangeBias, TheMarksDilationDoesNotChangeTheRingsScale) {
  DetectorParams p;
  p.use_square_edges = false;
  for (double gain : {0.3, 2.0}) {
    const RangeBias b = range_bias_at(gain, p, 30);
    EXPECT_EQ(b.found, 30) << "gain " << gain;
    EXPECT_LT(std::abs(b.mean_range_error_pct), 0.015) << "gain " << gain;
  }
}

// With the square's sides: at 2x the pad (198 DN) against the deck (132 DN) lies on the response's
// shoulder, so its anti-aliased sides move toward the deck, 0.094 px by the render's response
// (averaged over the pixel phase). Fitted undilated that was a range bias of -0.076% (the pad
// looked larger); with the square's edge bias it is fitted (+0.10 px) and the range is unbiased.
// At 1x (the linear part) the fitted bias is near zero.
TEST(RangeBias, TheSquaresEdgeBiasTakesUpTheResponsesShiftAtTwiceTheLight) {
  const RangeBias b2 = range_bias_at(2.0, DetectorParams{}, 30);
  EXPECT_EQ(b2.found, 30);
  EXPECT_LT(std::abs(b2.mean_range_error_pct), 0.015);
  EXPECT_GT(b2.mean_square_bias_px, 0.06);
  EXPECT_LT(b2.mean_square_bias_px, 0.14);
  DetectorParams undilated;
  undilated.estimate_square_edge_bias = false;
  EXPECT_LT(range_bias_at(2.0, undilated, 30).mean_range_error_pct, -0.04);  // the former model's bias
  const RangeBias b1 = range_bias_at(1.0, DetectorParams{}, 30);
  EXPECT_EQ(b1.found, 30);
  EXPECT_LT(std::abs(b1.mean_range_error_pct), 0.01);
  EXPECT_LT(std::abs(b1.mean_square_bias_px), 0.03);
}

// lead: the printed pad (dark ink on a light sheet, the sheet against a darker floor) under 3 px
// motion blur. Blur through the response moves every step across its path and not along it; with
// one scalar edge bias for the square, the difference between its sides across and along the blur
// became tilt: angle RMS 0.35 deg, mean NEES 458 (robust_eval --look dark_on_light --cases blur_3px,
// seed 7, 200 frames; 0.017 deg and 2.1 with the square's share of the marks' anisotropy). Here 30
// views, blur in any direction: angle RMS 0.012 deg, mean NEES 2.0 (chi-square 6 if the covariance
// is honest), the square's anisotropy 0.13 px with it; 0.26 deg and NEES 280 with the former model
// (the control).
struct BlurAccuracy {
  double angle_rms_deg = 0, mean_nees = 0, mean_square_anisotropy_px = 0;
  int found = 0;
};

BlurAccuracy printed_pad_under_blur(const DetectorParams& params, int frames) {
  Fixture& f = fixture();
  render::FrameRenderer renderer(f.camera);
  Detector det(params, f.camera, f.classifier);
  Rng rng(7, 310);
  cv::Mat img;
  BlurAccuracy out;
  for (int n = 0; n < frames; ++n) {
    render::FrameSpec spec = testing::random_view_between(rng, 3.0, 8.0);
    spec.scene.look = render::HelipadLook::dark_on_light();
    spec.effects.motion_blur_px = 3.0;
    spec.effects.motion_blur_angle_rad = rng.uniform(0, std::numbers::pi);
    const auto r = renderer.render(spec, img);
    const Detection d = det.detect(img);
    if (!d.detected || corner_error_px(d, r.truth) > 0.05 * testing::side_px(r.truth)) continue;
    ++out.found;
    out.angle_rms_deg += std::pow(testing::angle_error_deg(d, r.truth), 2);
    out.mean_nees += testing::nees(d, r.truth);
    out.mean_square_anisotropy_px += d.square_edge_bias_anisotropy_px;
  }
  if (out.found > 0) {
    out.angle_rms_deg = std::sqrt(out.angle_rms_deg / out.found);
    out.mean_nees /= out.found;
    out.mean_square_anisotropy_px /= out.found;
  }
  return out;
}

TEST(RangeBias, TheSquaresSidesTakeTheMarksBlurOnThePrintedPad) {
  // The pose's bias against the samples' own noise: without the lines' shared errors in the
  // covariance (pose_line_systematic_from_fit), which widen it where the sides disagree (the
  // control's NEES 280 -> 40 with them).
  DetectorParams p = testing::params_for(render::HelipadLook::dark_on_light());
  p.pose_line_systematic_from_fit = false;
  const BlurAccuracy with = printed_pad_under_blur(p, 30);
  EXPECT_EQ(with.found, 30);
  EXPECT_LT(with.angle_rms_deg, 0.05);
  EXPECT_LT(with.mean_nees, 12.0);
  EXPECT_GT(with.mean_nees, 0.5);  // not bought by a covariance inflated tenfold (review13 S6)
  EXPECT_GT(with.mean_square_anisotropy_px, 0.05);  // the square's bias is direction-dependent
  DetectorParams scalar = p;
  scalar.square_edge_bias_anisotropic = false;
  const BlurAccuracy without = printed_pad_under_blur(scalar, 30);
  EXPECT_GT(without.angle_rms_deg, 0.15);  // the former model's tilt
  EXPECT_GT(without.mean_nees, 50.0);
  // review14 S5: the same bounds with the defaults, where the lines' shared errors widen the
  // covariance: review13 S6's guard (not a covariance inflated tenfold) for the configuration
  // users run.
  const BlurAccuracy defaults = printed_pad_under_blur(testing::params_for(render::HelipadLook::dark_on_light()), 30);
  std::printf("printed pad under blur, defaults: found %d, angle RMS %.4f deg, mean NEES %.2f\n", defaults.found, defaults.angle_rms_deg,
              defaults.mean_nees);
  EXPECT_EQ(defaults.found, 30);
  EXPECT_LT(defaults.angle_rms_deg, 0.05);
  EXPECT_LT(defaults.mean_nees, 12.0);
  EXPECT_GT(defaults.mean_nees, 0.5);
}

}  // namespace
}  // namespace shipland::vision

// ---- vbias: the wrong pose of the contaminated stream Rng(21, 5) ----
namespace shipland::vision {
namespace {

// partial_pose_test's contaminated render scenes (6 dirt blobs, 3-8 sizes, tilt 0-45 deg, any yaw)
// at seed 21, where frame 49 gave a wrong pose on main 4a37f75 with and without the partial pose
// (corners 22.6 px off on a 203 px square, range +3.8%): the ring fallback's pose had the H's
// inner edges under dirt, and the ring's inner circle carried its dilation normal reversed, so a
// dilation moved both ring circles outward like a larger scale; the LM slid along that direction
// to a fitted dilation of 0.61 px (chi2/dof 14.9) where every edge and 5d sample still agreed.
// With the inner circle's normal right (collect_ring_edges) the ring's width fixes the dilation
// and its mean radius the scale.
TEST(RangeBias, NoWrongPoseInTheContaminatedStreamOfSeed21) {
  Fixture& f = fixture();
  render::FrameRenderer renderer(f.camera);
  DetectorParams without_partial;
  without_partial.partial_pose = false;
  without_partial.verify_dark_is_covered = false;
  for (const DetectorParams& p : {DetectorParams{}, without_partial}) {
    Detector det(p, f.camera, f.classifier);
    Rng rng(21, 5);
    cv::Mat img;
    int correct = 0, wrong = 0;
    for (int i = 0; i < 60; ++i) {
      render::FrameSpec spec = testing::random_view_in(rng, 3.0, 8.0);
      spec.scene.dirt_blobs = 6;
      const auto r = renderer.render(spec, img);
      const Detection d = det.detect(img);
      if (!d.detected) continue;
      if (corner_error_px(d, r.truth) <= 0.05 * testing::side_px(r.truth)) ++correct;
      else ADD_FAILURE() << "wrong pose in frame " << i << " (partial pose " << p.partial_pose << ")", ++wrong;
    }
    EXPECT_EQ(wrong, 0);
    EXPECT_GE(correct, p.partial_pose ? 18 : 12);  // measured 22 and 15
  }
}

// lead: robust_eval --per-case 100 --seed 3, occlusion frame 5 (the case's stream Rng(3, 106)):
// a dark bar across the H's leg and two square sides; the LM fitted the square's sides a 2.1 px
// edge bias and the pose 7% of the pad off (corners 13 px of 177). The bias gate refuses it; with
// the gate and vcont's chi2 limit off (checked here) the same frame is the wrong pose.
TEST(SquareBiasGate, TheOccludedFrameOfSeed3IsNoWrongPose) {
  Fixture& f = fixture();
  render::FrameRenderer renderer(f.camera);
  DetectorParams no_gate;
  no_gate.max_square_edge_bias_px = 1e9;
  no_gate.verify_ring_shape = false;  // vcont: the ring's shape check refuses this pose too
  no_gate.verify_max_chi2_per_dof = 0;  // vcont's chi2 limit refuses the frame too (chi2/dof 6.6)
  for (const DetectorParams& p : {DetectorParams{}, no_gate}) {
    Detector det(p, f.camera, f.classifier);
    Rng rng(3, 106);
    render::FrameSpec spec;
    for (int i = 0; i <= 5; ++i) spec = testing::random_view_in(rng, 3.0, 8.0);
    spec.effects.occlusion_fraction = 0.25;
    cv::Mat img;
    const auto r = renderer.render(spec, img);
    const Detection d = det.detect(img);
    const bool wrong = d.detected && corner_error_px(d, r.truth) > 0.05 * testing::side_px(r.truth);
    EXPECT_EQ(wrong, p.max_square_edge_bias_px > 1e8) << "square bias " << d.square_edge_bias_px << " px";
  }
}

}  // namespace
}  // namespace shipland::vision
