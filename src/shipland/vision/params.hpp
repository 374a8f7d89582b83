#pragma once
// Parameters of the helipad detector (docs/vision.md "Parameters"). A plain struct with documented
// defaults; check() throws shipland::InputError naming the field and the bad value. Intensities and
// HSV components are fractions in [0, 1], hue in degrees [0, 360), lengths in pixels of the image
// given to Detector::detect() unless a name says otherwise. The helipad YAML (data/vision/helipads/)
// fills the geometry, the zone colour and the polarity; it is parsed in the tool, not here.
#include <string>

#include "shipland/core/helipad.hpp"

namespace shipland::vision {

/// A box in HSV space: the colour of the heliport's ground (paper step 2). Hue wraps: hue_min_deg >
/// hue_max_deg means [hue_min, 360) U [0, hue_max]. A full hue range (0, 360) ignores hue.
struct HsvRange {
  double hue_min_deg = 0.0;    ///< [0, 360]
  double hue_max_deg = 360.0;  ///< [0, 360]
  double sat_min = 0.0;        ///< [0, 1]
  double sat_max = 0.30;       ///< [0, 1]; the canonical grey pad has saturation ~0
  double val_min = 0.06;       ///< [0, 1]; low enough for a grey pad at 0.3x illumination
  double val_max = 1.0;        ///< [0, 1]
  void check(const std::string& name) const;
};

/// Marks brighter than the ground (the paper's white marks on grey) or darker (a printed pad).
enum class Polarity { kBrightMarks, kDarkMarks };

/// The quarter test's limits (quarter_test.hpp; DetectorParams::square_quarter). Units: fractions
/// of the H's stroke or of the ring's contrast; areas in strokes squared, counted as grid points of
/// step_frac^2 each.
struct QuarterLimits {
  double step_frac = 0.125;           ///< grid step, strokes; (0, 0.5]
  double band_out_frac = 0.25;        ///< points outside the H nearer than this to its outline have no verdict, strokes (final pose)
  double band_out_coarse_frac = 0.6;  ///< ... at the square quad's homography (its corners a few px off)
  double band_out_min_px = 1.5;       ///< ... and at least this many image px (blur, pose error)
  double band_in_frac = 0.1;          ///< points inside the H less deep than this have no verdict, strokes (final pose)
  double band_in_coarse_frac = 0.25;  ///< ... at the square quad's homography (< 0.5: the bars' centre)
  double band_in_min_px = 1.0;        ///< ... and at least this many image px
  double paint_min_frac = 0.6;        ///< paint: at least this fraction of the ring's contrast above the ground
  double bare_max_frac = 0.15;        ///< bare pad: within this fraction of the contrast of the ground (< paint_min_frac)
  double colour_frac = 0.25;          ///< paint and bare: each BGR channel within this fraction of the contrast of the ring's paint / ground colour
  double flat_px = 1.0;               ///< a point is read only if its 4 neighbours this many image px away read the same (no mixed pixel at an occluder's border)
  double min_paint_in_area = 0.4;     ///< paint inside the pose's H, strokes squared (26 points)
  double min_other_area = 0.2;        ///< what contradicts the other quarter, strokes squared (13 points)
  int max_contradictions = 0;         ///< points contradicting the pose's quarter; >= 0
  /// vocc7: a light occluder's own colour (quarter_test.cpp). Between the H's circumscribed circle
  /// (radius 0.25 S at either quarter) plus the outer band and the grid's edge (the ring's inner
  /// edge less the band) the helipad has only bare pad, so what reads as paint there is something
  /// over the pad; at least occluder_min_area of it gives the occluder's colour (per-channel
  /// medians). If that colour differs from the ring's paint by more than occluder_margin_frac of
  /// the ring's contrast (any channel), a grid point read as paint counts as paint only when its
  /// colour is nearer the ring's paint than the occluder's by that margin (max channel
  /// difference); else it has no verdict. An occluder as white as the paint changes nothing (its
  /// points still contradict both quarters). Off: every point read as paint counts as paint.
  bool occluder_colour = true;
  double occluder_margin_frac = 0.1;  ///< of the ring's contrast, (0, colour_frac]
  double occluder_min_area = 0.2;     ///< strokes squared (13 points at step_frac 0.125), (0, 8]
  int points(double area) const;      ///< grid points of an area in strokes squared (rounded up)
  void check(const std::string& name) const;
};

/// How the pose is computed from the marks.
enum class PoseMethod {
  kPaper,    ///< paper step 5: homography of the 4 H outer corners -> square corners -> equations 2-5
  kRefined,  ///< beyond the paper: 12 sub-pixel H corners + ring edges, IPPE (both solutions) + LM
};

/// Which least-squares ellipse fit the robust pass's ring fallback uses (ellipse_fit.hpp).
enum class RingEllipseFit {
  kConic,   ///< general conic fit, cv::fitEllipse's method, our allocation-free code
  kDirect,  ///< Fitzgibbon's direct fit (always an ellipse; shrinks on short arcs)
  kOpenCv,  ///< cv::fitEllipse itself (allocates in OpenCV's SVD on every call): the reference
};

struct DetectorParams {
  // --- What to look for (from the helipad YAML) ---
  HelipadGeometry helipad;              ///< geometry; size_m sets the scale of the pose
  HsvRange zone_hsv;                    ///< colour of the heliport ground (step 2)
  Polarity polarity = Polarity::kBrightMarks;

  // --- Step 1: acquisition and preprocessing ---
  /// Decimation of the zone and marks stages: 0 = automatic (largest power of two that keeps the
  /// working image at least min_working_width_px wide, trying finer levels when nothing is found;
  /// 1 with PoseMethod::kPaper), else a fixed factor 1, 2 or 4. Corners are always refined on the
  /// full-resolution image.
  int decimation = 0;
  int min_working_width_px = 160;       ///< automatic decimation keeps at least this width
  int mean_kernel_px = 3;               ///< mean filter (odd, 1 = off), working resolution
  int opening_kernel_px = 3;            ///< morphological opening (odd, 1 = off), working resolution

  // --- Step 2: heliport zone ---
  int zone_median_kernel_px = 3;        ///< median filter of the zone mask (odd, 1 = off)
  double min_zone_area_px = 600.0;      ///< zone blobs smaller than this (full-resolution px^2) are removed
  /// lead: fill each zone blob's convex hull, not only its holes (the paper, and the default:
  /// holes). For a pad whose colour differs from the deck's (a helideck: helipad file key
  /// `zone_fill: convex_hull`, as data/vision/helipads/helideck_green.yaml): the heliport is
  /// convex, and where an occluder or dirt not of the pad's colour reaches the pad's border, the
  /// marks beside it lie in a bay of the zone, not a hole, which the paper's fill leaves out
  /// (measured, robust_eval --look helideck_green --seed 7: 25 % occlusion 64 -> 145 of 200). Not
  /// the default: where the deck is of the pad's colour (the canonical grey pad) the zone is the
  /// whole deck and its hull takes in more (measured, detect_eval: 30 sizes 47 -> 45 %,
  /// occlusion 83 -> 82 %).
  bool zone_fill_convex = false;

  // --- Step 3: marks ---
  /// The marks threshold of each zone blob: Otsu's three-class thresholds of its intensity (deck,
  /// pad ground, marks; or ground, marks), never below the blob's median plus min_mark_contrast
  /// (fraction of full scale), which is also the least separation of two classes.
  double min_mark_contrast = 0.06;
  int marks_median_kernel_px = 3;       ///< median filter of the marks mask (odd, 1 = off)
  double min_mark_area_px = 60.0;       ///< mark blobs smaller than this (full-resolution px^2) are removed
  double min_hole_area_frac = 0.03;     ///< holes smaller than this fraction of a blob are ignored

