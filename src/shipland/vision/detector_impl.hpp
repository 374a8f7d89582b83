// Private to the vision stage (not a public header): the detector's state and the declarations of
// its steps, whose definitions are split by the paper's steps over zone_marks.cpp (steps 1-3),
// classify.cpp (step 4), detector_pose.cpp (step 5, 5a-5d) and detector.cpp (attempts, tracking).
#pragma once

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "shipland/vision/detector.hpp"
#include "shipland/vision/quarter_test.hpp"
#include "shipland/vision/square_outline.hpp"

// Development trace of the robust pass's decisions in robust.cpp and partial_pose.cpp (off unless
// SHIPLAND_VQ_DEBUG is defined).
#ifdef SHIPLAND_VQ_DEBUG
#define VQ_LOG(...) std::fprintf(stderr, __VA_ARGS__)
#else
#define VQ_LOG(...) static_cast<void>(0)
#endif

namespace shipland::vision {
namespace detail {

using Clock = std::chrono::steady_clock;
inline double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

struct Blob {
  int contour = -1;
  int hole = -1;            // the largest hole's contour (rings)
  double area_px = 0;       // net area, working px^2 (outer minus holes)
  cv::Moments moments;
  cv::Point2f centroid;
};

struct HCandidate {
  int blob = -1;
  double p_h = 0;
  std::array<cv::Point2f, 4> maxima{};  // working px, cyclic order of the contour
  std::array<cv::Point2f, 4> minima{};
  bool bars_first = true;
  double diag_px = 0;  // mean distance between opposite maxima, working px
};

struct RingCandidate {
  int blob = -1;
  double p_ring = 0;
};

// Bilinear intensity (0..255, marks bright) of a BGR image at a full-resolution pixel; < 0 outside.
double sample_intensity(const cv::Mat& bgr, const Vec2& uv, bool dark_marks);
// Bilinear B, G, R (0..255) of a BGR image at a full-resolution pixel; false outside (the same
// bounds as sample_intensity).
bool sample_bgr(const cv::Mat& bgr, const Vec2& uv, Vec3& bgr_out);
// vocc: the colour of a BGR image at a full-resolution pixel, bilinear: max - min of its three
// channels (DN; 0 for grey); < 0 outside.
double sample_chroma(const cv::Mat& bgr, const Vec2& uv);
// vocc (foreign_colour_covered): the colour (sample_chroma, DN) above which a sample has something
// foreign over it: the larger of the marks' and the pad's colours (the medians of `mark` and
// `ground`, the supporting samples' and their partners') + margin_dn; infinity unless both have
// samples. Reorders both arrays.
double foreign_chroma_limit(double* mark, int n_mark, double* ground, int n_ground, double margin_dn);

// vspeed: out[i] = sample_intensity(bgr, p0 + i dp, dark_marks) for i < n, one bounds test per segment.
void sample_profile(const cv::Mat& bgr, const Vec2& p0, const Vec2& dp, int n, bool dark_marks, double* out);
// vspeed5: whether both ends of the profile p0 + i dp, i < n, are inside the image (then every
// sample is, and sample_profile_part may sample any part of it).
bool profile_inside(const cv::Mat& bgr, const Vec2& p0, const Vec2& dp, int n);
// vspeed5: out[i] for i0 <= i < i1 as sample_profile computes them (profile_inside must hold).
void sample_profile_part(const cv::Mat& bgr, const Vec2& p0, const Vec2& dp, int i0, int i1, bool dark_marks, double* out);
// vspeed: prefetches the cache lines that sample_profile(bgr, p0, dp, n) will read.
void prefetch_profile(const cv::Mat& bgr, const Vec2& p0, const Vec2& dp, int n);

// Decimation of an 8-bit BGR image by an integer factor d, each output pixel the mean of a d x d
// block (what cv::resize(INTER_AREA) computes for integer factors, without its per-call set-up).
void box_decimate(const cv::Mat& src, int d, cv::Mat& dst);

// The marks' threshold of one zone's 256-bin intensity histogram. A zone may hold two grey
// populations (the pad's ground and its marks) or three (a darker deck around the pad as well,
// when both have the zone's colour). Otsu's three-class thresholds t1 < t2 are found; the upper
// one separates the marks unless the middle class is within `min_step` of the upper class (then
// it is part of the marks, and t1 is the threshold). Never below the zone's median + min_step.
int marks_threshold(const int* hist, int min_step);
// villum: the threshold that splits the class above `threshold` in two (pad ground, marks), or -1
// when that class is not two populations (image_ops.cpp, the comment there).
int marks_upper_split(const int* hist, int threshold, int min_step);

// Edge location along a profile: the sub-pixel position of the steepest descent of `profile`
// (samples at spacing `step` from -half to +half); returns false if the step is below `min_step`.
bool steepest_descent(const double* profile, int n, double step, double half, double min_step, double& offset);

// Total-least-squares line through points: centre c and unit direction d. Drops outliers once.
bool fit_line(Vec2* pts, int n, Vec2& c, Vec2& d);

bool intersect_lines(const Vec2& c1, const Vec2& d1, const Vec2& c2, const Vec2& d2, Vec2& p);

// ---- vfast (speed, allocations): image operations without per-call allocation (image_ops.cpp,
// contours.cpp). Each writes into buffers that keep their size from frame to frame.

// box_decimate from the two central rows of each d x d block only (d = 4, 8, 16; else box_decimate).
void row_pair_decimate(const cv::Mat& src, int d, cv::Mat& dst);
// A rows x cols view of `store` (grown, never shrunk), so that working images of changing sizes
// (ROIs, decimations) reuse one buffer instead of reallocating at every size change.
inline cv::Mat view_of(cv::Mat& store, int rows, int cols, int type) {
  if (store.type() != type || store.rows < rows || store.cols < cols)
    store.create(std::max(rows, store.type() == type ? store.rows : 0), std::max(cols, store.type() == type ? store.cols : 0), type);
  return store(cv::Rect(0, 0, cols, rows));
}

// 3 x 3 mean of an 8-bit BGR image (cv::blur(3 x 3) with its default border).
void mean3x3_bgr(const cv::Mat& src, cv::Mat& dst);
// 3 x 3 opening (erosion, then dilation) of an 8-bit single-channel image, pixels outside the image
// ignored (cv::morphologyEx(MORPH_OPEN, 3 x 3 rectangle)); tmp and tmp2 are scratch (not src/dst).
void open3x3(const cv::Mat& src, cv::Mat& dst, cv::Mat& tmp, cv::Mat& tmp2);
// 3 x 3 median of a 0 / 255 mask (cv::medianBlur(3) on a binary image).
void median3x3_binary(const cv::Mat& src, cv::Mat& dst);

// ---- vspeed3: step 1 in one pass (image_ops.cpp) ----
/// The HSV box of step 2 in the integer form of the per-pixel test: V = max(B, G, R) in
/// [v_lo, v_hi] and 255 (V - min) in [s_lo V, s_hi V]; hue tested only when !any_hue.
struct ZoneColourTest {
  int v_lo = 0, v_hi = 255, s_lo = 0, s_hi = 255;
  bool any_hue = true, hue_wraps = false;
  double hue_min_deg = 0, hue_max_deg = 360;
};
/// Step 1 without its intermediate images: each output row decimates its block (the R = `rows`
/// central rows of each d x d block, d in 1, 2, 4, 8, 16), takes the 3 x 3 mean of the decimated
/// image (BORDER_REFLECT_101) and writes the intensity (Rec. 601, inverted for dark marks) and the
/// zone test; the source rows two blocks ahead are prefetched (a frame is cold in the caches, and
/// rows skipped by the decimation defeat the hardware's stream prefetch). The same numbers as
/// box_decimate / row_pair_decimate + mean3x3_bgr + the per-pixel test, bit for bit. gray and
/// zone must be CV_8UC1 of src.rows / d x src.cols / d. Returns false (nothing written) when the
/// case is not handled here (widths above 4096 px, a working image under 2 x 2, other d / rows).
bool fused_preprocess(const cv::Mat& src, int d, int rows, bool dark_marks, const ZoneColourTest& test, cv::Mat& gray,
                      cv::Mat& zone);
// ---- end vspeed3 ----

// ---- vspeed5: runtime-dispatched AVX2 (image_ops.cpp; the build itself targets SSE2 only) ----
/// Whether this CPU has AVX2.
bool simd_avx2_available();
/// Whether the image operations use their AVX2 paths (the default when the CPU has AVX2). Both
/// paths give the same numbers bit for bit (fast_ops_test compares them).
bool simd_avx2_enabled();
/// Switches the AVX2 paths off (or back on where available): for the tests. Not thread-safe
/// against detections running at the same time.
void set_simd_avx2_enabled(bool on);
// ---- end vspeed5 ----

/// One border found by ContourTracer.
struct ContourInfo {
  bool is_hole = false;  ///< a hole's border (inside a component) or a component's outer border
  int parent = -1;       ///< Suzuki's parent border (-1: the image frame); outer borders with -1 are RETR_EXTERNAL's
  int outer = -1;        ///< for a hole: the outer border of its component (RETR_CCOMP's parent)
};

/// Border following of the nonzero pixels of an 8-bit mask (Suzuki & Abe 1985, the algorithm of
/// cv::findContours, with CHAIN_APPROX_SIMPLE): every outer and hole border, the same vertices as
/// findContours. Contours and infos are written to the first n entries of the vectors, which are
/// grown but never shrunk (so their capacity is reused: no allocation once warmed up).
class ContourTracer {
 public:
  /// Returns n, the number of borders; contours[i] and info[i] for i < n.
  int trace(const cv::Mat& mask, std::vector<std::vector<cv::Point>>& contours, std::vector<ContourInfo>& info);

