// Step 5 of the paper's pipeline, 3-D reconstruction, and the steps beyond it: 5a sub-pixel H
// corners, 5b ring edges, 5c IPPE + LM pose and covariance, 5d model check.
#include "shipland/vision/detector_impl.hpp"

#include <cmath>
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

// 5a. Sub-pixel H corners: each of the 12 outline edges, predicted by the homography Hu
// (deck metres -> undistorted pixels), is located by the steepest intensity step along its
// normal at edge_samples places; a line is fitted per edge and neighbouring lines intersect
// at the corners. Returns how many corners were refined (valid[k] says which).
int Detector::Impl::refine_h_corners(const cv::Mat& bgr, const Mat3& Hu, double stroke_px, std::array<Vec2, 12>& corners_und, std::array<bool, 12>& valid) {
  const auto deck = params.helipad.h_corners_D();
  std::array<Vec2, 12> pred;
  for (int k = 0; k < 12; ++k) pred[static_cast<std::size_t>(k)] = apply_homography(Hu, deck[static_cast<std::size_t>(k)].head<2>());
  std::array<Vec2, 12> lc, ld;
  std::array<bool, 12> line_ok{};
  const double half = std::max(1.5, params.edge_search_frac * stroke_px);
  const double step = 0.5;
  const int np = 2 * static_cast<int>(std::ceil(half / step)) + 1;
  profile.resize(static_cast<std::size_t>(np));
  const bool dark = params.polarity == Polarity::kDarkMarks;
  const double min_step = params.min_verify_contrast * 255.0;
  for (int e = 0; e < 12; ++e) {
    const Vec2 a = pred[static_cast<std::size_t>(e)], b = pred[static_cast<std::size_t>((e + 1) % 12)];
    const Vec2 dir = b - a;
    const double len = dir.norm();
    if (len < 3.0) continue;
    const Vec2 t = dir / len;
    const Vec2 nout(t.y(), -t.x());  // outward normal of a positively oriented outline
    edge_pts.clear();
    // Stay away from the corners by the search half-width: there the profile meets the next edge.
    const double margin = std::min(0.45 * len, half + 1.0);
    for (int s = 0; s < params.edge_samples; ++s) {
      const double f = (s + 0.5) / params.edge_samples;
      const Vec2 base = a + t * (margin + f * (len - 2 * margin));
      for (int i = 0; i < np; ++i) {
        const Vec2 q = base + nout * (-half + i * step);
        profile[static_cast<std::size_t>(i)] = sample_intensity(bgr, image_px(q), dark);
      }
      double off = 0;
      if (!steepest_descent(profile.data(), np, step, half, min_step, off)) continue;
      edge_pts.push_back(base + nout * off);
    }
    Vec2 c, d;
    if (static_cast<int>(edge_pts.size()) < std::max(3, params.edge_samples / 2)) continue;
    if (!fit_line(edge_pts.data(), static_cast<int>(edge_pts.size()), c, d)) continue;
    lc[static_cast<std::size_t>(e)] = c;
    ld[static_cast<std::size_t>(e)] = d;
    line_ok[static_cast<std::size_t>(e)] = true;
  }
  int n = 0;
  for (int k = 0; k < 12; ++k) {
    // Corner k joins edge k-1 (from corner k-1) and edge k (to corner k+1).
    const int e0 = (k + 11) % 12, e1 = k;
    valid[static_cast<std::size_t>(k)] = false;
    if (!line_ok[static_cast<std::size_t>(e0)] || !line_ok[static_cast<std::size_t>(e1)]) continue;
    Vec2 p;
    if (!intersect_lines(lc[static_cast<std::size_t>(e0)], ld[static_cast<std::size_t>(e0)], lc[static_cast<std::size_t>(e1)], ld[static_cast<std::size_t>(e1)], p)) continue;
    if ((p - pred[static_cast<std::size_t>(k)]).norm() > std::max(1.5, 0.6 * stroke_px)) continue;
    corners_und[static_cast<std::size_t>(k)] = p;
    valid[static_cast<std::size_t>(k)] = true;
    ++n;
  }
  return n;
}