  // --- Step 4: the classification tree ---
  double mlp_min_probability = 0.20;    ///< level 2: minimum MLP probability of "H" (or "ring")
  int signature_samples = 128;          ///< level 3: contour resampled to this many points
  double signature_min_prominence = 0.12;  ///< level 3: maxima above neighbouring minima by this x max
  double centre_tolerance = 0.10;       ///< level 4: centres within this fraction of the H's diagonal
  double bar_line_tolerance = 0.10;     ///< level 5: bar minima off the maxima lines, x the H's diagonal
  double area_ratio_tolerance = 0.35;   ///< level 7: |ratio / expected - 1| below this
  /// Beyond the paper: accept an H without a ring blob (ring occluded, cut by the image border)
  /// when the final model check sees enough of the ring where it should be.
  bool allow_h_without_ring = true;

  // --- Beyond the paper: refinement, verification, pose ---
  PoseMethod pose_method = PoseMethod::kRefined;
  int edge_samples = 7;                 ///< sub-pixel edge samples per H edge
  int ring_edge_samples = 24;           ///< sub-pixel edge samples per ring circle (outer, inner)
  double edge_search_frac = 0.35;       ///< edge search half-width, fraction of the H's stroke
  double min_verify_contrast = 0.05;    ///< model check: mark minus ground intensity, full scale
  double verify_h_fraction = 0.85;      ///< model check: fraction of H samples that must look like mark
  double verify_ground_fraction = 0.85; ///< ... of ground samples that must look like ground
  double verify_ring_fraction = 0.75;   ///< ... of visible ring samples, when a ring blob was found
  double verify_ring_fraction_h_only = 0.6;  ///< ... when the ring blob was not found
  double max_reprojection_rms_px = 1.5; ///< refined pose: reject if the corner RMS is above this
  double pixel_sigma_floor_px = 0.05;   ///< covariance: the corner noise is never assumed below this
  /// Of the two 180-degree solutions, report the one whose deck +x axis points most toward image up
  /// (the default mount, camera top toward the nose, approaching along the ship's heading); in
  /// tracking mode the one nearer the previous yaw.
  bool prefer_deck_x_up = true;

  // --- Pose accuracy (vpose): dense edge measurements of 5a-5c ---
  /// Spacing of the edge samples along each straight edge (H outline, square), full-resolution px.
  double edge_sample_spacing_px = 2.0;
  int max_edge_samples = 24;            ///< at most this many samples per H edge
  int max_square_edge_samples = 40;     ///< at most this many per side of the heliport square
  /// Use the heliport square's four outer edges (pad ground against the deck) as line measurements
  /// when their contrast is at least min_verify_contrast and their samples lie on a line.
  bool use_square_edges = true;
  /// Fit the apparent dilation of the marks' and of the square's edges with the pose
  /// (PoseObservations::estimate_dilation): blur through the camera's non-linear response widens
  /// bright marks; without it the pose's scale absorbs that.
  bool estimate_dilation = true;
  /// A line's samples are dropped as outliers beyond max(this, 3 x their robust spread), px.
  double edge_outlier_px = 0.5;

  // --- Search strategy (speed) ---
  /// With automatic decimation: find the heliport zone first on a coarse image (twice the
  /// automatic decimation, from two rows of each block), then run steps 1-5 only inside each zone
  /// blob's box (largest first, at most 4) at the decimation its size needs; the whole image is
  /// searched as before only when that finds nothing. false = the whole image at once.
  bool zone_first = false;
  /// The decimation of a zone's box (and of the tracking ROI) is the coarsest (<= 8) that keeps
  /// the H's stroke, estimated from the zone's area (or the previous detection), at least this
  /// many working pixels; at 8 the image is averaged over two rows of each block.
  double min_stroke_working_px = 4.0;
  /// Decimations from this one on (4, 8 or 16) average two central rows of each block instead of
  /// all of them: a half (4) or a quarter (8) of the memory traffic of reading the frame, which
  /// is what the decimation's time goes to; 2d samples per working pixel remain.
  int row_pair_min_decimation = 4;

  // --- Robustness (vrobust): a second marks pass and a local model check ---
  /// When the per-zone threshold of step 3 yields no helipad in an attempt, step 3 is run again with
  /// a bar test instead of a threshold: a zone pixel is a mark if, along one of 4 directions
  /// (0, 45, 90, 135 deg), the pixels at +-w on both sides are darker than it, for one of the
  /// widths w of a geometric series (2 .. 19 working px). Marks are thin (stroke 0.075 S, ring
  /// 0.06 S), the ground on both sides of them is wider, so the test needs no global level and
  /// survives straight shadow edges and illumination changes (a shadow edge has ground darker on
  /// one side only). Large bright areas (a white occluder) are not thin and are not marks.
  bool bar_marks_fallback = true;
  /// Bar test: mark - max(side) must exceed bar_mark_ratio x max(side) (relative contrast, so
  /// the test holds from 0.3x to 2x illumination and in shadows) ...
  double bar_mark_ratio = 0.25;
  /// ... and at least this absolute contrast, fraction of full scale.
  double bar_mark_min_contrast = 0.03;
  /// Model check 5d, local form: each mark sample (H bars, crossbar, ring) is compared with the
  /// ground samples just beside it across its stroke (one stroke away from its centre line), not
  /// with one level for the whole pad: a sample supports the helipad if it exceeds every ground
  /// partner by max(min_verify_contrast, verify_local_ratio x partner). false = the original
  /// global form (one threshold between the median mark and ground levels).
  bool local_model_check = true;
  /// In the robust pass, when no H passes the tree: the ring's ellipse (whole or in arcs) and a
  /// yaw search over the H's local evidence give the first pose, then step 5 as usual.
  bool ring_fallback = true;
  double verify_local_ratio = 0.15;
  double verify_local_h_fraction = 0.75;     ///< fraction of the H's samples that must support it
  double verify_local_ring_fraction = 0.6;   ///< of the ring's visible samples (ring blob found)
  double verify_local_ring_fraction_h_only = 0.6;  ///< ... when no ring blob was found
  /// With the local check, a pose whose H-corner RMS is above this must also pass the H-edge
  /// consistency test below (edge_consistency_ok in robust.cpp); up to max_reprojection_rms_px. Shadow
  /// and dirt edges near the H corrupt a few corner fits: with the edge-based LM 10-17% of the
  /// robust pass's correct poses are above 0.8 px, and so are decoys of other H proportions.
  double verify_max_rms_px = 0.8;
  /// The local form is used when the H's stroke is at least this long in the image (px); a
  /// farther helipad gets the global form (measured at 8-30 sizes: the local one let one more
  /// wrong pose through at 45 px of square).
  double verify_local_min_stroke_px = 6.0;
  /// Local check, partly covered marks: samples that look like their partners (flat: dirt or an
  /// occluder over them) are set aside when the rest meets the fractions above, provided the
  /// supporting samples are still this fraction of all the H's and of all the ring's samples,
  /// and the ring was found as a mark (a ring blob or the ring fallback's ellipse).
  bool verify_allow_covered = true;
  double verify_covered_min_fraction = 0.5;
  /// Lead (this session): a flat sample counts as covered only if its intensity is not within the
  /// contrast of the pad's ground level (the median of the supporting samples' partners): a flat
  /// sample at that level shows bare pad where a mark should be, so it counts against the pose.
  bool verify_covered_not_bare = true;
  /// vrobust2: Huber threshold of the pose fit (5c), in sigmas of each measurement (a line: its
  /// samples' RMS distance to the projected line); 0 = least squares. Lines bent by dirt, an
  /// occluder's or a shadow's edge taken for a mark's then pull the pose with a bounded force.
  double pose_robust_k_sigma = 3.0;
  /// lead: the reported covariance includes a systematic offset and tilt of each straight edge (H
  /// edges, the square's sides): the share of a line's error that its samples have in common (a shadow over
  /// part of the pad, the deck's texture), which more samples do not average away. Its sigma is
  /// max(pose_line_systematic_px, the fit's own estimate from the lines' offsets when
  /// pose_line_systematic_from_fit) px (PoseObservations::line_systematic_px). The covariance
  /// only; no pose changes. The printed pad under shadows (robust_eval --look dark_on_light, seed
  /// 7): mean NEES 60 without, 16 with the estimate; the clean cases' NEES stay at 1.2.
  double pose_line_systematic_px = 0.0;  ///< px, >= 0 (0 = no floor)
  bool pose_line_systematic_from_fit = true;
  /// vrobust2, 5d: an H edge whose samples' RMS distance to the pose's projected edge is above
  /// verify_line_max_px (px) is inconsistent; a pose with a corner RMS above verify_max_rms_px is
  /// rejected when more than verify_max_bad_line_fraction of its measured H edges are (both paths).
  double verify_line_max_px = 1.0;
  double verify_max_bad_line_fraction = 0.1;