 private:
  static void follow(int* i0, const int* delta, int mark, cv::Point pt, bool hole, std::vector<cv::Point>& pts);
  std::vector<int> work_;  // the padded label image
};

/// Sets to `value` every pixel of dst inside or on the closed polygon (a traced outer border), as
/// cv::drawContours(FILLED) does; xs is scratch.
void fill_contour(const std::vector<cv::Point>& poly, cv::Mat& dst, uchar value, std::vector<double>& xs);
// ---- end vfast

/// lead: scratch of fill_convex_hull (grown only: no allocation once warm).
struct HullScratch {
  std::vector<int> row_min, row_max;   // per row of the border's span: its leftmost and rightmost vertex's x
  std::vector<cv::Point> left, right;  // the hull's left and right chains, top to bottom
};
/// lead: sets to `value` every pixel of dst whose centre lies in the convex hull of the closed
/// polygon `poly` (a traced outer border), its vertices included. O(vertices + rows), no
/// allocation once warm.
void fill_convex_hull(const std::vector<cv::Point>& poly, cv::Mat& dst, uchar value, HullScratch& sc);

/// The RMS distance (px) of a measured line's samples to the pose's image of its deck edge (K: the
/// camera matrix; undistorted px): the H-edge test's measure (robust.cpp edge_consistency_ok);
/// +infinity where the edge's image degenerates to a point.
double line_rms_to_pose(const Mat3& K, const Pose& T, const LineObservation& L);

// The noise of one edge sample of a family of edges (the H's, or the square's sides): the pooled
// scatter of their samples about their fitted lines, never below floor_px; the valid edges are
// appended to obs.lines with that sigma (their count in *n_added if given). Returns the sigma (px).
// Used by step 5 (detector_pose.cpp) and the partial pose (partial_pose.cpp).
template <std::size_t N, typename Edge>
double pooled_edges_into_obs(std::array<Edge, N>& edges, double floor_px, PoseObservations& obs,
                             int* n_added = nullptr) {
  double ss = 0;
  int dof = 0;
  for (const Edge& ef : edges)
    if (ef.ok) {
      ss += ef.ss_px2;
      dof += ef.dof;
    }
  const double sigma = std::max(floor_px, dof > 0 ? std::sqrt(ss / dof) : 0.0);
  int n = 0;
  for (Edge& ef : edges)
    if (ef.ok) {
      ef.line.sigma_px = sigma;
      obs.lines.push_back(ef.line);
      ++n;
    }
  if (n_added) *n_added = n;
  return sigma;
}

}  // namespace detail

struct Detector::Impl {
  using Blob = detail::Blob;
  using HCandidate = detail::HCandidate;
  using RingCandidate = detail::RingCandidate;

