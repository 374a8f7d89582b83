#include "shipland/vision/shape.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace shipland::vision {

namespace {

// vspeed11: the length of a contour step (dx, dy) in pixels, std::hypot(dx, dy). Border following
// with CHAIN_APPROX_SIMPLE gives steps along the 8 directions, mostly a few pixels long: those
// with |dx|, |dy| < kStepTable come from a table filled by std::hypot itself (the same doubles,
// without the library call, which was ~1 % of the peers' frame time), longer ones from hypot.
constexpr int kStepTable = 16;

struct StepLengths {
  double len[kStepTable][kStepTable];
  StepLengths() {
    for (int a = 0; a < kStepTable; ++a)
      for (int b = 0; b < kStepTable; ++b) len[a][b] = std::hypot(static_cast<double>(a), static_cast<double>(b));
  }
};

double step_length(cv::Point d) {
  static const StepLengths table;
  const int ax = d.x < 0 ? -d.x : d.x, ay = d.y < 0 ? -d.y : d.y;
  if (ax < kStepTable && ay < kStepTable) return table.len[ax][ay];  // hypot(|a|, |b|) = hypot(a, b)
  return std::hypot(static_cast<double>(d.x), static_cast<double>(d.y));
}

}  // namespace

void resample_closed_contour(const std::vector<cv::Point>& contour, int n, std::vector<cv::Point2f>& out) {
  out.resize(static_cast<std::size_t>(std::max(n, 0)));
  const std::size_t m = contour.size();
  if (n <= 0 || m == 0) return;
  // Perimeter of the closed polygon.
  double perimeter = 0.0;
  for (std::size_t i = 0; i < m; ++i) perimeter += step_length(contour[(i + 1) % m] - contour[i]);
  if (perimeter <= 0.0) {
    std::fill(out.begin(), out.end(), cv::Point2f(static_cast<float>(contour[0].x), static_cast<float>(contour[0].y)));
    return;
  }
  const double step = perimeter / n;
  std::size_t seg = 0;
  double seg_start = 0.0;  // arc length at contour[seg]
  for (int k = 0; k < n; ++k) {
    const double s = k * step;
    for (;;) {
      const cv::Point d = contour[(seg + 1) % m] - contour[seg];
      const double len = step_length(d);
      if (s <= seg_start + len || seg + 1 >= m) {
        const double a = len > 0 ? std::clamp((s - seg_start) / len, 0.0, 1.0) : 0.0;
        out[static_cast<std::size_t>(k)] = cv::Point2f(static_cast<float>(contour[seg].x + a * d.x),
                                                       static_cast<float>(contour[seg].y + a * d.y));
        break;
      }
      seg_start += len;
      ++seg;
    }
  }
}

void centroid_signature(const std::vector<cv::Point2f>& points, cv::Point2f centre, std::vector<double>& out) {
  out.resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const cv::Point2f d = points[i] - centre;
    out[i] = std::hypot(static_cast<double>(d.x), static_cast<double>(d.y));
  }
}

namespace {

// Index of the smallest value strictly between a and b going forward cyclically.
int cyclic_argmin(const std::vector<double>& s, int a, int b) {
  const int n = static_cast<int>(s.size());
  int best = (a + 1) % n;
  for (int i = (a + 1) % n; i != b; i = (i + 1) % n)
    if (s[static_cast<std::size_t>(i)] < s[static_cast<std::size_t>(best)]) best = i;
  return best;
}

}  // namespace

