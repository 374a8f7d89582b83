// vocc8: the heliport square from its sides' edge lines (square_edges.hpp).
#include "shipland/vision/square_edges.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <utility>

namespace shipland::vision::detail {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kThetaBins = 180;  // the normal's direction, 2 deg bins over 360 deg (the pad's side of a step is part of it)
constexpr double kThetaBin = 2.0 * kPi / kThetaBins;
constexpr int kRhoBin = 2;         // px
constexpr int kSample = 2;         // px either side of a step pixel where the two levels are read (edge_lines rounds for 2 only)
static_assert(kSample == 2);
constexpr int kFitThetaBins = 3;   // a line's step pixels: within 3 bins (6 deg) of its normal
constexpr double kFitDist = 1.5;   // and 1.5 px of it
constexpr int kMaxPeaks = 2 * kMaxEdgeLines;
constexpr int kRowStep = 2;       // every second row is read (half the cost; a side gives about half its step pixels)

double cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

bool in_range(int v, int lo, int hi) { return v >= lo && v < hi; }

// std::lround(v) for |v| < 2^31 (halves away from zero), without the library call: v - trunc(v)
// is exact in double, so the result is the same integer.
int round_half_away(double v) {
  const int r = static_cast<int>(v);  // truncates towards zero
  const double f = v - r;
  return r + static_cast<int>(f >= 0.5) - static_cast<int>(f <= -0.5);
}

bool intersect(const EdgeLine& a, const EdgeLine& b, Vec2& p) {
  const double den = cross2(a.d, b.d);
  if (std::abs(den) < std::sin(15.0 * kPi / 180.0)) return false;  // nearly parallel: no corner
  p = a.c + (cross2(b.c - a.c, b.d) / den) * a.d;
  return true;
}

// The line's step pixels [t0, t1] along it overlap the span of the side from p to q by at least
// 0.3 of the side and reach at most one side's length (+ 3 px) past its corners (a side's pieces
// lie on the side; a line that runs on far beyond the corner is some other edge).
bool covers_side(const EdgeLine& l, const Vec2& p, const Vec2& q) {
  const double s0 = (p - l.c).dot(l.d), s1 = (q - l.c).dot(l.d);
  const double lo = std::min(s0, s1), hi = std::max(s0, s1), len = hi - lo;
  return std::min(hi, l.t1) - std::max(lo, l.t0) >= 0.3 * len && l.t0 >= lo - len - 3.0 && l.t1 <= hi + len + 3.0;
}

// Convex in the given cyclic order (either orientation), no side shorter than 8 px.
bool convex_quad(const std::array<Vec2, 4>& q) {
  double sign = 0;
  for (int k = 0; k < 4; ++k) {
    const Vec2& a = q[static_cast<std::size_t>(k)];
    const Vec2& b = q[static_cast<std::size_t>((k + 1) % 4)];
    const Vec2& c = q[static_cast<std::size_t>((k + 2) % 4)];
    if ((b - a).norm() < 8.0) return false;
    const double z = cross2(b - a, c - b);
    if (z == 0 || (sign != 0 && (z > 0) != (sign > 0))) return false;
    sign = z;
  }
  return true;
}

}  // namespace