// 5b. Ring edges: points on the images of the ring's two circles, each with its radial normal.
int Detector::Impl::collect_ring_edges(const cv::Mat& bgr, const Mat3& Hu, double ring_width_px) {
  const int m = params.ring_edge_samples;
  if (m <= 0) return 0;
  const double half = std::max(1.5, 0.35 * ring_width_px);
  const double step = 0.5;
  const int np = 2 * static_cast<int>(std::ceil(half / step)) + 1;
  profile.resize(static_cast<std::size_t>(np));
  const bool dark = params.polarity == Polarity::kDarkMarks;
  const double min_step = params.min_verify_contrast * 255.0;
  int n = 0;
  for (int circle = 0; circle < 2; ++circle) {
    const double rho = circle == 0 ? params.helipad.ring_outer_m() : params.helipad.ring_inner_m();
    // Marks lie inside the outer circle and outside the inner one: intensity falls outward at
    // the outer edge and inward at the inner edge.
    const double sign = circle == 0 ? 1.0 : -1.0;
    for (int k = 0; k < m; ++k) {
      const double phi = 2.0 * std::numbers::pi * (k + 0.5 * circle) / m;
      const Vec2 dirD(std::cos(phi), std::sin(phi));
      const Vec2 p = apply_homography(Hu, rho * dirD);
      const Vec2 p2 = apply_homography(Hu, (rho + 0.01 * params.helipad.size_m) * dirD);
      if ((p2 - p).norm() < 1e-9) continue;
      const Vec2 nrm = sign * (p2 - p).normalized();
      if (!camera.in_image(image_px(p), half + 2.0)) continue;
      for (int i = 0; i < np; ++i)
        profile[static_cast<std::size_t>(i)] = sample_intensity(bgr, image_px(p + nrm * (-half + i * step)), dark);
      double off = 0;
      if (!steepest_descent(profile.data(), np, step, half, min_step, off)) continue;
      obs.edge_px.push_back(image_px(p + nrm * off));
      obs.edge_normal.push_back(sign * nrm);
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
  if (params.local_model_check && corner_rms_px > params.verify_max_rms_px) return false;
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
  for (int k = 0; k < 16; ++k) {
    const double phi = 2.0 * std::numbers::pi * (k + 0.5) / 16;
    double v = sample(r_gap * std::cos(phi), r_gap * std::sin(phi));
    if (v >= 0) gs[static_cast<std::size_t>(ng++)] = v;
    v = sample(r_out * std::cos(phi), r_out * std::sin(phi));
    if (v >= 0) gs[static_cast<std::size_t>(ng++)] = v;
  }
  for (double x : {0.6 * xb, -0.6 * xb}) {  // between the bars, fore and aft of the crossbar
    const double v = sample(x, 0.0);
    if (v >= 0) gs[static_cast<std::size_t>(ng++)] = v;
  }
  for (int k = 0; k < 32; ++k) {
    const double phi = 2.0 * std::numbers::pi * k / 32;
    const double v = sample(r_ring * std::cos(phi), r_ring * std::sin(phi));
    if (v >= 0) rs[static_cast<std::size_t>(nr++)] = v;
  }
  if (nh < 10 || ng < 12) return false;
  const int min_ring = ring_found ? 8 : 12;
  if (nr < min_ring) return false;
  std::nth_element(hs.begin(), hs.begin() + nh / 2, hs.begin() + nh);
  std::nth_element(gs.begin(), gs.begin() + ng / 2, gs.begin() + ng);
  const double mark = hs[static_cast<std::size_t>(nh / 2)], ground = gs[static_cast<std::size_t>(ng / 2)];
  if (mark - ground < params.min_verify_contrast * 255.0) return false;
  const double tau = 0.5 * (mark + ground);
  const auto frac_above = [&](const double* v, int n) {
    int c = 0;
    for (int i = 0; i < n; ++i) c += v[i] > tau;
    return static_cast<double>(c) / n;
  };
  const double need_ring = ring_found ? params.verify_ring_fraction : params.verify_ring_fraction_h_only;
  return frac_above(hs.data(), nh) >= params.verify_h_fraction &&
         1.0 - frac_above(gs.data(), ng) >= params.verify_ground_fraction && frac_above(rs.data(), nr) >= need_ring;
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
  double stroke_px = stroke_from_diag(diag_full);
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
    Eigen::VectorXd r;
    pose_residuals(camera, obs, T, r, nullptr);
    det.reprojection_rms_px = std::sqrt(r.squaredNorm() / std::max<Eigen::Index>(1, r.size()));
  } else {
    // 5a. All 12 corners, sub-pixel, in two passes (the second from the first's homography).
    std::array<Vec2, 12> cu;
    std::array<bool, 12> valid{};
    for (int pass = 0; pass < 2; ++pass) {
      n_refined = refine_h_corners(bgr, Hu, stroke_px, cu, valid);
      if (n_refined < 6) return kLevelPose;
      std::array<Vec2, 12> xy, uv;
      int n = 0;
      for (int k = 0; k < 12; ++k)
        if (valid[static_cast<std::size_t>(k)]) {
          xy[static_cast<std::size_t>(n)] = deck[static_cast<std::size_t>(k)].head<2>();
          uv[static_cast<std::size_t>(n++)] = cu[static_cast<std::size_t>(k)];
        }
      if (!homography_dlt(xy.data(), uv.data(), n, Hu)) return kLevelPose;
      stroke_px = std::max(1.0, 0.6 * stroke_px);  // the second pass searches closer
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
    // 5b. Ring edges, predicted by the corner homography.
    const double ring_w_px = stroke_from_diag(diag_full) * (g.ring_outer_frac - g.ring_inner_frac) / g.h_stroke_frac;
    det.ring_edge_points = collect_ring_edges(bgr, Hu, ring_w_px);
    // 5c. LM on both, with all measurements; the lower cost wins (continuity when ambiguous).
    std::array<PoseFit, 2> fits;
    std::array<bool, 2> ok{};
    // The mirror is refined too unless IPPE already finds it clearly worse (3x the RMS + 0.5 px).
    const int n_refine = (nc == 2 && rms[1] > 3.0 * rms[0] + 0.5) ? 1 : nc;
    for (int s = 0; s < n_refine; ++s)
      ok[static_cast<std::size_t>(s)] = refine_pose(camera, obs, cand[static_cast<std::size_t>(s)], fits[static_cast<std::size_t>(s)], params.pixel_sigma_floor_px);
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
    T = cand[static_cast<std::size_t>(best)];
    det.covariance = fits[static_cast<std::size_t>(best)].covariance;
    det.reprojection_rms_px = fits[static_cast<std::size_t>(best)].point_rms_px;
    if (det.reprojection_rms_px > params.max_reprojection_rms_px) return kLevelPose;
  }
  // 5d. The model check, against false positives (beyond the paper: not in its pipeline).
  if (params.pose_method == PoseMethod::kRefined && !model_check(bgr, T, ring_found, det.reprojection_rms_px)) return kLevelModelCheck;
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
