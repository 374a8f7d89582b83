// The ring fallback's two ellipse fits (ellipse_fit.cpp: direct and general conic) against the
// generating ellipse and against cv::fitEllipse: seeded random ellipses sampled as integer pixel
// chains, whole and as arcs.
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

// Largest distance (px) between two fitted ellipses' boundaries (64 samples of the first).
double gap_between(const cv::RotatedRect& a, const cv::RotatedRect& b) {
  const TrueEllipse t{b.center.x, b.center.y, 0.5 * static_cast<double>(b.size.width),
                      0.5 * static_cast<double>(b.size.height),
                      static_cast<double>(b.angle) * std::numbers::pi / 180.0};
  return boundary_gap_px(a, t);
}

TEST(EllipseFit, TheConicFitIsTheSameEllipseAsOpenCvsOnWholeEllipses) {
  Rng rng(31, 3);
  for (int i = 0; i < 300; ++i) {
    const TrueEllipse t = random_ellipse(rng);
    const auto pts = pixel_arc(t, 0.0, 2.0 * std::numbers::pi);
    cv::RotatedRect ours;
    ASSERT_TRUE(fit_ellipse_conic(pts, ours)) << i;
    EXPECT_LT(boundary_gap_px(ours, t), 0.5) << "case " << i << " a " << t.a << " b " << t.b;
    EXPECT_LT(gap_between(ours, cv::fitEllipse(pts)), 1e-3) << "case " << i;  // measured 2e-5
  }
}

TEST(EllipseFit, TheConicFitFollowsOpenCvOnQuarterAndHalfArcs) {
  // The arcs an occluder or dirt leaves of the ring: the conic fit must be OpenCV's method, not
  // the direct fit's shrinking one (the reason the ring fallback uses it).
  Rng rng(31, 4);
  double worst_cv = 0, sum_direct = 0, sum_conic = 0;
  for (int i = 0; i < 300; ++i) {
    TrueEllipse t = random_ellipse(rng);
    t.a = std::max(t.a, 20.0);
    t.b = std::max(t.b, 0.4 * t.a);
    const double t0 = rng.uniform(0.0, 2.0 * std::numbers::pi);
    const double span = (i % 2 == 0 ? 0.5 : 1.0) * std::numbers::pi;
    const auto pts = pixel_arc(t, t0, t0 + span);
    cv::RotatedRect conic, direct;
    const bool ok = fit_ellipse_conic(pts, conic);
    const cv::RotatedRect cv_e = cv::fitEllipse(pts);
    const bool cv_is_ellipse = cv_e.size.width > 0 && cv_e.size.height > 0;
    if (!ok) continue;  // a hyperbola: OpenCV then returns something no caller accepts either
    ASSERT_TRUE(cv_is_ellipse) << i;
    worst_cv = std::max(worst_cv, gap_between(conic, cv_e) / t.a);
    if (fit_ellipse_direct(pts, direct)) {
      sum_direct += boundary_gap_px(direct, t) / t.a;
      sum_conic += boundary_gap_px(conic, t) / t.a;
    }
  }
  EXPECT_LT(worst_cv, 1e-3);         // within 0.1% of the semi-axis of OpenCV's ellipse (measured 1.4e-5)
  EXPECT_LT(sum_conic, sum_direct);  // nearer the truth than the direct fit, on average
}

TEST(EllipseFit, RefusesDegenerateInput) {
  cv::RotatedRect e;
  std::vector<cv::Point> pts = {{0, 0}, {1, 1}, {2, 2}, {3, 3}, {4, 4}, {5, 5}, {6, 6}};
  EXPECT_FALSE(fit_ellipse_direct(pts, e));  // collinear
  EXPECT_FALSE(fit_ellipse_conic(pts, e));
  pts.resize(5);
  EXPECT_FALSE(fit_ellipse_direct(pts, e));  // too few
  EXPECT_FALSE(fit_ellipse_conic(pts, e));
  pts.assign(10, cv::Point(3, 4));
  EXPECT_FALSE(fit_ellipse_direct(pts, e));  // one point
  EXPECT_FALSE(fit_ellipse_conic(pts, e));
  pts.clear();  // a hyperbola's branches, x y = 100
  for (int x = 5; x <= 40; ++x) {
    pts.emplace_back(x, static_cast<int>(std::lround(100.0 / x)));
    pts.emplace_back(-x, -static_cast<int>(std::lround(100.0 / x)));
  }
  EXPECT_FALSE(fit_ellipse_conic(pts, e));
}

}  // namespace
}  // namespace shipland::vision::detail
