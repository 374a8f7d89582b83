#include "shipland/render/coverage.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <gtest/gtest.h>

#include "shipland/core/random.hpp"

namespace shipland::render {
namespace {

constexpr double kPi = std::numbers::pi;

ClipPolygon square(double x0, double y0, double x1, double y1) {
  ClipPolygon p;
  p.n = 4;
  p.v[0] = Vec2(x0, y0);
  p.v[1] = Vec2(x1, y0);
  p.v[2] = Vec2(x1, y1);
  p.v[3] = Vec2(x0, y1);
  return p;
}

TEST(Coverage, ShoelaceSignFollowsOrientation) {
  auto p = square(0, 0, 2, 3);
  EXPECT_DOUBLE_EQ(signed_area(p), 6.0);
  std::swap(p.v[1], p.v[3]);
  EXPECT_DOUBLE_EQ(signed_area(p), -6.0);
}

TEST(Coverage, HalfPlaneClipOfSquareIsTheAnalyticTrapezoid) {
  // Clip the unit square by the line through (0, a) and (1, b): area below is (a + b) / 2.
  Rng rng(7);
  for (int i = 0; i < 200; ++i) {
    const double a = rng.uniform(0.05, 0.95), b = rng.uniform(0.05, 0.95);
    // Points below the line y = a + (b - a) x: (-(b - a), 1) . p <= a.
    Vec2 n(-(b - a), 1.0);
    auto p = square(0, 0, 1, 1);
    clip_half_plane(p, n, a);
    EXPECT_NEAR(signed_area(p), 0.5 * (a + b), 1e-14);
    auto q = square(0, 0, 1, 1);
    clip_half_plane(q, -n, -a);  // the complement
    EXPECT_NEAR(signed_area(p) + signed_area(q), 1.0, 1e-14);
  }
}

TEST(Coverage, DiskAreasInClosedForm) {
  // Disk inside the polygon, polygon inside the disk, inscribed disk, half disk, quarter disk.
  EXPECT_NEAR(disk_intersection_area(square(-5, -5, 5, 5), Vec2(0.3, -0.2), 1.0), kPi, 1e-12);
  EXPECT_NEAR(disk_intersection_area(square(-0.5, -0.5, 0.5, 0.5), Vec2(0, 0), 0.75), 1.0, 1e-12);
  EXPECT_NEAR(disk_intersection_area(square(-1, -1, 1, 1), Vec2(0, 0), 1.0), kPi, 1e-12);
  EXPECT_NEAR(disk_intersection_area(square(0, -2, 2, 2), Vec2(0, 0), 1.0), kPi / 2, 1e-12);
  EXPECT_NEAR(disk_intersection_area(square(0, 0, 3, 3), Vec2(0, 0), 1.5), kPi * 2.25 / 4, 1e-12);
  // Square of side 2 centred, radius sqrt(2) > 1: area = pi r^2 - 4 circular segments of height r - 1.
  const double r = 1.2, h = r - 1.0;
  const double segment = r * r * std::acos((r - h) / r) - (r - h) * std::sqrt(2 * r * h - h * h);
  EXPECT_NEAR(disk_intersection_area(square(-1, -1, 1, 1), Vec2(0, 0), r), kPi * r * r - 4 * segment, 1e-12);
}

TEST(Coverage, DiskAreaOfRandomQuadsMatchesFineGridIntegration) {
  Rng rng(11);
  for (int k = 0; k < 40; ++k) {
    // A random convex quad (a jittered square) and a disk whose circle crosses it.
    ClipPolygon p = square(0, 0, 1, 1);
    for (auto& v : p.v) v += Vec2(rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2));
    const Vec2 c(rng.uniform(-0.5, 1.5), rng.uniform(-0.5, 1.5));
    const double R = rng.uniform(0.3, 1.2);
    // Reference: midpoint rule on a 600 x 600 grid over [-0.3, 1.3]^2, points inside quad and disk.
    const int N = 600;
    const double lo = -0.3, step = 1.6 / N;
    double ref = 0.0;
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < N; ++j) {
        const Vec2 q(lo + (i + 0.5) * step, lo + (j + 0.5) * step);
        if ((q - c).squaredNorm() > R * R) continue;
        bool inside = true;
        for (int e = 0; e < 4 && inside; ++e) {
          const Vec2 a = p.v[e], b = p.v[(e + 1) % 4];
          inside = (b - a).x() * (q - a).y() - (b - a).y() * (q - a).x() >= 0.0;
        }
        if (inside) ref += step * step;
      }
    const double area = disk_intersection_area(p, c, R);
    ASSERT_GT(signed_area(p), 0.0);
    // Grid error: perimeter (~ 4 + 2 pi R) x half a cell.
    EXPECT_NEAR(area, ref, (4.0 + 2 * kPi * R) * step * 0.5) << "case " << k;
  }
}