int edge_lines(const cv::Mat& gray, const cv::Mat& labels, const EdgeLevels& lv, double min_gradient, int min_votes, int max_lines, EdgeScratch& sc,
               std::array<EdgeLine, kMaxEdgeLines>& out) {
  const int rows = gray.rows, cols = gray.cols;
  max_lines = std::min(max_lines, kMaxEdgeLines);
  if (rows < 2 * kSample + 3 || cols < 2 * kSample + 3 || max_lines <= 0) return 0;
  const int diag = static_cast<int>(std::ceil(std::hypot(rows, cols)));
  const int n_rho = diag / kRhoBin * 2 + 2;  // rho in [-diag, diag]
  // The accumulator is all 0 between calls (its voted cells are cleared before returning; new
  // cells are 0), so only the voted rho span of each direction bin is read and cleared.
  sc.acc.resize(static_cast<std::size_t>(kThetaBins) * static_cast<std::size_t>(n_rho));
  // review15 S7: room for every pixel the scan can keep (every kRowStep-th row), taken once per
  // image size, so that a frame with more step pixels than the warm-up frames allocates nothing.
  const std::size_t max_px = static_cast<std::size_t>(rows / kRowStep + 1) * static_cast<std::size_t>(cols);
  if (sc.px.capacity() < max_px) {
    sc.px.reserve(max_px);
    sc.theta.reserve(max_px);
    sc.px_by_bin.reserve(max_px);
  }
  sc.px.clear();
  sc.theta.clear();
  std::array<double, kThetaBins> cs{}, sn{};
  for (int t = 0; t < kThetaBins; ++t) {
    cs[static_cast<std::size_t>(t)] = std::cos((t + 0.5) * kThetaBin);
    sn[static_cast<std::size_t>(t)] = std::sin((t + 0.5) * kThetaBin);
  }
  const auto rho_bin = [&](int t, double x, double y) {
    const double rho = x * cs[static_cast<std::size_t>(t)] + y * sn[static_cast<std::size_t>(t)];
    return std::clamp(round_half_away((rho + diag) / kRhoBin), 0, n_rho - 1);
  };
  // The Sobel kernel's weights sum to 8 x the gradient; at least 1, so that a pixel that passes has a
  // direction (review15 S6: min_mark_contrast 0 is valid and let flat pixels through).
  const int min_l1 = std::max(1, static_cast<int>(std::ceil(8.0 * min_gradient)));
  const int gate = static_cast<int>(std::floor(min_gradient));
  // The step pixels and their votes (each also in its two neighbouring direction bins: the
  // gradient's direction is read to a few degrees).
  const int x_end = cols - kSample;
  for (int y = kSample; y < rows - kSample; y += kRowStep) {
    const uchar* up = gray.ptr<uchar>(y - 1);
    const uchar* mid = gray.ptr<uchar>(y);
    const uchar* dn = gray.ptr<uchar>(y + 1);
    const uchar* l = labels.ptr<uchar>(y);
    for (int x = kSample; x < x_end; ++x) {
      const int z = l[x];
      if (z == 0) continue;
      const std::size_t zi = static_cast<std::size_t>(z);
      if (lv.pad_lo[0][zi] >= lv.pad_hi[0][zi] && lv.pad_lo[1][zi] >= lv.pad_hi[1][zi]) continue;
      // a cheap gate first: the central differences, about 2 x the gradient on a straight step
      // (half of that is asked: the Sobel test below decides)
      if (std::abs(mid[x + 1] - mid[x - 1]) + std::abs(dn[x] - up[x]) < gate) continue;
      const int gx = (up[x + 1] + 2 * mid[x + 1] + dn[x + 1]) - (up[x - 1] + 2 * mid[x - 1] + dn[x - 1]);  // 8 x DN/px
      const int gy = (dn[x - 1] + 2 * dn[x] + dn[x + 1]) - (up[x - 1] + 2 * up[x] + up[x + 1]);
      if (std::abs(gx) + std::abs(gy) < min_l1) continue;  // |g|_1 >= |g|_2
      // The samples kSample px either side along the gradient, at round(kSample g / |g|) per axis
      // (halves away from 0), from the integers: for kSample 2, |2 g_x / |g|| >= 0.5 <=> 16 g_x^2 >= |g|^2
      // and >= 1.5 <=> 16 g_x^2 >= 9 |g|^2. Neither is ever an equality for integer gradients
      // other than 0 (15 and 7 / 9 are not squares of rationals), and the quotient's double
      // rounding is far below the gap (>= 1 / (4 |g|^2)), so this is the same as rounding it.
      const int m2 = gx * gx + gy * gy;
      const auto offset = [m2](int gc) {
        const int r = static_cast<int>(16 * gc * gc >= m2) + static_cast<int>(16 * gc * gc >= 9 * m2);
        return gc < 0 ? -r : r;
      };
      const int sx = offset(gx), sy = offset(gy);
      const int xa = x + sx, ya = y + sy, xb = x - sx, yb = y - sy;
      const int g_light = gray.ptr<uchar>(ya)[xa], g_dark = gray.ptr<uchar>(yb)[xb];
      int reading = -1;
      bool pad_light = true;
      for (int k = 0; k < kEdgeReadings && reading < 0; ++k) {
        const std::size_t ki = static_cast<std::size_t>(k);
        if (lv.pad_lo[ki][zi] >= lv.pad_hi[ki][zi]) continue;
        pad_light = lv.pad_lo[ki][zi] >= lv.deck_hi[ki][zi];
        const int g_pad = pad_light ? g_light : g_dark, g_deck = pad_light ? g_dark : g_light;
        if (in_range(g_pad, lv.pad_lo[ki][zi], lv.pad_hi[ki][zi]) && in_range(g_deck, lv.deck_lo[ki][zi], lv.deck_hi[ki][zi])) reading = k;
      }
      if (reading < 0) continue;
      const double mag = std::sqrt(static_cast<double>(m2));
      const double ux = gx / mag, uy = gy / mag;  // towards the lighter side
      double th = pad_light ? std::atan2(uy, ux) : std::atan2(-uy, -ux);  // the normal towards the pad
      if (th < 0) th += 2.0 * kPi;
      const int t = std::min(static_cast<int>(th / kThetaBin), kThetaBins - 1);
      sc.px.emplace_back(x, y);
      sc.theta.push_back(static_cast<short>(t));
    }
  }
  if (static_cast<int>(sc.px.size()) < min_votes) return 0;
  // The step pixels by direction bin, so that a line's fit reads only its own bins; the
  // accumulator's rows are scanned only near bins that hold step pixels, over their voted span.
  std::array<int, kThetaBins + 1> bin_start{};
  for (const short t : sc.theta) ++bin_start[static_cast<std::size_t>(t) + 1];
  const auto bin_count = [&](int t) { return bin_start[static_cast<std::size_t>((t + 2 * kThetaBins) % kThetaBins) + 1]; };
  std::array<unsigned char, kThetaBins> scan{};
  for (int t = 0; t < kThetaBins; ++t) scan[static_cast<std::size_t>(t)] = bin_count(t - 1) + bin_count(t) + bin_count(t + 1) >= min_votes / 2;
  std::array<int, kThetaBins> r_lo, r_hi;  // each direction bin's voted rho bins [r_lo, r_hi] (empty: r_lo > r_hi)
  r_lo.fill(n_rho);
  r_hi.fill(-1);
  for (int t = 0; t < kThetaBins; ++t) bin_start[static_cast<std::size_t>(t) + 1] += bin_start[static_cast<std::size_t>(t)];
  for (std::size_t i = 0; i < sc.px.size(); ++i) {
    const int t = sc.theta[i], x = sc.px[i].x, y = sc.px[i].y;
    for (int dt = -1; dt <= 1; ++dt) {
      const int tb = (t + dt + kThetaBins) % kThetaBins;
      const int rb = rho_bin(tb, x, y);
      ++sc.acc[static_cast<std::size_t>(tb) * static_cast<std::size_t>(n_rho) + static_cast<std::size_t>(rb)];
      r_lo[static_cast<std::size_t>(tb)] = std::min(r_lo[static_cast<std::size_t>(tb)], rb);
      r_hi[static_cast<std::size_t>(tb)] = std::max(r_hi[static_cast<std::size_t>(tb)], rb);
    }
  }
  // The accumulator's local maxima (direction bins wrap) with at least min_votes / 2 votes (a
  // line's pixels spread over a few bins), the kMaxPeaks strongest. A cell outside its row's voted
  // span holds 0 < min_peak: only the span is read (its neighbours' rows are 0 outside theirs).
  std::array<std::pair<int, int>, kMaxPeaks> peak{};  // (votes, theta bin * n_rho + rho bin)
  int n_peak = 0;
  const int min_peak = std::max(2, min_votes / 2);
  for (int t = 0; t < kThetaBins; ++t) {
    if (!scan[static_cast<std::size_t>(t)]) continue;
    const int* row = &sc.acc[static_cast<std::size_t>(t) * static_cast<std::size_t>(n_rho)];
    const int* prev = &sc.acc[static_cast<std::size_t>((t + kThetaBins - 1) % kThetaBins) * static_cast<std::size_t>(n_rho)];
    const int* next = &sc.acc[static_cast<std::size_t>((t + 1) % kThetaBins) * static_cast<std::size_t>(n_rho)];
    const int r_end = std::min(n_rho - 2, r_hi[static_cast<std::size_t>(t)]);
    for (int r = std::max(1, r_lo[static_cast<std::size_t>(t)]); r <= r_end; ++r) {
      const int v = row[r];
      if (v < min_peak) continue;
      // ties go to the first cell in scan order
      if (v < row[r + 1] || v <= row[r - 1] || v < next[r - 1] || v < next[r] || v < next[r + 1] || v <= prev[r - 1] || v <= prev[r] ||
          v <= prev[r + 1])
        continue;
      if (n_peak < kMaxPeaks) {
        peak[static_cast<std::size_t>(n_peak++)] = {v, t * n_rho + r};
      } else {
        auto* weakest = std::min_element(peak.begin(), peak.end());
        if (v > weakest->first) *weakest = {v, t * n_rho + r};
      }
    }
  }
  for (int t = 0; t < kThetaBins; ++t)  // the accumulator back to all 0 (it is not read below)
    if (r_lo[static_cast<std::size_t>(t)] <= r_hi[static_cast<std::size_t>(t)])
      std::fill_n(sc.acc.begin() + static_cast<std::ptrdiff_t>(t) * n_rho + r_lo[static_cast<std::size_t>(t)],
                  r_hi[static_cast<std::size_t>(t)] - r_lo[static_cast<std::size_t>(t)] + 1, 0);
  // The step pixels' coordinates by direction bin (a counting sort, stable: within a bin in scan
  // order), read in place by the fits.
  sc.px_by_bin.resize(sc.px.size());
  {
    std::array<int, kThetaBins> fill{};
    for (std::size_t i = 0; i < sc.px.size(); ++i) {
      const std::size_t t = static_cast<std::size_t>(sc.theta[i]);
      sc.px_by_bin[static_cast<std::size_t>(bin_start[t] + fill[t]++)] = cv::Point2d(sc.px[i].x, sc.px[i].y);
    }
  }
  // Calls f(p) for each step pixel p within kFitThetaBins of bin t.
  const auto near_bin = [&](int t, auto&& f) {
    for (int dt = -kFitThetaBins; dt <= kFitThetaBins; ++dt) {
      const std::size_t tb = static_cast<std::size_t>((t + dt + kThetaBins) % kThetaBins);
      for (int k = bin_start[tb]; k < bin_start[tb + 1]; ++k) f(sc.px_by_bin[static_cast<std::size_t>(k)]);
    }
  };
  std::sort(peak.begin(), peak.begin() + n_peak, [](const auto& a, const auto& b) { return a.first > b.first || (a.first == b.first && a.second < b.second); });
  // Each peak's line: the total-least-squares fit of its step pixels (twice: from the bin's line,
  // then from the fit), kept unless a stronger line is the same one.
  int n_out = 0;
  for (int p = 0; p < n_peak && n_out < max_lines; ++p) {
    const int t = peak[static_cast<std::size_t>(p)].second / n_rho, r = peak[static_cast<std::size_t>(p)].second % n_rho;
    Vec2 nrm(cs[static_cast<std::size_t>(t)], sn[static_cast<std::size_t>(t)]);
    double rho = static_cast<double>(r) * kRhoBin - diag;
    double dist = 0.5 * kRhoBin + kFitDist;  // the bin's width, then the fit's
    EdgeLine L;
    bool ok = true;
    for (int iter = 0; iter < 2 && ok; ++iter) {
      double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
      int cnt = 0;
      near_bin(t, [&](const cv::Point2d& pt) {
        const double x = pt.x, y = pt.y;
        if (std::abs(x * nrm.x() + y * nrm.y() - rho) > dist) return;
        sx += x, sy += y, sxx += x * x, sxy += x * y, syy += y * y;
        ++cnt;
      });
      if (cnt < min_votes) {
        ok = false;
        break;
      }
      const double mx = sx / cnt, my = sy / cnt;
      const double cxx = sxx / cnt - mx * mx, cxy = sxy / cnt - mx * my, cyy = syy / cnt - my * my;
      const double th = 0.5 * std::atan2(2 * cxy, cxx - cyy);
      L.c = Vec2(mx, my);
      L.d = Vec2(std::cos(th), std::sin(th));
      L.n = Vec2(-L.d.y(), L.d.x());
      if (L.n.dot(nrm) < 0) L.n = -L.n;
      if (L.n.dot(nrm) < std::cos(2.0 * kFitThetaBins * kThetaBin)) ok = false;  // the fit turned away from the bin's direction
      nrm = L.n;
      rho = L.c.dot(nrm);
      dist = kFitDist;
    }
    if (!ok) continue;
    // The fitted line's step pixels: their number and extent.
    L.votes = 0;
    L.t0 = 1e18;
    L.t1 = -1e18;
    near_bin(t, [&](const cv::Point2d& pt) {
      const Vec2 q(pt.x, pt.y);
      if (std::abs((q - L.c).dot(L.n)) > kFitDist) return;
      const double s = (q - L.c).dot(L.d);
      L.t0 = std::min(L.t0, s);
      L.t1 = std::max(L.t1, s);
      ++L.votes;
    });
    if (L.votes < min_votes) continue;
    bool dup = false;
    for (int k = 0; k < n_out && !dup; ++k) {
      const EdgeLine& o = out[static_cast<std::size_t>(k)];
      dup = o.n.dot(L.n) > std::cos(2.0 * kFitThetaBins * kThetaBin) && std::abs((L.c - o.c).dot(o.n)) < 2.0 * kFitDist;
    }
    if (!dup) out[static_cast<std::size_t>(n_out++)] = L;
  }
  std::sort(out.begin(), out.begin() + n_out, [](const EdgeLine& a, const EdgeLine& b) { return a.votes > b.votes; });
  return n_out;
}

