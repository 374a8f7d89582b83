// vsquare: the heliport square's outline as a quadrilateral (square_outline.hpp).
#include "shipland/vision/square_outline.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include <Eigen/Dense>

namespace shipland::vision::detail {

namespace {

// A run of the simplified outline: chain points [first, last] (indices may exceed the chain's
// length: taken modulo it), its line (centre, unit direction) and whether it lies on the border.
struct Run {
  int first = 0, last = 0;
  Vec2 c = Vec2::Zero(), d = Vec2::UnitX();
  Vec2 p_first = Vec2::Zero(), p_last = Vec2::Zero();  // its trimmed ends
  double chord = 0;  // |last - first|, px
  bool border = false, fitted = false;
};

constexpr int kMaxVertices = 48;
constexpr int kMaxCandidates = 10;
constexpr int kMaxOpenCandidates = 16;  // vocc: for the U quads

double cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

bool intersect(const Run& a, const Run& b, Vec2& p) {
  const double den = cross2(a.d, b.d);
  if (std::abs(den) < std::sin(15.0 * 3.14159265358979 / 180.0)) return false;  // nearly parallel: no corner
  const double s = cross2(b.c - a.c, b.d) / den;
  p = a.c + s * a.d;
  return true;
}

}  // namespace

int quads_from_outline(const std::vector<cv::Point>& poly, cv::Size image, const OutlineLimits& lim, OutlineScratch& sc,
                       std::array<OutlineQuad, kMaxOutlineQuads>& quads) {
  // The chain: one point per pixel step along the traced border's segments.
  auto& chain = sc.chain;
  chain.clear();
  const int nv = static_cast<int>(poly.size());
  if (nv < 4) return 0;
  for (int i = 0; i < nv; ++i) {
    const cv::Point a = poly[static_cast<std::size_t>(i)], b = poly[static_cast<std::size_t>((i + 1) % nv)];
    const int steps = std::max(std::abs(b.x - a.x), std::abs(b.y - a.y));
    for (int s = 0; s < steps; ++s)
      chain.emplace_back(a.x + static_cast<int>(std::lround(static_cast<double>(s) * (b.x - a.x) / steps)),
                         a.y + static_cast<int>(std::lround(static_cast<double>(s) * (b.y - a.y) / steps)));
  }
  const int n = static_cast<int>(chain.size());
  if (n < 16) return 0;
  const auto P = [&](int i) {
    const cv::Point& q = chain[static_cast<std::size_t>(((i % n) + n) % n)];
    return Vec2(q.x, q.y);
  };
  // Douglas-Peucker on the closed chain, from its first point and the point farthest from it.
  const double eps = std::max(lim.dp_epsilon_min_px, lim.dp_epsilon_frac * n);
  sc.keep.assign(static_cast<std::size_t>(n), 0);
  int i1 = 0;
  double far = -1;
  for (int i = 0; i < n; ++i) {
    const double d = (P(i) - P(0)).squaredNorm();
    if (d > far) far = d, i1 = i;
  }
  if (i1 == 0) return 0;
  sc.keep[0] = sc.keep[static_cast<std::size_t>(i1)] = 1;
  std::array<std::pair<int, int>, 128> stack{};
  int top = 0;
  stack[static_cast<std::size_t>(top++)] = {0, i1};
  stack[static_cast<std::size_t>(top++)] = {i1, n};
  while (top > 0) {
    const auto [a, b] = stack[static_cast<std::size_t>(--top)];
    if (b - a < 2) continue;
    const Vec2 pa = P(a), pb = P(b);
    const Vec2 ab = pb - pa;
    const double len = ab.norm();
    int best = -1;
    double dmax = 0;
    for (int k = a + 1; k < b; ++k) {
      const double d = len > 1e-9 ? std::abs(cross2(ab, P(k) - pa)) / len : (P(k) - pa).norm();
      if (d > dmax) dmax = d, best = k;
    }
    if (best < 0 || dmax <= eps) continue;
    sc.keep[static_cast<std::size_t>(best % n)] = 1;
    if (top + 2 > static_cast<int>(stack.size())) continue;  // deep enough: this part stays as it is
    stack[static_cast<std::size_t>(top++)] = {a, best};
    stack[static_cast<std::size_t>(top++)] = {best, b};
  }
  std::array<int, kMaxVertices> v{};
  int m = 0;
  for (int i = 0; i < n; ++i)
    if (sc.keep[static_cast<std::size_t>(i)]) {
      if (m == kMaxVertices) return 0;  // not a simple outline
      v[static_cast<std::size_t>(m++)] = i;
    }
  if (m < 3) return 0;
  // The runs between vertices, their lines and whether they lie on the image border.
  std::array<Run, kMaxVertices> runs{};
  int longest = 0;
  for (int k = 0; k < m; ++k) {
    Run& r = runs[static_cast<std::size_t>(k)];
    r.first = v[static_cast<std::size_t>(k)];
    r.last = k + 1 < m ? v[static_cast<std::size_t>(k + 1)] : v[0] + n;
    longest = std::max(longest, r.last - r.first);
  }
  const double bx = image.width - 1 - lim.border_margin_px, by = image.height - 1 - lim.border_margin_px;
  for (int k = 0; k < m; ++k) {
    Run& r = runs[static_cast<std::size_t>(k)];
    const int len = r.last - r.first;
    if (len < lim.min_side_frac * longest || len < 4) continue;
    int on_border = 0;
    for (int i = r.first; i <= r.last; ++i) {
      const Vec2 p = P(i);
      on_border += p.x() <= lim.border_margin_px || p.y() <= lim.border_margin_px || p.x() >= bx || p.y() >= by;
    }
    r.border = 2 * on_border >= len + 1;
    if (r.border) continue;
    // Total-least-squares line of the run without its ends (a corner's rounding, a cut's start).
    const int trim = len >= 12 ? len / 8 : 0;
    sc.run.clear();
    for (int i = r.first + trim; i <= r.last - trim; ++i) sc.run.push_back(P(i));
    Vec2 c = Vec2::Zero();
    for (const Vec2& p : sc.run) c += p;
    c /= static_cast<double>(sc.run.size());
    double sxx = 0, sxy = 0, syy = 0;
    for (const Vec2& p : sc.run) {
      const Vec2 q = p - c;
      sxx += q.x() * q.x();
      sxy += q.x() * q.y();
      syy += q.y() * q.y();
    }
    const double th = 0.5 * std::atan2(2 * sxy, sxx - syy);
    r.c = c;
    r.d = Vec2(std::cos(th), std::sin(th));
    r.p_first = sc.run.front();
    r.p_last = sc.run.back();
    r.chord = (P(r.last) - P(r.first)).norm();
    r.fitted = true;
  }
  // Candidates: the longest fitted runs (at most `cap`), kept in the chain's order.
  const auto candidates = [&](int cap, std::array<int, kMaxOpenCandidates>& out) {
    int count = 0;
    const auto len_of = [&](int j) { return runs[static_cast<std::size_t>(j)].last - runs[static_cast<std::size_t>(j)].first; };
    for (int k = 0; k < m; ++k)
      if (runs[static_cast<std::size_t>(k)].fitted) {
        if (count < cap) {
          out[static_cast<std::size_t>(count++)] = k;
          continue;
        }
        int shortest = 0;  // replace the shortest kept if this one is longer (order restored below)
        for (int q = 1; q < count; ++q)
          if (len_of(out[static_cast<std::size_t>(q)]) < len_of(out[static_cast<std::size_t>(shortest)])) shortest = q;
        if (len_of(k) > len_of(out[static_cast<std::size_t>(shortest)])) out[static_cast<std::size_t>(shortest)] = k;
      }
    std::sort(out.begin(), out.begin() + count);
    return count;
  };
  std::array<int, kMaxOpenCandidates> cand{}, cand_u{};
  const int nc = candidates(kMaxCandidates, cand);
  // vocc: the U quads look among more runs: a light bar merged with the pad adds its own long edges.
  const int nu = lim.open_quads ? candidates(kMaxOpenCandidates, cand_u) : 0;
  if (nc < 4 && nu < 3) return 0;
  // The chain's orientation (sign of its shoelace area).
  double area2 = 0;
  for (int i = 0; i < nv; ++i) {
    const cv::Point a = poly[static_cast<std::size_t>(i)], b = poly[static_cast<std::size_t>((i + 1) % nv)];
    area2 += static_cast<double>(a.x) * b.y - static_cast<double>(b.x) * a.y;
  }
  const double orient = area2 >= 0 ? 1.0 : -1.0;
  std::array<double, kMaxOutlineQuads> len_of_quad{};
  int n_quads = 0;
  // Kept among the best kMaxOutlineQuads (by chain length on the sides), a near-duplicate (every
  // corner within 3 px) only if better than the one it duplicates.
  const auto keep = [&](const std::array<Vec2, 4>& q, double on_sides, double perim, int open_side) {
    int dup = -1;
    for (int i = 0; i < n_quads && dup < 0; ++i) {
      bool same = true;
      for (int s = 0; s < 4 && same; ++s) same = (quads[static_cast<std::size_t>(i)].corners[static_cast<std::size_t>(s)] - q[static_cast<std::size_t>(s)]).norm() < 3.0;
      if (same) dup = i;
    }
    int slot = dup;
    if (slot >= 0 && on_sides <= len_of_quad[static_cast<std::size_t>(slot)]) return;
    if (slot < 0) {
      if (n_quads < kMaxOutlineQuads) {
        slot = n_quads++;
      } else {
        slot = 0;
        for (int i = 1; i < n_quads; ++i)
          if (len_of_quad[static_cast<std::size_t>(i)] < len_of_quad[static_cast<std::size_t>(slot)]) slot = i;
        if (on_sides <= len_of_quad[static_cast<std::size_t>(slot)]) return;
      }
    }
    quads[static_cast<std::size_t>(slot)] = {q, on_sides / perim, open_side};
    len_of_quad[static_cast<std::size_t>(slot)] = on_sides;
  };
  // Convex, with the chain's orientation; no side much shorter than the longest. Returns the perimeter (0: not).
  const auto convex_perimeter = [&](const std::array<Vec2, 4>& q) {
    double perim = 0, max_side = 0, min_side = 1e300;
    for (int s = 0; s < 4; ++s) {
      const Vec2 e0 = q[static_cast<std::size_t>(s)] - q[static_cast<std::size_t>((s + 3) % 4)];
      const Vec2 e1 = q[static_cast<std::size_t>((s + 1) % 4)] - q[static_cast<std::size_t>(s)];
      if (!(orient * cross2(e0, e1) > 0)) return 0.0;
      perim += e1.norm();
      max_side = std::max(max_side, e1.norm());
      min_side = std::min(min_side, e1.norm());
    }
    return min_side < 0.2 * max_side ? 0.0 : perim;
  };
  // Run r lies on the side from c0 to c1 (its trimmed ends within run_off_side_frac of the side beyond its corners).
  const auto on_side = [&](const Run& r, const Vec2& c0, const Vec2& c1) {
    const Vec2 e = c1 - c0;
    const double L2 = e.squaredNorm();
    const double t0 = (r.p_first - c0).dot(e) / L2, t1 = (r.p_last - c0).dot(e) / L2;
    return std::min(t0, t1) >= -lim.run_off_side_frac && std::max(t0, t1) <= 1.0 + lim.run_off_side_frac;
  };
  for (int a = 0; a < nc; ++a)
    for (int b = a + 1; b < nc; ++b)
      for (int c = b + 1; c < nc; ++c)
        for (int d = c + 1; d < nc; ++d) {
          const std::array<const Run*, 4> R = {&runs[static_cast<std::size_t>(cand[static_cast<std::size_t>(a)])],
                                               &runs[static_cast<std::size_t>(cand[static_cast<std::size_t>(b)])],
                                               &runs[static_cast<std::size_t>(cand[static_cast<std::size_t>(c)])],
                                               &runs[static_cast<std::size_t>(cand[static_cast<std::size_t>(d)])]};
          // Corner q joins side q and side q + 1.
          std::array<Vec2, 4> q;
          bool ok = true;
          for (int s = 0; s < 4 && ok; ++s) ok = intersect(*R[static_cast<std::size_t>(s)], *R[static_cast<std::size_t>((s + 1) % 4)], q[static_cast<std::size_t>(s)]);
          if (!ok) continue;
          const double perim = convex_perimeter(q);
          if (!(perim > 0)) continue;
          // Each run lies on its side: side s runs from corner s - 1 to corner s.
          double on_sides = 0;
          for (int s = 0; s < 4 && ok; ++s) {
            const Run& r = *R[static_cast<std::size_t>(s)];
            ok = on_side(r, q[static_cast<std::size_t>((s + 3) % 4)], q[static_cast<std::size_t>(s)]);
            on_sides += r.chord;
          }
          if (!ok || on_sides < lim.min_support_frac * perim) continue;
          keep(q, on_sides, perim, -1);
        }
  // vocc: no quad of 4 runs: U quads of 3 (two arms and the base joining them; the fourth side
  // hidden, e.g. under a light bar whose edges run on beyond the pad). In the chain's cyclic order
  // A -> B -> C, corners A.B and B.C; the arms' far ends (A's first point, C's last, on their
  // lines) close the U provisionally: side 2 (corner 2 -> 3) is the open side.
  if (n_quads == 0 && lim.open_quads && nu >= 3)
    for (int a = 0; a < nu; ++a)
      for (int b = a + 1; b < nu; ++b)
        for (int c = b + 1; c < nu; ++c)
          for (int rot = 0; rot < 3; ++rot) {
            const std::array<int, 3> t = {cand_u[static_cast<std::size_t>(a)], cand_u[static_cast<std::size_t>(b)], cand_u[static_cast<std::size_t>(c)]};
            const Run& A = runs[static_cast<std::size_t>(t[static_cast<std::size_t>(rot)])];
            const Run& B = runs[static_cast<std::size_t>(t[static_cast<std::size_t>((rot + 1) % 3)])];
            const Run& C = runs[static_cast<std::size_t>(t[static_cast<std::size_t>((rot + 2) % 3)])];
            std::array<Vec2, 4> q;
            if (!intersect(A, B, q[0]) || !intersect(B, C, q[1])) continue;
            q[2] = C.c + (C.p_last - C.c).dot(C.d) * C.d;
            q[3] = A.c + (A.p_first - A.c).dot(A.d) * A.d;
            const double perim = convex_perimeter(q);
            if (!(perim > 0)) continue;
            const double base = (q[1] - q[0]).norm();
            if ((q[2] - q[1]).norm() < lim.open_min_depth_frac * base || (q[3] - q[0]).norm() < lim.open_min_depth_frac * base) continue;
            if (!on_side(A, q[3], q[0]) || !on_side(B, q[0], q[1]) || !on_side(C, q[1], q[2])) continue;
            const double on_sides = A.chord + B.chord + C.chord;
            if (on_sides < lim.min_support_frac * perim) continue;
            keep(q, on_sides, perim, 2);
          }
  // The most supported first.
  for (int i = 1; i < n_quads; ++i)
    for (int j = i; j > 0 && len_of_quad[static_cast<std::size_t>(j)] > len_of_quad[static_cast<std::size_t>(j - 1)]; --j) {
      std::swap(len_of_quad[static_cast<std::size_t>(j)], len_of_quad[static_cast<std::size_t>(j - 1)]);
      std::swap(quads[static_cast<std::size_t>(j)], quads[static_cast<std::size_t>(j - 1)]);
    }
  return n_quads;
}

// vocc: the square from three of its sides (square_outline.hpp).
bool complete_square_from_three_sides(const Mat3& K, const Mat3& K_inv, double side_m, const std::array<Vec2, 4>& cr, int j,
                                      std::array<Vec2, 4>& out) {
  const auto C = [&](int k) { return cr[static_cast<std::size_t>((j + k) % 4)]; };
  const auto h = [](const Vec2& p) { return Vec3(p.x(), p.y(), 1.0); };
  // The neighbours: side j + 1 (corner j + 1 -> j + 2) and side j + 3 (corner j + 3 -> j).
  Vec3 dn = K_inv * h(C(1)).cross(h(C(2))).cross(h(C(3)).cross(h(C(0))));
  if (!(dn.norm() > 1e-12)) return false;
  dn.normalize();
  Vec3 da = (K.transpose() * h(C(2)).cross(h(C(3)))).cross(dn);
  if (!(da.norm() > 1e-12)) return false;
  da.normalize();
  const Vec3 ra = K_inv * h(C(2)), rb = K_inv * h(C(3));
  Eigen::Matrix<double, 3, 2> M;
  M.col(0) = ra;
  M.col(1) = -rb;
  const Eigen::Matrix2d MtM = M.transpose() * M;
  if (!(std::abs(MtM.determinant()) > 1e-18)) return false;
  Eigen::Vector2d depth = MtM.inverse() * (M.transpose() * (side_m * da));
  if (depth.x() < 0 && depth.y() < 0) depth = -depth;
  if (!(depth.x() > 0 && depth.y() > 0)) return false;
  const Vec3 pa = depth.x() * ra, pb = depth.y() * rb;
  const auto project = [&](const Vec3& P, Vec2& uv) {
    if (!(P.z() > 1e-9)) return false;
    const Vec3 q = K * P;
    uv = q.head<2>() / q.z();
    return true;
  };
  // The neighbours' direction toward side j: the one whose image leaves corner j + 2 toward j + 1.
  Vec2 probe;
  if (!project(pa + 0.01 * side_m * dn, probe)) return false;
  if ((probe - C(2)).dot(C(1) - C(2)) < 0) dn = -dn;
  out = cr;
  return project(pa + side_m * dn, out[static_cast<std::size_t>((j + 1) % 4)]) && project(pb + side_m * dn, out[static_cast<std::size_t>(j)]);
}

namespace {

// vocc: Andrew's monotone chain over `pts` (sorted and made unique here) into `h`.
void monotone_chain(std::vector<cv::Point>& pts, std::vector<cv::Point>& h) {
  std::sort(pts.begin(), pts.end(), [](const cv::Point& p, const cv::Point& q) { return p.x < q.x || (p.x == q.x && p.y < q.y); });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  h.clear();
  const std::size_t n = pts.size();
  if (n < 3) {
    h.insert(h.end(), pts.begin(), pts.end());
    return;
  }
  // Twice the signed area of (o, p, q); > 0 for a left turn in x-right, y-up terms.
  const auto turn = [](const cv::Point& o, const cv::Point& p, const cv::Point& q) {
    return static_cast<long long>(p.x - o.x) * (q.y - o.y) - static_cast<long long>(p.y - o.y) * (q.x - o.x);
  };
  h.resize(2 * n);
  std::size_t k = 0;
  for (std::size_t i = 0; i < n; ++i) {  // the lower chain
    while (k >= 2 && turn(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
    h[k++] = pts[i];
  }
  for (std::size_t i = n - 1, lo = k + 1; i-- > 0;) {  // the upper chain
    while (k >= lo && turn(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
    h[k++] = pts[i];
  }
  h.resize(k - 1);  // the last point is the first
}

}  // namespace

// vocc: the hull of two borders' vertices (square_outline.hpp).
const std::vector<cv::Point>& convex_hull_of_two(const std::vector<cv::Point>& a, const std::vector<cv::Point>& b, OutlineScratch& sc) {
  sc.pts.clear();
  sc.pts.insert(sc.pts.end(), a.begin(), a.end());
  sc.pts.insert(sc.pts.end(), b.begin(), b.end());
  monotone_chain(sc.pts, sc.hull);
  return sc.hull;
}

// vocc3: the hull of one border's vertices (square_outline.hpp).
void convex_hull_of_one(const std::vector<cv::Point>& a, OutlineScratch& sc, std::vector<cv::Point>& out) {
  sc.pts.assign(a.begin(), a.end());
  monotone_chain(sc.pts, out);
}

}  // namespace shipland::vision::detail