  DetectorParams params;
  CameraModel camera;
  MlpClassifier classifier;
  bool keep_debug = false;
  DebugImages debug;

  // Working buffers (reused: allocated on the first frames only).
  cv::Mat small_bgr, blurred, gray, gray_open, zone, zone_tmp, zone_labels, marks_in, marks, marks_tmp;
  cv::Mat kernel_mean_open;
  std::vector<std::vector<cv::Point>> contours;
  std::vector<cv::Vec4i> hierarchy;
  std::vector<std::vector<cv::Point>> zone_contours;
  std::vector<cv::Vec4i> zone_hierarchy;
  std::vector<Blob> blobs;
  std::vector<HCandidate> h_cands;
  std::vector<RingCandidate> ring_cands;
  std::vector<cv::Point2f> resampled;
  std::vector<double> signature, signature_work;
  std::array<std::array<int, 256>, 256> zone_hist{};
  std::array<int, 256> zone_threshold{};
  std::vector<Vec2> edge_pts;
  std::vector<double> profile;
  PoseObservations obs;

  // vfast: buffers of the allocation-free steps 1-3 (reused from frame to frame).
  detail::ContourTracer tracer;
  std::vector<detail::ContourInfo> contour_info, zone_info;
  int n_contours = 0;  // contours[0, n_contours) are this attempt's mark borders
  cv::Mat morph_tmp, morph_tmp2;
  std::vector<double> fill_xs;
  detail::HullScratch hull_scratch;  // lead: step 2's convex fill (zone_fill_convex)
  std::vector<int> first_hole, next_hole;  // per border: its blob's first hole, the next hole of the same blob
  // The stores behind the working images (view_of), one per image.
  std::array<cv::Mat, 12> store;
  /// A zone blob of the zone-first pass: its box (working px of that pass) and filled area.
  struct ZoneBox {
    cv::Rect box;
    double area_px = 0;
  };
  std::vector<ZoneBox> zone_boxes;  // the labelled zone blobs of the last extract_zone()
  bool zone_pass = false;           // preprocess for the zone-first pass: steps 1-2 only

