// vquad (issue 5, robustness): a pose from whatever part of the helipad is measured, for the
// robust pass when the H is too damaged (dirt, an occluder) for the 6 refined corners step 5
// needs. The helipad is redundant: the heliport square's four long sides against the deck, the
// ring's two circles and the H's twelve edges each constrain the pose; an occluder or dirt hides
// some of them, rarely all. Starting from a first homography (the ring fallback's ellipse and yaw),
// the edges are measured where it predicts them, the pose is fitted by the LM of 5c on all of them
// (H lines, square sides, ring edge points), and the measurement is repeated from the fitted pose.
// The pose then goes through the same 5d model check as every robust pose (local form: the H's and
// the ring's samples against their ground partners), and its measured H edges must all agree with it.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

#include "shipland/vision/detector_impl.hpp"
#include "shipland/vision/foreign_colour.hpp"
#include "shipland/vision/reconstruction.hpp"

#include <cstdio>

namespace shipland::vision {

using namespace detail;

// The H's edges where the pose puts them: at `per_edge` points along each of the 12 outline
// edges, the intensity partial_edge_offset_frac x the stroke inside the mark against as far outside
// it. A pair supports the pose (+1) if the inside beats the outside by max(c_min, ratio x outside);
// it is covered (0: dirt, an occluder, no evidence) if the inside is darker than the pad's ground
// level (the median outside of the supporting pairs) by the contrast, or the pair is flat at
// neither the ground's nor the marks' level; anything else (bare pad or mark paint on both sides, a
// dark inside against a bright outside) contradicts (-1), unless (vpair1, pair_dirt_covered) its
// inside is darker than the pad and off the pad's colour: dirt, covered. Returns false when no
// pair supports.
bool Detector::Impl::h_edge_pairs(const cv::Mat& bgr, const Pose& T, int per_edge, EdgePairs& ep) const {
  const auto& g = params.helipad;
  const auto deck = g.h_corners_D();
  const bool dark = params.polarity == Polarity::kDarkMarks;
  const double off = params.partial_edge_offset_frac * g.h_stroke_frac * g.size_m;
  const double c_min = params.min_verify_contrast * 255.0, ratio = params.verify_local_ratio;
  per_edge = std::clamp(per_edge, 1, EdgePairs::kMaxPerEdge);
  ep.n = 0;
  // The outline runs counter-clockwise in the deck (positive shoelace area): the outward normal
  // of edge a -> b is (dy, -dx) / |ab|.
  for (int e = 0; e < 12; ++e) {
    const Vec3& a = deck[static_cast<std::size_t>(e)];
    const Vec3& b = deck[static_cast<std::size_t>((e + 1) % 12)];
    const Vec3 d = b - a;
    const double len = d.norm();
    if (!(len > 0)) continue;
    const Vec3 nout(d.y() / len, -d.x() / len, 0.0);
    for (int k = 0; k < per_edge; ++k) {
      const Vec3 p = a + d * ((k + 0.5) / per_edge);
      Vec2 ui, uo;
      if (!camera.project(T * (p - off * nout), ui) || !camera.project(T * (p + off * nout), uo)) continue;
      const double vi = sample_intensity(bgr, ui, dark), vo = sample_intensity(bgr, uo, dark);
      if (vi < 0 || vo < 0) continue;
      const auto i = static_cast<std::size_t>(ep.n++);
      ep.in[i] = vi;
      ep.out[i] = vo;
      ep.edge[i] = static_cast<std::int8_t>(e);
      ep.verdict[i] = vi - vo >= std::max(c_min, ratio * vo) ? 1 : 0;
      if (params.foreign_colour_covered) {  // vocc
        ep.chroma_in[i] = sample_chroma(bgr, ui);
        ep.chroma_out[i] = sample_chroma(bgr, uo);
      }
    }
  }
  std::array<double, EdgePairs::kMax> gl{}, ml{};
  int n_ok = 0;
  for (int i = 0; i < ep.n; ++i)
    if (ep.verdict[static_cast<std::size_t>(i)] > 0) {
      gl[static_cast<std::size_t>(n_ok)] = ep.out[static_cast<std::size_t>(i)];
      ml[static_cast<std::size_t>(n_ok++)] = ep.in[static_cast<std::size_t>(i)];
    }
  if (n_ok == 0) return false;
  std::nth_element(gl.begin(), gl.begin() + n_ok / 2, gl.begin() + n_ok);
  std::nth_element(ml.begin(), ml.begin() + n_ok / 2, ml.begin() + n_ok);
  const double ground = gl[static_cast<std::size_t>(n_ok / 2)], mark = ml[static_cast<std::size_t>(n_ok / 2)];
  const double tol = std::max(c_min, ratio * ground);
  // vshad6 (marks_level_any_light): the marks' level in another light. A shadow scales paint and
  // pad alike, so a light other than the one of the medians shows as supporting pairs whose
  // outside (the pad) is off the ground's level by the tolerance and whose inside (the paint) is
  // off the marks' level: an inside within c_min of the inside of at least
  // marks_level_min_samples such pairs is paint in that light. (The paint's spread in one light,
  // blur or dirt on the paint, moves the inside alone and makes no light.) The one median of the
  // supporting insides lies between the lit and the shaded paint (robust_eval --seed 7
  // --negative-effect shadows --look helideck_green, negative 0: an odd H's paint on both sides of
  // 10 pairs at the shaded paint's 94 DN, pad 14 DN, against the medians 182 and 65, read as covered).
  const auto paint_in_other_light = [&](double v) {
    if (!params.marks_level_any_light || !(std::abs(v - mark) >= c_min)) return false;
    int n = 0;
    for (int i = 0; i < ep.n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      n += ep.verdict[k] > 0 && std::abs(ep.in[k] - v) < c_min && std::abs(ep.out[k] - ground) >= tol;
    }
    return n >= params.marks_level_min_samples;
  };
  // vocc: the marks' and the pad's colour (medians over the supporting pairs); a sample more
  // coloured than both by foreign_chroma_margin_dn is foreign (an occluder).
  double chroma_limit = std::numeric_limits<double>::infinity();
  if (params.foreign_colour_covered) {
    int k = 0;
    for (int i = 0; i < ep.n; ++i)
      if (ep.verdict[static_cast<std::size_t>(i)] > 0) {
        gl[static_cast<std::size_t>(k)] = ep.chroma_out[static_cast<std::size_t>(i)];
        ml[static_cast<std::size_t>(k++)] = ep.chroma_in[static_cast<std::size_t>(i)];
      }
    chroma_limit = foreign_chroma_limit(ml.data(), k, gl.data(), k, params.foreign_chroma_margin_dn);
  }
  // vcont4: the pad's colour at each place's luma (foreign_colour.hpp): the pad's and the H's
  // (luma, colour), medians over the supporting pairs' outside and inside. review12: only from at
  // least kMinPadColourPairs supporting pairs (with none, the medians were 0 and every coloured
  // place read as foreign, i.e. covered).
  constexpr int kMinPadColourPairs = 3;
  detail::PadColourModel pad_colour;
  if (params.foreign_colour_covered && params.pad_colour_covered) {
    std::array<double, EdgePairs::kMax> yo{}, yi{}, co{}, ci{};
    int k = 0;
    for (int i = 0; i < ep.n; ++i)
      if (ep.verdict[static_cast<std::size_t>(i)] > 0) {
        const auto j = static_cast<std::size_t>(k++), ii = static_cast<std::size_t>(i);
        yo[j] = dark ? 255.0 - ep.out[ii] : ep.out[ii];
        yi[j] = dark ? 255.0 - ep.in[ii] : ep.in[ii];
        co[j] = ep.chroma_out[ii];
        ci[j] = ep.chroma_in[ii];
      }
    if (k >= kMinPadColourPairs)
      pad_colour = detail::pad_colour_model(detail::median_of(yo.data(), k), detail::median_of(co.data(), k), detail::median_of(yi.data(), k),
                                            detail::median_of(ci.data(), k), params.foreign_chroma_margin_dn,
                                            params.pad_colour_any_light);
  }
  const auto raw = [&](double v) { return dark ? 255.0 - v : v; };
  // vpair1 (pair_dirt_covered): the pad's raw luma and colour (the ground and the supporting
  // outsides' median colour), the point of the pad's ray (luma, colour) from the origin; set only
  // from at least kMinPadColourPairs supporting pairs.
  double pad_y = 0, pad_c = 0;
  bool pad_ray_known = false;
  if (params.foreign_colour_covered && params.pair_dirt_covered && n_ok >= kMinPadColourPairs) {
    int k = 0;
    for (int i = 0; i < ep.n; ++i)
      if (ep.verdict[static_cast<std::size_t>(i)] > 0) gl[static_cast<std::size_t>(k++)] = ep.chroma_out[static_cast<std::size_t>(i)];
    pad_y = raw(ground);
    pad_c = detail::median_of(gl.data(), k);
    pad_ray_known = pad_y > 0;
  }
  // Dirt, not bare pad: darker than the pad by pair_dirt_min_dark_dn and off the pad's ray by
  // pair_dirt_min_chroma_dn (a shadow keeps bare pad on the ray; see DetectorParams).
  const auto dirt = [&](double v, double c) {
    if (!pad_ray_known || c < 0) return false;
    const double y = raw(v);
    return pad_y - y >= params.pair_dirt_min_dark_dn && std::abs(c - pad_c * y / pad_y) >= params.pair_dirt_min_chroma_dn;
  };
  for (int i = 0; i < ep.n; ++i) {
    auto& v = ep.verdict[static_cast<std::size_t>(i)];
    if (v > 0) continue;
    const double vi = ep.in[static_cast<std::size_t>(i)], vo = ep.out[static_cast<std::size_t>(i)];
    const bool dark_inside = vi <= ground - tol;
    const bool flat = std::abs(vi - vo) < std::max(c_min, ratio * std::max(vi, vo));
    const bool at_level = std::abs(vi - ground) < tol || std::abs(vi - mark) < c_min || (flat && paint_in_other_light(vi));
    // vshad5 (pad_colour_any_light): an inside of the pad's own colour ratio is bare pad in a
    // shadow (or more light), not dirt darker than the pad nor something flat over the mark.
    const bool shaded_pad = pad_colour.pad_in_other_light(raw(vi), ep.chroma_in[static_cast<std::size_t>(i)]);
    // vshad6 (pad_ray_not_foreign): the colour limit is absolute, the lit pad beside a shaded one
    // exceeds it; an inside on the pad's ray is bare pad, not foreign by that limit. The pair's
    // outside is then not foreign by that limit either (review14 N1): the pair is judged, not set
    // aside, which can only count against the pose.
    const bool over_chroma = (ep.chroma_in[static_cast<std::size_t>(i)] > chroma_limit || ep.chroma_out[static_cast<std::size_t>(i)] > chroma_limit) &&
                             !(params.pad_ray_not_foreign && shaded_pad);
    const bool foreign = over_chroma || pad_colour.foreign(raw(vi), ep.chroma_in[static_cast<std::size_t>(i)]) ||
                         pad_colour.foreign(raw(vo), ep.chroma_out[static_cast<std::size_t>(i)]);
    const bool dirt_inside = dirt(vi, ep.chroma_in[static_cast<std::size_t>(i)]);
    v = (((dark_inside || (flat && !at_level)) && !shaded_pad) || foreign || (dirt_inside && !shaded_pad)) ? 0 : -1;
  }
  return true;
}

// The partial pose's H-edge pair test: 4 pairs per edge (h_edge_pairs), the supporting ones at
// least partial_edge_min_fraction of those not covered and square_covered_min_fraction /
// verify_covered_min_fraction of all. An H of other proportions matches some of the H's edges but
// puts paint or bare pad across others (measured: a fat-crossbar H and a thin-stroked H passed the
// bar-centre samples of 5d's local form with 6 of 12 edges measured).
bool Detector::Impl::partial_edges_ok(const cv::Mat& bgr, const Pose& T, int& n_pairs, int& n_ok, int& n_covered) const {
  EdgePairs ep;
  const bool any = h_edge_pairs(bgr, T, 4, ep);
  n_pairs = ep.n;
  n_ok = n_covered = 0;
  if (!any) return false;
  for (int i = 0; i < ep.n; ++i) {
    n_ok += ep.verdict[static_cast<std::size_t>(i)] > 0;
    n_covered += ep.verdict[static_cast<std::size_t>(i)] == 0;
  }
  const int n = ep.n;
  const int seen = n - n_covered;
  const double min_all = square_relaxed ? params.square_covered_min_fraction : params.verify_covered_min_fraction;
  // vcont: a pose fixed by the square's 4 sides may rest on sparse evidence: enough pairs support
  // it and at most sparse_max_contradictions of those seen contradict it (most of the H under dirt).
  const bool sparse = square_relaxed && params.sparse_h_evidence && n_ok >= params.sparse_pairs_min_support &&
                      seen - n_ok <= params.sparse_max_contradictions;
  // vocc: a pose with occluded_check (a square-outline start or, vocc5, the square's 4 sides in the
  // fit) under an occluder: no pair seen contradicts it (occluded_pairs_min_support).
  const bool occluded = occluded_check && params.occluded_edges_covered && n_ok >= params.occluded_pairs_min_support && seen == n_ok;
  // vocc4: the dense quarter test confirmed the pose's H (params verify_dense_h).
  const bool dense = occluded_check && dense_h_confirmed;
  return n >= 24 && n_ok >= params.partial_edge_min_fraction * seen && (n_ok >= min_all * n || sparse || occluded || dense);
}

// vcont: paint in the H's notch where a partial pose puts it (params verify_notch_paint*; every
// partial pose since the lead's change, see below). A square-outline pose is fixed by the square's sides and the ring, which an odd-H
// decoy (render's odd_h: the same square and ring, an H of other proportions) shares with the
// helipad; a fat-stroked or fat-crossbar H puts its paint where the canonical notch is bare pad. On
// a grid (verify_notch_paint_step_frac strokes apart) over the canonical notch (inside the H's box,
// outside its stroke, farther than max(verify_notch_paint_edge_frac strokes, verify_notch_paint_edge_px
// px) from its outline: pose error, blur), a point is paint if it is at least
// verify_notch_paint_white_frac of the mark's contrast above the ground and its colour is the
// ring's paint (each channel within verify_notch_paint_colour_frac of the contrast: a light
// occluder of another colour is no paint), bare if within verify_notch_paint_grey_frac of the
// ground; anything else (dirt, a shadow, a dark occluder) has no verdict. The levels and the colour
// are the ring's centre-line samples that beat both partners (medians). The pose fails if at
// least verify_notch_paint_min_points points are paint and they are more than
// verify_notch_paint_max_frac of the points with a verdict. Fixed arrays only (no allocation).
// vshad7 (verify_notch_paint_local_light): the ground's level is the notch point's own light, not
// the ring's. The point's references are the bare pad halfway between the H's box and the ring,
// fore and aft of it at the same x (bare for the helipad and for every odd H, whose paint lies
// inside the canonical box or, turned, within 0.22 S of the centre). The point lies on the segment
// between them, so for a straight shadow edge (a light monotone along the segment) bare pad there
// lies between the two references' levels: paint is at least verify_notch_paint_white_frac of the
// contrast above the brighter, bare is within verify_notch_paint_grey_frac of the contrast of the
// range between them. Without it, a shadow edge across the notch (shaded ring, lit notch, or its
// penumbra) read as paint (foreign_eval --conditions shadowed: 9 frames of 400). The references are
// clamped to the range of the ring's ground partners (a straight shadow edge across the notch
// crosses the ring's circle too): dirt, or a letter's paint, on a reference is no light (printed
// pad seed 7 contamination negative 642, a letter in the ring, accepted without the clamp).
bool Detector::Impl::notch_paint_ok(const cv::Mat& bgr, const Pose& T, int& seen, int& paint) const {
  seen = paint = 0;
  if (!params.verify_notch_paint) return true;
  const auto& g = params.helipad;
  const bool dark = params.polarity == Polarity::kDarkMarks;
  const double c_min = params.min_verify_contrast * 255.0, ratio = params.verify_local_ratio;
  const double S = g.size_m, st = g.h_stroke_frac * S;
  const auto px = [&](double x, double y, Vec2& uv) { return camera.project(T * Vec3(x, y, 0), uv); };
  const auto sample = [&](double x, double y) {
    Vec2 uv;
    if (!px(x, y, uv)) return -1.0;
    return sample_intensity(bgr, uv, dark);
  };
  // Bilinear BGR at uv (inside: sample_intensity >= 0 there, the same bounds as sample_bgr's).
  const auto colour = [&](const Vec2& uv) {
    Vec3 c = Vec3::Zero();
    sample_bgr(bgr, uv, c);
    return c;
  };
  const double r_mid = 0.5 * (g.ring_outer_frac + g.ring_inner_frac) * S;
  const double half_w = 0.5 * (g.ring_outer_frac - g.ring_inner_frac) * S;
  const double off = half_w + std::min(0.5 * st, 0.5 * (0.5 - g.ring_outer_frac) * S);
  std::array<double, 32> mark_v{};
  std::array<std::array<double, 32>, 3> mark_c{};
  std::array<double, 64> ground_v{};
  int n_mark = 0, n_ground = 0;
  for (int j = 0; j < 32; ++j) {
    const double phi = 2.0 * std::numbers::pi * (j + 0.25) / 32;
    const double c = std::cos(phi), s = std::sin(phi);
    Vec2 uv;
    if (!px(r_mid * c, r_mid * s, uv)) continue;
    const double m = sample_intensity(bgr, uv, dark);
    const double g0 = sample((r_mid - off) * c, (r_mid - off) * s), g1 = sample((r_mid + off) * c, (r_mid + off) * s);
    if (m < 0 || g0 < 0 || g1 < 0) continue;
    const double hi = std::max(g0, g1);
    if (m - hi < std::max(c_min, ratio * hi)) continue;
    const Vec3 col = colour(uv);
    for (std::size_t k = 0; k < 3; ++k) mark_c[k][static_cast<std::size_t>(n_mark)] = col(static_cast<int>(k));
    mark_v[static_cast<std::size_t>(n_mark++)] = m;
    ground_v[static_cast<std::size_t>(n_ground++)] = g0;
    ground_v[static_cast<std::size_t>(n_ground++)] = g1;
  }
  if (n_mark < 8) return true;
  // The range of the ring's ground partners, their 1/8 and 7/8 quantiles: the lights the pad shows
  // (local light, below). A straight shadow edge through the H's box (within 0.25 S of the centre)
  // leaves on each side at least 2 acos(0.25 / r) of the partners' circles (78 degrees at the inner
  // partners' r = 0.32 S, 114 at the outer's 0.46 S): over 1/4 of the partners, more than 1/8;
  // dirt on fewer than 1/8 of them does not widen the range.
  std::array<double, 64> ground_q = ground_v;
  std::nth_element(ground_q.begin(), ground_q.begin() + n_ground / 8, ground_q.begin() + n_ground);
  const double ground_min = ground_q[static_cast<std::size_t>(n_ground / 8)];
  std::nth_element(ground_q.begin(), ground_q.begin() + (7 * n_ground) / 8, ground_q.begin() + n_ground);
  const double ground_max = ground_q[static_cast<std::size_t>((7 * n_ground) / 8)];
  const auto median = [](double* v, int n) {
    std::nth_element(v, v + n / 2, v + n);
    return v[n / 2];
  };
  const double level_mark = median(mark_v.data(), n_mark), level_ground = median(ground_v.data(), n_ground);
  Vec3 paint_bgr;
  for (std::size_t k = 0; k < 3; ++k) paint_bgr(static_cast<int>(k)) = median(mark_c[k].data(), n_mark);
  const double contrast = level_mark - level_ground;
  if (!(contrast >= c_min)) return true;
  const double colour_tol = std::max(c_min, params.verify_notch_paint_colour_frac * contrast);
  // The stroke in px at the H's centre (the smaller of its two directions), for the band left out
  // along the outline.
  Vec2 u0, ux, uy;
  if (!px(0, 0, u0) || !px(st, 0, ux) || !px(0, st, uy)) return true;
  const double stroke_px = std::min((ux - u0).norm(), (uy - u0).norm());
  if (!(stroke_px > 0)) return true;
  const double band = std::max(params.verify_notch_paint_edge_frac, params.verify_notch_paint_edge_px / stroke_px) * st;
  const double step = params.verify_notch_paint_step_frac * st;
  const double xo = 0.5 * g.h_height_frac * S, yo = 0.5 * g.h_width_frac * S, yi = yo - st, xc = 0.5 * g.h_crossbar_frac * S;
  // The notch: |y| < yi, xc < |x| < xo; a point's distance to the H's outline is the least of its
  // distances to the bars' inner sides (|y| = yi), the crossbar's edges (|x| = xc, where |y| < yi)
  // and, at the notch's open end, the bars' ends' corners.
  const int nx = static_cast<int>(xo / step), ny = static_cast<int>(yi / step);
  const double r_in = g.ring_inner_frac * S;
  for (int i = -nx; i <= nx; ++i)
    for (int k = -ny; k <= ny; ++k) {
      const double x = i * step, y = k * step, ax = std::abs(x), ay = std::abs(y);
      if (!(ax > xc + band && ax < xo && ay < yi - band)) continue;
      Vec2 uv;
      if (!px(x, y, uv)) continue;
      const double v = sample_intensity(bgr, uv, dark);
      if (v < 0) continue;
      // The bare pad's level at the point: the ring's ground, or (local light) between the levels
      // of the bare references at y = +-yr (halfway between the box's side |y| = yo and the ring's
      // inner edge at this x, less the band; only one inside the image: that one).
      double lo = level_ground, hi = level_ground;
      if (params.verify_notch_paint_local_light) {
        const double yr = 0.5 * (yo + std::sqrt(std::max(0.0, r_in * r_in - x * x)) - band);
        const double b0 = sample(x, yr), b1 = sample(x, -yr);
        if (b0 >= 0 && b1 >= 0) {
          lo = std::min(b0, b1);
          hi = std::max(b0, b1);
        } else if (b0 >= 0 || b1 >= 0) {
          lo = hi = std::max(b0, b1);
        }
        // A straight shadow edge through the notch crosses the ring's circle too, so each light
        // of the notch is one of the ring's partners': the references count within their range
        // only (dirt on a reference, dark dirt on the printed pad read inverted, is no light).
        lo = std::clamp(lo, ground_min, ground_max);
        hi = std::clamp(hi, ground_min, ground_max);
      }
      const double t = (v - hi) / contrast;
      const double grey_tol = params.verify_notch_paint_grey_frac * contrast;
      const bool grey = v >= lo - grey_tol && v <= hi + grey_tol;
      bool white = false;
      if (t >= params.verify_notch_paint_white_frac) {
        const Vec3 d = colour(uv) - paint_bgr;
        white = d.cwiseAbs().maxCoeff() <= colour_tol;
      }
      if (!white && !grey) continue;
      ++seen;
      paint += white;
    }
  VQ_LOG("  NP: notch seen %d paint %d (levels %.0f/%.0f)\n", seen, paint, level_ground, level_mark);
  return !(paint >= params.verify_notch_paint_min_points &&
           paint > params.verify_notch_paint_max_frac * seen);
}

// The homography deck (metres) -> undistorted px of a pose: K [r1 r2 t].
Mat3 Detector::Impl::homography_of_pose(const Pose& T) const {
  Mat3 M;
  M.col(0) = T.R.col(0);
  M.col(1) = T.R.col(1);
  M.col(2) = T.t;
  return camera.K() * M;
}


namespace {

// vcont: the pad's levels at a pose, from its H-edge pairs (h_edge_pairs' supporting pairs): the
// ground (the median outside), the marks (the median inside), the contrast about the ground
// (max(min_verify_contrast, verify_local_ratio x ground)) and the colour above which a place is
// foreign (foreign_chroma_limit; infinite when foreign_colour_covered is off). Intensities in DN.
struct PadLevels {
  double ground = 0, mark = 0, tol = 0, c_min = 0, chroma_limit = std::numeric_limits<double>::infinity();
};

// vcont: whether the place uv_img (image px) reads as something over the pad, neither its ground
// nor the marks' paint: more coloured than both (a coloured occluder: pale green, pink, lilac),
// darker than the ground by the contrast (a dark one), or lighter than the ground and darker than
// the paint by the contrast (a grey one). 1 yes, 0 no, -1 not seen.
int over_pad(const cv::Mat& bgr, const Vec2& uv_img, bool dark, const PadLevels& lv) {
  const double v = sample_intensity(bgr, uv_img, dark);
  if (v < 0) return -1;
  if (sample_chroma(bgr, uv_img) > lv.chroma_limit || v <= lv.ground - lv.tol) return 1;
  return v >= lv.ground + lv.tol && v <= lv.mark - lv.c_min ? 1 : 0;
}

}  // namespace

// Returns kLevelCount on success (det filled as by reconstruct), else kLevelPose or
// kLevelModelCheck. Hu: deck metres -> undistorted px, the first guess; diag_full: the H's
// diagonal in full-resolution px (its scale).
int Detector::Impl::partial_pose(const cv::Mat& bgr, Mat3 Hu, double diag_full, bool ring_found, Detection& det) {
  if (!params.partial_pose || params.pose_method != PoseMethod::kRefined) return kLevelPose;
  square_relaxed = false;
  quarter_decides = false;  // lead: set per round below; not left over from an earlier call
  // vocc5: set after the last round below; false again on every return (no later check sees it).
  occluded_check = false;
  struct ClearOnReturn {
    bool& flag;
    ~ClearOnReturn() { flag = false; }
  } const clear_occluded{occluded_check};
  const auto& g = params.helipad;
  const auto deck = g.h_corners_D();
  const auto sq_D = g.square_corners_D();
  const double stroke_px = stroke_from_diag(diag_full);
  const double side_px = diag_full / std::hypot(g.h_height_frac, g.h_width_frac);
  const double ring_w_px = stroke_px * (g.ring_outer_frac - g.ring_inner_frac) / g.h_stroke_frac;
  Pose T;
  bool have_T = false;
  PoseFit fit;
  int n_corners = 0, n_h = 0, n_sq = 0, n_ring = 0;
  std::array<Vec2, 12> cu;
  std::array<bool, 12> valid{};
  double sigma_h = 0;
  // Three rounds: measure where the current guess predicts the edges, fit, predict again. The
  // first two search as widely as 5a's coarse pass (the ring's affine map is a few px off under
  // perspective), the last as narrowly as its dense pass.
  for (int round = 0; round < 3; ++round) {
    const bool last = round == 2;
    const double half = last ? std::clamp(0.1 * stroke_px, 1.0, 2.0) : std::max(1.5, params.edge_search_frac * stroke_px);
    n_corners = refine_h_corners(bgr, Hu, stroke_px, half, last ? params.max_edge_samples : params.edge_samples, cu, valid);
    obs.clear();
    sigma_h = pooled_edges_into_obs(h_edges, params.pixel_sigma_floor_px, obs, &n_h);
    n_sq = 0;
    double sigma_sq = 0;  // vocc
    if (params.use_square_edges) {
      measure_square_edges(bgr, Hu, side_px);
      sigma_sq = pooled_edges_into_obs(square_edges, params.pixel_sigma_floor_px, obs, &n_sq);
    }
    n_ring = collect_ring_edges(bgr, Hu, ring_w_px);
    // vocc: in quarter mode (quarter_test.cpp) the square's 4 sides and the ring fix the pose and
    // the quarter test picks its quarter: the H's lines may be few or none (their noise then
    // taken from the square's sides when fewer than partial_min_h_lines).
    quarter_decides = quarter_check && n_sq == 4;
    if (quarter_decides && n_h < params.partial_min_h_lines) sigma_h = std::max(sigma_h, sigma_sq);
    // Enough to fix the pose: H edges for the yaw (the ring is round, the square 90-degree
    // symmetric) and the ring's points or the square's sides for the rest.
    if ((n_h < params.partial_min_h_lines && !quarter_decides) ||
        n_ring + params.partial_ring_points_per_side * n_sq < params.partial_min_ring_points)
      { VQ_LOG("  PP: round %d h %d sq %d ring %d corners %d\n", round, n_h, n_sq, n_ring, n_corners); return kLevelPose; }
    VQ_LOG("  PP: round %d h %d sq %d ring %d corners %d\n", round, n_h, n_sq, n_ring, n_corners);
    obs.edge_sigma_px = std::max(sigma_h, params.pixel_sigma_floor_px);
    obs.sigmas_known = true;
    obs.estimate_dilation = params.estimate_dilation;
    // lead: no blur share for the square here: a few H lines do not measure the marks' tensor
    // well enough to carry it to the sides, whose sizes it would then trade freely (seed 7
    // contamination frame 30, a square-outline pose with 2 H lines, was lost with it).
    obs.square_bias_anisotropic = false;
    obs.robust_k_sigma = params.pose_robust_k_sigma;
    obs.line_systematic_px = params.pose_line_systematic_px;
    obs.line_systematic_from_fit = params.pose_line_systematic_from_fit;
    // Candidates: the first round's from IPPE on the guess's image of the H's and the square's
    // corners, later rounds' the previous pose and its mirror.
    std::array<Pose, 2> cand;
    int nc = 0;
    if (!have_T) {
      std::array<Vec3, 8> pd;
      std::array<Vec2, 8> pp;
      for (int k = 0; k < 4; ++k) {
        pd[static_cast<std::size_t>(k)] = deck[static_cast<std::size_t>(HelipadGeometry::kHOuterCornerIndices[static_cast<std::size_t>(k)])];
        pd[static_cast<std::size_t>(4 + k)] = sq_D[static_cast<std::size_t>(k)];
      }
      for (int k = 0; k < 8; ++k) pp[static_cast<std::size_t>(k)] = image_px(apply_homography(Hu, pd[static_cast<std::size_t>(k)].head<2>()));
      std::array<double, 2> rms{};
      nc = planar_pose_candidates(camera, pd.data(), pp.data(), 8, cand, rms);
    } else {
      cand[0] = T;
      cand[1] = det.T_C_D_mirror;
      nc = 2;
    }
    if (nc == 0) return kLevelPose;
    std::array<PoseFit, 2> fits;
    std::array<bool, 2> ok{};
    for (int s = 0; s < nc; ++s)
      ok[static_cast<std::size_t>(s)] = refine_pose(camera, obs, cand[static_cast<std::size_t>(s)], fits[static_cast<std::size_t>(s)], params.pixel_sigma_floor_px);
    int best = ok[0] ? 0 : (nc > 1 && ok[1] ? 1 : -1);
    if (best < 0) return kLevelPose;
    if (nc > 1 && ok[0] && ok[1] && fits[1].cost < fits[0].cost) best = 1;
    // Outliers against the chosen pose dropped (a dirt blob's or an occluder's edge), refitted once.
    // vcont: with the square's fitted edge bias, as reconstruct's drop (detector_pose.cpp).
    const int dropped = drop_outliers(camera, cand[static_cast<std::size_t>(best)], fits[static_cast<std::size_t>(best)], 3.0,
                                      params.edge_outlier_px, obs);
    det.pose_outliers_dropped += dropped;
    if (dropped > 0)
      for (int s = 0; s < nc; ++s)
        if (ok[static_cast<std::size_t>(s)])
          ok[static_cast<std::size_t>(s)] = refine_pose(camera, obs, cand[static_cast<std::size_t>(s)], fits[static_cast<std::size_t>(s)], params.pixel_sigma_floor_px);
    if (!ok[static_cast<std::size_t>(best)]) return kLevelPose;
    if (nc > 1 && ok[0] && ok[1]) best = fits[1].cost < fits[0].cost ? 1 : 0;
    const int other = 1 - best;
    T = cand[static_cast<std::size_t>(best)];
    fit = fits[static_cast<std::size_t>(best)];
    if (nc > 1 && ok[static_cast<std::size_t>(other)]) {
      det.T_C_D_mirror = cand[static_cast<std::size_t>(other)];
      det.mirror_cost_ratio = fit.cost / std::max(1e-30, fits[static_cast<std::size_t>(other)].cost);
    } else {
      det.T_C_D_mirror = T;
      det.mirror_cost_ratio = 0;
    }
    have_T = true;
    Hu = homography_of_pose(T);
  }
  // The H's refined corners (of the last round, fewer than 6 allowed) against the pose.
  double css = 0;
  int nk = 0;
  for (int k = 0; k < 12; ++k) {
    if (!valid[static_cast<std::size_t>(k)]) continue;
    Vec2 uv;
    if (!camera.project(T * deck[static_cast<std::size_t>(k)], uv)) return kLevelPose;
    css += (uv - image_px(cu[static_cast<std::size_t>(k)])).squaredNorm();
    ++nk;
  }
  det.reprojection_rms_px = nk > 0 ? std::sqrt(css / (2.0 * nk)) : 0.0;
  // vsquare: a pose fixed by the square's 4 sides (and the ring) takes the square_* limits.
  square_relaxed = square_check && n_sq == 4;
  // vocc5: the square's 4 sides measured fix the pose with the ring whatever started it (params
  // occluded_rules_on_measured_square); review13 M1: the 4 sides still in the final fit, after the
  // outlier drop (its lines are the H's, dilation group 1, then the square's).
  int n_sq_fit = 0;
  for (const LineObservation& L : obs.lines) n_sq_fit += L.dilation_group != 1;
  occluded_check = square_check || (params.occluded_rules_on_measured_square && n_sq == 4 && n_sq_fit == 4);
  const double corner_limit_px = square_relaxed ? params.square_max_corner_rms_px : params.max_reprojection_rms_px;
  // vcont3: a corner RMS above the limit is judged again below, without the corners at an
  // occluder, where the pose's H-edge pairs are known (params occluder_corners_set_aside).
  const bool corners_deferred = det.reprojection_rms_px > corner_limit_px;
  if (corners_deferred && !(params.occluder_corners_set_aside && params.partial_dirty_edges_covered)) return kLevelPose;
  // vcont: the plausibility gates of reconstruct's poses (detector_pose.cpp, lead), where this fit
  // measures them: the square's edge bias when its sides are in the fit, the marks' dilation
  // anisotropy (the H's lines always are). Both reported in the Detection.
  {
    const Vec3 D = fit.dilation_px;
    det.mark_dilation_px = 0.5 * (D.x() + D.z());
    det.mark_dilation_anisotropy_px = std::hypot(0.5 * (D.x() - D.z()), D.y());
    det.square_edge_bias_px = n_sq > 0 ? fit.square_bias_px : 0.0;
    det.square_edge_bias_anisotropy_px = n_sq > 0 ? fit.square_bias_anisotropy_px : 0.0;
    if (std::abs(det.square_edge_bias_px) > params.max_square_edge_bias_px) return kLevelPose;
    if (det.mark_dilation_anisotropy_px > params.max_mark_dilation_anisotropy_px) return kLevelPose;
  }
  // vcont: the H edges under dirt: 8 pairs per edge at the pose; an edge whose pairs show dirt
  // (covered) and none against the pose is set aside by the H-edge test when its line is off
  // (measure_edge fits part of it along a dirt blob's border).
  h_edge_covered_valid = false;
  std::array<std::array<std::int8_t, 2>, 12> end_verdict{};  // vcont3: 1 supports, 0 covered, -1 against
  for (auto& ev : end_verdict) ev = {-2, -2};  // -2: no pair
  PadLevels levels;
  bool have_levels = false;
  if (params.partial_dirty_edges_covered) {
    EdgePairs ep;
    h_edge_pairs_ok.fill(0);
    h_edge_pairs_covered.fill(0);
    h_edge_pairs_bad.fill(0);
    if (h_edge_pairs(bgr, T, EdgePairs::kMaxPerEdge, ep)) {
      for (int i = 0; i < ep.n; ++i) {
        const auto e = static_cast<std::size_t>(ep.edge[static_cast<std::size_t>(i)]);
        const int v = ep.verdict[static_cast<std::size_t>(i)];
        (v > 0 ? h_edge_pairs_ok : v == 0 ? h_edge_pairs_covered : h_edge_pairs_bad)[e] += 1;
      }
      for (std::size_t e = 0; e < 12; ++e) h_edge_covered[e] = h_edge_pairs_bad[e] == 0 && h_edge_pairs_covered[e] >= 1;
      h_edge_covered_valid = true;
      // vcont3: each edge's pairs nearest its two ends (h_edge_pairs keeps an edge's pairs in order).
      for (int i = 0; i < ep.n; ++i) {
        const auto e = static_cast<std::size_t>(ep.edge[static_cast<std::size_t>(i)]);
        const std::int8_t v = ep.verdict[static_cast<std::size_t>(i)];
        if (i == 0 || ep.edge[static_cast<std::size_t>(i - 1)] != ep.edge[static_cast<std::size_t>(i)]) end_verdict[e][0] = v;
        end_verdict[e][1] = v;
      }
      // vcont: the pad's levels for the occluder-border test below.
      std::array<double, EdgePairs::kMax> gl{}, ml{}, gc{}, mc{};
      int k = 0;
      for (int i = 0; i < ep.n; ++i)
        if (ep.verdict[static_cast<std::size_t>(i)] > 0) {
          const auto j = static_cast<std::size_t>(k++);
          gl[j] = ep.out[static_cast<std::size_t>(i)];
          ml[j] = ep.in[static_cast<std::size_t>(i)];
          gc[j] = ep.chroma_out[static_cast<std::size_t>(i)];
          mc[j] = ep.chroma_in[static_cast<std::size_t>(i)];
        }
      if (k > 0) {  // h_edge_pairs returned true: at least one pair supports
        std::nth_element(gl.begin(), gl.begin() + k / 2, gl.begin() + k);
        std::nth_element(ml.begin(), ml.begin() + k / 2, ml.begin() + k);
        levels.ground = gl[static_cast<std::size_t>(k / 2)];
        levels.mark = ml[static_cast<std::size_t>(k / 2)];
        levels.c_min = params.min_verify_contrast * 255.0;
        levels.tol = std::max(levels.c_min, params.verify_local_ratio * levels.ground);
        if (params.foreign_colour_covered)
          levels.chroma_limit = foreign_chroma_limit(mc.data(), k, gc.data(), k, params.foreign_chroma_margin_dn);
        have_levels = true;
      }
    }
  }
  // Every measured H edge must agree with the pose (the test 5d applies above 0.8 px of corner
  // RMS, here whatever the corners: with few corners their RMS says little), and so must the
  // square's sides.
  const auto done = [&](int status) {
    h_edge_covered_valid = false;
    dense_h_confirmed = false;
    return status;
  };
  // vcont3: a corner RMS above the limit without the corners at an occluder (params
  // occluder_corners_set_aside). Where an occluder's border crosses the H (a bar, a disc), the two
  // lines of the H's edges cut there meet on the occluder's corner, not the H's (robust_eval --seed
  // 7 occlusion_25 frames 79, 111, 156: one such corner 4.6-8.8 px off, the poses 0.001-0.38 deg
  // from the truth, refused at 1.57-2.28 px of RMS). Such a corner has a covered pair next to it
  // on one of its two edges. The others must agree with the pose within verify_max_rms_px (0.8
  // px), the limit on a complete H's corners in the 5d: with the limit of the partial pose (1.5
  // px) detect_eval --paper-frames 300 occlusion_25 frame 59 (a dark disc over half the H) passed
  // 4.9 deg off, 1.40 px over the 8 corners left (one left out). The lines themselves are judged
  // by the H-edge test below.
  // The RMS of the refined corners not at an occluder (n_left of them); false if a corner does not
  // project.
  const auto corners_left_rms = [&](double& rms_left, int& n_left) {
    double css_left = 0;
    n_left = 0;
    for (int k = 0; k < 12; ++k) {
      if (!valid[static_cast<std::size_t>(k)]) continue;
      // Corner k ends edge k-1 (its last pair) and starts edge k (its first pair).
      const auto e_in = static_cast<std::size_t>((k + 11) % 12), e_out = static_cast<std::size_t>(k);
      const bool at_occluder = end_verdict[e_in][1] == 0 || end_verdict[e_out][0] == 0;
      Vec2 uv;
      if (!camera.project(T * deck[static_cast<std::size_t>(k)], uv)) return false;
      const double err_px = (uv - image_px(cu[static_cast<std::size_t>(k)])).norm();
      VQ_LOG("  OC corner %d: err %.2f end pairs %d %d%s\n", k, err_px, end_verdict[e_in][1], end_verdict[e_out][0],
             at_occluder ? ": at an occluder" : "");
      if (at_occluder) continue;
      css_left += err_px * err_px;
      ++n_left;
    }
    rms_left = n_left > 0 ? std::sqrt(css_left / (2.0 * n_left)) : 0.0;
    VQ_LOG("  OC: corner rms %.2f -> %.2f over the %d not at an occluder\n", det.reprojection_rms_px, rms_left, n_left);
    return true;
  };
  if (corners_deferred) {
    if (!h_edge_covered_valid) return done(kLevelPose);
    double rms_left = 0;
    int n_left = 0;
    if (!corners_left_rms(rms_left, n_left)) return done(kLevelPose);
    if (n_left < params.occluder_corners_min_left || rms_left > params.verify_max_rms_px) return done(kLevelPose);
  }
  // vcont: on a pose fixed by the square's 4 sides and the ring (square_relaxed), an H edge off
  // the pose with no pair against it is measured again on the pose's edge, narrowly (params
  // verify_remeasure_*): a dirt blob's border beside the edge, which the last round's wider search
  // and area window took for the edge in part of its samples, is not reached then, and the samples
  // whose edge is under the dirt find no step. The test below judges the new line like any other.
  // (On poses with fewer sides a narrow search also pulls the lines of a pose 2 px off onto it:
  // robust_eval seed 7 occlusion frame 93, 3 sides, 3.5 deg off, passed.)
  if (params.verify_remeasure_off_edges && h_edge_covered_valid && square_relaxed) {
    const Mat3 K = camera.K();
    const Mat3 Hp = homography_of_pose(T);
    for (std::size_t e = 0; e < 12; ++e) {
      EdgeFit& ef = h_edges[e];
      if (!ef.ok || h_edge_pairs_bad[e] != 0 || line_rms_to_pose(K, T, ef.line) <= params.verify_line_max_px) continue;
      const Vec2 a = apply_homography(Hp, deck[e].head<2>()), b = apply_homography(Hp, deck[(e + 1) % 12].head<2>());
      const double len = (b - a).norm();
      if (len < 3.0) continue;
      const Vec2 t = (b - a) / len;
      const Vec2 nout(t.y(), -t.x());
      const double half = params.verify_remeasure_half_px;
      EdgeFit again;
      const bool found = measure_edge(bgr, a, b, nout, half, params.verify_remeasure_window_px, std::min(0.45 * len, half + 1.5),
                                      params.max_edge_samples, true, again);
      VQ_LOG("  RM edge %zu: rms %.2f n %d -> %s rms %.2f n %d\n", e, line_rms_to_pose(K, T, ef.line), ef.line.count, found ? "found" : "none",
             found ? line_rms_to_pose(K, T, [&] { LineObservation l = again.line; l.a_D = ef.line.a_D; l.b_D = ef.line.b_D; return l; }()) : 0.0,
             found ? again.line.count : 0);
      if (!found || again.line.count < params.verify_remeasure_min_fraction * ef.line.count) continue;
      again.line.a_D = ef.line.a_D;
      again.line.b_D = ef.line.b_D;
      again.line.dilation_group = ef.line.dilation_group;
      again.line.outward = nout;
      ef = again;
    }
  }
  // vcont: an H edge off the pose measured along an occluder's border. Where an occluder (a bar,
  // a disc) crosses the H or ends beside an H edge, the edge's search finds the occluder's border
  // and fits its line along it, 1-3 px off the H's edge (robust_eval --seed 7 occlusion_25 frames
  // 47 and 57: one such edge of 8, the poses 0.02 and 0.07 deg from the truth, refused by the
  // H-edge test). Such a line is not the H's, and it is set aside (not measured) if
  // (1) the pose's own edge shows the H's step at >= partial_border_min_pairs_ok of its 8 pairs and none
  //     against it, or hides it wholly (none supporting, none against, >= partial_border_min_pairs_covered
  //     covered), and
  // (2) one side of the measured line is something over the pad (over_pad: foreign colour, darker
  //     than the pad, grey between pad and paint) at >= partial_border_min_over of partial_border_places places.
  // An H of other proportions (a decoy) has paint and bare pad beside its shifted edge, and fails
  // (2). (1) matters: seed 7 occlusion frame 93's pose, 3.5 deg off, has an off edge with a bar
  // beside it and only 4 of its 8 pairs supporting; with (1) at 4 pairs it passed.
  // vocc9 (params partial_border_tilt_deg): (2) also holds if the measured line crosses the pose's
  // edge at a clear angle. Every H edge, of any proportions, is parallel to a deck axis and the
  // pose puts it within a fraction of a degree, so such a line is the straight border of something
  // across the edge; a light occluder's border reads as the H's step (paint-bright on one side,
  // pad on the other) and its colour as paint, which (2)'s places do not tell from the H (robust_eval
  // --seed 11 occlusion_25 frames 46, 67: lines 10.2 and 10.9 deg off their edges, 7-8 of 8 pairs
  // supporting; the poses 0.03-0.04 deg from the truth). tilted_only: only this form of (2).
  // review15 S2: a pose error turns every H line against its edge alike (a yaw error by its own
  // angle), an occluder's border turns one. A line counts as tilted only where the median signed
  // angle of the pose's other measured H lines that are not tilted themselves is within
  // partial_border_tilt_others_deg: the rest of the H agrees with the pose (seed 7 occlusion 093's
  // pose, 3.5 deg off, has its lines 5.7-5.9 deg off alike; a pose 8 deg or more off has no line left
  // to agree).
  int n_tilted_only = 0;  // review15 S1: lines set aside by the tilt alone (none beside them over the pad)
  const auto set_aside_border_edges = [&](bool tilted_only) {
    int n_set_aside = 0;
    const bool dark = params.polarity == Polarity::kDarkMarks;
    const Mat3 K = camera.K();
    const Mat3 Hp = homography_of_pose(T);  // vocc9: the pose's edges in undistorted px, as the lines
    // vocc9: a line is tilted where |cos| of its angle to the edge is at most cos_tilt (-1: never).
    const double cos_tilt = params.partial_border_tilt_deg > 0 ? std::cos(params.partial_border_tilt_deg * std::numbers::pi / 180.0) : -1.0;
    const double off_px = params.partial_edge_offset_frac * stroke_px + params.partial_border_offset_px;
    // review15 S2: each measured line's signed angle to the pose's edge (rad, in (-pi/2, pi/2]).
    std::array<double, 12> signed_angle{};
    std::array<bool, 12> measured{};
    for (std::size_t e = 0; e < 12; ++e) {
      if (!h_edges[e].ok) continue;
      const Vec2 edge_dir = (apply_homography(Hp, deck[(e + 1) % 12].head<2>()) - apply_homography(Hp, deck[e].head<2>())).normalized();
      Vec2 d = h_edges[e].d;
      if (edge_dir.dot(d) < 0) d = -d;
      signed_angle[e] = std::atan2(edge_dir.x() * d.y() - edge_dir.y() * d.x(), edge_dir.dot(d));
      measured[e] = true;
    }
    const double others_limit = params.partial_border_tilt_others_deg * std::numbers::pi / 180.0;
    const auto others_agree = [&](std::size_t e) {
      std::array<double, 12> a{};
      int n = 0;
      for (std::size_t k = 0; k < 12; ++k)
        if (k != e && measured[k] && std::cos(signed_angle[k]) > cos_tilt) a[static_cast<std::size_t>(n++)] = signed_angle[k];
      if (n == 0) return false;
      return std::abs(detail::median_of(a.data(), n)) <= others_limit;
    };
    for (std::size_t e = 0; e < 12; ++e) {
      EdgeFit& ef = h_edges[e];
      if (!ef.ok || h_edge_pairs_bad[e] != 0) continue;
      const bool step_seen = h_edge_pairs_ok[e] >= params.partial_border_min_pairs_ok;
      const bool hidden = h_edge_pairs_ok[e] == 0 && h_edge_pairs_covered[e] >= params.partial_border_min_pairs_covered;
      if (!(step_seen || hidden) || line_rms_to_pose(K, T, ef.line) <= params.verify_line_max_px) continue;
      // The measured line's half length from its samples' spread along it (uniform: sqrt(3) x sd).
      const double half_len = std::sqrt(3.0 * ef.d.dot(ef.line.scatter * ef.d) / std::max(1, ef.line.count));
      const Vec2 nrm(-ef.d.y(), ef.d.x());
      std::array<int, 2> over{};
      for (int j = 0; j < params.partial_border_places; ++j) {
        const double f = 0.8 * (2.0 * j / (params.partial_border_places - 1) - 1.0);
        const Vec2 p = ef.line.centroid_px + ef.d * (f * half_len);
        over[0] += over_pad(bgr, image_px(p + off_px * nrm), dark, levels) > 0;
        over[1] += over_pad(bgr, image_px(p - off_px * nrm), dark, levels) > 0;
      }
      // vocc9: |cos| of the angle between the measured line and the pose's edge (both unit, undistorted px).
      const Vec2 edge_dir = (apply_homography(Hp, deck[(e + 1) % 12].head<2>()) - apply_homography(Hp, deck[e].head<2>())).normalized();
      const double cos_angle = std::abs(edge_dir.dot(ef.d));
      const bool tilted = cos_angle <= cos_tilt && others_agree(e);
      const bool beside = over[0] >= params.partial_border_min_over || over[1] >= params.partial_border_min_over;
      const bool border = tilted || (!tilted_only && beside);
      n_tilted_only += border && !(!tilted_only && beside);
      VQ_LOG("  OB edge %zu: rms %.2f n %d pairs ok %d cov %d: over %d %d of %d, %.1f deg%s\n", e, line_rms_to_pose(K, T, ef.line),
             ef.line.count, h_edge_pairs_ok[e], h_edge_pairs_covered[e], over[0], over[1], params.partial_border_places,
             std::acos(std::min(1.0, cos_angle)) * 180.0 / std::numbers::pi, border ? ": set aside" : "");
      if (border) ef.ok = false;
      n_set_aside += border;
    }
    return n_set_aside;
  };
  // vocc: in quarter mode, no H line left (none measured, or all set aside as covered) is no
  // disagreement.
  // review15 S1: not where the tilt alone set lines aside: then at least one H line must be left
  // to check the pose against.
  const auto edges_agree = [&]() {
    return edge_consistency_ok(T, std::numeric_limits<double>::infinity()) || (quarter_decides && last_h_lines == 0 && n_tilted_only == 0);
  };
  // vcont: the occluder-border edges are set aside only where the test refuses the pose with them
  // counted (set aside always, a notch edge off by a border but tolerated by the test was lost to
  // the notch rule below: robust_eval --seed 3 contamination frames 54 and 103).
  // vcont3: not on a pose whose corners were judged without those at an occluder (above): the
  // lines set aside and the corners left out together leave too little of the H to check it
  // against (detect_eval --paper-frames 300 occlusion_25 frame 59, 4.9 deg off, had an edge set
  // aside here as well as a corner left out).
  // vocc9: there, only lines at a clear angle to their edges (partial_border_tilt_deg): such a
  // line is an occluder's border, and the corner left out is where it meets the next edge
  // (robust_eval --seed 11 occlusion_25 frame 46: a corner at the occluder, edge 9's line 10.2 deg
  // off its edge, the pose 0.031 deg from the truth).
  bool agree = edges_agree();
  if (!agree && have_levels && params.partial_border_edges && (!corners_deferred || params.partial_border_tilt_deg > 0) &&
      set_aside_border_edges(corners_deferred) > 0)
    agree = edges_agree();
  if (!agree) return done(kLevelModelCheck);
  // vocc: an H edge set aside by the occluded rule alone: the H corners must agree with the pose.
  // vocc4: that limit too is judged without the corners at an occluder (occluder_corners_set_aside):
  // the occluder whose border the set-aside edge followed cuts the H there, and the corners where
  // its border crosses the H's edges are its, not the H's (robust_eval --seed 7 occlusion_25 frames
  // 188 and 194: corner RMS 0.94 and 1.23 px).
  if (last_h_lines_occluded > 0 && det.reprojection_rms_px > params.occluded_max_corner_rms_px) {
    // review12: not on a pose whose corners were already judged without those at an occluder
    // (vcont3's rule above): lines set aside and corners left out together are refused there too.
    if (corners_deferred) return done(kLevelModelCheck);
    double rms_left = std::numeric_limits<double>::infinity();
    int n_left = 0;
    if (params.occluder_corners_set_aside && h_edge_covered_valid && !corners_left_rms(rms_left, n_left)) return done(kLevelModelCheck);
    if (n_left < params.occluder_corners_min_left || rms_left > params.occluded_max_corner_rms_px) return done(kLevelModelCheck);
  }
  // vocc: quarter mode: the quarter test at the final pose (quarter_test.hpp).
  // vocc4: on any other square-outline pose the same test, if it accepts the pose's quarter,
  // confirms the H where its local samples and edge pairs are too few (params verify_dense_h;
  // used by partial_edges_ok and model_check_local below).
  dense_h_confirmed = false;
  if (quarter_check) {
    QuarterCounts qc;
    if (!quarter_test(bgr, Hu, false, qc) || !quarter_accepts(qc, params.square_quarter)) return done(kLevelModelCheck);
    dense_h_confirmed = square_check && params.verify_dense_h;
  } else if (occluded_check && params.verify_dense_h) {
    QuarterCounts qc;
    dense_h_confirmed = quarter_test(bgr, Hu, false, qc) && quarter_accepts(qc, params.square_quarter);
  }
  // vcont: a partial pose needs a notch edge of the H where the pose puts it (params
  // verify_notch_min_lines): outline edges 3-5 and 9-11 (h_corners_D: the bars' inner sides and
  // the crossbar's edges) measured as lines by the last round, whose search is a few px about the
  // pose's edge; the test above has checked them against the pose. Then no paint in the notch.
  // lead: both for every partial pose, not only square-outline ones: a fat-stroked decoy under
  // dirt (robust_eval --seed 23 --negative-effect contamination, negative 3615) came through a
  // partial pose from 2 refined H corners and the ring with no notch edge; the correct partial
  // poses without the square's outline measured 2-6 notch edges and no paint (seed 7, 41 poses).
  det.h_notch_lines = 0;
  for (const int e : {3, 4, 5, 9, 10, 11}) det.h_notch_lines += h_edges[static_cast<std::size_t>(e)].ok;
  // vocc: with fewer than partial_min_h_lines H lines in quarter mode, the quarter test's
  // complement (the notch among it) stands for the notch rule.
  if (det.h_notch_lines < params.verify_notch_min_lines && !(quarter_decides && n_h < params.partial_min_h_lines))
    return done(kLevelModelCheck);
  if (!notch_paint_ok(bgr, T, det.h_notch_points, det.h_notch_paint)) return done(kLevelModelCheck);
  det.covariance = fit.covariance;
  det.pose_chi2_per_dof = fit.chi2_per_dof;
  det.edge_sigma_px = sigma_h;
  det.square_edges_used = n_sq;
  det.ring_edge_points = n_ring;
  {
    int np = 0, nok = 0, ncov = 0;
    bool edges_ok = !params.partial_edge_test || partial_edges_ok(bgr, T, np, nok, ncov);
    // vocc: quarter mode (the quarter test decided): the pairs seen must all support the pose, >= 1 of them.
    if (params.partial_edge_test && quarter_decides) edges_ok = np >= 24 && nok >= 1 && np - ncov == nok;
    VQ_LOG("  PE: pairs %d ok %d covered %d -> %d\n", np, nok, ncov, edges_ok);
    if (!edges_ok) return done(kLevelModelCheck);
  }
  partial_check = true;
  const int status = finish_pose(bgr, T, n_corners, diag_full, ring_found, det);
  partial_check = false;
  h_edge_covered_valid = false;
  dense_h_confirmed = false;
  if (status == kLevelCount) det.partial_pose = true;
  return status;
}

}  // namespace shipland::vision
