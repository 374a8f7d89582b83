// The helipad detector's numbered pipeline (paper, section "Computer Vision System"):
//   1. acquisition and preprocessing      (preprocess)
//   2. heliport zone extraction           (extract_zone)
//   3. helipad marks extraction           (extract_marks)
//   4. classification tree, levels 1-7    (classify)
//   5. 3-D reconstruction                 (reconstruct), with the steps beyond the paper:
//      5a sub-pixel H corners, 5b ring edges, 5c IPPE + LM pose and covariance, 5d model check.
#include "shipland/vision/detector.hpp"

#include <algorithm>
#include <cmath>

#include "shipland/core/error.hpp"
#include "shipland/vision/detector_impl.hpp"
#include "shipland/vision/shape.hpp"

namespace shipland::vision {

const char* level_name(int level) {
  static constexpr const char* kNames[kLevelCount] = {
      "euler_number", "mlp",        "signature", "centres",    "bar_lines",
      "inside_ring",  "area_ratio", "pose",      "model_check"};
  return level >= 0 && level < kLevelCount ? kNames[level] : "unknown";
}

namespace {

// Why a frame gave nothing, by the furthest step any candidate reached.
constexpr const char* kReasonNoZone = "no heliport-coloured zone";
constexpr const char* kReasonNoMarks = "no mark blobs inside the heliport zone";
constexpr const char* kReasonLevel[kLevelCount] = {
    "no blob with the Euler number of an H or a ring",
    "the classifier found no H",
    "no H signature with 4 maxima and 4 minima",
    "the centres of the H's signature maxima, minima and centroid disagree",
    "the H's signature minima are off its bars' lines",
    "no ring around the H",
    "the H / ring area ratio is off",
    "the pose could not be solved or fits the corners badly",
    "the helipad model does not match the image where the pose puts it"};

}  // namespace

using namespace detail;

// The quick try keeps only a clean pose: all 12 H corners refined, no outlier dropped, a corner
// RMS of at most quick_max_corner_rms_px (px).
bool Detector::Impl::quick_pose_kept(const Detection& det) const {
  return det.h_corners_refined == 12 && det.pose_outliers_dropped == 0 &&
         det.reprojection_rms_px <= params.quick_max_corner_rms_px;
}

// One attempt of steps 1-5 on a region at a decimation. Returns true on a detection.
// vspeed4: first the quick try (params.quick_first_try: one row per block, the paper's path
// only); when it finds nothing, its traces (rejection counts, the furthest level, "finer may
// help") are undone and the attempt runs as without it.
bool Detector::Impl::attempt(const cv::Mat& bgr, cv::Rect region, int dec, Detection& det) {
  if (params.quick_first_try && params.mean_kernel_px == 3 && dec >= params.row_pair_min_decimation &&
      (dec == 4 || dec == 8 || dec == 16) && !zone_pass) {
    const Detection before = det;  // no heap members: a plain copy
    const int furthest_before = furthest;
    const bool finer_before = finer_may_help;
    const bool box_before = box_pass;
    quick_pass = true;
    box_pass = true;  // the paper's path only
    furthest = -3;    // what this try reaches (restored below)
    const bool found = attempt_once(bgr, region, dec, det);
    const int quick_furthest = furthest;
    quick_pass = false;
    box_pass = box_before;
    if (found && quick_pose_kept(det)) {
      furthest = std::max(furthest_before, quick_furthest);
      return det.quick_try = true;
    }
    // vspeed5: marks too small for this decimation and no H candidate that reached the pose: the
    // full run here is skipped (params.quick_skip_when_too_small), the ladder goes finer. The
    // quick try's traces (rejections, attempts, the furthest level, "finer may help") stay.
    // Never where the whole frame's one robust pass would run (robust_attempt: at half the
    // coarsest decimation): at 1920 x 1080 that is decimation 4, and skipping it lost 8% of the
    // bench's stretched-camera frames.
    const bool whole_frame = region.x == 0 && region.y == 0 && region.width > bgr.cols - dec &&
                             region.height > bgr.rows - dec;
    const bool robust_here = dec == std::max(1, coarsest_decimation(bgr.cols) / 2);
    if (!found && params.quick_skip_when_too_small && whole_frame && !robust_here && finer_may_help &&
        quick_furthest < kLevelPose) {
      furthest = std::max(furthest_before, quick_furthest);
      det.quick_skipped = true;
      return false;
    }
    const StageTimes times = det.times;  // what the quick try cost stays counted
    det = before;
    det.times = times;
    furthest = furthest_before;
    finer_may_help = finer_before;
  }
  return attempt_once(bgr, region, dec, det);
}

bool Detector::Impl::attempt_once(const cv::Mat& bgr, cv::Rect region, int dec, Detection& det) {
  roi = region;
  decimation = dec;
  marks_box_px = cv::Rect();
  if (roi.width / dec < 16 || roi.height / dec < 16) return false;
  ++det.attempts;
  auto t0 = Clock::now();
  preprocess(bgr);  // step 1
  det.times.preprocess_ms += ms_since(t0);
  t0 = Clock::now();
  const int n_zones = extract_zone();  // step 2
  det.times.zone_ms += ms_since(t0);
  if (n_zones == 0) {
    furthest = std::max(furthest, -2);
    return false;
  }
  t0 = Clock::now();
  const int n_blobs = extract_marks(n_zones);  // step 3
  det.times.marks_ms += ms_since(t0);
  if (keep_debug) {
    marks_in.copyTo(debug.intensity_zone);
    zone_labels.copyTo(debug.zone);
    debug.decimation = dec;
  }
  furthest = std::max(furthest, -1);
  // vspeed3: the box of this attempt's mark blobs (full-resolution px), where the ladder's next
  // finer level looks first (reset at the top of the attempt).
  for (const Blob& b : blobs) {
    const cv::Rect bb = cv::boundingRect(contours[static_cast<std::size_t>(b.contour)]);
    marks_box_px = marks_box_px.empty() ? bb : (marks_box_px | bb);
  }
  if (!marks_box_px.empty())
    marks_box_px = cv::Rect(roi.x + marks_box_px.x * dec, roi.y + marks_box_px.y * dec, marks_box_px.width * dec,
                            marks_box_px.height * dec);
  if (n_blobs > 0 && find_in_blobs(bgr, det)) return true;
  // villum: a zone whose brightest class holds the pad's ground and the marks (four grey levels)
  // gets its second threshold (marks_upper_split), steps 3-5 again; only where the first failed.
  if (any_split) {
    t0 = Clock::now();
    split_pass = true;
    const int n_split = extract_marks(n_zones);
    split_pass = false;
    det.times.marks_ms += ms_since(t0);
    if (n_split > 0 && find_in_blobs(bgr, det)) return true;
  }
  // vspeed11: the quick try's marks too thin for the median (params.quick_unfiltered_marks): step 3
  // again on the same thresholds (the primary, then the split ones) without the median, then
  // steps 4-5. Only when no H candidate
  // reached the pose and finer may help. It keeps only the quick try's clean pose; otherwise its
  // traces (the detection's fields and counts, the furthest level, "finer may help") are undone,
  // so that the quick try's decision (attempt(): skip the full run or not) and the search after
  // it are those without it.
  if (quick_pass && params.quick_unfiltered_marks && params.marks_median_kernel_px > 1 && finer_may_help &&
      furthest < kLevelPose) {
    const Detection before = det;  // no heap members: a plain copy
    const int furthest_before = furthest;
    // The debug images (set_keep_debug) show the quick try's filtered pass unless this one is
    // kept: copied here (copyTo would write into the same buffers) and put back on undo. The
    // copies allocate, in debug mode only.
    DebugImages debug_before;
    if (keep_debug) {
      debug_before.marks = debug.marks.clone();
      debug_before.h_blob = debug.h_blob.clone();
      debug_before.ring_blob = debug.ring_blob.clone();
    }
    debug_before.signature_maxima_px = debug.signature_maxima_px;
    debug_before.signature_minima_px = debug.signature_minima_px;
    // The primary thresholds, then (villum) the second ones where a zone has them, as above.
    for (int pass = 0; pass < (any_split ? 2 : 1); ++pass) {
      t0 = Clock::now();
      // Both flags are false again right after the marks' extraction (find_in_blobs runs without
      // them), and, by the guard, on every other way out of this block, an exception included
      // (review13; review14 N6).
      struct ClearOnExit {
        bool& a;
        bool& b;
        ~ClearOnExit() { a = b = false; }
      } const clear_flags{unfiltered_pass, split_pass};
      unfiltered_pass = true;
      split_pass = pass == 1;
      const int n_unfiltered = extract_marks(n_zones);
      unfiltered_pass = split_pass = false;
      det.times.marks_ms += ms_since(t0);
      if (n_unfiltered > 0 && find_in_blobs(bgr, det)) {
        if (quick_pose_kept(det)) return true;
        break;  // a pose the quick try does not keep: undone, as when none is found
      }
    }
    const StageTimes times = det.times;  // what it cost stays counted
    det = before;
    det.times = times;
    furthest = furthest_before;
    finer_may_help = true;
    if (keep_debug) {
      debug.marks = debug_before.marks;
      debug.h_blob = debug_before.h_blob;
      debug.ring_blob = debug_before.ring_blob;
    }
    debug.signature_maxima_px = debug_before.signature_maxima_px;
    debug.signature_minima_px = debug_before.signature_minima_px;
  }
  if (box_pass) return false;  // vspeed3: the ladder's box attempt is the paper's path only
  return robust_attempt(bgr, n_zones, det);  // the paper's marks gave nothing: robust.cpp
}

// Steps 4-5 on the blobs of the last step 3: classification, then the pose of the first H
// candidate that holds. Returns true on a detection.
bool Detector::Impl::find_in_blobs(const cv::Mat& bgr, Detection& det) {
  auto t0 = Clock::now();
  classify_blobs(det);  // step 4, levels 1-5
  // Levels 6-7 per H candidate (best MLP score first), then step 5 for the first that holds.
  std::sort(h_cands.begin(), h_cands.end(), [](const HCandidate& a, const HCandidate& b) { return a.p_h > b.p_h; });
  det.times.classify_ms += ms_since(t0);
  finer_may_help |= !h_cands.empty();  // an H that fails levels 6-7 or the pose may do better finer
  for (const HCandidate& hc : h_cands) {
    t0 = Clock::now();
    const int ring_blob = pair_with_ring(hc, det);
    det.times.classify_ms += ms_since(t0);
    if (ring_blob < 0 && !params.allow_h_without_ring) continue;
    t0 = Clock::now();
    reach(kLevelPose);
    const int status = reconstruct(bgr, hc, ring_blob >= 0, det);  // step 5
    det.times.pose_ms += ms_since(t0);
    if (status != kLevelCount) {  // the step that failed: pose, or the model check
      reach(status);
      ++det.rejections[static_cast<std::size_t>(status)];
      continue;
    }
    save_blob_debug(hc, ring_blob);
    return true;
  }
  return false;
}

void Detector::Impl::save_blob_debug(const HCandidate& hc, int ring_blob) {
  for (int k = 0; k < 4; ++k) {
    debug.signature_maxima_px[static_cast<std::size_t>(k)] = full_from_working(hc.maxima[static_cast<std::size_t>(k)]);
    debug.signature_minima_px[static_cast<std::size_t>(k)] = full_from_working(hc.minima[static_cast<std::size_t>(k)]);
  }
  if (!keep_debug) return;
  debug.h_blob = cv::Mat::zeros(marks.size(), CV_8UC1);
  debug.ring_blob = cv::Mat::zeros(marks.size(), CV_8UC1);
  cv::drawContours(debug.h_blob, contours, blobs[static_cast<std::size_t>(hc.blob)].contour, cv::Scalar(255), cv::FILLED);
  if (ring_blob >= 0) {
    const Blob& rb = blobs[static_cast<std::size_t>(ring_blob)];
    cv::drawContours(debug.ring_blob, contours, rb.contour, cv::Scalar(255), cv::FILLED);
    cv::drawContours(debug.ring_blob, contours, rb.hole, cv::Scalar(0), cv::FILLED);
  }
}

int Detector::Impl::coarsest_decimation(int width) const {
  if (params.decimation != 0) return params.decimation;
  if (params.pose_method == PoseMethod::kPaper) return 1;  // the paper worked at full resolution
  int d = 1;
  while (d < 8 && width / (2 * d) >= params.min_working_width_px) d *= 2;
  return d;
}

// The coarsest decimation (<= 8) that keeps an H stroke of `stroke_px` full-resolution pixels at
// least min_stroke_working_px working pixels wide (fixed decimation and the paper's pose: as set).
int Detector::Impl::decimation_for_stroke(double stroke_px) const {
  if (params.decimation != 0) return params.decimation;
  if (params.pose_method == PoseMethod::kPaper) return 1;
  int d = 8;
  while (d > 1 && stroke_px / d < params.min_stroke_working_px) d /= 2;
  return d;
}

// Attempts on `region` at decimation d, then finer while the last level saw marks it could not
// resolve. The region is aligned to d (x, y, width and height multiples of d) so that its working
// pixels are those of the whole image's decimation: the same blobs, the same results.
//
// vspeed3: before the next finer level searches the whole region, it searches the box of the
// coarse level's mark blobs (grown by 0.3 x its larger side and two coarse pixels each side, so
// that it holds the pad around the ring), when that box is at most a quarter of the region:
// a far helipad whose H the coarse level could not resolve is found there at a fraction of the
// cost. That attempt runs the paper's path only (no robust pass) and, when it fails, leaves no
// rejection counts behind; the whole region at that level follows as before.
bool Detector::Impl::ladder(const cv::Mat& bgr, const cv::Rect& region, int d, Detection& det) {
  // The region aligned to d (clipped to the image's whole blocks); empty if nothing is left.
  const auto aligned = [&](const cv::Rect& r, int dd) {
    const int x0 = std::max(0, r.x - r.x % dd), y0 = std::max(0, r.y - r.y % dd);
    int x1 = r.x + r.width, y1 = r.y + r.height;
    x1 = std::min(x1 + (dd - x1 % dd) % dd, bgr.cols - bgr.cols % dd);
    y1 = std::min(y1 + (dd - y1 % dd) % dd, bgr.rows - bgr.rows % dd);
    return x1 <= x0 || y1 <= y0 ? cv::Rect() : cv::Rect(x0, y0, x1 - x0, y1 - y0);
  };
  for (; d >= 1; d /= 2) {
    const cv::Rect r = aligned(region, d);
    if (r.empty()) return false;
    finer_may_help = false;
    if (attempt(bgr, r, d, det)) return true;
    if (!finer_may_help) return false;
    if (d > 1 && !marks_box_px.empty()) {
      const cv::Rect& mb = marks_box_px;
      const int grow = static_cast<int>(std::ceil(0.3 * std::max(mb.width, mb.height))) + 2 * d;
      const cv::Rect box = aligned(cv::Rect(mb.x - grow, mb.y - grow, mb.width + 2 * grow, mb.height + 2 * grow) & r, d / 2);
      if (!box.empty() && 4.0 * box.area() <= static_cast<double>(r.area())) {
        const auto rejections = det.rejections;
        const int furthest_before = furthest;
        box_pass = true;
        const bool found = attempt(bgr, box, d / 2, det);
        box_pass = false;
        if (found) return true;
        det.rejections = rejections;
        furthest = furthest_before;
      }
    }
  }
  return false;
}

// The zone-first search: steps 1-2 on the whole frame at twice the automatic decimation (two rows
// per block), then the ladder inside each zone blob's box, largest first, starting at the
// decimation that the zone's size calls for. The box is grown by two coarse pixels and 10% each
// side (the coarse zone's outline is uncertain by about a coarse pixel).
bool Detector::Impl::zone_first_search(const cv::Mat& bgr, Detection& det) {
  const int dz = std::min(16, 2 * coarsest_decimation(bgr.cols));
  roi = cv::Rect(0, 0, bgr.cols - bgr.cols % dz, bgr.rows - bgr.rows % dz);
  decimation = dz;
  if (roi.width / dz < 16 || roi.height / dz < 16) return false;
  zone_pass = true;
  auto t0 = Clock::now();
  preprocess(bgr);  // step 1, coarse
  det.times.preprocess_ms += ms_since(t0);
  t0 = Clock::now();
  const int n_zones = extract_zone();  // step 2, coarse: the zones' boxes
  det.times.zone_ms += ms_since(t0);
  zone_pass = false;
  std::sort(zone_boxes.begin(), zone_boxes.end(), [](const ZoneBox& a, const ZoneBox& b) { return a.area_px > b.area_px; });
  const auto& g = params.helipad;
  for (int i = 0; i < std::min(n_zones, 4); ++i) {
    const ZoneBox& z = zone_boxes[static_cast<std::size_t>(i)];
    const double grow = 2.0 * dz + 0.1 * dz * std::max(z.box.width, z.box.height);
    const cv::Rect box(cv::Point(static_cast<int>(std::floor(z.box.x * dz - grow)), static_cast<int>(std::floor(z.box.y * dz - grow))),
                       cv::Point(static_cast<int>(std::ceil((z.box.x + z.box.width) * dz + grow)),
                                 static_cast<int>(std::ceil((z.box.y + z.box.height) * dz + grow))));
    const cv::Rect region = box & cv::Rect(0, 0, bgr.cols, bgr.rows);
    // The zone is at least the pad's square (more when the deck around it has the pad's colour).
    const double stroke_px = g.h_stroke_frac * std::sqrt(z.area_px) * dz;
    // Never coarser than the whole image's first level: the zone may be more than the pad.
    const int d = std::min(decimation_for_stroke(stroke_px), coarsest_decimation(bgr.cols));
    if (ladder(bgr, region, d, det)) return det.zone_first = true;
  }
  return false;
}

// vspeed: the model-based tracking. The previous pose predicts this frame's helipad (a target
// that moved little since); its homography (deck metres -> undistorted px, K [r1 r2 t]) starts
// step 5 in place of the signature's, so 5a's coarse pass searches each H edge within
// +-edge_search_frac x the stroke of the prediction, then the dense pass, 5b, 5c and the model
// check 5d as on any detection. Steps 1-4 are skipped. The ring counts as found when half of its
// edge points were located (else the model check asks for more of the ring, as for an H alone).
// Returns false (det reset but for its rejection counts) when the pose fails.
bool Detector::Impl::track_by_model(const cv::Mat& bgr, Detection& det) {
  if (params.pose_method != PoseMethod::kRefined || !(previous_diag_px > 0)) return false;
  const Pose& P = previous_T_C_D;
  const auto deck = params.helipad.h_corners_D();
  for (int idx : HelipadGeometry::kHOuterCornerIndices) {
    Vec2 uv;
    if (!camera.project(P * deck[static_cast<std::size_t>(idx)], uv) || !camera.in_image(uv, 2.0)) return false;
  }
  Mat3 M;
  M.col(0) = P.R.col(0);
  M.col(1) = P.R.col(1);
  M.col(2) = P.t;
  Mat3 Hu = camera.K() * M;
  if (!(std::abs(Hu(2, 2)) > 1e-12)) return false;
  Hu /= Hu(2, 2);
  Pose T;
  int n_refined = 0;
  int status = refined_pose(bgr, Hu, previous_diag_px, det, T, n_refined);
  if (status == kLevelCount) {
    const bool ring_found = det.ring_edge_points >= params.ring_edge_samples;
    status = finish_pose(bgr, T, n_refined, previous_diag_px, ring_found, det);
  }
  if (status != kLevelCount) {
    const auto rejections = det.rejections;
    det = Detection{};
    det.rejections = rejections;
    ++det.rejections[static_cast<std::size_t>(status)];
    return false;
  }
  // The H's diagonal as this pose sees it (the mean of the outer corners' two diagonals).
  const auto& o = HelipadGeometry::kHOuterCornerIndices;
  const auto& hc = det.h_corners_px;
  det.h_size_px = 0.5 * ((hc[static_cast<std::size_t>(o[0])] - hc[static_cast<std::size_t>(o[2])]).norm() +
                         (hc[static_cast<std::size_t>(o[1])] - hc[static_cast<std::size_t>(o[3])]).norm());
  det.decimation = 0;
  return true;
}

Detection Detector::Impl::detect(const cv::Mat& bgr) {
  const auto t_start = Clock::now();
  if (bgr.empty() || bgr.type() != CV_8UC3)
    throw InputError("detector: expected an 8-bit 3-channel BGR image, got type " + std::to_string(bgr.type()) +
                     (bgr.empty() ? " (empty)" : ""));
  if (bgr.cols != camera.width_px || bgr.rows != camera.height_px)
    throw InputError("detector: image is " + std::to_string(bgr.cols) + " x " + std::to_string(bgr.rows) +
                     " pixels but the calibration is for " + std::to_string(camera.width_px) + " x " +
                     std::to_string(camera.height_px));
  Detection det;
  furthest = -3;
  const cv::Rect full(0, 0, bgr.cols, bgr.rows);
  bool found = false;
  // Tracking mode: the previous helipad's neighbourhood first, at the coarsest decimation that
  // keeps the H's stroke at least 4 working pixels.
  if (params.tracking && has_previous && params.track_by_model) {
    const auto t0 = Clock::now();
    found = track_by_model(bgr, det);
    det.times.pose_ms += ms_since(t0);
    det.tracked = det.model_tracked = found;
  }
  if (!found && params.tracking && has_previous) {
    double x0 = 1e30, y0 = 1e30, x1 = -1e30, y1 = -1e30;
    for (const Vec2& c : previous_corners) {
      x0 = std::min(x0, c.x());
      y0 = std::min(y0, c.y());
      x1 = std::max(x1, c.x());
      y1 = std::max(y1, c.y());
    }
    const double grow = params.track_margin_frac * std::max(x1 - x0, y1 - y0);
    const cv::Rect box(cv::Point(static_cast<int>(std::floor(x0 - grow)), static_cast<int>(std::floor(y0 - grow))),
                       cv::Point(static_cast<int>(std::ceil(x1 + grow)), static_cast<int>(std::ceil(y1 + grow))));
    const cv::Rect region = box & full;
    if (region.area() > 0) {
      found = ladder(bgr, region, decimation_for_stroke(previous_stroke_px), det);
      det.tracked = found;
    }
  }
  const bool zone_first = params.zone_first && params.decimation == 0 && params.pose_method != PoseMethod::kPaper;
  if (!found && zone_first) found = zone_first_search(bgr, det);
  if (!found) {
    // The whole image, from the coarsest decimation; a finer level only where this one saw marks
    // too small or too coarse to classify.
    found = ladder(bgr, full, coarsest_decimation(bgr.cols), det);
  }
  det.detected = found;
  if (found) {
    det.reason = "";
    det.h_lines_measured = last_h_lines;  // vrobust2: of the accepted pose (its check was the last)
    det.h_lines_inconsistent = last_h_lines_bad;
    det.ring_shape_probes = last_ring_probes;  // vcont: of the accepted pose (its check was the last)
    det.ring_ellipticity = last_ring_ellipticity;
    det.ring_ellipticity_sigma = last_ring_ellipticity_sigma;
    det.ring_scale_error = last_ring_scale;
    has_previous = true;
    previous_T_C_D = det.T_C_D;
    previous_corners = det.corners_px;
    previous_stroke_px = stroke_from_diag(det.h_size_px);
    previous_diag_px = det.h_size_px;
  } else {
    det.reason = furthest <= -2 ? kReasonNoZone : furthest == -1 ? kReasonNoMarks : kReasonLevel[furthest];
    has_previous = false;
  }
  det.times.total_ms = ms_since(t_start);
  return det;
}


Detector::Detector(DetectorParams params, CameraModel camera, MlpClassifier classifier)
    : impl_(std::make_unique<Impl>()) {
  params.check();
  camera.check();
  classifier.check();
  impl_->params = std::move(params);
  impl_->camera = camera;
  impl_->classifier = std::move(classifier);
  const int k = impl_->params.opening_kernel_px;
  impl_->kernel_mean_open = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k));
  impl_->blobs.reserve(256);
  impl_->h_cands.reserve(64);
  impl_->ring_cands.reserve(64);
  impl_->edge_pts.reserve(64);
  impl_->ring_probes.reserve(256);
  impl_->obs.points_D.reserve(12);
  impl_->obs.points_px.reserve(12);
  impl_->obs.edge_px.reserve(1024);
  impl_->obs.edge_normal.reserve(1024);
  impl_->obs.edge_radius_m.reserve(1024);
}