  // Tracking state.
  bool has_previous = false;
  Pose previous_T_C_D;
  std::array<Vec2, 4> previous_corners{};
  double previous_stroke_px = 0;
  double previous_diag_px = 0;  // vspeed: the previous H's diagonal (Detection::h_size_px)
  std::vector<std::pair<Vec2, Vec2>> ring_probes;  // vspeed: 5b's points and normals of one circle (undistorted px)
  std::vector<Vec2> ring_dirs;  // vspeed6: 5b's probe directions on the deck (cos, sin), circle 0 then 1
  int ring_dirs_m = -1;         // vspeed6: the ring_edge_samples they were computed for

  // Per-level scratch of the current attempt.
  int furthest = -3;  // -2 no zone, -1 no marks, >= 0 the furthest classification level reached
  bool finer_may_help = false;  // this level saw blobs too small to classify, or shapes failing levels 1-3
  int decimation = 1;
  cv::Rect roi;
  // vspeed3: the ladder's box of the last attempt's mark blobs (full-resolution px; empty: none)
  // and whether the current attempt is the ladder's attempt in such a box (no robust pass).
  cv::Rect marks_box_px;
  bool box_pass = false;

  // ------------------------------------------------------------------------------------------
  Vec2 full_from_working(cv::Point2f p) const {
    return {(static_cast<double>(p.x) + 0.5) * decimation - 0.5 + roi.x, (static_cast<double>(p.y) + 0.5) * decimation - 0.5 + roi.y};
  }
  // Distorted image pixel <-> undistorted pixel (the pinhole image the homography lives in).
  Vec2 undistorted_px(const Vec2& uv) const {
    if (!camera.has_distortion()) return uv;
    const Vec2 xn = camera.normalized_from_pixel(uv);
    return {camera.fx_px * xn.x() + camera.cx_px, camera.fy_px * xn.y() + camera.cy_px};
  }
  Vec2 image_px(const Vec2& und) const {
    if (!camera.has_distortion()) return und;
    Vec2 uv;
    camera.project(Vec3((und.x() - camera.cx_px) / camera.fx_px, (und.y() - camera.cy_px) / camera.fy_px, 1.0), uv);
    return uv;
  }
  double stroke_from_diag(double diag_px) const {
    const auto& g = params.helipad;
    return g.h_stroke_frac / std::hypot(g.h_height_frac, g.h_width_frac) * diag_px;
  }