bool find_h_signature_extrema(const std::vector<double>& signature, double min_prominence, int smooth_half_window,
                              HSignatureExtrema& out, std::vector<double>& work) {
  const int n = static_cast<int>(signature.size());
  if (n < 16) return false;
  // Circular moving average.
  work.resize(static_cast<std::size_t>(n));
  const int w = std::clamp(smooth_half_window, 0, n / 8);
  for (int i = 0; i < n; ++i) {
    double acc = 0.0;
    for (int k = -w; k <= w; ++k) acc += signature[static_cast<std::size_t>((i + k + n) % n)];
    work[static_cast<std::size_t>(i)] = acc / (2 * w + 1);
  }
  const std::vector<double>& s = work;
  const double top = *std::max_element(s.begin(), s.end());
  if (!(top > 0.0)) return false;
  // The four maxima: greedy picks of the largest value, each suppressing a window of n/10 around it
  // (the H's corners are at least ~n/14 apart along its outline; a much closer pair is one corner).
  std::array<int, 5> picks{};
  const int suppress = std::max(2, n / 12);
  int found = 0;
  auto suppressed = [&](int i) {
    for (int p = 0; p < found; ++p) {
      const int d = std::abs(i - picks[static_cast<std::size_t>(p)]);
      if (std::min(d, n - d) <= suppress) return true;
    }
    return false;
  };
  while (found < 5) {
    int best = -1;
    for (int i = 0; i < n; ++i) {
      if (suppressed(i)) continue;
      // Only local maxima of the smoothed signature qualify.
      if (s[static_cast<std::size_t>(i)] < s[static_cast<std::size_t>((i + 1) % n)] ||
          s[static_cast<std::size_t>(i)] < s[static_cast<std::size_t>((i + n - 1) % n)])
        continue;
      if (best < 0 || s[static_cast<std::size_t>(i)] > s[static_cast<std::size_t>(best)]) best = i;
    }
    if (best < 0) break;
    picks[static_cast<std::size_t>(found++)] = best;
  }
  if (found < 4) return false;
  std::array<int, 4> mx{picks[0], picks[1], picks[2], picks[3]};
  std::sort(mx.begin(), mx.end());
  std::array<int, 4> mn{};
  for (int k = 0; k < 4; ++k) mn[static_cast<std::size_t>(k)] = cyclic_argmin(s, mx[static_cast<std::size_t>(k)], mx[static_cast<std::size_t>((k + 1) % 4)]);
  const double prom = min_prominence * top;
  for (int k = 0; k < 4; ++k) {
    const double v = s[static_cast<std::size_t>(mx[static_cast<std::size_t>(k)])];
    const double before = s[static_cast<std::size_t>(mn[static_cast<std::size_t>((k + 3) % 4)])];
    const double after = s[static_cast<std::size_t>(mn[static_cast<std::size_t>(k)])];
    if (v - before < prom || v - after < prom) return false;
  }
  // A fifth maximum as prominent as the four means the shape is not an H (e.g. a star, a polygon).
  if (found == 5) {
    const int i5 = picks[4];
    int k = 0;  // the maxima interval containing i5
    for (int j = 0; j < 4; ++j) {
      const int a = mx[static_cast<std::size_t>(j)], b = mx[static_cast<std::size_t>((j + 1) % 4)];
      const bool inside = a < b ? (i5 > a && i5 < b) : (i5 > a || i5 < b);
      if (inside) k = j;
    }
    const int a = mx[static_cast<std::size_t>(k)], b = mx[static_cast<std::size_t>((k + 1) % 4)];
    const double v5 = s[static_cast<std::size_t>(i5)];
    const double lo = std::max(s[static_cast<std::size_t>(cyclic_argmin(s, a, i5))], s[static_cast<std::size_t>(cyclic_argmin(s, i5, b))]);
    if (v5 - lo >= prom) return false;
  }
  // The minima alternate: two large (middle of the outer bar edges) and two small (crossbar).
  const double m0 = s[static_cast<std::size_t>(mn[0])], m1 = s[static_cast<std::size_t>(mn[1])];
  const double m2 = s[static_cast<std::size_t>(mn[2])], m3 = s[static_cast<std::size_t>(mn[3])];
  // The canonical H's bar minima are 4x its crossbar minima; demand a clear 1.5x under any view.
  const bool bars_first = std::min(m0, m2) > 1.5 * std::max(m1, m3);
  const bool bars_second = std::min(m1, m3) > 1.5 * std::max(m0, m2);
  if (!bars_first && !bars_second) return false;
  out.max_index = mx;
  out.min_index = mn;
  out.bars_first = bars_first;
  return true;
}

std::array<double, 7> log_hu_moments(const cv::Moments& m) {
  std::array<double, 7> hu{};
  cv::HuMoments(m, hu.data());
  for (double& h : hu) {
    const double a = std::abs(h);
    h = a > 1e-300 ? -std::copysign(1.0, h) * std::log10(a) : 0.0;
  }
  return hu;
}

cv::Moments subtract_moments(const cv::Moments& outer, const cv::Moments& hole) {
  // Raw spatial moments are additive over disjoint regions; central and normalised moments are
  // recomputed from them by cv::Moments' constructor.
  return cv::Moments(outer.m00 - hole.m00, outer.m10 - hole.m10, outer.m01 - hole.m01, outer.m20 - hole.m20,
                     outer.m11 - hole.m11, outer.m02 - hole.m02, outer.m30 - hole.m30, outer.m21 - hole.m21,
                     outer.m12 - hole.m12, outer.m03 - hole.m03);
}

double distance_to_line(cv::Point2f p, cv::Point2f a, cv::Point2f b) {
  const cv::Point2f d = b - a;
  const double len = std::hypot(static_cast<double>(d.x), static_cast<double>(d.y));
  if (len <= 0) return std::hypot(static_cast<double>(p.x - a.x), static_cast<double>(p.y - a.y));
  const double ex = static_cast<double>(p.x) - static_cast<double>(a.x), ey = static_cast<double>(p.y) - static_cast<double>(a.y);
  return std::abs(static_cast<double>(d.x) * ey - static_cast<double>(d.y) * ex) / len;
}

}  // namespace shipland::vision
