#include "shipland/render/coverage.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace shipland::render {

namespace {
double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

/// atan2(y, x) for the angle between two fan edges. Pixel footprints are far smaller than the
/// circles, so the angle is usually tiny: there the odd series of atan(y / x) to x^11 is exact to
/// 1e-13 relative (|y / x| < 0.05) and avoids the library call.
double angle(double y, double x) {
  if (x > 0.0 && std::abs(y) < 0.05 * x) {
    const double t = y / x, t2 = t * t;
    return t * (1.0 - t2 * (1.0 / 3 - t2 * (1.0 / 5 - t2 * (1.0 / 7 - t2 * (1.0 / 9 - t2 / 11)))));
  }
  return std::atan2(y, x);
}

/// Signed area of the fan triangle (centre, a, b) intersected with the disk of radius R centred at
/// the origin (a and b relative to the centre). The segment is cut where it crosses the circle;
/// each piece inside contributes its triangle, each piece outside its circular sector.
double fan_disk_area(const Vec2& a, const Vec2& b, double R) {
  const Vec2 d = b - a;
  const double A = d.squaredNorm();
  const double R2 = R * R;
  std::array<double, 4> ts{0.0, 0.0, 0.0, 1.0};
  int nt = 1;
  if (A > 0.0) {
    const double B = a.dot(d);  // half of the linear coefficient
    const double C = a.squaredNorm() - R2;
    const double disc = B * B - A * C;
    if (disc > 0.0) {
      const double s = std::sqrt(disc);
      const double t1 = (-B - s) / A, t2 = (-B + s) / A;
      if (t1 > 0.0 && t1 < 1.0) ts[nt++] = t1;
      if (t2 > 0.0 && t2 < 1.0) ts[nt++] = t2;
    }
  }
  ts[nt++] = 1.0;
  double area = 0.0;
  Vec2 p = a;
  for (int i = 1; i < nt; ++i) {
    const Vec2 q = a + ts[i] * d;
    const Vec2 mid = 0.5 * (p + q);
    if (mid.squaredNorm() < R2) {  // a chord piece is inside; a tangent point is not
      area += 0.5 * cross(p, q);
    } else {
      area += 0.5 * R2 * angle(cross(p, q), p.dot(q));
    }
    p = q;
  }
  return area;
}

/// Area between a chord of the unit circle and its arc, the arc running counter-clockwise from
/// e to a (both on the circle): (theta - sin theta) / 2, theta the arc's angle in [0, 2 pi). For
/// short arcs (sin theta = cross(e, a) small, cos theta > 0) the series of asin(s) - s in
/// s = sin theta, to s^11 (relative error below 1e-14 for s < 0.05), avoids atan2.
double unit_circle_segment(const Vec2& e, const Vec2& a) {
  const double s = cross(e, a), c = e.dot(a);
  if (c > 0.0 && std::abs(s) < 0.05) {
    const double s2 = s * s;
    return 0.5 * s * s2 * (1.0 / 6 + s2 * (3.0 / 40 + s2 * (5.0 / 112 + s2 * (35.0 / 1152 + s2 * (63.0 / 2816)))));
  }
  double theta = std::atan2(s, c);
  if (theta < 0.0) theta += 2.0 * std::numbers::pi;
  return 0.5 * (theta - s);
}
}  // namespace

double signed_area(const ClipPolygon& p) {
  double a = 0.0;
  for (int i = 0; i < p.n; ++i) a += cross(p.v[i], p.v[(i + 1) % p.n]);
  return 0.5 * a;
}

void clip_half_plane(ClipPolygon& p, const Vec2& normal, double offset) {
  if (p.n == 0) return;
  ClipPolygon out;
  Vec2 prev = p.v[p.n - 1];
  double dprev = normal.dot(prev) - offset;
  for (int i = 0; i < p.n; ++i) {
    const Vec2 cur = p.v[i];
    const double dcur = normal.dot(cur) - offset;
    if ((dprev <= 0.0) != (dcur <= 0.0)) {
      const double t = dprev / (dprev - dcur);
      if (out.n < kMaxClipVertices) out.v[out.n++] = prev + t * (cur - prev);
    }
    if (dcur <= 0.0 && out.n < kMaxClipVertices) out.v[out.n++] = cur;
    prev = cur;
    dprev = dcur;
  }
  p = out;
}