  // --- vquad: poses from a partly measured helipad (partial_pose.cpp) ---
  /// When the robust pass's start (the ring fallback's ellipse and yaw) gives fewer than 6 refined
  /// H corners, fit the pose to whatever is measured: the H's edges, the square's sides and the
  /// ring's edge points (then 5d as usual, and every measured H edge checked against the pose).
  bool partial_pose = true;
  /// At least this many H edges measured as lines (the yaw: the ring is round, the square has a
  /// 90-degree symmetry).
  int partial_min_h_lines = 3;
  /// Ring edge points + partial_ring_points_per_side x square sides measured must reach
  /// partial_min_ring_points (the scale, the tilt and the centre).
  int partial_min_ring_points = 24;
  int partial_ring_points_per_side = 8;
  /// Local check 5d, partly covered marks: a mark sample darker than the pad's ground level (the
  /// median of the supporting samples' partners) by the contrast counts as covered (dirt or an
  /// occluder over it), not against the pose; bare pad where a mark should be still counts against.
  bool verify_dark_is_covered = true;
  /// The partial pose's 5d: a flat sample within min_verify_contrast of the marks' level (paint
  /// where the pose puts ground beside a mark: an H of other proportions) counts against it.
  bool partial_marklike_contradicts = true;
  /// The partial pose's edge test (partial_edges_ok): pairs of samples this fraction of the stroke
  /// inside and outside each H edge; the supporting pairs must be partial_edge_min_fraction of
  /// those not covered (and verify_covered_min_fraction of all).
  bool partial_edge_test = true;
  /// 5d's H-edge test for every refined pose with fewer than 12 H edges measured and a stroke below
  /// verify_local_min_stroke_px, whatever its corner RMS: more than verify_max_bad_line_fraction of
  /// them off the pose rejects it.
  bool verify_lines_when_incomplete = true;
  double partial_edge_offset_frac = 0.25;
  double partial_edge_min_fraction = 0.8;

  // --- Tracking mode ---
  bool tracking = false;                ///< search around the previous detection first
  double track_margin_frac = 0.3;       ///< ROI = previous square's box grown by this x its size

  // --- vspeed: speed of the tracking mode ---
  /// Tracking mode, first: the model-based path. The previous pose predicts the helipad's edges in
  /// this frame and step 5 runs from that prediction (5a's coarse pass searches each H edge within
  /// +-edge_search_frac x the stroke of it), without steps 1-4. The ROI search and then the whole
  /// frame run only when that pose fails (too few edges, the corner RMS, the model check).
  bool track_by_model = true;
  /// Spacing of the samples of each edge profile across an edge (5a, 5b, the square's sides), px;
  /// never above a quarter of the area method's half-window. In (0, 1]. 1 px halves the bilinear
  /// samples (tracking 0.26 -> 0.20 ms) and was as accurate on clean frames, but lost a shadowed and
  /// a contaminated frame of detect_eval's 100 each (docs/vision.md "Speed"), so 0.5 stays.
  double edge_profile_step_px = 0.5;

  // --- vspeed3: speed of step 5 ---
  /// 5c: the mirror IPPE solution's LM stops once the choice is decided (LmRival in
  /// reconstruction.hpp): when after mirror_abandon_after_iterations its cost is still above
  /// mirror_abandon_cost_ratio x the first solution's (the first wins; Detection::mirror_cost_ratio
  /// is then taken at that cost, an upper bound of the mirror's minimum, so the ratio is at most
  /// 1 / mirror_abandon_cost_ratio), or when a step brings it within mirror_merge_px (image motion,
  /// px) of the first solution (the same minimum). 0 turns a test off.
  double mirror_abandon_cost_ratio = 100.0;
  int mirror_abandon_after_iterations = 2;
  double mirror_merge_px = 0.02;

  // --- villum: the marks' second threshold (step 3) ---
  /// When no helipad is found with a zone's marks threshold and the class above it holds two
  /// populations (the pad's ground and the marks, e.g. at 2x illumination where the pad is at
  /// 198 DN: deck, patches, pad and marks are four grey levels of one zone), steps 3-5 run again
  /// with Otsu's split of that class (marks_upper_split in image_ops.cpp). Frames found with the
  /// first threshold are unchanged; frames without a helipad pay the extra pass where a zone has
  /// a split (robust_eval's negatives with decoys: median 8.3 -> 9.6 ms CPU, docs/vision.md).
  bool marks_upper_split = true;

  // --- vring: the ring's threshold in the global model check (5d) ---
  /// The global model check's ring samples count as ring when they are above the ground's median
  /// by max(min_verify_contrast, verify_ring_contrast_ratio x (H median - ground median)): the ring
  /// has to be clearly brighter than the ground, not nearly as bright as the H (a ring 0.81-0.87
  /// of the H's brightness, e.g. yellow beside a white H, failed the former halfway threshold).
  /// Fraction of the H's contrast, in [0, 1]; 0.5 = the H's own threshold (the former rule).
  double verify_ring_contrast_ratio = 0.25;
  /// lead (18 Dec): ... and above the ground beside it, by the same margin: the brighter of two
  /// further samples at the ring sample's own azimuth, one inside the ring and one outside it (at
  /// the ground samples' radii, halfway to the H's corners and to the square's edge, but not the
  /// ground samples themselves): a ring is a band brighter than the pad on both its sides. A grey patch beside
  /// a decoy pad, as bright as the threshold but flat (robust_eval --look helideck_green --seed 3
  /// negative 1317: patches 0.26-0.33 of the H's contrast), is not ring; a ring in a shadow that
  /// spares the H keeps its local contrast (seed 7 shadows frame 177: 0.44 of the H's contrast
  /// globally, twice the margin locally). Off: the global threshold alone.
  bool verify_ring_local_ground = true;

