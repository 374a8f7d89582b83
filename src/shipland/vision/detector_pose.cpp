// Step 5 of the paper's pipeline, 3-D reconstruction, and the steps beyond it: 5a sub-pixel H
// corners, 5b ring edges, 5c IPPE + LM pose and covariance, 5d model check.
#include "shipland/vision/detector_impl.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "shipland/vision/reconstruction.hpp"

namespace shipland::vision {

using namespace detail;

// The four outer corners in deck order 1, 2, 7, 8 of h_corners_D (full-resolution pixels).
std::array<Vec2, 4> Detector::Impl::outer_corners(const HCandidate& hc) const {
  std::array<cv::Point2f, 4> M = hc.maxima;
  if (!hc.bars_first) std::rotate(M.begin(), M.begin() + 1, M.end());  // now 0-1 and 2-3 share a bar
  double area2 = 0;
  for (int k = 0; k < 4; ++k) {
    const cv::Point2f a = M[static_cast<std::size_t>(k)], b = M[static_cast<std::size_t>((k + 1) % 4)];
    area2 += static_cast<double>(a.x) * static_cast<double>(b.y) - static_cast<double>(b.x) * static_cast<double>(a.y);
  }
  // The deck's corners 1 -> 2 -> 7 -> 8 have a positive shoelace area, and a camera looking at
  // the deck's top keeps the sign (x right, y down in the image; x, y in the deck, z away).
  if (area2 < 0) M = {M[1], M[0], M[3], M[2]};
  std::array<Vec2, 4> out;
  for (int k = 0; k < 4; ++k) out[static_cast<std::size_t>(k)] = full_from_working(M[static_cast<std::size_t>(k)]);
  return out;
}

namespace {

// Sub-pixel location of an intensity step along a profile P (n samples at `step` px from -half - w
// to +half + w, the bright side first). The steepest descent within +-half gives the step's
// neighbourhood; the position is then the area method over +-w around it: with the plateaus hi
// and lo taken at the window's ends, x_e = x_start + integral of (P - lo) / (hi - lo). For a step
// blurred by any symmetric kernel and area-sampled pixels this is unbiased (no "pixel locking" of a
// parabola through differences). Returns false if the contrast is below min_step or a sample lies
// outside the image (P < 0 there).
// (vspeed5: in two parts, so that a profile can be sampled only where they read it.)
// The steepest descent's sample within the search range (-1: none); reads P[c - reach - 1 ..
// c + reach + 1] (clipped to the profile), reach = n / 2 - w.
int steepest_sample(const double* P, int n, int w) {
  const int c = n / 2;
  const int reach = c - w;  // the search range in samples on each side of the centre
  int best = -1;
  double best_g = 0;
  for (int i = std::max(1, c - reach); i <= std::min(n - 2, c + reach); ++i) {
    const double g = P[i - 1] - P[i + 1];
    if (g > best_g) {
      best_g = g;
      best = i;
    }
  }
  return best;
}

// The half-width of the area window around sample `best`: reads P[best - ww .. best + ww].
int window_half(int n, int w, int best) { return std::min({w, best, n - 1 - best}); }

// The area method over +-ww samples around `best` (ww = window_half >= 2).
bool area_step(const double* P, int n, double step, int ww, int best, double min_step, double& offset, double& contrast) {
  const int c = n / 2;
  const int i0 = best - ww, i1 = best + ww;
  const double hi = 0.5 * (P[i0] + P[i0 + 1]), lo = 0.5 * (P[i1] + P[i1 - 1]);
  contrast = hi - lo;
  if (contrast < min_step) return false;
  double area = 0.5 * (P[i0] + P[i1]);
  for (int i = i0 + 1; i < i1; ++i) area += P[i];
  area = (area - (i1 - i0) * lo) / contrast * step;  // integral of the normalised profile, px
  const double x0 = (i0 - c) * step;
  offset = std::clamp(x0 + area, x0, (i1 - c) * step);
  return true;
}

bool locate_step(const double* P, int n, double step, int w, double min_step, double& offset, double& contrast) {
  for (int i = 0; i < n; ++i)
    if (P[i] < 0) return false;
  const int best = steepest_sample(P, n, w);
  if (best < 0) return false;
  const int ww = window_half(n, w, best);
  if (ww < 2) return false;
  return area_step(P, n, step, ww, best, min_step, offset, contrast);
}

// vspeed5: locate_step on the profile p0 + i dp (i < n, inside the image: profile_inside), sampled
// only where it reads: the search range (and one sample each side), then the rest of the window
// around the steepest descent: the same samples, the same result, for about 1/4 (the dense H
// pass) to 2/5 (the coarse pass) fewer samples. `flip`: the profile as 255 - value (the darker
// side first). P holds n entries; those not read are left unset.
bool locate_step_sampled(const cv::Mat& bgr, const Vec2& p0, const Vec2& dp, int n, bool dark, bool flip, double step, int w,
                         double min_step, double* P, double& offset, double& contrast) {
  const auto fill = [&](int i0, int i1) {  // P[i0 .. i1), then flipped if asked
    if (i1 <= i0) return;
    sample_profile_part(bgr, p0, dp, i0, i1, dark, P);
    if (flip)
      for (int i = i0; i < i1; ++i) P[i] = 255.0 - P[i];
  };
  const int c = n / 2, reach = c - w;
  const int s0 = std::max(1, c - reach) - 1, s1 = std::min(n - 2, c + reach) + 1;  // what steepest_sample reads
  if (s1 - s0 < 2) return false;
  fill(s0, s1 + 1);
  const int best = steepest_sample(P, n, w);
  if (best < 0) return false;
  const int ww = window_half(n, w, best);
  if (ww < 2) return false;
  fill(best - ww, s0);
  fill(s1 + 1, best + ww + 1);
  return area_step(P, n, step, ww, best, min_step, offset, contrast);
}

// Total-least-squares line of pts (centre c, unit direction d) and the inliers' squared distances.
void tls_line(const Vec2* pts, int n, Vec2& c, Vec2& d, Eigen::Matrix2d& scatter) {
  c = Vec2::Zero();
  for (int i = 0; i < n; ++i) c += pts[i];
  c /= n;
  scatter.setZero();
  for (int i = 0; i < n; ++i) scatter += (pts[i] - c) * (pts[i] - c).transpose();
  // Direction: the major eigenvector of the 2x2 scatter, in closed form: the angle theta with
  // (cos 2 theta, sin 2 theta) along (a - e, 2 b), theta in (-pi/2, pi/2], by half-angle formulas
  // (vspeed: no atan2 / cos / sin), each from the better-conditioned side.
  const double a = scatter(0, 0), b = scatter(0, 1), e = scatter(1, 1);
  const double r = std::sqrt((a - e) * (a - e) + 4 * b * b);
  const double c2 = r > 0 ? (a - e) / r : 1.0, s2 = r > 0 ? 2 * b / r : 0.0;
  if (c2 >= 0) {
    const double ct = std::sqrt(0.5 * (1 + c2));
    d = Vec2(ct, s2 / (2 * ct));
  } else {
    const double st = std::sqrt(0.5 * (1 - c2)) * (s2 < 0 ? -1.0 : 1.0);
    d = Vec2(s2 / (2 * st), st);
  }
}

}  // namespace

bool Detector::Impl::measure_edge(const cv::Mat& bgr, const Vec2& a, const Vec2& b, const Vec2& nout, double half_px,
                                  double window_px, double margin_px, int max_samples, bool bright_inside,
                                  EdgeFit& out) {
  out.ok = false;
  const Vec2 ab = b - a;
  const double len = ab.norm();
  const double usable = len - 2 * margin_px;
  if (usable < 0.2) return false;
  const Vec2 t = ab / len;
  const int n_s = std::clamp(static_cast<int>(usable / params.edge_sample_spacing_px) + 1, 3, max_samples);
  // At least 4 profile samples per half-window (small, far helipads keep the 0.5 px of before).
  const double step = std::clamp(0.25 * window_px, std::min(0.5, params.edge_profile_step_px), params.edge_profile_step_px);
  const int w = std::max(2, static_cast<int>(std::lround(window_px / step)));
  const int reach = std::max(1, static_cast<int>(std::ceil(half_px / step)));
  const int np = 2 * (reach + w) + 1;
  profile.resize(static_cast<std::size_t>(np));
  const bool dark = params.polarity == Polarity::kDarkMarks;
  const double min_step = params.min_verify_contrast * 255.0;
  edge_pts.clear();
  out.brighter_inside_votes = 0;
  const auto base_of = [&](int s) { return Vec2(a + t * (margin_px + (s + 0.5) / n_s * usable)); };
  constexpr int kAhead = 3;  // profiles prefetched ahead of use
  if (!camera.has_distortion())
    for (int s = 0; s < std::min(kAhead, n_s); ++s) prefetch_profile(bgr, base_of(s) - nout * ((np / 2) * step), nout * step, np);
  for (int s = 0; s < n_s; ++s) {
    const Vec2 base = base_of(s);
    if (!camera.has_distortion() && s + kAhead < n_s)
      prefetch_profile(bgr, base_of(s + kAhead) - nout * ((np / 2) * step), nout * step, np);
    const Vec2 p0 = base - nout * ((np / 2) * step), dp = nout * step;
    if (!camera.has_distortion() && profile_inside(bgr, p0, dp, np)) {
      // vspeed5: sampled only where locate_step reads (and the two ends for the heliport's edge):
      // the same result as the whole profile below.
      bool flip = false;
      if (!bright_inside) {
        // vspeed6: the two ends in one call, as the samples 0 and 1 of the profile p0 + i (np - 1) dp
        // (the same positions: 1 x ((np - 1) dp) = (np - 1) dp exactly).
        std::array<double, 2> ends{};
        sample_profile_part(bgr, p0, dp * static_cast<double>(np - 1), 0, 2, dark, ends.data());
        profile[0] = ends[0];
        profile[static_cast<std::size_t>(np - 1)] = ends[1];
        const double in = profile[0], outside = profile[static_cast<std::size_t>(np - 1)];
        out.brighter_inside_votes += in < outside ? -1 : 1;
        flip = in < outside;
      }
      double off = 0, contrast = 0;
      if (!locate_step_sampled(bgr, p0, dp, np, dark, flip, step, w, min_step, profile.data(), off, contrast)) continue;
      edge_pts.push_back(base + nout * off);
      continue;
    }
    if (!camera.has_distortion())  // the profile is a straight segment in the image
      sample_profile(bgr, base - nout * ((np / 2) * step), nout * step, np, dark, profile.data());
    else
      for (int i = 0; i < np; ++i)
        profile[static_cast<std::size_t>(i)] = sample_intensity(bgr, image_px(base + nout * ((i - np / 2) * step)), dark);
    if (!bright_inside) {
      // The heliport's edge: ground against deck, either may be the brighter.
      const double in = profile[0], outside = profile[static_cast<std::size_t>(np - 1)];
      if (in < 0 || outside < 0) continue;
      out.brighter_inside_votes += in < outside ? -1 : 1;
      if (in < outside)
        for (double& v : profile) v = 255.0 - v;
    }
    double off = 0, contrast = 0;
    if (!locate_step(profile.data(), np, step, w, min_step, off, contrast)) continue;
    edge_pts.push_back(base + nout * off);
  }
  int n = static_cast<int>(edge_pts.size());
  if (n < std::max(3, n_s / 2)) return false;
  Vec2 c, d;
  Eigen::Matrix2d S;
  tls_line(edge_pts.data(), n, c, d, S);
  // Outliers: beyond max(edge_outlier_px, 3 x the robust spread) of the line, once.
  {
    Vec2 nr(-d.y(), d.x());
    double mad_sum = 0;
    for (int i = 0; i < n; ++i) mad_sum += std::abs(nr.dot(edge_pts[static_cast<std::size_t>(i)] - c));
    const double lim = std::max(params.edge_outlier_px, 3.0 * 1.25 * mad_sum / n);
    int k = 0;
    for (int i = 0; i < n; ++i)
      if (std::abs(nr.dot(edge_pts[static_cast<std::size_t>(i)] - c)) <= lim) edge_pts[static_cast<std::size_t>(k++)] = edge_pts[static_cast<std::size_t>(i)];
    if (k < n) {
      n = k;
      if (n < std::max(3, n_s / 2)) return false;
      tls_line(edge_pts.data(), n, c, d, S);
    }
  }
  const Vec2 nr(-d.y(), d.x());
  out.c = c;
  out.d = d;
  out.ss_px2 = nr.dot(S * nr);
  out.dof = n - 2;
  out.line.centroid_px = c;
  out.line.scatter = S;
  out.line.count = n;
  out.ok = true;
  return true;
}

// 5a. Sub-pixel H corners: each of the 12 outline edges, predicted by the homography Hu
// (deck metres -> undistorted pixels), is located along its normal (area method) every
// edge_sample_spacing_px (at most max_samples); a line is fitted per edge (kept in h_edges for the
// pose fit) and neighbouring lines intersect at the corners. Returns how many corners were refined.
int Detector::Impl::refine_h_corners(const cv::Mat& bgr, const Mat3& Hu, double stroke_px, double half_px,
                                     int max_samples, std::array<Vec2, 12>& corners_und, std::array<bool, 12>& valid) {
  const auto deck = params.helipad.h_corners_D();
  std::array<Vec2, 12> pred;
  for (int k = 0; k < 12; ++k) pred[static_cast<std::size_t>(k)] = apply_homography(Hu, deck[static_cast<std::size_t>(k)].head<2>());
  const double window = std::clamp(0.4 * stroke_px, 1.5, 4.0);
  for (int e = 0; e < 12; ++e) {
    EdgeFit& ef = h_edges[static_cast<std::size_t>(e)];
    ef.ok = false;
    const Vec2 a = pred[static_cast<std::size_t>(e)], b = pred[static_cast<std::size_t>((e + 1) % 12)];
    const double len = (b - a).norm();
    if (len < 3.0) continue;
    const Vec2 t = (b - a) / len;
    const Vec2 nout(t.y(), -t.x());  // outward normal of a positively oriented outline
    // Stay away from the corners by the prediction's uncertainty (the profiles run parallel to the
    // neighbouring edges, which are at right angles, so only that and the blur matter).
    const double margin = std::min(0.45 * len, half_px + 1.5);
    if (!measure_edge(bgr, a, b, nout, half_px, window, margin, max_samples, true, ef)) continue;
    ef.line.a_D = deck[static_cast<std::size_t>(e)];
    ef.line.b_D = deck[static_cast<std::size_t>((e + 1) % 12)];
    ef.line.dilation_group = 1;
    ef.line.outward = nout;
  }
  int n = 0;
  for (int k = 0; k < 12; ++k) {
    // Corner k joins edge k-1 (from corner k-1) and edge k (to corner k+1).
    const EdgeFit& e0 = h_edges[static_cast<std::size_t>((k + 11) % 12)];
    const EdgeFit& e1 = h_edges[static_cast<std::size_t>(k)];
    valid[static_cast<std::size_t>(k)] = false;
    if (!e0.ok || !e1.ok) continue;
    Vec2 p;
    if (!intersect_lines(e0.c, e0.d, e1.c, e1.d, p)) continue;
    if ((p - pred[static_cast<std::size_t>(k)]).norm() > std::max(1.5, 0.6 * stroke_px)) continue;
    corners_und[static_cast<std::size_t>(k)] = p;
    valid[static_cast<std::size_t>(k)] = true;
    ++n;
  }
  return n;
}

// 5c (beyond the H). The heliport square's four outer edges, the pad's ground against the deck:
// long lines far from the centre, the strongest leverage on the angles. An edge is kept only if
// enough of its samples see a step and lie on one line (the deck around a real pad may be of the
// pad's colour, cluttered or in shadow).
int Detector::Impl::measure_square_edges(const cv::Mat& bgr, const Mat3& Hu, double side_px) {
  const auto& g = params.helipad;
  const auto sq = g.square_corners_D();
  const Vec2 centre = apply_homography(Hu, Vec2::Zero());
  // The band between the ring and the square's edge bounds the window; the homography of the H
  // extrapolated to the square bounds the search.
  const double gap_px = (0.5 - g.ring_outer_frac) * side_px;
  const double window = std::clamp(0.35 * gap_px, 1.5, 4.0);
  const double half = std::clamp(0.012 * side_px, 1.5, 6.0);
  int n = 0;
  for (int e = 0; e < 4; ++e) {
    EdgeFit& ef = square_edges[static_cast<std::size_t>(e)];
    ef.ok = false;
    const Vec3 A = sq[static_cast<std::size_t>(e)], B = sq[static_cast<std::size_t>((e + 1) % 4)];
    const Vec2 a = apply_homography(Hu, A.head<2>()), b = apply_homography(Hu, B.head<2>());
    const double len = (b - a).norm();
    if (len < 8.0) continue;
    const Vec2 t = (b - a) / len;
    Vec2 nout(t.y(), -t.x());
    if (nout.dot(0.5 * (a + b) - centre) < 0) nout = -nout;
    const double margin = std::min(0.45 * len, half + 2.0);
    if (!measure_edge(bgr, a, b, nout, half, window, margin, params.max_square_edge_samples, false, ef)) continue;
    // Most of the side must be seen (an occluded or cluttered side is left out).
    const int n_expected = std::clamp(static_cast<int>((len - 2 * margin) / params.edge_sample_spacing_px) + 1, 3,
                                      params.max_square_edge_samples);
    if (ef.line.count < (3 * n_expected) / 4) {
      ef.ok = false;
      continue;
    }
    ef.line.a_D = A;
    ef.line.b_D = B;
    // vbias: the pad's edge against the deck is not moved by the marks' dilation, but by its own
    // edge bias (estimate_square_edge_bias), toward the side's darker region.
    ef.line.dilation_group = params.estimate_square_edge_bias ? 2 : 0;
    ef.line.outward = ef.brighter_inside_votes >= 0 ? nout : Vec2(-nout);
    ++n;
  }
  return n;
}

// 5b. Ring edges: points on the images of the ring's two circles, each with its radial normal.
int Detector::Impl::collect_ring_edges(const cv::Mat& bgr, const Mat3& Hu, double ring_width_px) {
  const int m = params.ring_edge_samples;
  if (m <= 0) return 0;
  const double window = std::clamp(0.4 * ring_width_px, 1.5, 4.0);
  const double half = std::clamp(0.25 * ring_width_px, 1.0, 3.0);
  const double step = std::clamp(0.25 * window, std::min(0.5, params.edge_profile_step_px), params.edge_profile_step_px);
  const int w = std::max(2, static_cast<int>(std::lround(window / step)));
  const int reach = std::max(1, static_cast<int>(std::ceil(half / step)));
  const int np = 2 * (reach + w) + 1;
  profile.resize(static_cast<std::size_t>(np));
  const bool dark = params.polarity == Polarity::kDarkMarks;
  const double min_step = params.min_verify_contrast * 255.0;
  int n = 0;
  for (int circle = 0; circle < 2; ++circle) {
    const double rho = circle == 0 ? params.helipad.ring_outer_m() : params.helipad.ring_inner_m();
    // Marks lie inside the outer circle and outside the inner one: intensity falls outward at
    // the outer edge and inward at the inner edge.
    const double sign = circle == 0 ? 1.0 : -1.0;
    // The probes' points and normals first, so that their pixels can be fetched ahead of use.
    ring_probes.clear();
    // vspeed6: the probes' directions on the deck depend on m only: computed when m changes.
    if (ring_dirs_m != m) {
      ring_dirs.resize(2 * static_cast<std::size_t>(m));
      for (int cc = 0; cc < 2; ++cc)
        for (int k = 0; k < m; ++k) {
          const double phi = 2.0 * std::numbers::pi * (k + 0.5 * cc) / m;
          ring_dirs[static_cast<std::size_t>(cc * m + k)] = Vec2(std::cos(phi), std::sin(phi));
        }
      ring_dirs_m = m;
    }
    for (int k = 0; k < m; ++k) {
      const Vec2& dirD = ring_dirs[static_cast<std::size_t>(circle * m + k)];
      const Vec2 p = apply_homography(Hu, rho * dirD);
      const Vec2 p2 = apply_homography(Hu, (rho + 0.01 * params.helipad.size_m) * dirD);
      if ((p2 - p).norm() < 1e-9) continue;
      const Vec2 nrm = sign * (p2 - p).normalized();
      if (!camera.in_image(image_px(p), half + window + 2.0)) continue;
      ring_probes.push_back({p, nrm});
    }
    constexpr int kAhead = 3;  // profiles prefetched ahead of use
    const int n_probes = static_cast<int>(ring_probes.size());
    const auto prefetch = [&](int j) {
      const auto& [q, u] = ring_probes[static_cast<std::size_t>(j)];
      prefetch_profile(bgr, q - u * ((np / 2) * step), u * step, np);
    };
    if (!camera.has_distortion())
      for (int j = 0; j < std::min(kAhead, n_probes); ++j) prefetch(j);
    for (int j = 0; j < n_probes; ++j) {
      const auto& [p, nrm] = ring_probes[static_cast<std::size_t>(j)];
      if (!camera.has_distortion() && j + kAhead < n_probes) prefetch(j + kAhead);
      const Vec2 p0 = p - nrm * ((np / 2) * step), dp = nrm * step;
      double off = 0, contrast = 0;
      if (!camera.has_distortion() && profile_inside(bgr, p0, dp, np)) {
        // vspeed5: sampled only where locate_step reads (the same result).
        if (!locate_step_sampled(bgr, p0, dp, np, dark, false, step, w, min_step, profile.data(), off, contrast)) continue;
      } else {
        if (!camera.has_distortion())
          sample_profile(bgr, p0, dp, np, dark, profile.data());
        else
          for (int i = 0; i < np; ++i)
            profile[static_cast<std::size_t>(i)] = sample_intensity(bgr, image_px(p + nrm * ((i - np / 2) * step)), dark);
        if (!locate_step(profile.data(), np, step, w, min_step, off, contrast)) continue;
      }
      obs.edge_px.push_back(image_px(p + nrm * off));
      // vbias: nrm already runs from the mark toward the ground on both circles (the profile's
      // bright side first), which is the direction the marks' dilation moves the edge. It was
      // sign * nrm, i.e. the inner circle's dilation had the wrong sign: a dilation then changed
      // the ring's mean radius, a range bias of -0.08% at 0.3x illumination and +0.03% at 2x
      // (illumination_sweep, H and ring only).
      obs.edge_normal.push_back(nrm);
      obs.edge_radius_m.push_back(rho);
      ++n;
    }
  }
  return n;
}

// 5d. Model check: the whole helipad where the pose puts it. Samples on the H, on the ring and
// on the ground between and around them must look like marks and ground respectively.
bool Detector::Impl::model_check(const cv::Mat& bgr, const Pose& T, bool ring_found, double corner_rms_px) {
  // robust.cpp: with the robust settings, a corner RMS limit for every pose, and the local form of
  // the check for the poses of the robust pass (the paper's path keeps the global form).
  if (params.local_model_check && !edge_consistency_ok(T, corner_rms_px)) return false;
  if (params.local_model_check && !ring_shape_ok(bgr, T)) return false;  // vcont: the ring's shape (robust.cpp)
  if (params.local_model_check && bar_pass && local_check_applies(T)) return model_check_local(bgr, T, ring_found);
  const auto& g = params.helipad;
  const double S = g.size_m;
  const bool dark = params.polarity == Polarity::kDarkMarks;
  std::array<double, 16> hs{};
  std::array<double, 36> gs{};
  std::array<double, 32> rs{};
  int nh = 0, ng = 0, nr = 0;
  const auto sample = [&](double x, double y) {
    Vec2 uv;
    if (!camera.project(T * Vec3(x, y, 0), uv)) return -1.0;
    return sample_intensity(bgr, uv, dark);
  };
  const double yb = 0.5 * g.h_width_frac * S - 0.5 * g.h_stroke_frac * S;  // bar centre lines
  const double xb = 0.5 * g.h_height_frac * S;
  for (int i = 0; i < 6; ++i) {
    const double x = (-0.8 + 0.32 * i) * xb;
    for (double y : {yb, -yb}) {
      const double v = sample(x, y);
      if (v >= 0) hs[static_cast<std::size_t>(nh++)] = v;
    }
  }
  for (double y : {-0.5 * (yb - 0.5 * g.h_stroke_frac * S), 0.0, 0.5 * (yb - 0.5 * g.h_stroke_frac * S)}) {
    const double v = sample(0.0, y);
    if (v >= 0) hs[static_cast<std::size_t>(nh++)] = v;
  }
  const double r_gap = 0.5 * (0.5 * std::hypot(g.h_height_frac, g.h_width_frac) + g.ring_inner_frac) * S;
  const double r_out = 0.5 * (g.ring_outer_frac + 0.5) * S;
  const double r_ring = 0.5 * (g.ring_outer_frac + g.ring_inner_frac) * S;
  // vspeed6: the samples' azimuths are fixed: (cos, sin) computed once (the same values).
  const auto unit_circle = [](int n, double offset) {
    std::array<Vec2, 32> u;
    for (int k = 0; k < n; ++k) {
      const double phi = 2.0 * std::numbers::pi * (k + offset) / n;
      u[static_cast<std::size_t>(k)] = Vec2(std::cos(phi), std::sin(phi));
    }
    return u;
  };
  static const std::array<Vec2, 32> kGround = unit_circle(16, 0.5), kRing = unit_circle(32, 0.0);
  for (int k = 0; k < 16; ++k) {
    const Vec2& u = kGround[static_cast<std::size_t>(k)];
    double v = sample(r_gap * u.x(), r_gap * u.y());
    if (v >= 0) gs[static_cast<std::size_t>(ng++)] = v;
    v = sample(r_out * u.x(), r_out * u.y());
    if (v >= 0) gs[static_cast<std::size_t>(ng++)] = v;
  }
  for (double x : {0.6 * xb, -0.6 * xb}) {  // between the bars, fore and aft of the crossbar
    const double v = sample(x, 0.0);
    if (v >= 0) gs[static_cast<std::size_t>(ng++)] = v;
  }
  // lead: with verify_ring_local_ground, the ground beside each ring sample (inside and outside the
  // ring at its azimuth, the ground samples' radii): the brighter of the two seen, or -1 if neither.
  std::array<double, 32> rg{};
  for (int k = 0; k < 32; ++k) {
    const Vec2& u = kRing[static_cast<std::size_t>(k)];
    const double v = sample(r_ring * u.x(), r_ring * u.y());
    if (v < 0) continue;
    rg[static_cast<std::size_t>(nr)] =
        params.verify_ring_local_ground ? std::max(sample(r_gap * u.x(), r_gap * u.y()), sample(r_out * u.x(), r_out * u.y())) : -1.0;
    rs[static_cast<std::size_t>(nr++)] = v;
  }
  if (nh < 10 || ng < 12) return false;
  const int min_ring = ring_found ? 8 : 12;
  if (nr < min_ring) return false;
  std::nth_element(hs.begin(), hs.begin() + nh / 2, hs.begin() + nh);
  std::nth_element(gs.begin(), gs.begin() + ng / 2, gs.begin() + ng);
  const double mark = hs[static_cast<std::size_t>(nh / 2)], ground = gs[static_cast<std::size_t>(ng / 2)];
  if (mark - ground < params.min_verify_contrast * 255.0) return false;
  // The H and the ground against the threshold halfway between them; the ring, which may be a
  // different paint than the H (a yellow helideck ring beside a white H, a worn ring), only has to
  // be clearly brighter than the ground: ground + max(min contrast, verify_ring_contrast_ratio x
  // the H's contrast) (0.5 = the H's threshold).
  const double tau = 0.5 * (mark + ground);
  const double tau_ring =
      ground + std::max(params.min_verify_contrast * 255.0, params.verify_ring_contrast_ratio * (mark - ground));
  const auto frac_above = [](const double* v, int n, double t) {
    int c = 0;
    for (int i = 0; i < n; ++i) c += v[i] > t;
    return static_cast<double>(c) / n;
  };
  const double need_ring = ring_found ? params.verify_ring_fraction : params.verify_ring_fraction_h_only;
  const double margin = tau_ring - ground;
  int n_ring = 0;
  for (int k = 0; k < nr; ++k) {
    const double v = rs[static_cast<std::size_t>(k)], beside = rg[static_cast<std::size_t>(k)];
    n_ring += v > tau_ring && (beside < 0 || v > beside + margin);
  }
  return frac_above(hs.data(), nh, tau) >= params.verify_h_fraction &&
         1.0 - frac_above(gs.data(), ng, tau) >= params.verify_ground_fraction &&
         static_cast<double>(n_ring) / nr >= need_ring;
}

// Chooses between the two 180-degree solutions: continuity with the previous pose in tracking
// mode, else the deck-x-up preference.
Pose Detector::Impl::choose_yaw_branch(const Pose& T) const {
  const Pose T180 = rotated_180_about_deck_z(T);
  if (params.tracking && has_previous) {
    return pose_difference(T, previous_T_C_D).rotation_rad <= pose_difference(T180, previous_T_C_D).rotation_rad ? T
                                                                                                                  : T180;
  }
  if (params.prefer_deck_x_up) return T.R(1, 0) <= T180.R(1, 0) ? T : T180;
  return T;
}

// Returns kLevelCount on success, else the level that failed (kLevelPose or kLevelModelCheck).
int Detector::Impl::reconstruct(const cv::Mat& bgr, const HCandidate& hc, bool ring_found, Detection& det) {
  const auto& g = params.helipad;
  const auto deck = g.h_corners_D();
  const auto outer = outer_corners(hc);
  std::array<Vec2, 4> outer_xy, outer_und;
  for (int k = 0; k < 4; ++k) {
    outer_xy[static_cast<std::size_t>(k)] = deck[static_cast<std::size_t>(HelipadGeometry::kHOuterCornerIndices[static_cast<std::size_t>(k)])].head<2>();
    outer_und[static_cast<std::size_t>(k)] = undistorted_px(outer[static_cast<std::size_t>(k)]);
  }
  // The paper's homography from the H's corners (the signature maxima) to the target.
  Mat3 Hu;
  if (!homography_dlt(outer_xy.data(), outer_und.data(), 4, Hu)) return kLevelPose;
  const double diag_full = hc.diag_px * decimation;
  Pose T;
  int n_refined = 0;
  if (params.pose_method == PoseMethod::kPaper) {
    // The heliport's corners from the homography, then equations 2-5.
    std::array<Vec2, 4> sq;
    const auto sq_D = g.square_corners_D();
    for (int k = 0; k < 4; ++k) sq[static_cast<std::size_t>(k)] = image_px(apply_homography(Hu, sq_D[static_cast<std::size_t>(k)].head<2>()));
    if (!paper_pose_from_square(camera, sq, g.size_m, T)) return kLevelPose;
    obs.clear();
    for (int k = 0; k < 4; ++k) {
      obs.points_D.push_back(deck[static_cast<std::size_t>(HelipadGeometry::kHOuterCornerIndices[static_cast<std::size_t>(k)])]);
      obs.points_px.push_back(outer[static_cast<std::size_t>(k)]);
    }
    PoseFit fit;
    Pose Tc = T;
    refine_pose(camera, obs, Tc, fit, params.pixel_sigma_floor_px, 0);  // covariance at the paper's pose
    det.covariance = fit.covariance;
    det.reprojection_rms_px = fit.point_rms_px;  // at the paper's pose (no iteration)
  } else {
    const int status = refined_pose(bgr, Hu, diag_full, det, T, n_refined);
    if (status != kLevelCount) return status;
  }
  return finish_pose(bgr, T, n_refined, diag_full, ring_found, det);
}

// 5a-5c from a first homography Hu (deck metres -> undistorted px): the signature's (reconstruct)
// or the previous pose's (track_by_model); diag_full = the H's diagonal in px. On success T is the
// refined pose (before the yaw branch), and det holds its covariance and fit diagnostics.
int Detector::Impl::refined_pose(const cv::Mat& bgr, Mat3 Hu, double diag_full, Detection& det, Pose& T, int& n_refined) {
  const auto& g = params.helipad;
  const auto deck = g.h_corners_D();
  const double stroke_px = stroke_from_diag(diag_full);
  {
    // 5a. All 12 corners, sub-pixel, in two passes: a coarse one (edge_samples per edge, the
    // search as wide as the signature's corners need), then a dense one from its homography.
    std::array<Vec2, 12> cu;
    std::array<bool, 12> valid{};
    for (int pass = 0; pass < 2; ++pass) {
      const double half = pass == 0 ? std::max(1.5, params.edge_search_frac * stroke_px) : std::clamp(0.1 * stroke_px, 1.0, 2.0);
      const int max_s = pass == 0 ? params.edge_samples : params.max_edge_samples;
      n_refined = refine_h_corners(bgr, Hu, stroke_px, half, max_s, cu, valid);
      if (n_refined < 6) return kLevelPose;
      std::array<Vec2, 12> xy, uv;
      int n = 0;
      for (int k = 0; k < 12; ++k)
        if (valid[static_cast<std::size_t>(k)]) {
          xy[static_cast<std::size_t>(n)] = deck[static_cast<std::size_t>(k)].head<2>();
          uv[static_cast<std::size_t>(n++)] = cu[static_cast<std::size_t>(k)];
        }
      if (!homography_dlt(xy.data(), uv.data(), n, Hu)) return kLevelPose;
    }
    obs.clear();
    for (int k = 0; k < 12; ++k)
      if (valid[static_cast<std::size_t>(k)]) {
        obs.points_D.push_back(deck[static_cast<std::size_t>(k)]);
        obs.points_px.push_back(image_px(cu[static_cast<std::size_t>(k)]));
      }
    // 5c. Both IPPE solutions from the corners.
    std::array<Pose, 2> cand;
    std::array<double, 2> rms{};
    const int nc = planar_pose_candidates(camera, obs.points_D, obs.points_px, cand, rms);
    if (nc == 0) return kLevelPose;
    // The corners' reprojection error is checked at the end; the fit itself uses the edges they
    // came from (corners and their edges together would count the same samples twice).
    std::array<Vec3, 12> corner_D;
    std::array<Vec2, 12> corner_px;
    const int n_corners = static_cast<int>(obs.points_D.size());
    std::copy(obs.points_D.begin(), obs.points_D.end(), corner_D.begin());
    std::copy(obs.points_px.begin(), obs.points_px.end(), corner_px.begin());
    obs.points_D.clear();
    obs.points_px.clear();
    // The noise of one edge sample: the pooled scatter of the H's edge samples about their lines
    // (independent of the pose), never below pixel_sigma_floor_px. The ring's edges are the same
    // kind of step (mark against ground) and get the same sigma; the square's sides their own.
    const double sigma_h = pooled_edges_into_obs(h_edges, params.pixel_sigma_floor_px, obs);
    const double side_px = diag_full / std::hypot(g.h_height_frac, g.h_width_frac);
    int n_square = 0;
    if (params.use_square_edges) {
      n_square = measure_square_edges(bgr, Hu, side_px);
      pooled_edges_into_obs(square_edges, params.pixel_sigma_floor_px, obs);
    }
    det.square_edges_used = n_square;
    // 5b. Ring edges, predicted by the corner homography.
    const double ring_w_px = stroke_from_diag(diag_full) * (g.ring_outer_frac - g.ring_inner_frac) / g.h_stroke_frac;
    det.ring_edge_points = collect_ring_edges(bgr, Hu, ring_w_px);
    obs.edge_sigma_px = sigma_h;
    obs.sigmas_known = true;
    obs.estimate_dilation = params.estimate_dilation;
    obs.square_bias_anisotropic = params.square_edge_bias_anisotropic;
    obs.square_blur_ratio_prior = params.square_blur_ratio_prior;
    obs.robust_k_sigma = params.pose_robust_k_sigma;  // vrobust2: Huber loss of the fit
    obs.line_systematic_px = params.pose_line_systematic_px;
    obs.line_systematic_from_fit = params.pose_line_systematic_from_fit;
    // 5c. LM on both, with all measurements; the lower cost wins (continuity when ambiguous).
    std::array<PoseFit, 2> fits;
    std::array<bool, 2> ok{};
    // The mirror is refined too unless IPPE already finds it clearly worse (3x the RMS + 0.5 px).
    const int n_refine = (nc == 2 && rms[1] > 3.0 * rms[0] + 0.5) ? 1 : nc;
    // vspeed3: the mirror's LM only has to decide against the first solution (LmRival): it stops
    // when still far worse after a few iterations, or when it reaches the first's minimum.
    const auto refine_second = [&](int s, int rival) {
      LmRival r;
      const LmRival* rp = nullptr;
      if (ok[static_cast<std::size_t>(rival)]) {
        r.T_C_D = cand[static_cast<std::size_t>(rival)];
        r.cost = fits[static_cast<std::size_t>(rival)].cost;
        r.abandon_ratio = params.mirror_abandon_cost_ratio;
        r.abandon_after = params.mirror_abandon_after_iterations;
        r.merge_px = params.mirror_merge_px;
        rp = &r;
      }
      return refine_pose(camera, obs, cand[static_cast<std::size_t>(s)], fits[static_cast<std::size_t>(s)],
                         params.pixel_sigma_floor_px, 15, 1e-3, rp);
    };
    ok[0] = refine_pose(camera, obs, cand[0], fits[0], params.pixel_sigma_floor_px);
    if (n_refine == 2) ok[1] = refine_second(1, 0);
    int best = ok[0] ? 0 : (ok[1] ? 1 : -1);
    if (best < 0) return kLevelPose;
    if (n_refine == 1 && nc == 2) {
      det.mirror_cost_ratio = (rms[0] * rms[0]) / std::max(1e-30, rms[1] * rms[1]);
      det.T_C_D_mirror = cand[1];
    }
    if (nc == 2 && ok[0] && ok[1]) {
      best = fits[1].cost < fits[0].cost ? 1 : 0;
      int other = 1 - best;
      det.mirror_cost_ratio = fits[static_cast<std::size_t>(best)].cost / std::max(1e-30, fits[static_cast<std::size_t>(other)].cost);
      det.T_C_D_mirror = cand[static_cast<std::size_t>(other)];
      if (params.tracking && has_previous && det.mirror_cost_ratio > 0.5) {
        // Near-ambiguous tilt: keep the solution nearer the previous pose (mod 180 deg yaw).
        const auto dist = [&](const Pose& p) {
          return std::min(pose_difference(p, previous_T_C_D).rotation_rad,
                          pose_difference(rotated_180_about_deck_z(p), previous_T_C_D).rotation_rad);
        };
        if (dist(cand[static_cast<std::size_t>(other)]) < dist(cand[static_cast<std::size_t>(best)])) std::swap(best, other);
      }
    }
    // Outliers against the chosen pose are dropped and both solutions refitted, at most twice.
    for (int round = 0; round < 2; ++round) {
      const int dropped = drop_outliers(camera, cand[static_cast<std::size_t>(best)], fits[static_cast<std::size_t>(best)], 3.0, params.edge_outlier_px, obs);
      det.pose_outliers_dropped += dropped;
      if (dropped == 0) break;
      const int other = 1 - best;
      ok[static_cast<std::size_t>(best)] = refine_pose(camera, obs, cand[static_cast<std::size_t>(best)], fits[static_cast<std::size_t>(best)], params.pixel_sigma_floor_px);
      if (ok[static_cast<std::size_t>(other)]) ok[static_cast<std::size_t>(other)] = refine_second(other, best);
      if (!ok[static_cast<std::size_t>(best)]) return kLevelPose;
      if (ok[static_cast<std::size_t>(other)] && !(params.tracking && has_previous && det.mirror_cost_ratio > 0.5)) {
        if (fits[static_cast<std::size_t>(other)].cost < fits[static_cast<std::size_t>(best)].cost) best = other;
        det.mirror_cost_ratio = fits[static_cast<std::size_t>(best)].cost / std::max(1e-30, fits[static_cast<std::size_t>(1 - best)].cost);
        det.T_C_D_mirror = cand[static_cast<std::size_t>(1 - best)];
      }
    }
    // vcont: the square's sides again where the fitted pose puts them, when the corners'
    // homography (extrapolated from the H, e.g. one half of it under an occluder) missed some of
    // them; the pose is refitted with the sides found and the ring's points at that pose. The
    // refit is kept unless it moves the pose off the H's corners beyond verify_max_rms_px (where the
    // corners alone no longer vouch for the pose: a shadow's edge along an H edge, which the sides
    // then expose; the first fit's decision stands there).
    const auto corner_rms = [&](const Pose& P) {
      double ss = 0;
      for (int k = 0; k < n_corners; ++k) {
        Vec2 uv;
        if (!camera.project(P * corner_D[static_cast<std::size_t>(k)], uv)) return std::numeric_limits<double>::infinity();
        ss += (uv - corner_px[static_cast<std::size_t>(k)]).squaredNorm();
      }
      return std::sqrt(ss / (2.0 * std::max(1, n_corners)));
    };
    if (params.use_square_edges && params.square_edges_at_pose && n_square < 4) {
      const std::array<EdgeFit, 4> kept_sides = square_edges;
      const Mat3 Hp = homography_of_pose(cand[static_cast<std::size_t>(best)]);
      const int n2 = measure_square_edges(bgr, Hp, side_px);
      VQ_LOG("  SP: square sides at the pose %d -> %d\n", n_square, n2);
      if (n2 > n_square) {
        const std::array<Pose, 2> cand1 = cand;
        const std::array<PoseFit, 2> fits1 = fits;
        const std::array<bool, 2> ok1 = ok;
        const int best1 = best, dropped1 = det.pose_outliers_dropped, ring1 = det.ring_edge_points;
        const double ratio1 = det.mirror_cost_ratio;
        const Pose mirror1 = det.T_C_D_mirror;
        obs.clear();
        pooled_edges_into_obs(h_edges, params.pixel_sigma_floor_px, obs);
        pooled_edges_into_obs(square_edges, params.pixel_sigma_floor_px, obs);
        det.ring_edge_points = collect_ring_edges(bgr, Hp, ring_w_px);
        obs.edge_sigma_px = sigma_h;
        obs.sigmas_known = true;
        obs.estimate_dilation = params.estimate_dilation;
        obs.square_bias_anisotropic = params.square_edge_bias_anisotropic;
        obs.square_blur_ratio_prior = params.square_blur_ratio_prior;
        obs.robust_k_sigma = params.pose_robust_k_sigma;
        obs.line_systematic_px = params.pose_line_systematic_px;
        obs.line_systematic_from_fit = params.pose_line_systematic_from_fit;
        const int other = 1 - best;
        bool refit = refine_pose(camera, obs, cand[static_cast<std::size_t>(best)], fits[static_cast<std::size_t>(best)], params.pixel_sigma_floor_px);
        if (refit && nc == 2 && ok[static_cast<std::size_t>(other)]) ok[static_cast<std::size_t>(other)] = refine_second(other, best);
        if (refit) {
          const int dropped = drop_outliers(camera, cand[static_cast<std::size_t>(best)], fits[static_cast<std::size_t>(best)], 3.0,
                                            params.edge_outlier_px, obs);
          det.pose_outliers_dropped += dropped;
          if (dropped > 0) {
            refit = refine_pose(camera, obs, cand[static_cast<std::size_t>(best)], fits[static_cast<std::size_t>(best)], params.pixel_sigma_floor_px);
            if (refit && nc == 2 && ok[static_cast<std::size_t>(other)]) ok[static_cast<std::size_t>(other)] = refine_second(other, best);
          }
        }
        if (refit && nc == 2 && ok[static_cast<std::size_t>(other)] && !(params.tracking && has_previous && det.mirror_cost_ratio > 0.5) &&
            fits[static_cast<std::size_t>(other)].cost < fits[static_cast<std::size_t>(best)].cost)
          best = other;
        const double rms1 = corner_rms(cand1[static_cast<std::size_t>(best1)]);
        const double rms2 = refit ? corner_rms(cand[static_cast<std::size_t>(best)]) : std::numeric_limits<double>::infinity();
        VQ_LOG("  SP: corner rms %.3f -> %.3f\n", rms1, rms2);
        if (refit && !(rms2 > params.verify_max_rms_px && rms2 > rms1)) {
          n_square = n2;
          det.square_edges_used = n2;
          if (nc == 2 && ok[static_cast<std::size_t>(1 - best)]) {
            det.mirror_cost_ratio = fits[static_cast<std::size_t>(best)].cost / std::max(1e-30, fits[static_cast<std::size_t>(1 - best)].cost);
            det.T_C_D_mirror = cand[static_cast<std::size_t>(1 - best)];
          } else {  // lead: no mirror solution of the refit (the first fit's is another pose's)
            det.mirror_cost_ratio = 0;
            det.T_C_D_mirror = cand[static_cast<std::size_t>(best)];
          }
        } else {  // the first fit stands
          cand = cand1;
          fits = fits1;
          ok = ok1;
          best = best1;
          det.pose_outliers_dropped = dropped1;
          det.ring_edge_points = ring1;
          det.mirror_cost_ratio = ratio1;
          det.T_C_D_mirror = mirror1;
          square_edges = kept_sides;
        }
      } else {
        square_edges = kept_sides;
      }
    }
    T = cand[static_cast<std::size_t>(best)];
    det.covariance = fits[static_cast<std::size_t>(best)].covariance;
    det.pose_chi2_per_dof = fits[static_cast<std::size_t>(best)].chi2_per_dof;
    det.edge_sigma_px = sigma_h;
    {
      // The mean outward dilation over directions: (a + c) / 2; and its anisotropy (the eigenvalue spread).
      const Vec3 D = fits[static_cast<std::size_t>(best)].dilation_px;
      det.mark_dilation_px = 0.5 * (D.x() + D.z());
      det.mark_dilation_anisotropy_px = std::hypot(0.5 * (D.x() - D.z()), D.y());
      det.square_edge_bias_px = fits[static_cast<std::size_t>(best)].square_bias_px;
      det.square_edge_bias_anisotropy_px = fits[static_cast<std::size_t>(best)].square_bias_anisotropy_px;
    }
    // The corners' RMS against the final pose (the consistency check of the edges' intersections).
    const double final_rms = corner_rms(T);
    if (final_rms == std::numeric_limits<double>::infinity()) return kLevelPose;  // a corner not projected
    det.reprojection_rms_px = final_rms;
    if (det.reprojection_rms_px > params.max_reprojection_rms_px) return kLevelPose;
    // lead: an implausible square edge bias (params.hpp) means a wrong scale, not a camera response.
    // review13 S3: the largest shift over directions (the mean and the blur's share).
    if (std::abs(det.square_edge_bias_px) + det.square_edge_bias_anisotropy_px > params.max_square_edge_bias_px) return kLevelPose;
    // lead: strokes of other widths in one direction than in another: an H of other proportions.
    if (det.mark_dilation_anisotropy_px > params.max_mark_dilation_anisotropy_px) return kLevelPose;
  }
  return kLevelCount;
}

// 5d and the outputs: the model check of a pose T (beyond the paper: not in its pipeline), the
// 180-degree branch, the corners in the chosen frame.
int Detector::Impl::finish_pose(const cv::Mat& bgr, const Pose& T, int n_refined, double diag_full, bool ring_found,
                                Detection& det) {
  const auto& g = params.helipad;
  const auto deck = g.h_corners_D();
  // 5d. The model check, against false positives.
  if (params.pose_method == PoseMethod::kRefined && !model_check(bgr, T, ring_found, det.reprojection_rms_px)) return kLevelModelCheck;
  // vcont: the fit's chi2/dof against its own edge noise (params.verify_max_chi2_per_dof).
  if (params.pose_method == PoseMethod::kRefined && params.verify_max_chi2_per_dof > 0 &&
      det.pose_chi2_per_dof > params.verify_max_chi2_per_dof && local_check_applies(T))
    return kLevelModelCheck;
  // The 180-degree branch, then the outputs in the chosen frame.
  const Pose chosen = choose_yaw_branch(T);
  const bool turned = !chosen.R.isApprox(T.R, 1e-12);
  if (turned) {
    // Rotating the frame by pi about z: t unchanged; the covariance (in C) is unchanged too.
    det.T_C_D_mirror = rotated_180_about_deck_z(det.T_C_D_mirror);
  }
  det.T_C_D = chosen;
  const auto sq_D = g.square_corners_D();
  for (int k = 0; k < 4; ++k) camera.project(chosen * sq_D[static_cast<std::size_t>(k)], det.corners_px[static_cast<std::size_t>(k)]);
  for (int k = 0; k < 12; ++k) camera.project(chosen * deck[static_cast<std::size_t>(k)], det.h_corners_px[static_cast<std::size_t>(k)]);
  det.h_corners_refined = n_refined;
  det.h_size_px = diag_full;
  det.ring_found = ring_found;
  det.decimation = decimation;
  det.yaw_ambiguous_180 = true;
  return kLevelCount;
}

}  // namespace shipland::vision