TEST(Coverage, UnitDiskParallelogramMatchesTheGeneralDiskClipper) {
  // The fast form (parallelograms, unit disk) against disk_intersection_area on the same polygon:
  // large ones and pixel-sized ones (sides 1e-3..0.1 of the radius) lying across the circle, inside
  // it and beyond it. Both are exact, so they agree to rounding.
  Rng rng(23);
  double worst = 0.0;
  for (int k = 0; k < 4000; ++k) {
    const double scale = k < 400 ? rng.uniform(0.2, 2.0) : std::pow(10.0, rng.uniform(-3.0, -1.0));
    const double a = rng.uniform(-kPi, kPi), shear = rng.uniform(-0.8, 0.8), aspect = rng.uniform(0.3, 3.0);
    const Vec2 ex = scale * Vec2(std::cos(a), std::sin(a));
    const Vec2 ey = scale * aspect * Vec2(std::cos(a + kPi / 2 + shear), std::sin(a + kPi / 2 + shear));
    const double rho = k % 3 == 0 ? rng.uniform(0.0, 2.5) : 1.0 + rng.uniform(-2.0, 2.0) * scale;
    const double phi = rng.uniform(-kPi, kPi);
    const Vec2 centre = rho * Vec2(std::cos(phi), std::sin(phi));
    const Vec2 w0 = centre - 0.5 * (ex + ey);
    ClipPolygon p;
    p.n = 4;
    p.v[0] = w0, p.v[1] = w0 + ex, p.v[2] = w0 + ex + ey, p.v[3] = w0 + ey;
    const double ref = disk_intersection_area(p, Vec2::Zero(), 1.0);
    const double fast = unit_disk_parallelogram_area(w0, ex, ey);
    const double full = signed_area(p);
    ASSERT_GT(full, 0.0);
    // Rounding only, mostly the general clipper's (its fan from the disk centre cancels where the
    // fast form gives exactly 0 or the full area); 1e-10 of a pixel is 4e-8 DN of the output.
    const double tol = 1e-10 * full;
    EXPECT_NEAR(fast, ref, tol) << "case " << k;
    EXPECT_GE(fast, -tol);
    EXPECT_LE(fast, full + tol);
    worst = std::max(worst, std::abs(fast - ref) / full);
  }
  std::printf("unit disk parallelogram vs general clipper: worst relative difference %.1e\n", worst);
  // Closed forms: the parallelogram wholly inside; the half disk; a square around the disk.
  EXPECT_NEAR(unit_disk_parallelogram_area(Vec2(-0.1, -0.1), Vec2(0.2, 0), Vec2(0, 0.2)), 0.04, 1e-15);
  EXPECT_NEAR(unit_disk_parallelogram_area(Vec2(0, -2), Vec2(2, 0), Vec2(0, 4)), kPi / 2, 1e-12);
  EXPECT_NEAR(unit_disk_parallelogram_area(Vec2(-3, -3), Vec2(6, 0), Vec2(0, 6)), kPi, 1e-12);
}

}  // namespace
}  // namespace shipland::render