  // --- vsquare: the square-outline hypothesis of the robust pass (robust.cpp, square_outline.cpp) ---
  /// When the robust pass's bands find no helipad (the ring broken into many pieces, the H too
  /// damaged for its signature), the pad's outline (zone pixels brighter than Otsu's split of the
  /// zone's levels below the marks threshold: the grey square against the darker deck) is fitted
  /// with a quadrilateral, its sides are measured at full resolution, and the square's homography
  /// in its 2 distinct yaws (90 degrees apart; the H has 180-degree symmetry) starts the partial
  /// pose (partial_pose.cpp), the yaw with the most H evidence first; then the partial pose's tests.
  bool square_outline = true;
  /// Largest outlines tried per robust pass (0: no outline work at all, the hulls of two pieces
  /// included; those take their own square_merge_outlines largest).
  int square_max_outlines = 3;
  /// Partial poses tried per robust pass (the hypotheses with the most H support first).
  int square_max_poses = 3;
  /// The 4 sides' runs must cover this fraction of the quad's perimeter (an occluder hides the rest).
  double square_min_support = 0.45;
  /// A yaw is tried if its H samples support it: this fraction of those not covered, and
  /// square_min_h_fraction_all of all of them.
  double square_min_h_fraction_seen = 0.5;
  double square_min_h_fraction_all = 0.34;
  /// The square-outline poses whose 4 sides are measured (the pose is fixed by the square and the
  /// ring; the H only picks the yaw): at most this fraction of the measured H edges may lie off the
  /// pose (5d's H-edge test; verify_max_bad_line_fraction elsewhere: under dirt one H edge of 7 is
  /// often fitted partly along a dirt blob's edge), the H-edge pair test and the local 5d's covered
  /// form need this fraction of all their samples to support it (verify_covered_min_fraction
  /// elsewhere), and the H corners' RMS may reach square_max_corner_rms_px (px).
  double square_max_bad_line_fraction = 0.25;
  double square_covered_min_fraction = 0.4;
  double square_max_corner_rms_px = 3.0;

  // --- vcont: the verification under dirt (partial_pose.cpp, robust.cpp's checks) ---
  /// The partial pose's H-edge test: an H edge whose line lies off the pose (verify_line_max_px)
  /// but whose pairs at the pose (8 along it, as in the H-edge pair test) show dirt over it and
  /// none against the pose is set aside as covered instead of counted bad (measure_edge fitted
  /// part of it along a dirt blob's border).
  bool partial_dirty_edges_covered = true;
  /// ... and only if its samples' scatter about their own line is at least this fraction of its
  /// RMS distance to the pose's edge (a mix of mark and dirt borders; an H of other proportions
  /// gives a clean line, shifted or turned).
  double partial_dirty_edge_scatter_frac = 0.5;
  /// Every refined pose whose H stroke is at least verify_local_min_stroke_px: the pose fit's
  /// chi2 per degree of freedom (its edge residuals against the pooled H-edge noise) must not
  /// exceed this (0 = no limit). Measured: correct poses <= 2.6 (robust_eval, 3 seeds x 8 cases x
  /// 200 frames), <= 4.9 (vbias, 2400 hard frames), <= 2.1 (foreign_eval); the wrong poses seen
  /// had 6.6 (an occluder along the square's sides, the paper's path) and 14.9.
  double verify_max_chi2_per_dof = 5.0;
  /// Sparse H evidence, for the square-outline poses whose 4 sides are measured (the square and
  /// the ring fix the pose; the H only decides between the two yaws): where fewer than
  /// square_min_h_fraction_all (the yaw) / square_covered_min_fraction (the local 5d, the H-edge
  /// pair test) of all the H's samples support it (most of the H under dirt), the pose still
  /// passes if at least sparse_h_min_support local samples (of 21) and sparse_pairs_min_support
  /// edge pairs (of 48) support it and at most sparse_max_contradictions of the H's samples, and as
  /// many of its pairs, that are seen contradict it (one at a dirt blob's border or a bar's end is
  /// common). The ring's evidence is not relaxed.
  bool sparse_h_evidence = true;
  int sparse_h_min_support = 5;
  int sparse_pairs_min_support = 12;
  int sparse_max_contradictions = 1;
  /// The ring's shape against every pose of the model check (robust.cpp ring_shape_ok): along 32
  /// deck radii the ring's centre line is found across its width; its offsets from the pose's mid
  /// circle (relative to the mid radius) are fitted by a scale, a shift and an ellipticity. The
  /// pose fails if that ellipticity (relative) exceeds verify_ring_max_ellipticity: an H of other
  /// proportions fits the canonical H only under another tilt, which makes the round ring an
  /// ellipse against the pose's. A probe is clean if the ground on its two ends differs by at most
  /// verify_ring_shape_ground_ratio x the mark's contrast and one run of about the ring's width
  /// lies above half the mark's height; probes off the fit by more than
  /// max(verify_ring_shape_outlier_px, 3 robust sigmas) are dropped (up to 3 rounds); with fewer
  /// than verify_ring_shape_min_probes clean probes left there is no verdict.
  /// The pose fails if its ellipticity less verify_ring_ellipticity_sigmas standard errors exceeds
  /// verify_ring_max_ellipticity (relative).
  bool verify_ring_shape = true;
  double verify_ring_max_ellipticity = 0.01;
  double verify_ring_ellipticity_sigmas = 2.0;
  double verify_ring_shape_ground_ratio = 0.25;
  double verify_ring_shape_outlier_px = 0.3;
  int verify_ring_shape_min_probes = 12;
  /// A partial pose (partial_pose.cpp; square-outline or not) must have at least this many of the H's 6 notch edges (the bars' inner sides, the crossbar's
  /// two edges) measured as lines (the last round's search: a few px about the pose's edge; the
  /// H-edge test checks them against the pose) (0 = no such rule). The
  /// square and the ring fix the pose; an odd-H decoy shares them with the helipad, and under dirt
  /// its few visible edges can all lie on the canonical H's outline (a fat-stroked H has the
  /// canonical outline, a wide H turned by 90 degrees the canonical box), but none of its inner
  /// edges lies where the canonical notch's are. Measured (robust_eval --per-case 200, seeds
  /// 3/7/11, contamination, occlusion_25, shadows): 463 correct square-outline partial poses, each
  /// with 1-6 such lines; the 6 decoys under dirt taken for the helipad in 5000-frame streams (seeds
  /// 5, 11, 13): 0 each. Applied to every partial pose, not only square-outline ones, since the
  /// fat-stroked decoy of seed 23 (negative 3615) came through a partial pose from the H's corners
  /// and the ring with 0 notch lines; the 41 correct partial poses without the square's outline of
  /// robust_eval --per-case 200 --seed 7 (same cases) have 2-6. docs/vision.md "Robustness".
  int verify_notch_min_lines = 1;
  /// Paint in the H's notch against every partial pose (partial_pose.cpp
  /// notch_paint_ok): on a grid verify_notch_paint_step_frac strokes apart over the canonical notch
  /// (inside the H's box, outside its stroke, farther than max(verify_notch_paint_edge_frac strokes,
  /// verify_notch_paint_edge_px px) from its outline), a point is paint if it lies at least
  /// verify_notch_paint_white_frac of the mark's contrast above the ground and its colour is the
  /// ring's paint (each BGR channel within max(min_verify_contrast, verify_notch_paint_colour_frac
  /// x the contrast): a light occluder of another colour is no paint), bare pad if within
  /// verify_notch_paint_grey_frac of the contrast of the ground, else no verdict (dirt, a shadow, a
  /// dark occluder). Levels and colour: the medians of the ring's centre-line samples that beat
  /// both partners, and of those partners. The pose fails if at least
  /// verify_notch_paint_min_points points are paint and they are more than
  /// verify_notch_paint_max_frac of the points with a verdict: a fat-stroked or fat-crossbar H puts
  /// paint where the canonical notch is bare. Measured: docs/vision.md "Robustness".
  bool verify_notch_paint = true;
  double verify_notch_paint_step_frac = 0.25;
  double verify_notch_paint_edge_frac = 0.2;
  double verify_notch_paint_edge_px = 1.5;
  double verify_notch_paint_white_frac = 0.6;
  double verify_notch_paint_grey_frac = 0.15;
  double verify_notch_paint_colour_frac = 0.15;
  int verify_notch_paint_min_points = 2;
  double verify_notch_paint_max_frac = 0.1;
  /// vshad6: the same notch test for every pose of the robust pass checked by the local 5d, not
  /// only the partial poses: the fat-stroked, fat-crossbar odd H (render's 0.40 x 0.30, stroke
  /// 0.11, crossbar 0.16) has the canonical H's outer box, so its outer corners refine and give a
  /// bar-marks pose whose local 5d samples are mostly on paint (robust_eval --seed 11
  /// --negative-effect shadows, negative 4546: H 18/21, corner RMS 0.70 px); its paint fills the
  /// canonical notch.
  bool verify_notch_paint_robust = true;
  /// vshad7: the notch test's bare pad at each point's own light (partial_pose.cpp's
  /// notch_paint_ok): between the levels of the bare pad halfway between the H's box and the ring,
  /// fore and aft of the point at its x, instead of the ring's ground. A cast shadow's edge across
  /// the notch (the ring's medians shaded, part of the notch lit, and the penumbra between) read
  /// as paint: foreign_eval --conditions shadowed lost 5 of 200 frames (real base) and 4 (ideal).
  /// false: the ring's ground for every point (as before).
  bool verify_notch_paint_local_light = true;
  /// vcont (18 Dec): the heliport square's sides measured again where the fitted pose puts them,
  /// when the H corners' homography (its extrapolation to the square, poor when the corners are
  /// those of one half of the H, the other under an occluder) found fewer than 4 of them; the pose
  /// is refitted with the sides then found and the ring's points at the same pose (reconstruct,
  /// detector_pose.cpp). The refit is kept unless it moves the pose off the H's corners beyond
  /// verify_max_rms_px (and further than the first fit): there the first fit stands. Measured:
  /// docs/vision.md "Pose accuracy".
  bool square_edges_at_pose = true;
  /// vcont (18 Dec): on a partial pose from the square's outline with its 4 sides measured
  /// (square_relaxed: the square and the ring fix it), an H edge whose measured line lies off it (more than
  /// verify_line_max_px RMS), none of whose pairs at the pose contradicts it, is measured again
  /// on the pose's edge with a narrow search (+-verify_remeasure_half_px) and area window
  /// (+-verify_remeasure_window_px): the steps of a dirt blob's border a few px beside the edge
  /// (which the first measurement's wider window and search took for the edge) are no longer
  /// reached, and a sample whose edge is under the dirt finds no step. The re-measured line is
  /// kept if it has at least verify_remeasure_min_fraction of the first one's samples; the H-edge
  /// test then judges it like any other line (an H of other proportions, whose edge lies off the
  /// pose, stays off). Measured: docs/vision.md "Robustness".
  bool verify_remeasure_off_edges = true;
  double verify_remeasure_half_px = 1.0;
  double verify_remeasure_window_px = 1.5;
  double verify_remeasure_min_fraction = 0.5;
  /// vcont (18 Dec): an H edge off the pose measured along an occluder's border (partial_pose.cpp
  /// set_aside_border_edges): where the H-edge test refuses a partial pose, an off edge none of whose
  /// pairs is against the pose is set aside (not measured) if (1) the pose's own edge shows the H's
  /// step at >= partial_border_min_pairs_ok of its 8 pairs, or hides it wholly (none supporting,
  /// >= partial_border_min_pairs_covered covered), and (2) one side of the measured line is over the
  /// pad (a foreign colour, darker than the pad, grey between pad and paint) at
  /// >= partial_border_min_over of partial_border_places places along it, sampled
  /// partial_border_offset_px beyond partial_edge_offset_frac x the stroke from the line. Pairs 1..8,
  /// places 2..16, over 1..places, offset px [0, 5]. Measured: docs/vision.md "Robustness".
  bool partial_border_edges = true;
  int partial_border_min_pairs_ok = 6;
  int partial_border_min_pairs_covered = 4;
  int partial_border_places = 5;
  int partial_border_min_over = 4;
  double partial_border_offset_px = 1.0;
  /// vocc9 (18 Dec): (2) also holds, whatever lies beside the line, if the measured line crosses
  /// the pose's edge at >= partial_border_tilt_deg degrees in the image. The H's 12 edges, of the
  /// canonical H and of any H of other proportions, are parallel to the deck's axes, and the pose
  /// (its square's sides, the ring, the other H lines) puts them within a fraction of a degree; a
  /// line at a clear angle to its edge is not the H's edge but the straight border of something
  /// lying across it (an occluder as light as the paint, which (2)'s colours do not see: robust_eval
  /// --seed 11 occlusion_25 frame 67, a pale disc beside a bar, 10.9 deg). (1) and no pair against
  /// still apply. On a pose whose corners were judged without those at an occluder (vcont3) only
  /// this form of (2) sets an edge aside: the corner there is where the border's line meets the
  /// next edge. 0 turns it off; else degrees in [2, 45].
  double partial_border_tilt_deg = 8.0;
  /// review15 S2: a line counts as tilted only where the pose's other measured H lines that are not
  /// tilted themselves agree with it: their median signed angle to their edges within this many
  /// degrees (a pose error turns every line alike, an occluder's border one). (0, 45] deg; 45 keeps
  /// any pose with such lines (off in effect).
  double partial_border_tilt_others_deg = 2.0;