double disk_intersection_area(const ClipPolygon& p, const Vec2& centre, double radius_m) {
  double area = 0.0;
  for (int i = 0; i < p.n; ++i) area += fan_disk_area(p.v[i] - centre, p.v[(i + 1) % p.n] - centre, radius_m);
  return area;
}

double unit_disk_parallelogram_area(const Vec2& w0, const Vec2& ex, const Vec2& ey) {
  return unit_disk_parallelogram_area(w0, ex, ey, 1.0 / ex.squaredNorm(), 1.0 / ey.squaredNorm());
}

double unit_disk_parallelogram_area(const Vec2& w0, const Vec2& ex, const Vec2& ey, double inv_ex2, double inv_ey2) {
  // The intersection is convex: walking the parallelogram counter-clockwise, its boundary is the
  // corners inside the disk, the points where an edge leaves or enters the disk, and between an
  // exit and the next entry an arc. Area = shoelace of those points + the arcs' circular segments.
  const std::array<Vec2, 4> w{w0, w0 + ex, w0 + ex + ey, w0 + ey};
  const std::array<Vec2, 4> d{ex, ey, -ex, -ey};
  const std::array<double, 4> inv_len2{inv_ex2, inv_ey2, inv_ex2, inv_ey2};
  const double ex2 = ex.squaredNorm(), ey2 = ey.squaredNorm();
  const std::array<double, 4> len2{ex2, ey2, ex2, ey2};
  std::array<double, 4> c;  // |w|^2 - 1: < 0 inside
  int n_in = 0;
  for (int k = 0; k < 4; ++k) {
    c[k] = w[k].squaredNorm() - 1.0;
    n_in += c[k] < 0.0;
  }
  const double full = cross(ex, ey);
  if (n_in == 4) return full;
  std::array<Vec2, 12> v;  // boundary points in order (at most 4 corners + 2 crossings per edge)
  std::array<bool, 12> exit{};  // v[i] is a point where the boundary leaves the parallelogram's edges
  int n = 0;
  for (int k = 0; k < 4; ++k) {
    const int k1 = (k + 1) & 3;
    const bool in0 = c[k] < 0.0, in1 = c[k1] < 0.0;
    if (in0 && in1) {
      v[n++] = w[k1];
      continue;
    }
    // |w_k + t d|^2 = 1: t^2 |d|^2 + 2 t (w_k . d) + c_k = 0.
    const double B = w[k].dot(d[k]);
    const double disc = B * B - c[k] * len2[k];
    if (in0) {  // leaves the disk on this edge
      const double t = std::min((-B + std::sqrt(std::max(disc, 0.0))) * inv_len2[k], 1.0);
      v[n] = w[k] + t * d[k];
      exit[n++] = true;
    } else if (in1) {  // enters it
      const double t = std::max((-B - std::sqrt(std::max(disc, 0.0))) * inv_len2[k], 0.0);
      v[n++] = w[k] + t * d[k];
      v[n++] = w[k1];
    } else if (disc > 0.0) {  // both ends outside: the edge may cut through the disk
      const double sq = std::sqrt(disc);
      const double t0 = (-B - sq) * inv_len2[k], t1 = (-B + sq) * inv_len2[k];
      if (t0 > 0.0 && t1 < 1.0) {
        v[n++] = w[k] + t0 * d[k];
        v[n] = w[k] + t1 * d[k];
        exit[n++] = true;
      }
    }
  }
  if (n == 0) {  // no corner inside, no edge crossing: the disk is inside the parallelogram or apart
    const bool origin_inside = cross(ex, -w0) >= 0.0 && cross(ey, -(w0 + ex)) >= 0.0 &&
                               cross(-ex, -(w0 + ex + ey)) >= 0.0 && cross(-ey, -(w0 + ey)) >= 0.0;
    return origin_inside ? std::numbers::pi : 0.0;
  }
  // Shoelace about the first point (precision: the points lie within one cell of each other).
  double twice_area = 0.0, segments = 0.0;
  for (int i = 0; i < n; ++i) {
    const int i1 = i + 1 == n ? 0 : i + 1;
    twice_area += cross(v[i] - v[0], v[i1] - v[0]);
    if (exit[i]) segments += unit_circle_segment(v[i], v[i1]);  // the arc to the next entry
  }
  return 0.5 * twice_area + segments;
}

}  // namespace shipland::render
