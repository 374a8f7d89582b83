// Step 2's convex fill of a zone blob (DetectorParams::zone_fill_convex): the pixels of the convex
// hull of a traced outer border, computed from the border's leftmost and rightmost vertex of each
// row that has one (the hull of a set is the hull of those row extremes; the border's runs
// between its kept vertices are straight, so the vertices' hull is the border's) with Andrew's
// monotone chain, whose points arrive already sorted by row.
#include <algorithm>
#include <climits>
#include <cmath>

#include "shipland/vision/detector_impl.hpp"

namespace shipland::vision::detail {

namespace {

// Twice the signed area of (o, a, b) in (row, column) coordinates: > 0 when b lies to the left
// of o -> a seen with rows as the abscissa and columns as the ordinate.
long long turn(const cv::Point& o, const cv::Point& a, const cv::Point& b) {
  return static_cast<long long>(a.y - o.y) * (b.x - o.x) - static_cast<long long>(a.x - o.x) * (b.y - o.y);
}

// One chain of the hull: the points (x_of_row[r], y0 + r), r = 0..n-1, reduced to the lower
// (lowest = true: the smallest columns, the hull's left side) or the upper envelope of the
// columns as a function of the row.
void chain(const std::vector<int>& x_of_row, int y0, int n, bool lowest, std::vector<cv::Point>& out) {
  out.clear();
  for (int r = 0; r < n; ++r) {
    if (x_of_row[static_cast<std::size_t>(r)] == INT_MAX || x_of_row[static_cast<std::size_t>(r)] == INT_MIN) continue;  // no vertex in this row
    const cv::Point p(x_of_row[static_cast<std::size_t>(r)], y0 + r);
    // The left side's columns are a convex function of the row: drop a point that lies on or
    // right of the chord of its neighbours (the right side: mirrored).
    while (out.size() >= 2) {
      const long long t = turn(out[out.size() - 2], out.back(), p);
      if (lowest ? t > 0 : t < 0) break;
      out.pop_back();
    }
    out.push_back(p);
  }
}

}  // namespace

void fill_convex_hull(const std::vector<cv::Point>& poly, cv::Mat& dst, uchar value, HullScratch& sc) {
  if (poly.empty()) return;
  int y_lo = INT_MAX, y_hi = INT_MIN;
  for (const cv::Point& p : poly) {
    y_lo = std::min(y_lo, p.y);
    y_hi = std::max(y_hi, p.y);
  }
  const int n = y_hi - y_lo + 1;
  if (sc.row_min.size() < static_cast<std::size_t>(n)) {
    // Grown at once to at least the image's height (a border may run past dst: then to its
    // rows), so a taller blob after the first frame does not allocate again; the chains hold one
    // point per row.
    const std::size_t rows = static_cast<std::size_t>(std::max(n, dst.rows));
    sc.row_min.resize(rows);
    sc.row_max.resize(rows);
    sc.left.reserve(rows);
    sc.right.reserve(rows);
  }
  std::fill_n(sc.row_min.begin(), n, INT_MAX);
  std::fill_n(sc.row_max.begin(), n, INT_MIN);
  for (const cv::Point& p : poly) {
    const std::size_t r = static_cast<std::size_t>(p.y - y_lo);
    sc.row_min[r] = std::min(sc.row_min[r], p.x);
    sc.row_max[r] = std::max(sc.row_max[r], p.x);
  }
  chain(sc.row_min, y_lo, n, true, sc.left);
  chain(sc.row_max, y_lo, n, false, sc.right);
  // Each row between its chains' crossings (pixel centres inside or on the hull; the chains'
  // vertices are border pixels, so the border is filled too).
  std::size_t li = 0, ri = 0;
  for (int y = std::max(y_lo, 0); y <= std::min(y_hi, dst.rows - 1); ++y) {
    while (li + 1 < sc.left.size() && sc.left[li + 1].y < y) ++li;
    while (ri + 1 < sc.right.size() && sc.right[ri + 1].y < y) ++ri;
    const auto x_at = [y](const std::vector<cv::Point>& c, std::size_t i) {
      if (i + 1 >= c.size() || c[i].y == y) return static_cast<double>(c[i].x);
      const cv::Point a = c[i], b = c[i + 1];
      return a.x + static_cast<double>(y - a.y) * (b.x - a.x) / (b.y - a.y);
    };
    const int x0 = std::max(0, static_cast<int>(std::ceil(x_at(sc.left, li) - 1e-9)));
    const int x1 = std::min(dst.cols - 1, static_cast<int>(std::floor(x_at(sc.right, ri) + 1e-9)));
    uchar* row = dst.ptr<uchar>(y);
    for (int x = x0; x <= x1; ++x) row[x] = value;
  }
}

}  // namespace shipland::vision::detail