  // --- vocc: more square-outline hypotheses, tried only when the quads above gave no pose ---
  /// Each side of a quad is also taken for an occluder's edge (a strip of the pad hidden along it,
  /// or the pad cut in two by a bar): the square is completed from the other three sides, all
  /// measured on the full-resolution image, with the camera matrix and the known size (robust.cpp
  /// complete_square_from_three_sides), if that side moves out by more than
  /// square_complete_min_frac and less than square_complete_max_frac of the quad's mean side.
  bool square_complete_sides = true;
  double square_complete_min_frac = 0.04;
  double square_complete_max_frac = 0.9;
  /// The pad's mask is also taken as a band of levels, so that a light occluder (or a light object
  /// beside the pad) does not merge with the pad, in two readings: Otsu's three classes of the
  /// zone's levels (deck, pad, marks and anything as light: the middle one; a large light occluder
  /// moves the marks threshold itself), and the deck/pad split up to the pad's mean +
  /// square_band_above_pad x (pad mean - deck mean) (at least the marks' contrast).
  bool square_pad_band = true;
  double square_band_above_pad = 0.5;
  /// An outline with no quad of 4 sides but 3 runs in a U (two sides and the one joining them;
  /// the fourth side hidden, e.g. under a light bar that merges with the pad's mask, whose own
  /// edges run on beyond the pad): the U's open ends close it provisionally, and only its
  /// completion from the 3 sides (square_complete_sides, on that side alone) is tried. Each arm
  /// must reach square_open_min_depth_frac of the base (working px / working px).
  bool square_open_quads = true;
  double square_open_min_depth_frac = 0.15;
  /// The hull of two pieces (robust.cpp square_hypothesis, collect_pieces): a bar across the pad cuts
  /// its outline in two. After each mask reading's trace, the convex hulls of the pairs among its
  /// square_merge_outlines largest outlines whose area is at most square_merge_max_growth times the
  /// two pieces' areas' sum (a bar covering up to half the pad) give quads that are tried after every
  /// hypothesis above failed, before the quarter test (which gets them too). Outlines 2..4 (at most
  /// 6 pairs per reading, 18 hulls per frame: square_outline.hpp kMaxMergedHulls); growth >= 1.
  bool square_merge_pieces = true;
  int square_merge_outlines = 4;
  double square_merge_max_growth = 2.0;
  /// vocc6: a light occluder's blurred border on the deck is a ramp whose middle pixels fall in
  /// the pad's band and join the pad's pieces to the occluder's far ends (robust.cpp cut_ramps).
  /// When every hypothesis above (the quarter test too) failed, the two band readings are traced
  /// again without their pixels that have a level at or above the band on one side and below it
  /// on the other, at the same distance of 1..square_ramp_cut_px working px along one of 4
  /// directions; their quads, completions, pieces' hulls and quarter test are tried. Working px,
  /// 0..4 (an edge's blur at the working resolution); 0: off. Off by default (review14 S3): at 2 it
  /// found 1 frame more in robust_eval's 4 x 200 occluded frames (seed 7 frame 100) and cost 35 %
  /// more CPU per negative frame, and its stage also gives the band readings' quads to the quarter
  /// test, which the first band pass does not; 2 turns it on (robust_eval --ramp-cut 2).
  int square_ramp_cut_px = 0;
  /// vocc8: the pad's square from its sides' edge lines (square_edges.hpp), for a bar (light or
  /// dark) lying across the pad, whose pieces and hulls give no quad of the square. Last, when
  /// every hypothesis above failed: the luma steps with the pad's level on one side and the
  /// deck's on the other (the pad lighter, or darker where the zone's border says so) vote for
  /// straight lines (a Hough transform of the step's position and its normal's direction, so a
  /// side's pieces on both sides of a bar are one line); the square_edge_max_lines lines with the
  /// most votes (at least square_edge_min_votes step pixels each) make quads of 4 lines
  /// (two pairs of facing sides) and U's of 3 (completed from the three, as a U quad of the
  /// outline), which go through refine, the yaws, the completions, the partial pose and the
  /// quarter test as the outline's quads do. Off: no such quad.
  bool square_edge_lines = true;
  int square_edge_max_lines = 16;   ///< vocc8: 4..16 lines (a quad needs 4; 8 lost seed 7 occlusion 059: the deck's decoys and hangar have long steps too)
  int square_edge_min_votes = 16;   ///< vocc8: 4..1000 step pixels on a line (every second working row read)
  /// The quarter test (quarter_test.hpp): last, each square quad with its 4 sides measured is tried
  /// at the quarter turn a dense test of the H's area picks, for an H mostly hidden; the partial
  /// pose then needs no fraction of H evidence, only nothing seen against it. Off: no such pose.
  bool square_quarter_test = true;
  /// vocc7: the quarter test also tries each completion of a quad (add_completions: one side taken
  /// for an occluder's edge, the square rebuilt from the other three measured sides and its known
  /// size, square_complete_sides), not only the quads with their 4 sides measured: a bar across
  /// the pad that hides one side and most of the H leaves the square fixed by its other three
  /// sides and the ring, up to the quarter turn (robust_eval --seed 7 occlusion_25 frame 145, a
  /// light bar over one side and the H's centre). Off: only quads with 4 sides measured.
  bool square_quarter_completions = true;
  /// vcont4: the square hypothesis's pad level (robust.cpp square_hypothesis). Below the marks'
  /// threshold a zone holding the deck has two levels, the deck's and the pad's; the deck
  /// surrounds the pad, so the zone's own border (its pixels next to one outside it or on the
  /// image's edge) votes for the deck's level. The pad is brighter than the deck on the paper's
  /// pad (the mask: the zone's pixels above Otsu's split) but darker in the detector's intensity
  /// on a printed pad (white paper, inverted, on a greyer floor): where the border's votes for the
  /// upper level are more than twice those for the lower, the mask is the pixels below the split
  /// and the marks' (at or above the marks' threshold) instead. Off: always the upper level.
  /// lead (end of the 18 Dec 09:48 session): off by default, on in the printed pad's helipad file
  /// (printed_dark.yaml pad_level_by_border: true), where it is needed. On the canonical pad, under
  /// cast shadows the vote flipped and a decoy passed (robust_eval --seed 3 --negative-effect
  /// shadows, negative 605; 0 there without it), for 1 frame gained (seed 7 occlusion).
  /// vshad5: guarded (square_border_max_minority below), still off by default: guarded, on the
  /// foreign generator's hard effects it lost frames (ForeignRender's streams 11-13: 52 found
  /// with it, 56 without; the unguarded vote's gains there were on borders the guard refuses).
  bool square_pad_by_border = false;
  /// vshad5: the border's vote counts only when the losing level holds at most this fraction of
  /// the border's votes (a deck of one level all round); a border split between the deck's lit and
  /// shadowed levels (a cast shadow's edge crossing it: robust_eval --seed 3 --negative-effect
  /// shadows negative 605, 167 of 569 votes below the split) keeps the upper level. Fraction in
  /// (0, 1/3]; 1/3 is the unguarded rule (more than twice the votes). printed_dark.yaml: 0.2 (its
  /// zone's holes at dirt vote for the sheet: robust_eval --look dark_on_light --seed 7
  /// contamination 185 found at 0.1, 190 at 0.2 and 1/3).
  double square_border_max_minority = 0.1;
  QuarterLimits square_quarter;
  /// A foreign colour is covered (the partial pose's H-edge pairs, partial_pose.cpp h_edge_pairs):
  /// a pair that does not support the pose, one of whose two samples is more coloured (max - min
  /// of B, G, R) than the supporting pairs' inside and outside (the marks' and the pad's colour,
  /// medians) by more than foreign_chroma_margin_dn, has something over it that is neither mark
  /// nor pad (an occluder as light as the marks, which otherwise reads as "paint on both sides"),
  /// and counts as covered instead of against the pose.
  bool foreign_colour_covered = true;
  double foreign_chroma_margin_dn = 12.0;
  /// vcont4: the pad's colour model (foreign_colour.hpp; only with foreign_colour_covered): a
  /// sample that does not support the pose (an H-edge pair's side, a local 5d or yaw-test sample or
  /// one of its partners), whose colour (max - min of B, G, R) is off the colour that the pad, the
  /// mark or a mixture of the two would have at its luma (in less light: scaled towards black) by
  /// more than foreign_chroma_margin_dn, has something else over it and counts as covered, as a
  /// more coloured one does. Pad and mark: the medians of the supporting samples' places, each
  /// mark its own (a yellow ring beside a white H). Brown dirt on a green helideck (sRGB 38, 82,
  /// 52: luma 65, colour 44) has about the green's luma but a third of its colour: the intensity
  /// alone reads it as bare pad, i.e. as evidence against the pose. On a grey pad with white marks
  /// (both colours about 0) it is about the test above. Off: that test alone.
  /// review12: off by default, on in a coloured pad's helipad file (helideck_green.yaml's
  /// pad_colour_model: true). On the canonical grey pad it also judged places the test above does
  /// not (a pair's outside, a sample's partners) and let a decoy under dirt through (robust_eval
  /// --seed 31 --negative-effect contamination, negative 3928, a letter in a ring), for 3 frames
  /// gained (seed 7 occlusion 197, seed 3 87 and 196); on the printed pad it gains 1 (seed 7
  /// contamination). The helideck's gains are its own (seed 7 contamination 73 -> 120).
  bool pad_colour_covered = false;
  /// vshad5: the pad's colour model in any light (foreign_colour.hpp): a shadow scales a place's
  /// light, luma and colour alike, not its reflectance's ratio, so a place of the pad's own ratio of
  /// colour to luma (the pad in a shadow or in more light) and one of the brighter end's ratio
  /// at or above the darker end's luma (a white H or a yellow ring in a shadow) are the helipad's,
  /// not foreign, whatever their luma. Off: the segment and the ray below the darker end only (robust_eval
  /// --seed 11 --negative-effect shadows --look helideck_green, negative 1378: the lit pad beside
  /// the model's shadowed one read as foreign, a contradiction counted as covered).
  bool pad_colour_any_light = true;
  /// vshad6: the marks' level in another light (partial_pose.cpp's H-edge pairs). A cast shadow
  /// scales the light of paint and pad alike, so another light shows as supporting pairs whose
  /// outside (the pad) is off the ground's median by the tolerance and whose inside (the paint) is
  /// off the marks' median. A flat pair within min_verify_contrast of the inside of at least
  /// marks_level_min_samples such pairs shows paint on both sides of an H edge, where the pose puts
  /// ground: it counts against the pose, not as covered. The marks' one median lies between the lit
  /// and the shaded paint (robust_eval --seed 7 --negative-effect shadows --look helideck_green,
  /// negative 0: an odd H's paint on both sides of 10 pairs at the shaded paint's 94 DN, median
  /// 182 DN). The pad's level moving too is what makes a light: paint alone at another level (blur,
  /// a light occluder, dirt on the paint) does not (measured: without that condition, and in the
  /// local 5d, 4 canonical occluded frames and 9 printed contaminated ones were lost, seeds 3-13).
  /// marks_level_min_samples: >= 2 (one pair is no light), <= 64.
  bool marks_level_any_light = true;
  int marks_level_min_samples = 3;
  /// vshad6: the colour limit (foreign_colour_covered's, an absolute colour) does not make a place
  /// foreign that lies on the pad's ray (pad_colour_any_light's pad_in_other_light): a shadow
  /// scales colour with luma, the lit pad is more coloured than the shaded pad the medians may be
  /// of. Such a place where a mark should be is bare pad, evidence against the pose (robust_eval
  /// --seed 13 --negative-effect shadows --look helideck_green, negative 775: 5 bar samples on the
  /// lit green, colour 44 DN against the limit 32 from the shaded green, read as covered). Acts
  /// only where the pad's ray exists: foreign_colour_covered, pad_colour_covered and
  /// pad_colour_any_light all on (review14 N2; the helideck's look).
  bool pad_ray_not_foreign = true;
  /// vpair1: in the H-edge pair test (partial_pose.cpp h_edge_pairs), a pair that would contradict
  /// the pose is covered instead when its inside is dirt, not bare pad: darker (raw luma, whatever
  /// the marks' polarity) than the pad's ground by at least pair_dirt_min_dark_dn and off the pad's
  /// colour at that luma (the pad's ray from the origin through (ground, the supporting outsides'
  /// median colour)) by at least pair_dirt_min_chroma_dn (colour = max - min of B, G, R). A shadow
  /// scales luma and colour alike and keeps bare pad on that ray; an odd-H decoy's bare pad is at
  /// the pad's level and colour: both still contradict. Measured (robust_eval --seed 3 --cases
  /// contamination, frames 002, 066, 105, 135: quarter mode refused for 1-12 such pairs): the dirt
  /// read 7.4-29 DN darker than the pad with colour 4.6-12 DN on a grey pad (colour 0); the defaults
  /// lie between those least values and 0. Needs foreign_colour_covered (the colours are sampled
  /// there). Units DN; pair_dirt_min_dark_dn in (0, 64], pair_dirt_min_chroma_dn in
  /// (0, foreign_chroma_margin_dn] (above the margin, pad_colour_covered's test already covers it).
  bool pair_dirt_covered = true;
  double pair_dirt_min_dark_dn = 5.0;
  double pair_dirt_min_chroma_dn = 4.0;
  /// The square-outline poses' H under an occluder (partial_pose.cpp, robust.cpp's H-edge test;
  /// only on a partial pose whose occluded_check is set: a square-outline start, or, vocc5, the
  /// square's 4 sides in the fit, occluded_rules_on_measured_square): (1) an H edge whose line lies off
  /// the pose but whose pairs at the pose show something over it that is neither pad nor mark
  /// (at least occluded_edge_min_covered of its 8 pairs covered: darker than the pad, or flat at
  /// neither level) and none against the pose is set aside as covered whatever its samples'
  /// scatter (measure_edge fitted part of it along the occluder's border); (2) the H-edge pair
  /// test passes with fewer supporting pairs than verify_covered_min_fraction of all when none of
  /// the pairs seen contradicts the pose and at least occluded_pairs_min_support support it. A pose
  /// with an edge set aside by (1) alone needs its H corners' RMS within occluded_max_corner_rms_px
  /// (px; measured: the one such pose above it, 1.22 px, was 3.5 deg off).
  bool occluded_edges_covered = true;
  int occluded_edge_min_covered = 2;
  double occluded_max_corner_rms_px = 0.8;
  /// (3) The local 5d's H: at least occluded_h_min_support of its 21 samples support the pose and
  /// none of those seen contradicts it (the rest covered), instead of verify_covered_min_fraction of all.
  int occluded_h_min_support = 8;
  int occluded_pairs_min_support = 16;
  /// vocc4: the dense H test confirms a partial pose whose occluded_check is set (a square-outline
  /// start or, vocc5, the square's 4 sides in the fit; partial_pose.cpp). Where an
  /// occluder hides most of the H, its 21 local samples and 48 edge pairs are too coarse a count:
  /// a pose fixed by 3 or more H lines, the square's sides and the ring may show 7 supporting
  /// samples, 14 covered and none against (robust_eval --seed 7 occlusion frames 90, 122, 199),
  /// short of occluded_h_min_support and of verify_covered_min_fraction of all. The quarter test
  /// (quarter_test.hpp, limits square_quarter) at the pose's final homography reads the whole
  /// ring's inner disc an eighth of a stroke apart (QuarterLimits::step_frac): if it accepts the
  /// pose's quarter (nothing seen against the canonical H, enough paint inside it, the H turned by
  /// 90 degrees clearly contradicted), that replaces the "of all" minimum (verify_covered_min_fraction,
  /// square_covered_min_fraction, occluded_*_min_support) in the pair test and in the local 5d's
  /// H. The fractions of what is seen (partial_edge_min_fraction, verify_local_h_fraction), the
  /// ring's limits and every other check are unchanged. Off: those minima as before.
  bool verify_dense_h = true;
  /// vocc5: the occluded-H rules (occluded_edges_covered's (1)-(3)) and the dense H test
  /// (verify_dense_h) also judge a partial pose that did not start from the square's outline (the
  /// ring fallback's) when its last round measured all 4 of the square's sides: the square's sides
  /// and the ring then fix the pose as they fix a square-outline pose, whatever start found it, and
  /// the H only has to show nothing against it. The square's looser limits (square_relaxed:
  /// square_max_bad_line_fraction, square_covered_min_fraction, square_max_corner_rms_px) stay with
  /// square-outline poses. false: these rules only where the partial pose started from the square's outline.
  bool occluded_rules_on_measured_square = true;