Detector::~Detector() = default;
Detector::Detector(Detector&&) noexcept = default;
Detector& Detector::operator=(Detector&&) noexcept = default;

Detection Detector::detect(const cv::Mat& bgr) { return impl_->detect(bgr); }
void Detector::collect_mark_blobs(const cv::Mat& bgr, int decimation, std::vector<MarkBlob>& out) {
  out.clear();
  Impl& m = *impl_;
  if (bgr.empty() || bgr.type() != CV_8UC3) throw InputError("collect_mark_blobs: expected an 8-bit BGR image");
  if (decimation != 1 && decimation != 2 && decimation != 4) throw InputError("collect_mark_blobs: decimation 1, 2 or 4");
  m.roi = cv::Rect(0, 0, bgr.cols - bgr.cols % decimation, bgr.rows - bgr.rows % decimation);
  m.decimation = decimation;
  m.preprocess(bgr);
  const int n_zones = m.extract_zone();
  if (n_zones == 0) return;
  m.extract_marks(n_zones);
  const double d2 = static_cast<double>(decimation) * decimation;
  for (const Blob& b : m.blobs) {
    if (b.hole == -2) continue;  // Euler number < 0: not an H or ring shape
    MarkBlob mb;
    mb.euler_number = b.hole == -1 ? 1 : 0;
    mb.log_hu = log_hu_moments(b.moments);
    mb.centroid_px = m.full_from_working(b.centroid);
    mb.area_px = b.area_px * d2;
    out.push_back(mb);
  }
}

void Detector::reset_tracking() { impl_->has_previous = false; }
void Detector::set_keep_debug(bool keep) { impl_->keep_debug = keep; }
const DebugImages& Detector::debug() const { return impl_->debug; }
const DetectorParams& Detector::params() const { return impl_->params; }
const CameraModel& Detector::camera() const { return impl_->camera; }

}  // namespace shipland::vision
