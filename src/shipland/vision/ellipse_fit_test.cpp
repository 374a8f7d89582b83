// The ring fallback's direct ellipse fit (ellipse_fit.cpp) against the generating ellipse and
// against cv::fitEllipse: seeded random ellipses sampled as integer pixel chains, whole and as arcs.
#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "shipland/core/random.hpp"
#include "shipland/vision/ellipse_fit.hpp"

namespace shipland::vision::detail {
namespace {

struct TrueEllipse {
  double cx, cy, a, b, theta;  // centre (px), semi-axes (px), angle of a (rad)
};

// Integer pixels of the ellipse between parameter angles t0 and t1 (rad), one step per pixel.
std::vector<cv::Point> pixel_arc(const TrueEllipse& t, double t0, double t1) {
  std::vector<cv::Point> pts;
  const int n = static_cast<int>(std::ceil((t1 - t0) * std::max(t.a, t.b))) + 1;
  for (int k = 0; k < n; ++k) {
    const double u = t0 + (t1 - t0) * k / std::max(1, n - 1);
    const double x = t.a * std::cos(u), y = t.b * std::sin(u);
    pts.emplace_back(static_cast<int>(std::lround(t.cx + std::cos(t.theta) * x - std::sin(t.theta) * y)),
                     static_cast<int>(std::lround(t.cy + std::sin(t.theta) * x + std::cos(t.theta) * y)));
  }
  return pts;
}

// Largest distance (px) between two ellipses' boundaries, sampled at 64 points of the first.
double boundary_gap_px(const cv::RotatedRect& e, const TrueEllipse& t) {
  const double th = static_cast<double>(e.angle) * std::numbers::pi / 180.0;
  double worst = 0;
  for (int k = 0; k < 64; ++k) {
    const double u = 2.0 * std::numbers::pi * k / 64.0;
    const double x = 0.5 * static_cast<double>(e.size.width) * std::cos(u);
    const double y = 0.5 * static_cast<double>(e.size.height) * std::sin(u);
    const double px = static_cast<double>(e.center.x) + std::cos(th) * x - std::sin(th) * y - t.cx;
    const double py = static_cast<double>(e.center.y) + std::sin(th) * x + std::cos(th) * y - t.cy;
    // Normalised radius of the point in the true ellipse's frame, times the mean semi-axis.
    const double ut = (std::cos(t.theta) * px + std::sin(t.theta) * py) / t.a;
    const double vt = (-std::sin(t.theta) * px + std::cos(t.theta) * py) / t.b;
    worst = std::max(worst, std::abs(std::hypot(ut, vt) - 1.0) * 0.5 * (t.a + t.b));
  }
  return worst;
}

TrueEllipse random_ellipse(Rng& rng) {
  const double a = rng.uniform(8.0, 150.0);
  return {rng.uniform(100.0, 500.0), rng.uniform(100.0, 400.0), a, a * rng.uniform(0.3, 1.0),
          rng.uniform(0.0, std::numbers::pi)};
}

TEST(EllipseFit, WholePixelEllipsesWithinHalfAPixelLikeOpenCv) {
  Rng rng(31, 1);
  for (int i = 0; i < 300; ++i) {
    const TrueEllipse t = random_ellipse(rng);
    const auto pts = pixel_arc(t, 0.0, 2.0 * std::numbers::pi);
    cv::RotatedRect ours;
    ASSERT_TRUE(fit_ellipse_direct(pts, ours)) << i;
    const double gap = boundary_gap_px(ours, t), gap_cv = boundary_gap_px(cv::fitEllipse(pts), t);
    EXPECT_LT(gap, 0.5) << "case " << i << " a " << t.a << " b " << t.b;
    EXPECT_LT(gap, gap_cv + 0.25) << "case " << i;
  }
}

TEST(EllipseFit, HalfArcsStayEllipsesNearTheTruth) {
  // A ring broken by dirt or an occluder: half of the ring's outline, at semi-axes >= 20 px.
  Rng rng(31, 2);
  for (int i = 0; i < 200; ++i) {
    TrueEllipse t = random_ellipse(rng);
    t.a = std::max(t.a, 20.0);
    t.b = std::max(t.b, 0.4 * t.a);
    const double t0 = rng.uniform(0.0, 2.0 * std::numbers::pi);
    const auto pts = pixel_arc(t, t0, t0 + std::numbers::pi);
    cv::RotatedRect ours;
    ASSERT_TRUE(fit_ellipse_direct(pts, ours)) << i;
    EXPECT_LT(boundary_gap_px(ours, t), 0.1 * t.a + 1.0) << "case " << i;
  }
}

TEST(EllipseFit, RefusesDegenerateInput) {
  cv::RotatedRect e;
  std::vector<cv::Point> pts = {{0, 0}, {1, 1}, {2, 2}, {3, 3}, {4, 4}, {5, 5}, {6, 6}};
  EXPECT_FALSE(fit_ellipse_direct(pts, e));  // collinear
  pts.resize(5);
  EXPECT_FALSE(fit_ellipse_direct(pts, e));  // too few
  pts.assign(10, cv::Point(3, 4));
  EXPECT_FALSE(fit_ellipse_direct(pts, e));  // one point
}

}  // namespace
}  // namespace shipland::vision::detail