  // --- vcont3: the partial pose's corners at an occluder (partial_pose.cpp) ---
  /// A partial pose whose H-corner RMS is above its limit (max_reprojection_rms_px, or
  /// square_max_corner_rms_px with the square's 4 sides) is judged again without the corners at an
  /// occluder: a refined corner (where two neighbouring H edges' lines meet) is at one if the pose's
  /// H-edge pair nearest it on either edge (h_edge_pairs, 8 per edge) is covered (darker than the
  /// pad, foreign-coloured, or flat at neither level: an occluder's border crosses the H there,
  /// and the lines' intersection lands on the occluder's corner). At least
  /// occluder_corners_min_left corners must be left, and their RMS within verify_max_rms_px (the
  /// limit on a complete H's corners in the 5d); the occluder-border rule (partial_border_edges)
  /// does not act on such a pose. The reported corner RMS stays that of all corners (every later
  /// gate sees it). vocc4: the occluded-edge rule's own corner limit (occluded_max_corner_rms_px)
  /// is judged the same way, without the corners at an occluder. Off: both limits on all corners.
  /// Measured: docs/vision.md "Robustness".
  bool occluder_corners_set_aside = true;
  int occluder_corners_min_left = 3;

  // --- lead: the ring fallback's ellipse fit ---
  /// The ring fallback fits up to 22 ellipses per bar band. kOpenCv allocates on every call
  /// (~110 allocations per frame without a helipad); kConic is the same method without
  /// allocation; kDirect loses occluded frames to its shrinking on arcs (61 instead of 64 of 100,
  /// robust_eval --per-case 100 --seed 7). Figures: docs/vision.md "Allocations".
  RingEllipseFit ring_ellipse_fit = RingEllipseFit::kConic;

