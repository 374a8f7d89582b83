// vocc (issue 5): the quarter test of a square-outline pose whose H is mostly hidden; see
// quarter_test.hpp for what it decides and why.
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "shipland/vision/detector_impl.hpp"
#include "shipland/vision/foreign_colour.hpp"  // detail::median_of
#include "shipland/vision/quarter_test.hpp"
#include "shipland/vision/reconstruction.hpp"

namespace shipland::vision {

using namespace detail;

bool detail::quarter_accepts(const QuarterCounts& qc, const QuarterLimits& lim, int q) {
  return qc.levels && qc.contradictions(q) <= lim.max_contradictions && qc.paint_in[q] >= lim.points(lim.min_paint_in_area) &&
         qc.contradictions(1 - q) >= lim.points(lim.min_other_area);
}

namespace {

// The canonical H in the deck (metres; bars along x at yi <= |y| <= yo, |x| <= xo; crossbar
// |x| <= xc, |y| < yi), folded to the first quadrant (ax = |x|, ay = |y|).
struct HShape {
  double xo, yo, yi, xc;
  bool inside(double ax, double ay) const { return (ax <= xo && ay >= yi && ay <= yo) || (ax <= xc && ay <= yi); }
  // Inside: the distance to the complement (the bounding box's exterior, or the notch |x| >= xc,
  // |y| <= yi). Outside: the distance to the nearer of the bar and the crossbar.
  double depth(double ax, double ay) const {
    const double box = std::min(xo - ax, yo - ay);
    const double notch = ay > yi ? std::hypot(std::max(0.0, xc - ax), ay - yi) : xc - ax;
    return std::min(box, notch);
  }
  double distance(double ax, double ay) const {
    const double bar = std::hypot(std::max(0.0, ax - xo), std::max({0.0, yi - ay, ay - yo}));
    const double cross = std::hypot(std::max(0.0, ax - xc), std::max(0.0, ay - yi));
    return std::min(bar, cross);
  }
};

}  // namespace

// Hu: deck metres -> undistorted px. coarse: the square quad's own homography (a wider band).
// Fixed arrays only (no allocation).
bool Detector::Impl::quarter_test(const cv::Mat& bgr, const Mat3& Hu, bool coarse, QuarterCounts& qc) const {
  qc = QuarterCounts{};
  const QuarterLimits& lim = params.square_quarter;
  const auto& g = params.helipad;
  const bool dark = params.polarity == Polarity::kDarkMarks;
  const double c_min = params.min_verify_contrast * 255.0, ratio = params.verify_local_ratio;
  const double S = g.size_m, st = g.h_stroke_frac * S;
  const auto to_px = [&](double x, double y) { return image_px(apply_homography(Hu, Vec2(x, y))); };
  // The levels and colours: the ring's centre line where it beats both partners (paint), and
  // those partners (ground), medians.
  const double r_mid = 0.5 * (g.ring_outer_frac + g.ring_inner_frac) * S;
  const double half_w = 0.5 * (g.ring_outer_frac - g.ring_inner_frac) * S;
  const double off = half_w + std::min(0.5 * st, 0.5 * (0.5 - g.ring_outer_frac) * S);
  constexpr int kRing = 32;
  std::array<double, kRing> mark_v{};
  std::array<double, 2 * kRing> ground_v{};
  std::array<std::array<double, kRing>, 3> mark_c{};
  std::array<std::array<double, 2 * kRing>, 3> ground_c{};
  int n_mark = 0, n_ground = 0;
  for (int j = 0; j < kRing; ++j) {
    const double phi = 2.0 * std::numbers::pi * (j + 0.5) / kRing;
    const double c = std::cos(phi), s = std::sin(phi);
    const Vec2 um = to_px(r_mid * c, r_mid * s), u0 = to_px((r_mid - off) * c, (r_mid - off) * s),
               u1 = to_px((r_mid + off) * c, (r_mid + off) * s);
    const double m = sample_intensity(bgr, um, dark), g0 = sample_intensity(bgr, u0, dark), g1 = sample_intensity(bgr, u1, dark);
    if (m < 0 || g0 < 0 || g1 < 0) continue;
    const double hi = std::max(g0, g1);
    if (m - hi < std::max(c_min, ratio * hi)) continue;
    Vec3 cm, c0, c1;
    if (!sample_bgr(bgr, um, cm) || !sample_bgr(bgr, u0, c0) || !sample_bgr(bgr, u1, c1)) continue;
    for (int k = 0; k < 3; ++k) {
      mark_c[static_cast<std::size_t>(k)][static_cast<std::size_t>(n_mark)] = cm(k);
      ground_c[static_cast<std::size_t>(k)][static_cast<std::size_t>(n_ground)] = c0(k);
      ground_c[static_cast<std::size_t>(k)][static_cast<std::size_t>(n_ground + 1)] = c1(k);
    }
    mark_v[static_cast<std::size_t>(n_mark++)] = m;
    ground_v[static_cast<std::size_t>(n_ground++)] = g0;
    ground_v[static_cast<std::size_t>(n_ground++)] = g1;
  }
  // Half the ring's samples must show it as paint (the ring is found whole in this mode).
  if (n_mark < kRing / 2) return false;
  const double level_mark = median_of(mark_v.data(), n_mark), level_ground = median_of(ground_v.data(), n_ground);
  const double contrast = level_mark - level_ground;
  if (!(contrast >= std::max(c_min, 1.0))) return false;  // lead: >= 1 DN, so t below is finite with min_verify_contrast 0
  Vec3 paint_bgr, ground_bgr;
  for (int k = 0; k < 3; ++k) {
    paint_bgr(k) = median_of(mark_c[static_cast<std::size_t>(k)].data(), n_mark);
    ground_bgr(k) = median_of(ground_c[static_cast<std::size_t>(k)].data(), n_ground);
  }
  const double colour_tol = std::max(c_min, lim.colour_frac * contrast);
  qc.levels = true;
  // The stroke in image px at the centre (the smaller direction) sets the band's floor.
  const Vec2 p0 = to_px(0, 0), px_ = to_px(st, 0), py_ = to_px(0, st);
  const double stroke_px = std::min((px_ - p0).norm(), (py_ - p0).norm());
  if (!(stroke_px > 0)) return false;
  const double band_out = std::max(coarse ? lim.band_out_coarse_frac : lim.band_out_frac, lim.band_out_min_px / stroke_px) * st;
  const double band_in = std::max(coarse ? lim.band_in_coarse_frac : lim.band_in_frac, lim.band_in_min_px / stroke_px) * st;
  const HShape h{0.5 * g.h_height_frac * S, 0.5 * g.h_width_frac * S, 0.5 * g.h_width_frac * S - st, 0.5 * g.h_crossbar_frac * S};
  const double step = lim.step_frac * st;
  const double r_lim = g.ring_inner_frac * S - band_out;
  const int n = static_cast<int>(r_lim / step);
  // One grid point's reading: 0 no verdict, 1 paint, 2 bare pad, at uv and at its 4 neighbours
  // flat_px away (col: the point's own colour).
  const auto read = [&](const Vec2& u, Vec3& col) {
    const double v = sample_intensity(bgr, u, dark);
    if (v < 0) return 0;
    const double t = (v - level_ground) / contrast;
    const bool maybe_paint = t >= lim.paint_min_frac, maybe_bare = std::abs(t) <= lim.bare_max_frac;
    if (!maybe_paint && !maybe_bare) return 0;
    if (!sample_bgr(bgr, u, col)) return 0;
    if (maybe_paint) return (col - paint_bgr).cwiseAbs().maxCoeff() <= colour_tol ? 1 : 0;
    return (col - ground_bgr).cwiseAbs().maxCoeff() <= colour_tol ? 2 : 0;
  };
  const auto read_flat = [&](const Vec2& uv, Vec3& col) {
    const int r0 = read(uv, col);
    if (r0 == 0) return 0;
    const double f = lim.flat_px;
    Vec3 c_n;
    if (read(uv + Vec2(f, 0), c_n) != r0 || read(uv - Vec2(f, 0), c_n) != r0 || read(uv + Vec2(0, f), c_n) != r0 ||
        read(uv - Vec2(0, f), c_n) != r0)
      return 0;
    return r0;
  };
  // vocc7: a light occluder's own colour. Between the H's circumscribed circle (at either quarter)
  // and the ring's inner edge the helipad has bare pad only, so what reads as paint there (farther
  // than the band from both H_q) is something over the pad: its colour, the per-channel median of
  // those points, is the occluder's model. Where that model is farther than occluder_margin_frac of
  // the contrast from the ring's paint colour, a point read as paint counts as paint only when its
  // colour is nearer the ring's paint than the occluder's by that margin, else it has no verdict
  // (an occluder over the H or over the bare pad, or a mixed pixel between). A model within the
  // margin of the paint (a white occluder, paint-coloured dirt, a decoy's paint) changes nothing:
  // those points contradict both quarters as before.
  bool occ_model = false;
  Vec3 occ_bgr = Vec3::Zero();
  const double occ_margin = std::max(c_min, lim.occluder_margin_frac * contrast);
  if (lim.occluder_colour) {
    const double r_out = std::hypot(h.xo, h.yo) + band_out;
    std::array<std::array<int, 256>, 3> hist{};
    int n_occ = 0;
    for (int i = -n; i <= n; ++i)
      for (int k = -n; k <= n; ++k) {
        const double x = i * step, y = k * step, r2 = x * x + y * y;
        if (r2 > r_lim * r_lim || r2 <= r_out * r_out) continue;
        Vec3 col;
        if (read_flat(to_px(x, y), col) != 1) continue;
        for (int c = 0; c < 3; ++c) ++hist[static_cast<std::size_t>(c)][static_cast<std::size_t>(std::clamp(static_cast<int>(std::lround(col(c))), 0, 255))];
        ++n_occ;
      }
    if (n_occ >= lim.points(lim.occluder_min_area)) {
      for (int c = 0; c < 3; ++c) {
        int acc = 0, v = 0;
        for (; v < 255; ++v)
          if ((acc += hist[static_cast<std::size_t>(c)][static_cast<std::size_t>(v)]) * 2 >= n_occ) break;
        occ_bgr(c) = v;
      }
      occ_model = (occ_bgr - paint_bgr).cwiseAbs().maxCoeff() > occ_margin;
    }
    qc.occluder_points = n_occ;
    qc.occluder_model = occ_model;
  }
  for (int i = -n; i <= n; ++i)
    for (int k = -n; k <= n; ++k) {
      const double x = i * step, y = k * step;
      if (x * x + y * y > r_lim * r_lim) continue;
      const Vec2 uv = to_px(x, y);
      if (sample_intensity(bgr, uv, dark) < 0) continue;
      ++qc.points;
      Vec3 col;
      int r0 = read_flat(uv, col);
      if (r0 == 1 && occ_model &&
          (col - occ_bgr).cwiseAbs().maxCoeff() + occ_margin <= (col - paint_bgr).cwiseAbs().maxCoeff()) {
        ++qc.occluded;
        r0 = 0;
      }
      if (r0 == 0) continue;
      const bool paint = r0 == 1, bare = r0 == 2;
      qc.paint += paint;
      qc.bare += bare;
      // Quarter 0: the canonical H as the pose puts it; quarter 1: turned by 90 degrees (x <-> y).
      for (int q = 0; q < 2; ++q) {
        const double ax = std::abs(q == 0 ? x : y), ay = std::abs(q == 0 ? y : x);
        const bool in = h.inside(ax, ay);
        if (in ? h.depth(ax, ay) < band_in : h.distance(ax, ay) < band_out) continue;
        if (in) {
          qc.paint_in[q] += paint;
          qc.bare_in[q] += bare;
        } else {
          qc.paint_out[q] += paint;
          qc.bare_out[q] += bare;
        }
      }
    }
  VQ_LOG("  QT: %s occluder %d points, model %d (%.0f %.0f %.0f), %d given no verdict\n", coarse ? "coarse" : "final", qc.occluder_points,
         static_cast<int>(qc.occluder_model), occ_bgr(0), occ_bgr(1), occ_bgr(2), qc.occluded);
  VQ_LOG("  QT: %s points %d paint %d bare %d | q0 paint_in %d bare_out %d against %d+%d | q1 paint_in %d bare_out %d against %d+%d\n",
         coarse ? "coarse" : "final", qc.points, qc.paint, qc.bare, qc.paint_in[0], qc.bare_out[0], qc.paint_out[0], qc.bare_in[0],
         qc.paint_in[1], qc.bare_out[1], qc.paint_out[1], qc.bare_in[1]);
  return true;
}

}  // namespace shipland::vision
