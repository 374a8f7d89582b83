// Step 4 of the paper's pipeline: the seven-level classification tree.
#include "shipland/vision/detector_impl.hpp"

#include <cmath>

#include "shipland/vision/shape.hpp"

namespace shipland::vision {

using namespace detail;

// Step 4, levels 1-5: individual classification of each blob as H or ring candidate.
void Detector::Impl::classify_blobs(Detection& det) {
  h_cands.clear();
  ring_cands.clear();
  for (int bi = 0; bi < static_cast<int>(blobs.size()); ++bi) {
    const Blob& b = blobs[static_cast<std::size_t>(bi)];
    reach(kLevelEuler);
    // A small blob rejected at any level may be marks merged or broken by a too coarse decimation.
    const bool smallish = decimation > 1 && b.area_px < 300.0 * params.min_mark_area_px / (decimation * decimation);
    // Level 1: Euler number (components - holes): H = 1 (no hole), ring = 0 (one hole).
    if (b.hole == -2) {
      finer_may_help |= smallish;
      ++det.rejections[kLevelEuler];
      continue;
    }
    const bool is_h_topology = b.hole == -1;
    reach(kLevelMlp);
    // Level 2: MLP on the PCA of the 7 Hu moments.
    const auto p = classifier.classify(log_hu_moments(b.moments));
    const double p_want = is_h_topology ? p(static_cast<int>(BlobClass::kH)) : p(static_cast<int>(BlobClass::kRing));
    if (p_want < params.mlp_min_probability) {
      finer_may_help |= smallish;
      ++det.rejections[kLevelMlp];
      continue;
    }
    if (!is_h_topology) {
      ring_cands.push_back({bi, p_want});
      continue;
    }
    reach(kLevelSignature);
    // Level 3: the signature (centroid distance along the contour): 4 maxima, 4 minima.
    HCandidate hc;
    hc.blob = bi;
    hc.p_h = p_want;
    // From here on a rejected H-shaped blob may be a real H resolved too coarsely at this
    // decimation: a finer level is worth a try.
    if (!signature_of(b, hc)) {
      finer_may_help = true;
      ++det.rejections[kLevelSignature];
      continue;
    }
    reach(kLevelCentres);
    // Level 4: the centres of the maxima, of the minima and the centroid agree.
    cv::Point2f cmax(0, 0), cmin(0, 0);
    for (int k = 0; k < 4; ++k) {
      cmax += 0.25f * hc.maxima[static_cast<std::size_t>(k)];
      cmin += 0.25f * hc.minima[static_cast<std::size_t>(k)];
    }
    const double tol_c = params.centre_tolerance * hc.diag_px;
    if (cv::norm(cmax - b.centroid) > tol_c || cv::norm(cmin - b.centroid) > tol_c || cv::norm(cmax - cmin) > tol_c) {
      finer_may_help = true;
      ++det.rejections[kLevelCentres];
      continue;
    }
    reach(kLevelBarLines);
    // Level 5: the outer-bar minima lie on the lines through their bar's two maxima.
    const int k0 = hc.bars_first ? 0 : 1;
    const double tol_l = params.bar_line_tolerance * hc.diag_px;
    const auto& M = hc.maxima;
    const auto& N = hc.minima;
    if (distance_to_line(N[static_cast<std::size_t>(k0)], M[static_cast<std::size_t>(k0)], M[static_cast<std::size_t>((k0 + 1) % 4)]) > tol_l ||
        distance_to_line(N[static_cast<std::size_t>(k0 + 2)], M[static_cast<std::size_t>(k0 + 2)], M[static_cast<std::size_t>((k0 + 3) % 4)]) > tol_l) {
      finer_may_help = true;
      ++det.rejections[kLevelBarLines];
      continue;
    }
    h_cands.push_back(hc);
  }
}

bool Detector::Impl::signature_of(const Blob& b, HCandidate& hc) {
  const auto& contour = contours[static_cast<std::size_t>(b.contour)];
  if (contour.size() < 8) return false;
  const int n = params.signature_samples;
  resample_closed_contour(contour, n, resampled);
  centroid_signature(resampled, b.centroid, signature);
  HSignatureExtrema ex;
  if (!find_h_signature_extrema(signature, params.signature_min_prominence, std::max(1, n / 64), ex,
                                signature_work))
    return false;
  for (int k = 0; k < 4; ++k) {
    hc.maxima[static_cast<std::size_t>(k)] = resampled[static_cast<std::size_t>(ex.max_index[static_cast<std::size_t>(k)])];
    hc.minima[static_cast<std::size_t>(k)] = resampled[static_cast<std::size_t>(ex.min_index[static_cast<std::size_t>(k)])];
  }
  hc.bars_first = ex.bars_first;
  hc.diag_px = 0.5 * (cv::norm(hc.maxima[0] - hc.maxima[2]) + cv::norm(hc.maxima[1] - hc.maxima[3]));
  return hc.diag_px > 2.0;
}

// Step 4, levels 6-7: an H and a ring that belong together. Returns the ring's blob or -1.
int Detector::Impl::pair_with_ring(const HCandidate& hc, Detection& det) {
  const Blob& hb = blobs[static_cast<std::size_t>(hc.blob)];
  const double expected = params.helipad.h_to_ring_area_ratio();
  int best = -1;
  double best_err = 1e30;
  for (const RingCandidate& rc : ring_cands) {
    const Blob& rb = blobs[static_cast<std::size_t>(rc.blob)];
    reach(kLevelInsideRing);
    // Level 6: the H (centroid and outer corners) lies inside the ring's hole.
    const auto& hole = contours[static_cast<std::size_t>(rb.hole)];
    bool inside = cv::pointPolygonTest(hole, hb.centroid, false) > 0;
    for (int k = 0; k < 4 && inside; ++k) inside = cv::pointPolygonTest(hole, hc.maxima[static_cast<std::size_t>(k)], false) > 0;
    if (!inside) {
      ++det.rejections[kLevelInsideRing];
      continue;
    }
    reach(kLevelAreaRatio);
    // Level 7: H area / ring area near the helipad's ratio (0.4846 canonical); perspective
    // changes it little because both marks are concentric and of similar extent.
    const double err = std::abs(hb.area_px / rb.area_px / expected - 1.0);
    if (err > params.area_ratio_tolerance) {
      ++det.rejections[kLevelAreaRatio];
      continue;
    }
    if (err < best_err) {
      best_err = err;
      best = rc.blob;
    }
  }
  return best;
}

}  // namespace shipland::vision