  void reach(int level) { furthest = std::max(furthest, level); }

  // Steps 1-3 (zone_marks.cpp).
  void preprocess(const cv::Mat& bgr);
  int extract_zone();
  int extract_marks(int n_zones);
  void open_mask(const cv::Mat& src, cv::Mat& dst);  // vfast: the steps' opening, src -> dst

  // Step 4 (classify.cpp).
  void classify_blobs(Detection& det);
  bool signature_of(const Blob& b, HCandidate& hc);
  int pair_with_ring(const HCandidate& hc, Detection& det);

  // Step 5 (detector_pose.cpp).
  std::array<Vec2, 4> outer_corners(const HCandidate& hc) const;
  // ---- Pose accuracy (vpose): 5a-5c's edge measurements ----
  // One straight edge measured in the image: its samples' line (undistorted px), their moments for
  // the pose fit and their scatter about the line (sum of squares, degrees of freedom).
  struct EdgeFit {
    bool ok = false;
    Vec2 c = Vec2::Zero(), d = Vec2::UnitX();  // centre and unit direction of the fitted line
    LineObservation line;
    double ss_px2 = 0;  // squared distances of the inliers to their line
    int dof = 0;        // inliers - 2
    // vbias: profiles whose inner side was the brighter minus those whose outer side was (the
    // heliport square's sides, bright_inside false in measure_edge; 0 for the H's edges).
    int brighter_inside_votes = 0;
  };
  std::array<EdgeFit, 12> h_edges;
  std::array<EdgeFit, 4> square_edges;
  // Samples the segment a -> b (undistorted px) every edge_sample_spacing_px (at most max_samples,
  // margin_px kept from both ends), locates the step along nout within +-half_px (area method over
  // +-window_px), fits a line with outlier rejection. bright_inside: the inner side is the marks'
  // side; else the polarity is taken from each profile's ends.
  bool measure_edge(const cv::Mat& bgr, const Vec2& a, const Vec2& b, const Vec2& nout, double half_px,
                    double window_px, double margin_px, int max_samples, bool bright_inside, EdgeFit& out);
  int refine_h_corners(const cv::Mat& bgr, const Mat3& Hu, double stroke_px, double half_px, int max_samples,
                       std::array<Vec2, 12>& corners_und, std::array<bool, 12>& valid);
  int measure_square_edges(const cv::Mat& bgr, const Mat3& Hu, double side_px);
  int collect_ring_edges(const cv::Mat& bgr, const Mat3& Hu, double ring_width_px);
  // ---- end of vpose's block ----
  // ---- vspeed: step 5 split so that the model-based tracking can enter it with its own homography ----
  int refined_pose(const cv::Mat& bgr, Mat3 Hu, double diag_full, Detection& det, Pose& T, int& n_refined);
  int finish_pose(const cv::Mat& bgr, const Pose& T, int n_refined, double diag_full, bool ring_found, Detection& det);
  bool track_by_model(const cv::Mat& bgr, Detection& det);  // detector.cpp
  // ---- end vspeed ----
  bool model_check(const cv::Mat& bgr, const Pose& T, bool ring_found, double corner_rms_px);
  Pose choose_yaw_branch(const Pose& T) const;
  int reconstruct(const cv::Mat& bgr, const HCandidate& hc, bool ring_found, Detection& det);