int quads_from_edge_lines(const std::array<EdgeLine, kMaxEdgeLines>& lines, int n, std::array<EdgeQuad, kMaxEdgeQuads>& out) {
  n = std::min(n, kMaxEdgeLines);
  const auto L = [&](int i) -> const EdgeLine& { return lines[static_cast<std::size_t>(i)]; };
  // i and j face each other: normals within 50 deg of opposite, each line on the other's pad side.
  const auto facing = [&](int i, int j) {
    return L(i).n.dot(L(j).n) < -std::cos(50.0 * kPi / 180.0) && L(i).n.dot(L(j).c - L(i).c) > 4.0 && L(j).n.dot(L(i).c - L(j).c) > 4.0;
  };
  const auto perpendicular = [&](int i, int j) { return std::abs(L(i).n.dot(L(j).n)) < std::cos(45.0 * kPi / 180.0); };
  int n_out = 0, n_four = 0;
  // Kept among the kMaxEdgeQuads with the most votes (quads of 4 before U's).
  const auto keep = [&](const EdgeQuad& q, int lo) {
    int slot = -1;
    if (n_out < kMaxEdgeQuads) {
      slot = n_out++;
    } else {
      for (int i = lo; i < n_out; ++i)
        if (out[static_cast<std::size_t>(i)].votes < q.votes && (slot < 0 || out[static_cast<std::size_t>(i)].votes < out[static_cast<std::size_t>(slot)].votes))
          slot = i;
      if (slot < 0) return;
    }
    out[static_cast<std::size_t>(slot)] = q;
  };
  const auto pad_inside = [&](const std::array<Vec2, 4>& q, const std::array<int, 4>& side_line, int n_sides) {
    Vec2 centre = Vec2::Zero();
    for (const Vec2& p : q) centre += 0.25 * p;
    for (int k = 0; k < n_sides; ++k) {
      const EdgeLine& l = L(side_line[static_cast<std::size_t>(k)]);
      if (l.n.dot(centre - l.c) <= 0) return false;
    }
    return true;
  };
  // Quads of 4 lines: pairs of facing lines (a, c) and (b, d), a perpendicular to b and d.
  for (int a = 0; a < n; ++a)
    for (int c = a + 1; c < n; ++c) {
      if (!facing(a, c)) continue;
      for (int b = a + 1; b < n; ++b) {
        if (b == c || !perpendicular(a, b) || !perpendicular(c, b)) continue;
        for (int d = b + 1; d < n; ++d) {
          if (d == c || !perpendicular(a, d) || !perpendicular(c, d) || !facing(b, d)) continue;
          std::array<Vec2, 4> q;  // corner k joins side k - 1 and side k; sides a, b, c, d
          if (!intersect(L(d), L(a), q[0]) || !intersect(L(a), L(b), q[1]) || !intersect(L(b), L(c), q[2]) || !intersect(L(c), L(d), q[3])) continue;
          if (!convex_quad(q)) continue;
          const std::array<int, 4> side{a, b, c, d};
          if (!pad_inside(q, side, 4)) continue;
          bool ok = true;
          std::array<double, 4> len{};
          for (int k = 0; k < 4; ++k) len[static_cast<std::size_t>(k)] = (q[static_cast<std::size_t>((k + 1) % 4)] - q[static_cast<std::size_t>(k)]).norm();
          for (int k = 0; k < 2 && ok; ++k) {
            const double r = len[static_cast<std::size_t>(k)] / len[static_cast<std::size_t>(k + 2)];
            ok = r <= 2.5 && r >= 1.0 / 2.5;
          }
          for (int k = 0; k < 4 && ok; ++k)
            ok = covers_side(L(side[static_cast<std::size_t>(k)]), q[static_cast<std::size_t>(k)], q[static_cast<std::size_t>((k + 1) % 4)]);
          if (!ok) continue;
          keep({q, -1, L(a).votes + L(b).votes + L(c).votes + L(d).votes}, 0);
        }
      }
    }
  n_four = n_out;
  std::sort(out.begin(), out.begin() + n_four, [](const EdgeQuad& x, const EdgeQuad& y) { return x.votes > y.votes; });
  // U's of 3 lines: a base b and its facing arms a, c; the open side between the arms' far ends.
  for (int b = 0; b < n && n_out < kMaxEdgeQuads; ++b)
    for (int a = 0; a < n; ++a) {
      if (a == b || !perpendicular(a, b)) continue;
      for (int c = a + 1; c < n; ++c) {
        if (c == b || !perpendicular(c, b) || !facing(a, c)) continue;
        std::array<Vec2, 4> q;
        if (!intersect(L(a), L(b), q[1]) || !intersect(L(b), L(c), q[2])) continue;
        // each arm's far end: its step pixels' end farthest into the pad from the base
        const auto far_end = [&](const EdgeLine& arm) {
          const Vec2 e0 = arm.c + arm.t0 * arm.d, e1 = arm.c + arm.t1 * arm.d;
          return L(b).n.dot(e0 - L(b).c) > L(b).n.dot(e1 - L(b).c) ? e0 : e1;
        };
        q[0] = far_end(L(a));
        q[3] = far_end(L(c));
        const double base = (q[2] - q[1]).norm();
        if (L(b).n.dot(q[0] - L(b).c) < 0.15 * base || L(b).n.dot(q[3] - L(b).c) < 0.15 * base) continue;
        if (!convex_quad(q)) continue;
        const std::array<int, 4> side{a, b, c, -1};
        if (!pad_inside(q, side, 3) || !covers_side(L(b), q[1], q[2])) continue;
        keep({q, 3, L(a).votes + L(b).votes + L(c).votes}, n_four);
      }
    }
  std::sort(out.begin() + n_four, out.begin() + n_out, [](const EdgeQuad& x, const EdgeQuad& y) { return x.votes > y.votes; });
  return n_out;
}

}  // namespace shipland::vision::detail
