// Checks that the comparison's peers are set up correctly: the tag scenes put the black square where
// the ground truth says, and the AprilTag and ArUco wrappers find a clean rendered tag with a small
// pose error in our deck frame (so a frame-convention slip or a wrong corner order would fail here).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <opencv2/aruco.hpp>
#include <opencv2/imgproc.hpp>

#include "peer_detectors.hpp"
#include "comparison.hpp"
#include "peer_targets.hpp"
#include "shipland/core/error.hpp"
#include "shipland/core/random.hpp"
#include "shipland/render/helipad_renderer.hpp"
#include "shipland/render/rasterizer.hpp"
#include "shipland/render/truth.hpp"
#include "shipland/vision/detector.hpp"
#include "shipland/vision/reconstruction.hpp"

namespace shipland::peers {
namespace {

constexpr double kSize = 0.19;

double bilinear(const cv::Mat& grey, const Vec2& p) {
  const int x0 = static_cast<int>(std::floor(p.x())), y0 = static_cast<int>(std::floor(p.y()));
  const double fx = p.x() - x0, fy = p.y() - y0;
  auto at = [&](int x, int y) { return static_cast<double>(grey.at<std::uint8_t>(y, x)); };
  return (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x0 + 1, y0)) + fy * ((1 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1));
}

TEST(PeerTargets, BitmapsHaveQuietZoneAndBlackBorder) {
  for (const TagBitmap& b : {apriltag36h11_bitmap(0), apriltag36h11_bitmap(17), aruco_bitmap(cv::aruco::DICT_6X6_250, 0)}) {
    ASSERT_EQ(b.cells, 10) << b.name;
    ASSERT_EQ(b.black_cells, 8) << b.name;
    int data_black = 0;
    for (int r = 0; r < b.cells; ++r)
      for (int c = 0; c < b.cells; ++c) {
        const int ring = std::min(std::min(r, c), std::min(b.cells - 1 - r, b.cells - 1 - c));
        if (ring == 0) {
          EXPECT_FALSE(b.is_black(c, r)) << b.name << " quiet zone at " << c << "," << r;
        } else if (ring == 1) {
          EXPECT_TRUE(b.is_black(c, r)) << b.name << " border at " << c << "," << r;
        } else {
          data_black += b.is_black(c, r);
        }
      }
    EXPECT_GT(data_black, 4) << b.name;
    EXPECT_LT(data_black, 32) << b.name;
  }
  EXPECT_THROW(apriltag36h11_bitmap(587), InputError);
  EXPECT_THROW(aruco_bitmap(cv::aruco::DICT_6X6_250, 250), InputError);
}

// The black square's edges lie on the ground-truth projection of the helipad square: at the truth
// edge the box-filtered image is half way between black and white, and 1.5 px to either side it is
// black inside and white outside. Seeded poses, both tags.
TEST(PeerTargets, BlackSquareEdgesMatchTruthProjection) {
  const CameraModel camera = CameraModel::paper_default();
  render::Rasterizer raster(camera);
  HelipadGeometry g;
  g.size_m = kSize;
  const TagLook look;
  Rng rng(5, 0);
  cv::Mat image, grey;
  for (const TagBitmap& b : {apriltag36h11_bitmap(0), aruco_bitmap(cv::aruco::DICT_6X6_250, 0)}) {
    const render::DeckScene scene = tag_scene(b, kSize, look, render::Rgb{62, 66, 70});
    for (int trial = 0; trial < 6; ++trial) {
      const Pose T_C_D = render::look_at_pad(rng.uniform(4.5, 7.0) * kSize, rng.uniform(0.0, 0.7),
                                             rng.uniform(-3.1, 3.1), rng.uniform(-3.1, 3.1));
      raster.render(T_C_D, scene, image);
      cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
      const render::GroundTruth truth = render::helipad_truth(camera, T_C_D, g);
      ASSERT_TRUE(truth.all_corners_in_image(camera, 10.0));
      const double mid = 0.5 * (look.black.luma() + look.white.luma());
      for (int k = 0; k < 4; ++k) {
        const Vec2 a = truth.corners_px[static_cast<std::size_t>(k)];
        const Vec2 c = truth.corners_px[static_cast<std::size_t>((k + 1) % 4)];
        const Vec2 centre = 0.25 * (truth.corners_px[0] + truth.corners_px[1] + truth.corners_px[2] + truth.corners_px[3]);
        Vec2 n(-(c - a).y(), (c - a).x());
        n.normalize();
        if (n.dot(centre - a) > 0) n = -n;  // outward
        for (double s : {0.3, 0.5, 0.7}) {
          const Vec2 p = a + s * (c - a);
          EXPECT_NEAR(bilinear(grey, p), mid, 22.0) << b.name << " edge " << k;
          EXPECT_GT(bilinear(grey, p + 1.5 * n), look.white.luma() - 8.0) << b.name;
          EXPECT_LT(bilinear(grey, p - 1.5 * n), look.black.luma() + 8.0) << b.name;
        }
      }
    }
  }
}

// The wrappers, on clean renders at 4 and 6 helipad sizes with seeded tilts and yaws: the right id,
// corners within 0.15 px (AprilTag) or 0.6 px (ArUco) of the truth, position error < 1% of the distance, angle error < 1.5 deg.
TEST(PeerDetectors, FindCleanTagsWithSmallPoseError) {
  const CameraModel camera = CameraModel::paper_default();
  render::Rasterizer raster(camera);
  HelipadGeometry g;
  g.size_m = kSize;
  const render::DeckScene april = tag_scene(apriltag36h11_bitmap(0), kSize, {}, render::Rgb{62, 66, 70});
  const render::DeckScene aruco = tag_scene(aruco_bitmap(cv::aruco::DICT_6X6_250, 0), kSize, {}, render::Rgb{62, 66, 70});
  AprilTagParams ap;
  ap.size_m = kSize;
  AprilTagDetector april_d2(camera, ap);
  ap.quad_decimate = 1.0;
  AprilTagDetector april_d1(camera, ap);
  ArucoParams rp;
  rp.size_m = kSize;
  ArucoDetector aruco_det(camera, rp);
  Rng rng(11, 0);
  cv::Mat image;
  int cases = 0;
  for (double sizes : {4.0, 6.0}) {
    for (int trial = 0; trial < 4; ++trial) {
      const Pose T_C_D = render::look_at_pad(sizes * kSize, rng.uniform(0.05, 0.75), rng.uniform(-3.1, 3.1),
                                             rng.uniform(-3.1, 3.1));
      const render::GroundTruth truth = render::helipad_truth(camera, T_C_D, g);
      ASSERT_TRUE(truth.all_corners_in_image(camera, 2.0));
      // Corner tolerance: AprilTag's edge-refined corners are within 0.1 px on exact renders (a
      // half-pixel convention slip gives 0.7 px); ArUco's cornerSubPix corners are 0.3-0.4 px off.
      struct Case {
        const render::DeckScene* scene;
        PeerDetector* det;
        double corner_tol_px;
      };
      for (const Case& cs : {Case{&april, &april_d2, 0.15}, Case{&april, &april_d1, 0.15}, Case{&aruco, &aruco_det, 0.6}}) {
        raster.render(T_C_D, *cs.scene, image);
        const PeerDetection d = cs.det->detect(image);
        ASSERT_TRUE(d.found) << cs.det->name() << " at " << sizes << " sizes: " << d.reason;
        EXPECT_EQ(d.id, 0) << cs.det->name();
        for (int k = 0; k < 4; ++k)
          EXPECT_LT((d.corners_px[static_cast<std::size_t>(k)] - truth.corners_px[static_cast<std::size_t>(k)]).norm(), cs.corner_tol_px)
              << cs.det->name() << " corner " << k << " at " << sizes << " sizes";
        const PoseDifference e = pose_difference(d.T_C_D, T_C_D);
        EXPECT_LT(e.translation_m / T_C_D.t.norm(), 0.01) << cs.det->name() << " at " << sizes << " sizes";
        EXPECT_LT(e.rotation_rad * 180.0 / M_PI, 1.5) << cs.det->name() << " at " << sizes << " sizes";
        ++cases;
      }
    }
  }
  EXPECT_EQ(cases, 24);
}

// Same conditions: in an effect condition the helipad image of the comparison is bit for bit the
// render stage's own frame (FrameRenderer), and the tag images share its scene and effects (the pixels
// far from the target are identical).
TEST(PeerConditions, HelipadFrameIsTheRenderStagesFrameAndTagsShareTheScene) {
  const CameraModel camera = CameraModel::paper_default();
  HelipadGeometry g;
  g.size_m = kSize;
  TargetRenderer renderer(camera, g, TagLook{});
  render::FrameRenderer reference(camera);
  for (const std::string& name : {std::string("moderate"), std::string("occlusion")}) {
    const Condition condition = condition_by_name(name);
    PoseRange range;
    range.count = 3;
    const std::vector<PoseSample> frames = sample_frames(range, condition, camera, kSize, 21);
    ASSERT_EQ(frames.size(), 3u);
    for (const PoseSample& f : frames) {
      ASSERT_TRUE(f.has_spec);
      cv::Mat ours, theirs, tag;
      const render::GroundTruth truth = renderer.render(Target::kHelipad, f, ours);
      const render::FrameResult ref = reference.render(f.spec, theirs);
      EXPECT_EQ(cv::norm(ours, theirs, cv::NORM_INF), 0.0) << name;
      EXPECT_NEAR(truth.occluded_fraction, ref.truth.occluded_fraction, 1e-12);
      renderer.render(Target::kAprilTag, f, tag);
      // Outside a disk of 1.6 S around the pad centre (the tag's 1.5 S quiet-zone square reaches
      // 1.07 S; margin for perspective and blur) the two images are the same: same scene, same
      // occluder, same noise.
      cv::Mat far_mask(ours.size(), CV_8UC1, cv::Scalar(255));
      Vec2 c;
      ASSERT_TRUE(camera.project(f.T_C_D.t, c));
      const double r_px = 1.6 * camera.fx_px / truth.distance_sizes;
      cv::circle(far_mask, cv::Point(static_cast<int>(c.x()), static_cast<int>(c.y())), static_cast<int>(r_px + 8), cv::Scalar(0), -1);
      cv::Mat diff;
      cv::absdiff(ours, tag, diff);
      cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
      double max_far = 0.0;
      cv::minMaxLoc(diff, nullptr, &max_far, nullptr, nullptr, far_mask);
      EXPECT_EQ(max_far, 0.0) << name;
      EXPECT_GT(cv::countNonZero(diff > 30), 100) << name << ": the tag should differ from the helipad";
    }
  }
  EXPECT_THROW(condition_by_name("foggy"), InputError);
}

TEST(PeerDetectors, RejectBadInput) {
  CameraModel camera = CameraModel::paper_default();
  AprilTagParams ap;
  ap.quad_decimate = 0.5;
  EXPECT_THROW(AprilTagDetector(camera, ap), InputError);
  ArucoParams rp;
  rp.size_m = -1.0;
  EXPECT_THROW(ArucoDetector(camera, rp), InputError);
  camera.distortion[0] = 0.1;
  EXPECT_THROW(ArucoDetector(camera, ArucoParams{}), InputError);
  AprilTagDetector det(CameraModel::paper_default(), AprilTagParams{});
  EXPECT_THROW(det.detect(cv::Mat()), InputError);
  const PeerDetection none = det.detect(cv::Mat(480, 640, CV_8UC3, cv::Scalar(90, 90, 90)));
  EXPECT_FALSE(none.found);
}

// vcont: frame 133 of the hard run's occlusion cell (`shipland_peers --paper-count 150 --no-long
// --conditions occlusion`, seed 1: the cell's key 5, seed 5001): 7.4 sizes, tilt 4.4 deg, half the H
// under a light-green blob. The ring fallback's 6 refined corners (one half of the H) predict the
// square's sides too poorly for 3 of the 4 to be measured; the pose rested on the H's half, the ring
// and one side: 4.66 deg off with a predicted sigma of 0.4-0.5 deg (NEES 124). With the sides
// measured again at the fitted pose (square_edges_at_pose) all 4 are found and the pose is 0.1 deg off.
TEST(PeerConditions, OcclusionFrame133TakesTheSquaresSidesMeasuredAtItsPose) {
  const CameraModel camera = CameraModel::paper_default();
  HelipadGeometry g;
  g.size_m = 0.19;
  const PoseRange paper{"paper", 2.0, 8.0, 45.0, 0.5, 134};
  const std::vector<PoseSample> frames = sample_frames(paper, condition_by_name("occlusion"), camera, g.size_m, 1 + 1000 * 5);
  ASSERT_EQ(frames.size(), 134u);
  TargetRenderer renderer(camera, g, TagLook{});
  cv::Mat img;
  const render::GroundTruth truth = renderer.render(Target::kHelipad, frames[133], img);
  vision::DetectorParams on, off;
  on.helipad.size_m = off.helipad.size_m = g.size_m;
  off.square_edges_at_pose = false;
  const auto mlp = vision::MlpClassifier::load(vision::MlpClassifier::default_path());
  const auto angle_deg = [&](const vision::Detection& d) {
    const double a = pose_difference(d.T_C_D, truth.T_C_D).rotation_rad;
    const double b = pose_difference(vision::rotated_180_about_deck_z(d.T_C_D), truth.T_C_D).rotation_rad;
    return std::min(a, b) * 180.0 / 3.14159265358979;
  };
  const vision::Detection before = vision::Detector(off, camera, mlp).detect(img);
  ASSERT_TRUE(before.detected);
  EXPECT_LT(before.square_edges_used, 4);
  EXPECT_GT(angle_deg(before), 2.0);
  const vision::Detection after = vision::Detector(on, camera, mlp).detect(img);
  ASSERT_TRUE(after.detected);
  EXPECT_EQ(after.square_edges_used, 4);
  EXPECT_LT(angle_deg(after), 0.3);
}

}  // namespace
}  // namespace shipland::peers