  // --- vspeed4: speed of steps 1-3 ---
  /// Each attempt at a decimation from row_pair_min_decimation on first runs the paper's path
  /// (steps 1-5, no robust pass) on a step 1 that reads ONE central row of each block (a quarter
  /// of the frame's lines at decimation 4: half the memory traffic of the two rows); only when that
  /// finds no helipad does the attempt run as without it (two rows, the same steps, the robust
  /// pass), its rejection counts and "finer may help" taken from that run alone. Frames found by
  /// the quick try cost ~0.1 ms less at 640 x 480; frames it misses pay for it (~0.1 ms). The
  /// quick try keeps only a clean pose: all 12 H corners refined, no outlier dropped, a corner RMS
  /// of at most quick_max_corner_rms_px (px); any other pose is left to the full attempt.
  bool quick_first_try = true;
  double quick_max_corner_rms_px = 0.5;

  // --- vspeed5: the decimation chosen from the quick try's evidence ---
  /// On the whole frame, when the quick try found no helipad, no H candidate of it reached the
  /// pose (all failed at levels 1-7) and it saw marks too small or too coarse for this decimation
  /// ("finer may help"), the attempt's full run at this decimation is skipped: the ladder goes on
  /// to the next finer level (its box of the quick try's marks first), where the full run at this
  /// level would have sent it too. The quick try's rejection counts stay in the detection. A far
  /// helipad (H diagonal ~65-72 px at 640 x 480, decimation 4) so costs ~0.12 ms less. false = the
  /// full run always follows a failed quick try (vspeed4's behaviour).
  bool quick_skip_when_too_small = true;

