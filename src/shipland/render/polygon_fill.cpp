#include "shipland/render/polygon_fill.hpp"

#include <algorithm>
#include <cmath>

#include "shipland/core/error.hpp"

namespace shipland::render {

// Coordinates inside: X = u + 1/2, Y = v + 1/2, so that pixel (x, y) is the cell [x, x + 1] x [y, y + 1].
// acc_[row][c] collects, for the edges crossing that row, their signed height in cell c times the
// share of the cell to their right, and the rest in cell c + 1; the running sum along the row is
// then the covered area of each cell (a downward edge counts +, an upward one -).

void PolygonFiller::add_edge(Vec2 a, Vec2 b) {
  if (a.y() == b.y()) return;  // horizontal: no height
  const double dir = b.y() > a.y() ? 1.0 : -1.0;
  if (a.y() > b.y()) std::swap(a, b);
  const double dxdy = (b.x() - a.x()) / (b.y() - a.y());
  const double y_start = std::max(a.y(), 0.0), y_end = std::min(b.y(), static_cast<double>(H_));
  if (!(y_start < y_end)) return;
  const std::size_t stride = static_cast<std::size_t>(W_) + 2;
  const double W = W_;
  for (int r = static_cast<int>(std::floor(y_start)); r < H_ && r < y_end; ++r) {
    const double ya = std::max(static_cast<double>(r), y_start), yb = std::min(r + 1.0, y_end);
    if (!(ya < yb)) continue;
    const double xa = a.x() + (ya - a.y()) * dxdy, xb = a.x() + (yb - a.y()) * dxdy;
    const double d = dir * (yb - ya);
    double* row = acc_.data() + static_cast<std::size_t>(r) * stride;
    double lo = std::min(xa, xb), hi = std::max(xa, xb);
    if (hi - lo < 1e-12) {  // vertical within this row
      const double x = std::clamp(lo, 0.0, W);
      const int c = static_cast<int>(x);
      if (c >= W_) continue;
      const double f = x - c;
      row[c] += d * (1.0 - f);
      row[c + 1] += d * f;
      continue;
    }
    const double per_x = d / (hi - lo);  // height per unit of x along this piece
    if (lo < 0.0) {  // left of the image: it covers all of cell 0's width
      const double end = std::min(hi, 0.0);
      row[0] += per_x * (end - lo);
      lo = end;
    }
    hi = std::min(hi, W);  // right of the image: touches no pixel
    while (lo < hi) {
      const int c = static_cast<int>(lo);
      const double right = std::min(c + 1.0, hi);
      const double h = per_x * (right - lo), mid = 0.5 * (lo + right) - c;
      row[c] += h * (1.0 - mid);
      row[c + 1] += h * mid;
      lo = right;
    }
  }
}

double PolygonFiller::fill(const Vec2* pts, int n, const Rgb& colour, cv::Mat* image, cv::Mat* mask,
                           std::uint8_t mask_value) {
  if (image && image->type() != CV_8UC3) throw InputError("PolygonFiller: image must be CV_8UC3");
  if (mask && mask->type() != CV_8UC1) throw InputError("PolygonFiller: mask must be CV_8UC1");
  if (image && mask && image->size() != mask->size()) throw InputError("PolygonFiller: image and mask sizes differ");
  const cv::Mat* ref = image ? image : mask;
  if (!ref || n < 3) return 0.0;
  double x_min = 1e300, x_max = -1e300, y_min = 1e300, y_max = -1e300;
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(pts[i].x()) || !std::isfinite(pts[i].y())) return 0.0;
    x_min = std::min(x_min, pts[i].x() + 0.5);
    x_max = std::max(x_max, pts[i].x() + 0.5);
    y_min = std::min(y_min, pts[i].y() + 0.5);
    y_max = std::max(y_max, pts[i].y() + 0.5);
  }
  if (ref->cols != W_ || ref->rows != H_) {
    W_ = ref->cols;
    H_ = ref->rows;
    acc_.assign((static_cast<std::size_t>(W_) + 2) * static_cast<std::size_t>(H_), 0.0);
  }
  if (x_min >= W_ || y_min >= H_ || y_max <= 0.0 || x_max <= 0.0) return 0.0;
  const Vec2 half(0.5, 0.5);
  for (int i = 0; i < n; ++i) add_edge(pts[i] + half, pts[i + 1 == n ? 0 : i + 1] + half);
  // Rows and cells that edges touched; the sums are read and the buffer zeroed again.
  const int r0 = std::max(0, static_cast<int>(std::floor(y_min))), r1 = std::min(H_, static_cast<int>(std::ceil(y_max)));
  const int c0 = std::max(0, static_cast<int>(std::floor(x_min)));
  const int c1 = std::min(W_, static_cast<int>(std::floor(x_max)) + 1);  // last cell written (<= W)
  const std::size_t stride = static_cast<std::size_t>(W_) + 2;
  const double cb = colour.b, cg = colour.g, cr = colour.r;
  const auto to_u8 = [](double v) { return static_cast<std::uint8_t>(std::clamp(v + 0.5, 0.0, 255.0)); };
  const std::uint8_t full_b = to_u8(cb), full_g = to_u8(cg), full_r = to_u8(cr);
  double area = 0.0;
  for (int r = r0; r < r1; ++r) {
    double* row = acc_.data() + static_cast<std::size_t>(r) * stride;
    std::uint8_t* px = image ? image->ptr<std::uint8_t>(r) : nullptr;
    std::uint8_t* mk = mask ? mask->ptr<std::uint8_t>(r) : nullptr;
    double sum = 0.0;
    for (int c = c0; c <= c1; ++c) {
      sum += row[c];
      row[c] = 0.0;
      if (c >= W_) continue;
      const double cov = std::min(1.0, std::abs(sum));
      if (cov < 1e-9) continue;
      area += cov;
      if (mk && cov >= 0.5) mk[c] = mask_value;
      if (!px) continue;
      std::uint8_t* p = px + 3 * c;
      if (cov >= 1.0 - 1e-12) {
        p[0] = full_b, p[1] = full_g, p[2] = full_r;
      } else {
        p[0] = to_u8(p[0] + cov * (cb - p[0]));
        p[1] = to_u8(p[1] + cov * (cg - p[1]));
        p[2] = to_u8(p[2] + cov * (cr - p[2]));
      }
    }
    row[W_ + 1] = 0.0;
  }
  return area;
}

}  // namespace shipland::render
