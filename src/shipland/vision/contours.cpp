// Border following without allocation (declared in detector_impl.hpp): the algorithm of
// S. Suzuki and K. Abe, "Topological structural analysis of digitized binary images by border
// following", CVGIP 30 (1985), which cv::findContours implements. The same raster scan, the same
// start conditions, the same neighbourhood searches and the same CHAIN_APPROX_SIMPLE compression
// (a point is kept where the chain code changes), so the contours are the ones findContours
// returns, vertex for vertex (tested in detector_test.cpp); what differs is that every buffer is
// reused from call to call.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "shipland/vision/detector_impl.hpp"

namespace shipland::vision::detail {

namespace {

// Chain code directions 0..7: right, up-right, up, up-left, left, down-left, down, down-right
// (counter-clockwise on the screen), as (dx, dy).
constexpr int kDx[8] = {1, 1, 0, -1, -1, -1, 0, 1};
constexpr int kDy[8] = {0, -1, -1, -1, 0, 1, 1, 1};

}  // namespace

// Pixel values of the padded work image: 0 background, 1 foreground not yet on a traced border,
// +(id + 2) on border id, -(id + 2) on border id where the pixel's right neighbour is background
// examined by the trace (Suzuki's "-NBD").
int ContourTracer::trace(const cv::Mat& mask, std::vector<std::vector<cv::Point>>& contours,
                         std::vector<ContourInfo>& info) {
  const int w = mask.cols, h = mask.rows, step = w + 2;
  work_.resize(static_cast<std::size_t>(step) * static_cast<std::size_t>(h + 2));
  int* f = work_.data();
  std::fill(f, f + step, 0);
  std::fill(f + static_cast<std::ptrdiff_t>(step) * (h + 1), f + static_cast<std::ptrdiff_t>(step) * (h + 2), 0);
  for (int y = 0; y < h; ++y) {
    const uchar* m = mask.ptr<uchar>(y);
    int* row = f + static_cast<std::ptrdiff_t>(step) * (y + 1);
    row[0] = 0;
    row[w + 1] = 0;
    for (int x = 0; x < w; ++x) row[x + 1] = m[x] != 0 ? 1 : 0;
  }
  int delta[16];
  for (int k = 0; k < 8; ++k) delta[k] = delta[k + 8] = kDx[k] + kDy[k] * step;

  // vspeed4: the raster scan visits only the pixels where the mask changes between zero and
  // non-zero (found 8 bytes at a time). Every start condition of a new border needs such a change
  // (one of the two pixels is background), and the work image is zero exactly where the mask is.
  // Suzuki's lnbd (the last border met on the row) is only needed at a new border: it is then
  // taken by a backward scan of the pixels since the previous one, whose values have not changed
  // since the full scan would have visited them (only a border's following changes values, and
  // that happens at the new borders), so the borders, their order and their parents are the same.
  int n = 0;
  for (int y = 1; y <= h; ++y) {
    int* row = f + static_cast<std::ptrdiff_t>(step) * y;
    const uchar* m = mask.ptr<uchar>(y - 1);  // m[x - 1] is row[x]
    int lnbd = -1;     // the last border met on this row (-1: the frame), up to pixel `scanned`
    int scanned = 0;
    int k = 0;         // next mask index to examine: a change between m[k - 1] and m[k] (m[-1] = 0)
    while (k < w) {
      if (k == 0) {
        if (m[0] == 0) {
          k = 1;
          continue;
        }
      } else {
        // Skip 8 at a time where m[k - 1 .. k + 6] equals m[k .. k + 7].
        while (k + 8 <= w) {
          std::uint64_t a, b;
          std::memcpy(&a, m + k - 1, 8);
          std::memcpy(&b, m + k, 8);
          const std::uint64_t d = a ^ b;
          if (d != 0) {
            k += __builtin_ctzll(d) >> 3;
            break;
          }
          k += 8;
        }
        if (k >= w) break;
        if ((m[k] != 0) == (m[k - 1] != 0)) {
          ++k;
          continue;
        }
      }
      const int x = k + 1;  // the padded column of m[k]
      ++k;
      const int prev = row[x - 1], p = row[x];
      const bool outer = prev == 0 && p == 1;
      const bool hole = !outer && p == 0 && prev >= 1;
      if (!outer && !hole) continue;
      for (int xx = x - 1; xx > scanned; --xx) {  // lnbd over the pixels since the last new border
        const int v = row[xx];
        if (v != 0 && v != 1) {
          lnbd = (v > 0 ? v : -v) - 2;
          break;
        }
      }
      // A new border: its parent by Suzuki's rule from the last border on the row (B'):
      // same kind -> B''s parent, other kind -> B' itself. For a hole, also the outer border
      // of the component it belongs to (findContours' RETR_CCOMP parent).
      ContourInfo ci;
      ci.is_hole = hole;
      if (lnbd < 0) ci.parent = -1;
      else ci.parent = info[static_cast<std::size_t>(lnbd)].is_hole == hole ? info[static_cast<std::size_t>(lnbd)].parent : lnbd;
      if (hole) ci.outer = lnbd < 0 ? -1 : (info[static_cast<std::size_t>(lnbd)].is_hole ? info[static_cast<std::size_t>(lnbd)].outer : lnbd);
      if (n == static_cast<int>(info.size())) info.push_back(ci);
      else info[static_cast<std::size_t>(n)] = ci;
      if (n == static_cast<int>(contours.size())) contours.emplace_back();
      std::vector<cv::Point>& pts = contours[static_cast<std::size_t>(n)];
      pts.clear();
      const int ox = hole ? x - 1 : x;
      follow(row + ox, delta, n + 2, cv::Point(ox - 1, y - 1), hole, pts);
      // After the follow, pixel x holds this border's mark (an outer start) or is background (a
      // hole start, whose border pixel is x - 1): either way the last border met is this one.
      lnbd = n;
      scanned = x;
      ++n;
    }
  }
  return n;
}

// Steps 3.1-3.5 of Suzuki & Abe from the start pixel i0 (value 1 or a mark), marking the border
// with `mark`; pt is i0's position in the unpadded image. The code mirrors findContours' chain
// following so that the kept vertices are the same.
void ContourTracer::follow(int* i0, const int* delta, int mark, cv::Point pt, bool hole, std::vector<cv::Point>& pts) {
  // 3.1: clockwise from the background neighbour (left of an outer start, right of a hole start).
  int s = hole ? 0 : 4;
  const int s_start = s;
  int* i1 = nullptr;
  do {
    s = (s - 1) & 7;
    i1 = i0 + delta[s];
  } while (*i1 == 0 && s != s_start);
  if (s == s_start) {  // an isolated pixel
    *i0 = -mark;
    pts.push_back(pt);
    return;
  }
  int* i3 = i0;
  int prev_s = s ^ 4;
  for (;;) {
    // 3.3: counter-clockwise around i3 from the neighbour after the one we came from.
    const int s_end = s;
    int* i4 = nullptr;
    while (s < 15) {
      i4 = i3 + delta[++s];
      if (*i4 != 0) break;
    }
    s &= 7;
    // 3.4: the right neighbour was examined and is background -> negative mark.
    if (static_cast<unsigned>(s - 1) < static_cast<unsigned>(s_end)) *i3 = -mark;
    else if (*i3 == 1) *i3 = mark;
    if (s != prev_s) {  // CHAIN_APPROX_SIMPLE: keep the vertices where the direction changes
      pts.push_back(pt);
      prev_s = s;
    }
    pt.x += kDx[s];
    pt.y += kDy[s];
    // 3.5: back at the start, about to repeat the first move.
    if (i4 == i0 && i3 == i1) break;
    i3 = i4;
    s = (s + 4) & 7;
  }
}

// Scanline fill of a closed polygon with integer vertices (a traced outer border), pixel centres
// inside by the even-odd rule, plus every pixel on the polygon's edges (the border itself), with
// `value`. The filled set is the component and everything it encloses, as drawContours(FILLED).
void fill_contour(const std::vector<cv::Point>& poly, cv::Mat& dst, uchar value, std::vector<double>& xs) {
  const int n = static_cast<int>(poly.size());
  if (n == 0) return;
  int y_lo = poly[0].y, y_hi = poly[0].y;
  for (const cv::Point& p : poly) {
    y_lo = std::min(y_lo, p.y);
    y_hi = std::max(y_hi, p.y);
  }
  y_lo = std::max(y_lo, 0);
  y_hi = std::min(y_hi, dst.rows - 1);
  for (int y = y_lo; y <= y_hi; ++y) {
    xs.clear();
    for (int i = 0; i < n; ++i) {
      const cv::Point a = poly[static_cast<std::size_t>(i)], b = poly[static_cast<std::size_t>((i + 1) % n)];
      if ((a.y <= y && y < b.y) || (b.y <= y && y < a.y))
        xs.push_back(a.x + static_cast<double>(y - a.y) * (b.x - a.x) / (b.y - a.y));
    }
    std::sort(xs.begin(), xs.end());
    uchar* row = dst.ptr<uchar>(y);
    for (std::size_t k = 0; k + 1 < xs.size(); k += 2) {
      const int x0 = std::max(0, static_cast<int>(std::ceil(xs[k]))), x1 = std::min(dst.cols - 1, static_cast<int>(std::floor(xs[k + 1])));
      for (int x = x0; x <= x1; ++x) row[x] = value;
    }
  }
  // The edges (horizontal, vertical or diagonal runs between kept vertices).
  for (int i = 0; i < n; ++i) {
    cv::Point a = poly[static_cast<std::size_t>(i)];
    const cv::Point b = poly[static_cast<std::size_t>((i + 1) % n)];
    const int dx = (b.x > a.x) - (b.x < a.x), dy = (b.y > a.y) - (b.y < a.y);
    for (;;) {
      if (a.x >= 0 && a.y >= 0 && a.x < dst.cols && a.y < dst.rows) dst.at<uchar>(a.y, a.x) = value;
      if (a == b) break;
      a.x += dx;
      a.y += dy;
    }
  }
}

}  // namespace shipland::vision::detail
