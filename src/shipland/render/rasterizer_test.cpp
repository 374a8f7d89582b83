// Geometric exactness and anti-aliasing of the clean helipad renderer, measured on the images
// themselves with code independent of the renderer's internals.
#include <cmath>
#include <numbers>
#include <vector>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "shipland/core/random.hpp"
#include "shipland/render/helipad_renderer.hpp"
#include "shipland/render/rasterizer.hpp"
#include "shipland/render/scene_builder.hpp"

namespace shipland::render {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

/// Grey look (all channels equal) so that one channel carries the whole signal.
HelipadLook grey_look() {
  HelipadLook l;
  l.deck = {60, 60, 60};
  l.pad = {128, 128, 128};
  l.h = {235, 235, 235};
  l.ring = {235, 235, 235};
  return l;
}

/// An image line a + s d (d unit), fitted to points by total least squares.
struct Line {
  Vec2 point;
  Vec2 dir;
};

Line fit_line(const std::vector<Vec2>& pts) {
  Vec2 mean = Vec2::Zero();
  for (const auto& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  Eigen::Matrix2d C = Eigen::Matrix2d::Zero();
  for (const auto& p : pts) C += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(C);
  return {mean, es.eigenvectors().col(1)};
}

Vec2 intersect(const Line& a, const Line& b) {
  Eigen::Matrix2d M;
  M.col(0) = a.dir;
  M.col(1) = -b.dir;
  const Vec2 st = M.partialPivLu().solve(b.point - a.point);
  return a.point + st.x() * a.dir;
}

/// Measures the straight edge between image points a and b from the pixel values alone: along each
/// pixel column (for a mostly horizontal edge) or row crossing its middle half, the edge position
/// is the start of a window plus the summed normalised coverage of the window's pixels (exact for
/// area-coverage anti-aliasing of a straight edge). `in` and `out` are the values on the two sides.
std::vector<Vec2> measure_edge(const cv::Mat& img, Vec2 a, Vec2 b, double in, double out) {
  std::vector<Vec2> pts;
  const bool horizontal = std::abs(b.x() - a.x()) >= std::abs(b.y() - a.y());
  if (!horizontal) {  // work in transposed coordinates: scan along x for each row
    std::swap(a.x(), a.y());
    std::swap(b.x(), b.y());
  }
  const auto value = [&](int major, int minor) {  // major: scan position along the edge
    const int u = horizontal ? major : minor, v = horizontal ? minor : major;
    return static_cast<double>(img.at<cv::Vec3b>(v, u)[1]);
  };
  if (a.x() > b.x()) std::swap(a, b);
  const double len = b.x() - a.x();
  constexpr int kHalf = 4;
  for (int m = static_cast<int>(std::ceil(a.x() + 0.25 * len)); m <= std::floor(a.x() + 0.75 * len); ++m) {
    const double cross = a.y() + (m - a.x()) / len * (b.y() - a.y());  // rough crossing, only for the window
    const int lo = static_cast<int>(std::lround(cross)) - kHalf, hi = lo + 2 * kHalf;
    double sum = 0.0;
    for (int k = lo; k <= hi; ++k) sum += (value(m, k) - out) / (in - out);
    const bool inside_high = std::abs(value(m, hi) - in) < std::abs(value(m, lo) - in);
    const double pos = inside_high ? (hi + 0.5) - sum : (lo - 0.5) + sum;
    pts.push_back(horizontal ? Vec2(m, pos) : Vec2(pos, m));
  }
  return pts;
}

/// Fits each edge of the closed polygon `corners` (truth pixels, used only to place the windows)
/// and returns the corners measured as intersections of consecutive fitted edges.
std::vector<Vec2> measured_polygon(const cv::Mat& img, const std::vector<Vec2>& corners, double in, double out) {
  const int n = static_cast<int>(corners.size());
  std::vector<Line> lines;
  for (int i = 0; i < n; ++i) lines.push_back(fit_line(measure_edge(img, corners[i], corners[(i + 1) % n], in, out)));
  std::vector<Vec2> measured;
  for (int i = 0; i < n; ++i) measured.push_back(intersect(lines[(i + n - 1) % n], lines[i]));
  return measured;
}

TEST(HelipadRenderer, CornersMeasuredFromEdgesMatchTruthWithin005PxRms) {
  const CameraModel cam = CameraModel::paper_default();
  HelipadRenderer renderer(cam);
  HelipadGeometry pad;  // canonical, 0.19 m
  const HelipadLook look = grey_look();
  Rng rng(2026, 1);
  cv::Mat img;
  double sq_sum = 0.0, h_sum = 0.0;
  int sq_n = 0, h_n = 0, cases = 0;
  double worst = 0.0;
  while (cases < 12) {
    // Random pose of the paper's range: 3.5-7 sizes, tilt to 40 deg, any azimuth and image roll,
    // the centre pushed off the principal point by a random translation.
    Pose T = look_at_pad(rng.uniform(3.5, 7.0) * pad.size_m, rng.uniform(0, 40) * kDeg, rng.uniform(-3.2, 3.2),
                         rng.uniform(-3.2, 3.2));
    T.t += Vec3(rng.uniform(-0.03, 0.03), rng.uniform(-0.03, 0.03), 0);
    const GroundTruth truth = renderer.render(T, pad, look, img);
    if (!truth.all_corners_in_image(cam, 12.0)) continue;
    ++cases;
    const std::vector<Vec2> sq(truth.corners_px.begin(), truth.corners_px.end());
    const auto sq_meas = measured_polygon(img, sq, look.pad.g, look.deck.g);
    for (int i = 0; i < 4; ++i) {
      const double e2 = (sq_meas[i] - sq[i]).squaredNorm();
      sq_sum += e2;
      worst = std::max(worst, std::sqrt(e2));
      ++sq_n;
    }
    const std::vector<Vec2> h(truth.h_corners_px.begin(), truth.h_corners_px.end());
    const auto h_meas = measured_polygon(img, h, look.h.g, look.pad.g);
    for (int i = 0; i < 12; ++i) {
      const double e2 = (h_meas[i] - h[i]).squaredNorm();
      h_sum += e2;
      worst = std::max(worst, std::sqrt(e2));
      ++h_n;
    }
  }
  const double sq_rms = std::sqrt(sq_sum / sq_n), h_rms = std::sqrt(h_sum / h_n);
  RecordProperty("square_rms_px", std::to_string(sq_rms));
  RecordProperty("h_rms_px", std::to_string(h_rms));
  std::printf("edge-fitted corners vs truth: square %.4f px RMS, H %.4f px RMS, worst %.4f px\n", sq_rms, h_rms, worst);
  EXPECT_LT(sq_rms, 0.05);
  EXPECT_LT(h_rms, 0.05);
}

TEST(HelipadRenderer, ChannelSumsEqualAnalyticAreasWhenFrontoParallel) {
  // Fronto-parallel: image area = deck area x (f / z)^2 exactly. Each colour in its own channel.
  const CameraModel cam = CameraModel::paper_default();
  HelipadRenderer renderer(cam);
  HelipadGeometry pad;
  HelipadLook look;
  look.deck = {0, 0, 0};
  look.pad = {0, 0, 100};   // blue channel: pad minus marks
  look.h = {0, 200, 0};     // green: the H
  look.ring = {200, 0, 0};  // red: the ring
  Rng rng(5);
  cv::Mat img, cov;
  for (int k = 0; k < 8; ++k) {
    const double z = rng.uniform(4.0, 8.0) * pad.size_m;
    Pose T = look_at_pad(z, 0.0, 0.0, rng.uniform(-3.2, 3.2));
    T.t.x() += rng.uniform(-0.01, 0.01);  // sub-pixel and larger offsets, still in the image
    T.t.y() += rng.uniform(-0.01, 0.01);
    const auto truth = renderer.render(T, pad, look, img, &cov);
    ASSERT_TRUE(truth.all_corners_in_image(cam, 1.0));
    const double px2_per_m2 = (cam.fx_px / z) * (cam.fy_px / z);
    const cv::Scalar sums = cv::sum(img);  // B, G, R
    const double a_sq = pad.size_m * pad.size_m * px2_per_m2;
    const double a_h = pad.h_area_m2() * px2_per_m2, a_ring = pad.ring_area_m2() * px2_per_m2;
    // 8-bit rounding adds at most 0.5 per edge pixel, and its errors average out: 1e-4 relative.
    EXPECT_NEAR(sums[2] / 200.0, a_ring, 1e-4 * a_ring) << "ring, case " << k;
    EXPECT_NEAR(sums[1] / 200.0, a_h, 1e-4 * a_h) << "H, case " << k;
    EXPECT_NEAR(sums[0] / 100.0, a_sq - a_h - a_ring, 2e-4 * a_sq) << "pad, case " << k;
    EXPECT_NEAR(cv::sum(cov)[0], a_sq, 1e-6 * a_sq);
    EXPECT_NEAR(renderer.last_stats().pad_area_px, a_sq, 1e-6 * a_sq);
    EXPECT_DOUBLE_EQ(truth.visible_fraction, 1.0);
  }
}

/// Reference value of one pixel by brute force: n x n sub-pixel samples, each undistorted exactly by
/// the camera, cast onto the deck and classified with HelipadGeometry's own membership tests.
double reference_pixel(const CameraModel& cam, const Pose& T_C_D, const HelipadGeometry& g, const HelipadLook& l,
                       int u, int v, int n) {
  const Mat3 R_D_C = T_C_D.R.transpose();
  const Vec3 cam_D = -(R_D_C * T_C_D.t);
  double sum = 0.0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const Vec2 uv(u - 0.5 + (i + 0.5) / n, v - 0.5 + (j + 0.5) / n);
      const Vec3 ray_D = R_D_C * cam.ray_from_pixel(uv);
      const double s = -cam_D.z() / ray_D.z();
      const Vec3 p = cam_D + s * ray_D;
      double value = l.deck.g;
      if (g.on_h(p.x(), p.y())) value = l.h.g;
      else if (g.on_ring(p.x(), p.y())) value = l.ring.g;
      else if (g.on_square(p.x(), p.y())) value = l.pad.g;
      sum += value;
    }
  return sum / (n * n);
}

TEST(HelipadRenderer, MatchesBruteForceSupersamplingWithStrongDistortion) {
  CameraModel cam = CameraModel::paper_default();
  cam.fx_px = cam.fy_px = 500.0;  // wide angle, so that distortion matters across the pad
  cam.distortion = {-0.28, 0.09, 0.0012, -0.0007, 0.0};
  HelipadRenderer renderer(cam);
  HelipadGeometry pad;
  const HelipadLook look = grey_look();
  Rng rng(99);
  cv::Mat img;
  double sum2 = 0.0, worst = 0.0;
  int n = 0, cases = 0;
  while (cases < 4) {
    Pose T = look_at_pad(rng.uniform(1.5, 3.0) * pad.size_m, rng.uniform(0, 35) * kDeg, rng.uniform(-3.2, 3.2),
                         rng.uniform(-3.2, 3.2));
    T.t += Vec3(rng.uniform(-0.08, 0.08), rng.uniform(-0.06, 0.06), 0);  // pad towards the distorted edges
    const auto truth = renderer.render(T, pad, look, img);
    if (!truth.all_corners_in_image(cam, 3.0)) continue;
    ++cases;
    // Test pixels near edges (value strictly between levels) and random ones.
    int tested = 0;
    for (int attempt = 0; attempt < 200000 && tested < 60; ++attempt) {
      const int u = static_cast<int>(rng.below(cam.width_px)), v = static_cast<int>(rng.below(cam.height_px));
      const int val = img.at<cv::Vec3b>(v, u)[1];
      const bool edge = val != 60 && val != 128 && val != 235;
      if (!edge && attempt % 50 != 0) continue;
      const double ref = reference_pixel(cam, T, pad, look, u, v, 48);
      const double d = val - ref;
      sum2 += d * d;
      worst = std::max(worst, std::abs(d));
      ++n;
      ++tested;
    }
  }
  const double rms = std::sqrt(sum2 / n);
  std::printf("distorted camera vs 48x48 supersampled reference: RMS %.3f, worst %.3f grey levels (%d px)\n", rms,
              worst, n);
  // The 48 x 48 reference itself errs by up to ~contrast/48 = 3.7 levels at an edge, ~1 RMS.
  EXPECT_LT(rms, 1.5);
  EXPECT_LT(worst, 5.0);
}

TEST(HelipadRenderer, GroundTruthOfLookAtPad) {
  const CameraModel cam = CameraModel::paper_default();
  HelipadGeometry pad;
  for (double tilt_deg : {0.0, 10.0, 30.0, 45.0}) {
    const Pose T = look_at_pad(1.0, tilt_deg * kDeg, 0.7, -0.4);
    const auto truth = helipad_truth(cam, T, pad);
    EXPECT_NEAR(truth.tilt_deg(), tilt_deg, 1e-9);
    EXPECT_NEAR(truth.distance_sizes, 1.0 / pad.size_m, 1e-9);
    Vec2 centre;
    ASSERT_TRUE(cam.project(T * Vec3::Zero(), centre));
    EXPECT_NEAR(centre.x(), cam.cx_px, 1e-9);
    EXPECT_NEAR(centre.y(), cam.cy_px, 1e-9);
  }
  // Straight above, image top toward deck forward: the +x corners are at the top of the image and
  // the +y (starboard) corners at the right.
  const auto truth = helipad_truth(cam, look_at_pad(1.0, 0.0), pad);
  EXPECT_LT(truth.corners_px[0].y(), cam.cy_px);  // (+S/2, +S/2)
  EXPECT_GT(truth.corners_px[0].x(), cam.cx_px);
  EXPECT_GT(truth.corners_px[2].y(), cam.cy_px);  // (-S/2, -S/2)
  EXPECT_LT(truth.corners_px[2].x(), cam.cx_px);
}

TEST(HelipadRenderer, VisibleFractionWhenThePadLeavesTheImage) {
  const CameraModel cam = CameraModel::paper_default();
  HelipadGeometry pad;
  // Fronto-parallel at 1 m: the pad is 248 px wide. Shift it right until its centre is on the
  // image's right border: half of it is then outside.
  Pose T = look_at_pad(1.0, 0.0);
  const double half_width_m = (cam.width_px / 2.0) / cam.fx_px;  // metres at z = 1
  T.t.x() += half_width_m;
  const auto truth = helipad_truth(cam, T, pad);
  EXPECT_NEAR(truth.visible_fraction, 0.5, 1.0 / 64);
  EXPECT_TRUE(truth.positive);
  T.t.x() += 1.0;  // far out of view
  const auto gone = helipad_truth(cam, T, pad);
  EXPECT_EQ(gone.visible_fraction, 0.0);
  EXPECT_FALSE(gone.positive);
}

TEST(HelipadRenderer, ColourPresetsAndNoReallocation) {
  const CameraModel cam = CameraModel::paper_default().resized(1920, 1080);
  HelipadRenderer renderer(cam);
  HelipadGeometry pad;
  pad.size_m = 13.0;  // a frigate's deck seen from 60 m
  cv::Mat img;
  const Pose T = look_at_pad(60.0, 20 * kDeg, 0.3, 0.1);
  renderer.render(T, pad, HelipadLook::helideck_green(), img);
  ASSERT_EQ(img.cols, 1920);
  ASSERT_EQ(img.rows, 1080);
  const auto* data = img.data;
  const cv::Mat first = img.clone();
  const auto truth = renderer.render(T, pad, HelipadLook::helideck_green(), img);
  EXPECT_EQ(img.data, data);                         // buffer reused
  EXPECT_EQ(cv::norm(img, first, cv::NORM_INF), 0);  // deterministic
  // The ring is yellow: sample a point on the ring's centre line, projected.
  const double r = 0.5 * (pad.ring_inner_m() + pad.ring_outer_m());
  Vec2 uv;
  ASSERT_TRUE(cam.project(T * Vec3(0, r, 0), uv));
  const auto px = img.at<cv::Vec3b>(static_cast<int>(std::lround(uv.y())), static_cast<int>(std::lround(uv.x())));
  EXPECT_EQ(px[2], 232);  // R
  EXPECT_EQ(px[1], 196);
  EXPECT_EQ(px[0], 36);
  EXPECT_TRUE(truth.all_corners_in_image(cam));
  // Dark marks on a light ground: the H's centre is dark.
  renderer.render(T, pad, HelipadLook::dark_on_light(), img);
  ASSERT_TRUE(cam.project(T * Vec3::Zero(), uv));
  EXPECT_EQ(img.at<cv::Vec3b>(static_cast<int>(std::lround(uv.y())), static_cast<int>(std::lround(uv.x())))[1], 30);
}

TEST(HelipadRenderer, CameraBelowTheDeckSeesSky) {
  const CameraModel cam = CameraModel::paper_default();
  HelipadRenderer renderer(cam);
  HelipadGeometry pad;
  Pose T = look_at_pad(1.0, 0.0);
  T.t = -T.t;  // the deck origin behind the camera
  cv::Mat img;
  const auto truth = renderer.render(T, pad, {}, img);
  EXPECT_FALSE(renderer.last_stats().deck_visible);
  EXPECT_FALSE(truth.positive);
}

TEST(Rasterizer, ImageSpaceSpansAgreeWithTheReferencePathWithin1Dn) {
  // The span path (no distortion: polygons and ellipses in the image) against the reference path
  // (every pixel's footprint ray-cast onto the deck, exact deck-area coverage), on random poses
  // and complete scenes: decoys of every kind, deck lines, grey regions, dirt, scratches, shadows.
  // Image-area and deck-area coverage differ by the perspective change across one pixel (<= 1e-3).
  const CameraModel cam = CameraModel::paper_default();
  Rasterizer fast(cam), ref(cam);
  ref.set_reference_only(true);
  Rng rng(2024, 9);
  HelipadGeometry g;
  int used = 0;
  double worst = 0.0, sum_abs = 0.0, n_ch = 0.0;
  for (int i = 0; i < 40; ++i) {
    SceneParams sp;
    sp.decoys = static_cast<int>(rng.below(4));
    sp.dirt_blobs = static_cast<int>(rng.below(3));
    sp.scratches = static_cast<int>(rng.below(3));
    sp.shadows = static_cast<int>(rng.below(3));
    sp.wear = rng.uniform(0, 0.3);
    sp.helipad = rng.uniform() < 0.85;
    sp.look = i % 3 == 0 ? HelipadLook::paper() : (i % 3 == 1 ? HelipadLook::helideck_green() : HelipadLook::dark_on_light());
    Rng srng(100 + static_cast<std::uint64_t>(i), 1);
    const BuiltScene scene = build_scene(sp, g, srng);
    const double sizes = i < 30 ? rng.uniform(2, 8) : rng.uniform(8, 30);
    const Pose T = look_at_pad(sizes * g.size_m, rng.uniform(0, 55) * kDeg, rng.uniform(-3, 3), rng.uniform(-3, 3));
    cv::Mat a, b, cov_a, cov_b;
    const RasterStats sa = fast.render(T, scene.deck, a, &cov_a);
    const RasterStats sb = ref.render(T, scene.deck, b, &cov_b);
    used += fast.last_used_spans();
    EXPECT_FALSE(ref.last_used_spans());
    cv::Mat d;
    cv::absdiff(a, b, d);
    double mx = 0.0;
    cv::minMaxLoc(d.reshape(1), nullptr, &mx);
    worst = std::max(worst, mx);
    sum_abs += cv::sum(d)[0] + cv::sum(d)[1] + cv::sum(d)[2];
    n_ch += 3.0 * static_cast<double>(d.total());
    EXPECT_LE(mx, 1.0) << "case " << i;
    EXPECT_NEAR(sa.pad_area_px, sb.pad_area_px, 1e-3 * sb.pad_area_px + 0.5) << "case " << i;
    EXPECT_LE(cv::norm(cov_a, cov_b, cv::NORM_INF), 0.01) << "case " << i;
  }
  std::printf("span path vs reference path, 40 scenes: worst %.0f DN, mean |diff| %.5f DN; span path used %d/40\n",
              worst, sum_abs / n_ch, used);
  EXPECT_EQ(used, 40);
  EXPECT_LT(sum_abs / n_ch, 0.01);
}

}  // namespace
}  // namespace shipland::render