  // Attempts and tracking (detector.cpp).
  bool attempt(const cv::Mat& bgr, cv::Rect region, int dec, Detection& det);
  void save_blob_debug(const HCandidate& hc, int ring_blob);
  int coarsest_decimation(int width) const;
  int decimation_for_stroke(double stroke_px) const;  // vfast
  bool zone_first_search(const cv::Mat& bgr, Detection& det);  // vfast
  bool ladder(const cv::Mat& bgr, const cv::Rect& region, int d, Detection& det);  // vfast
  Detection detect(const cv::Mat& bgr);

  // --- Robustness (vrobust, robust.cpp): the bar-test marks pass and the local model check ---
  bool bar_pass = false;  // step 3 uses the bar test instead of the per-zone threshold
  int bar_band = 0;       // which band of bar widths (robust.cpp kBarBands)
  cv::Mat bar_bits;       // per working pixel: the bar widths at which it passes (bit set)
  std::vector<int> ring_order, ring_members;
  std::vector<cv::Point> ring_pts;
  bool ring_fallback(const cv::Mat& bgr, Detection& det);
  void compute_bar_bits();
  void threshold_marks_bar();
  bool robust_attempt(const cv::Mat& bgr, int n_zones, Detection& det);
  bool model_check_local(const cv::Mat& bgr, const Pose& T, bool ring_found);
  // vrobust2: the pose against the H's measured edges (each line's samples' RMS distance to its
  // projected deck line): the counts of the last call, copied to the Detection that is accepted.
  bool edge_consistency_ok(const Pose& T, double corner_rms_px);
  int last_h_lines = 0, last_h_lines_bad = 0;
  bool local_check_applies(const Pose& T) const;
  // --- vquad (partial_pose.cpp): a pose from the partly measured helipad ---
  int partial_pose(const cv::Mat& bgr, Mat3 Hu, double diag_full, bool ring_found, Detection& det);
  Mat3 homography_of_pose(const Pose& T) const;
  bool partial_edges_ok(const cv::Mat& bgr, const Pose& T, int& n_pairs, int& n_ok, int& n_covered) const;
  bool partial_check = false;  // the model check runs on a partial pose (its stricter local evidence)
  // --- vsquare (robust.cpp, square_outline.cpp): the square-outline hypothesis ---
  bool square_hypothesis(const cv::Mat& bgr, int n_zones, Detection& det);
  cv::Mat sq_mask, sq_mask_clean;                        // the pad's mask (working px)
  cv::Mat bar_bits_store;                                // lead: bar_bits' store (view_of)
  cv::Mat sq_mask_store, sq_mask_clean_store;            // lead: their stores (view_of)
  std::vector<std::vector<cv::Point>> sq_contours;      // its borders (reused)
  std::vector<detail::ContourInfo> sq_info;
  detail::OutlineScratch sq_scratch;
  bool square_check = false;    // partial_pose runs from the square's outline
  bool square_relaxed = false;  // ... and measured the 4 sides: the square_* limits apply (params.hpp)
  // vocc (quarter_test.cpp): the square's quarter turn decided by a dense test over the H's area
  // and its complement, for a square-outline pose whose H is mostly hidden (fewer than
  // partial_min_h_lines H lines). quarter_check: partial_pose runs in that mode (the square's 4
  // sides and the ring fix the pose; the quarter test replaces the H's fraction limits).
  bool quarter_check = false;
  bool quarter_decides = false;  // ... and the partial pose measured the square's 4 sides: the H's evidence needs no fraction, only nothing seen against
  // vocc4: the quarter test accepted a square-outline partial pose's own quarter at its final pose
  // (params verify_dense_h): the pair test and the local 5d's H need no minimum of all samples.
  bool dense_h_confirmed = false;
  // vocc5: the occluded-H rules and the dense H test apply to this partial pose: it started from
  // the square's outline, or its last round measured the square's 4 sides
  // (params occluded_rules_on_measured_square). Set in partial_pose, false outside it.
  bool occluded_check = false;
  bool quarter_test(const cv::Mat& bgr, const Mat3& Hu, bool coarse, detail::QuarterCounts& qc) const;

