// The image-space polygon filler (hangar faces, occluders): exact area coverage per pixel, checked
// against pixel squares clipped by the polygon (coverage.hpp) and against closed-form areas.
#include "shipland/render/polygon_fill.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "shipland/core/random.hpp"
#include "shipland/render/coverage.hpp"

namespace shipland::render {
namespace {

double shoelace(const std::vector<Vec2>& p) {
  double a = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec2& u = p[i];
    const Vec2& v = p[(i + 1) % p.size()];
    a += u.x() * v.y() - u.y() * v.x();
  }
  return 0.5 * a;
}

/// Exact coverage of pixel (x, y) by a convex polygon: the pixel square clipped by its edges.
double convex_pixel_coverage(const std::vector<Vec2>& poly, int x, int y) {
  ClipPolygon q;
  q.n = 4;
  q.v[0] = Vec2(x - 0.5, y - 0.5), q.v[1] = Vec2(x + 0.5, y - 0.5), q.v[2] = Vec2(x + 0.5, y + 0.5),
  q.v[3] = Vec2(x - 0.5, y + 0.5);
  Vec2 centroid = Vec2::Zero();
  for (const auto& p : poly) centroid += p;
  centroid /= static_cast<double>(poly.size());
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vec2 a = poly[i], b = poly[(i + 1) % poly.size()];
    Vec2 n(b.y() - a.y(), a.x() - b.x());
    if (n.dot(centroid - a) > 0.0) n = -n;  // outward
    clip_half_plane(q, n, n.dot(a));
  }
  return std::abs(signed_area(q));
}

/// n points at sorted random angles on an ellipse of half-axes r, 0.6 r (convex position).
std::vector<Vec2> random_convex(Rng& rng, const Vec2& c, double r, int n) {
  std::vector<double> angles;
  for (int i = 0; i < n; ++i) angles.push_back(rng.uniform(0, 2 * std::numbers::pi));
  std::sort(angles.begin(), angles.end());
  std::vector<Vec2> p;
  for (double a : angles) p.push_back(c + r * Vec2(std::cos(a), 0.6 * std::sin(a)));
  return p;
}

TEST(PolygonFill, EveryPixelGetsItsExactAreaCoverage) {
  // White over black: each pixel is round(255 x coverage); compare with the clipped pixel square,
  // skipping only values within 1e-6 of a rounding boundary.
  Rng rng(5);
  PolygonFiller filler;
  int checked = 0;
  for (int k = 0; k < 30; ++k) {
    cv::Mat img(60, 80, CV_8UC3, cv::Scalar(0, 0, 0));
    const int n = 3 + static_cast<int>(rng.below(6));
    const auto poly = random_convex(rng, Vec2(rng.uniform(20, 60), rng.uniform(15, 45)), rng.uniform(3, 30), n);
    const double area = filler.fill(poly.data(), n, Rgb{255, 255, 255}, &img, nullptr);
    double ref_area = 0.0;
    for (int y = 0; y < img.rows; ++y)
      for (int x = 0; x < img.cols; ++x) {
        const double cov = convex_pixel_coverage(poly, x, y);
        ref_area += cov;
        const double v = 255.0 * cov;
        if (std::abs(v - std::floor(v) - 0.5) < 1e-6) continue;
        ASSERT_EQ(img.at<cv::Vec3b>(y, x)[1], static_cast<int>(std::floor(v + 0.5))) << "case " << k << " at " << x << ", " << y;
        ++checked;
      }
    EXPECT_NEAR(area, ref_area, 1e-9 * ref_area + 1e-9) << "case " << k;
  }
  EXPECT_GT(checked, 100000);
}

TEST(PolygonFill, AreaOfConcaveAndClippedPolygons) {
  PolygonFiller filler;
  cv::Mat img(48, 64, CV_8UC3, cv::Scalar(10, 20, 30));
  // A concave arrow wholly inside: its area in closed form (shoelace), either orientation, same image.
  std::vector<Vec2> arrow{{10.3, 20.1}, {40.7, 8.2}, {30.4, 20.6}, {41.2, 35.9}};
  cv::Mat a = img.clone(), b = img.clone();
  EXPECT_NEAR(filler.fill(arrow.data(), 4, Rgb{200, 100, 50}, &a, nullptr), std::abs(shoelace(arrow)), 1e-9);
  std::reverse(arrow.begin(), arrow.end());
  filler.fill(arrow.data(), 4, Rgb{200, 100, 50}, &b, nullptr);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  // A big quad with vertices far outside the image: the part inside is the image clipped by it.
  const std::vector<Vec2> big{{-500.0, -300.2}, {900.5, 20.3}, {60.1, 700.0}, {-800.0, 400.0}};
  ClipPolygon frame;
  frame.n = 4;
  frame.v[0] = Vec2(-0.5, -0.5), frame.v[1] = Vec2(63.5, -0.5), frame.v[2] = Vec2(63.5, 47.5), frame.v[3] = Vec2(-0.5, 47.5);
  Vec2 centroid = Vec2::Zero();
  for (const auto& p : big) centroid += p / 4.0;
  for (int i = 0; i < 4; ++i) {
    const Vec2 p = big[static_cast<std::size_t>(i)], q = big[static_cast<std::size_t>((i + 1) % 4)];
    Vec2 n(q.y() - p.y(), p.x() - q.x());
    if (n.dot(centroid - p) > 0.0) n = -n;
    clip_half_plane(frame, n, n.dot(p));
  }
  cv::Mat c = img.clone(), mask(img.size(), CV_8UC1, cv::Scalar(0));
  const double inside = filler.fill(big.data(), 4, Rgb{255, 255, 255}, &c, &mask);
  EXPECT_NEAR(inside, std::abs(signed_area(frame)), 1e-7);
  // The mask: 255 exactly where at least half of the pixel is covered.
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x) {
      const double cov = convex_pixel_coverage(big, x, y);
      if (std::abs(cov - 0.5) < 1e-9) continue;
      EXPECT_EQ(mask.at<std::uint8_t>(y, x), cov >= 0.5 ? 255 : 0) << x << ", " << y;
    }
  // Nothing in view: nothing drawn.
  const std::vector<Vec2> away{{-50, -50}, {-10, -50}, {-10, -10}};
  cv::Mat d = img.clone();
  EXPECT_EQ(filler.fill(away.data(), 3, Rgb{255, 255, 255}, &d, nullptr), 0.0);
  EXPECT_EQ(cv::norm(d, img, cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace shipland::render