  // --- vspeed11: the quick try's marks without their median where the strokes are thin ---
  /// When the quick try's step 3 gives no H candidate that reaches the pose and it saw marks too
  /// small or too coarse for this decimation ("finer may help"), its step 3 is run again on the
  /// same thresholds (the primary ones, then marks_upper_split's where a zone has them) without
  /// the median filter (marks_median_kernel_px), the opening kept, then steps 4-5 as in the quick
  /// try. At decimation 4 an H stroke of 2.4-2.8 working px
  /// (H diagonal ~65-72 px at 640 x 480) loses its bars to the 3 x 3 median and the H fails the
  /// MLP or its signature; without the median it passes and the helipad is found there instead
  /// of at decimation 2 in the marks' box (bench_peers views 9 and 15). What it finds is kept
  /// only as the quick try's pose is (12 corners refined, no outlier, corner RMS at most
  /// quick_max_corner_rms_px); otherwise its traces are undone and the search goes on as
  /// without it. false = the quick try's step 3 once, with the median (vspeed10's behaviour).
  bool quick_unfiltered_marks = true;

  // --- vbias: the heliport square's edge bias (step 5c) ---
  /// With estimate_dilation, the square's four sides share one more fitted parameter, an edge bias
  /// (px, along each side's normal from its brighter region to its darker one; prior
  /// PoseObservations::dilation_prior_px): a concave camera response moves an anti-aliased or
  /// blurred step toward its dark side, so the pad looks larger against a darker deck (the render
  /// at 2x illumination: 0.094 px per side, a -0.076% range bias before). The H and the ring fix
  /// the scale; the sides then give the pose their position and direction, not their size.
  /// false = the sides fitted undilated (the former model).
  bool estimate_square_edge_bias = true;
  /// lead: the square's edge bias direction-dependent (PoseObservations::square_bias_anisotropic):
  /// motion blur moves the sides across its path, not those along it, and one scalar bias turned
  /// the difference into tilt (the printed pad under 3 px blur, docs/vision.md "Pose accuracy").
  /// The partial poses (partial_pose) never use it: their few H lines do not measure the blur.
  /// Off by default, on in printed_dark.yaml (helipad-file key square_blur_share): on the canonical
  /// grey pad, whose sides hardly move under blur, its freedom cost angle accuracy and gained none
  /// (detect_eval blur 0.008 -> 0.013 deg, 20-30 sizes +6-16 %; review13 S2). false = one scalar
  /// per pose (vbias).
  bool square_edge_bias_anisotropic = false;
  /// lead: the prior sigma of kappa, the square's share of the marks' anisotropic dilation
  /// (PoseObservations::square_blur_ratio_prior; dimensionless, > 0). 1 lets the printed pad's
  /// measured share (~0.65) through; 0.5 held its occluded poses at 0.76 deg against 0.37.
  double square_blur_ratio_prior = 1.0;
  /// lead: a pose whose fitted square edge bias exceeds this (px; 5 sigma of the bias' prior
  /// PoseObservations::dilation_prior_px = 0.2 px) is refused (level "pose"): a bias that large is no
  /// camera response but the LM trading the square's size against a wrong scale. Measured
  /// (robust_eval --per-case 100 --verbose, seeds 7, 3, 11, 2223 correct detections): |bias| <= 0.30 px
  /// but for one shadowed frame at 0.87 px; the one wrong pose (seed 3, occlusion frame 5) had 2.13 px.
  double max_square_edge_bias_px = 1.0;
  /// lead: a pose whose fitted marks' dilation is anisotropic by more than this (px: half the
  /// spread of the outward shift between edge directions, Detection::mark_dilation_anisotropy_px)
  /// is refused (level "pose"): the H's strokes would differ in width between directions by twice
  /// that, which is an H of other proportions (render's odd-H decoys), not a camera. Measured
  /// (robust_eval --per-case 100 --verbose, seeds 7, 3, 11): <= 0.249 px on the 1666 correct
  /// detections of the paper's path (the largest under the 3 px motion blur), 0.49 px on one
  /// shadowed frame of the robust pass; 0.642 px on the odd-H decoy taken for the helipad
  /// (robust_eval --negatives 1000 --seed 11, negative 903).
  double max_mark_dilation_anisotropy_px = 0.5;

  void check() const;
};

}  // namespace shipland::vision