  // --- vcont (partial_pose.cpp, robust.cpp's verification): evidence under dirt ---
  // The H-edge pairs of a pose (h_edge_pairs): per pair its inside and outside intensity, its edge
  // (0..11) and its verdict (+1 supports, 0 covered, -1 contradicts). Fixed size: no allocation.
  struct EdgePairs {
    static constexpr int kMaxPerEdge = 8;
    static constexpr int kMax = 12 * kMaxPerEdge;
    int n = 0;
    std::array<double, kMax> in{}, out{};
    std::array<std::int8_t, kMax> edge{}, verdict{};
    std::array<double, kMax> chroma_in{}, chroma_out{};  // vocc: colour (sample_chroma) of each side
  };
  bool h_edge_pairs(const cv::Mat& bgr, const Pose& T, int per_edge, EdgePairs& ep) const;
  // Set by partial_pose for its final pose: H edges whose pairs show dirt and no contradiction
  // (h_edge_covered[e]); the H-edge test (edge_consistency_ok) sets them aside when their line is off.
  bool h_edge_covered_valid = false;
  std::array<bool, 12> h_edge_covered{};
  std::array<int, 12> h_edge_pairs_ok{}, h_edge_pairs_covered{}, h_edge_pairs_bad{};
  int last_h_lines_covered = 0;  // the last edge_consistency_ok's edges set aside as covered
  // vcont: paint in the H's notch where a square-outline partial pose puts it (partial_pose.cpp):
  // false if the pose fails; `seen` grid points with a verdict, `paint` of them paint.
  bool notch_paint_ok(const cv::Mat& bgr, const Pose& T, int& seen, int& paint) const;
  int last_h_lines_occluded = 0;  // vocc: ... of them, those set aside by the occluded rule alone (params occluded_edges_covered)
  // The ring's shape against the pose (robust.cpp ring_shape_ok), and what its last call measured
  // (copied to the Detection that is accepted).
  bool ring_shape_ok(const cv::Mat& bgr, const Pose& T);
  int last_ring_probes = 0;
  double last_ring_ellipticity = 0.0, last_ring_scale = 0.0, last_ring_ellipticity_sigma = 0.0;

  // --- villum: the marks' second threshold (params.marks_upper_split; zone_marks.cpp, detector.cpp) ---
  bool split_pass = false;                 // step 3 uses zone_split_threshold instead of zone_threshold
  bool any_split = false;                  // some zone of the last primary step 3 has a second threshold
  std::array<int, 256> zone_split_threshold{};
  bool find_in_blobs(const cv::Mat& bgr, Detection& det);  // steps 4-5 on the current blobs

  // --- vspeed4: the quick first try of an attempt (params.quick_first_try; detector.cpp) ---
  bool quick_pass = false;  // step 1 averages one row per block (decimation >= row_pair_min_decimation)
  bool unfiltered_pass = false;  // vspeed11: step 3 again on the same threshold, without the marks' median
  bool quick_pose_kept(const Detection& det) const;  // the quick try's clean pose (detector.cpp)
  bool attempt_once(const cv::Mat& bgr, cv::Rect region, int dec, Detection& det);  // attempt() without the quick try
};

}  // namespace shipland::vision
