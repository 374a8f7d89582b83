#pragma once
// The helipad detector: the paper's computer vision system (section "Computer Vision System"),
// steps 1-5, and beyond it (sub-pixel corners, the ring, IPPE + LM pose with covariance, a model
// check against false positives, tracking). docs/vision.md describes every step and parameter.
//
//   Detector detector(params, camera, classifier);
//   Detection d = detector.detect(bgr);   // 8-bit BGR image of camera.width_px x camera.height_px
//   if (d.detected) use(d.T_C_D, d.covariance); else log(d.reason);
//
// A Detector owns every buffer it needs and reuses them from frame to frame; it is not thread-safe
// (use one per thread). In tracking mode (params.tracking) it remembers the previous detection.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "shipland/core/camera.hpp"
#include "shipland/core/pose.hpp"
#include "shipland/vision/classifier.hpp"
#include "shipland/vision/params.hpp"
#include "shipland/vision/reconstruction.hpp"

namespace shipland::vision {

/// The levels of the classification tree (paper step 4) and the steps after it, in order; a
/// candidate rejected at a level is counted there. Level names: level_name().
enum Level : int {
  kLevelEuler = 0,      ///< (1) Euler number: H = 1, ring = 0
  kLevelMlp,            ///< (2) MLP on the PCA of the Hu moments
  kLevelSignature,      ///< (3) signature with 4 maxima and 4 minima
  kLevelCentres,        ///< (4) centres of maxima, minima and centroid agree
  kLevelBarLines,       ///< (5) outer-bar minima on the lines of the maxima
  kLevelInsideRing,     ///< (6) the H inside the ring
  kLevelAreaRatio,      ///< (7) H / ring area ratio
  kLevelPose,           ///< step 5: the pose solution and its reprojection error
  kLevelModelCheck,     ///< beyond the paper: the whole helipad where the pose puts it
  kLevelCount
};
const char* level_name(int level);

/// Wall-clock time of each step of the last detect() call, milliseconds.
struct StageTimes {
  double preprocess_ms = 0;   ///< step 1
  double zone_ms = 0;         ///< step 2
  double marks_ms = 0;        ///< step 3
  double classify_ms = 0;     ///< step 4
  double pose_ms = 0;         ///< step 5 (refinement, pose, model check)
  double fallback_ms = 0;     ///< the robust passes (bar-test marks + steps 4-5 again), included above in no step
  double total_ms = 0;
};

struct Detection {
  bool detected = false;
  const char* reason = "";            ///< why nothing was detected ("" when detected); static text
  Pose T_C_D;                          ///< the heliport centre and axes in the camera frame
  Mat6 covariance = Mat6::Zero();      ///< of (t_C_D [m], rotation vector in C [rad]); see PoseFit
  std::array<Vec2, 4> corners_px{};    ///< square corners, deck order (in T_C_D's frame), pixels
  std::array<Vec2, 12> h_corners_px{}; ///< the H's 12 corners, helipad.md order, pixels
  int h_corners_refined = 0;           ///< how many of them came from sub-pixel edge fits
  int ring_edge_points = 0;            ///< ring edge points used by the pose
  int square_edges_used = 0;           ///< sides of the heliport square used by the pose (0-4)
  double edge_sigma_px = 0.0;          ///< noise of one H edge sample (pooled line-fit scatter, floored), px
  double pose_chi2_per_dof = 0.0;      ///< the pose fit's chi-square per degree of freedom (~1 if consistent)
  double mark_dilation_px = 0.0;       ///< fitted outward shift of the marks' edges, mean over directions, px
  double mark_dilation_anisotropy_px = 0.0;  ///< half its spread over directions (motion blur), px
  double square_edge_bias_px = 0.0;    ///< vbias: fitted shift of the square's sides toward their darker side, px (mean over directions)
  double square_edge_bias_anisotropy_px = 0.0;  ///< lead: half its spread over directions (motion blur), px
  int pose_outliers_dropped = 0;       ///< edge lines and ring points the pose fit left out as outliers
  bool ring_found = false;             ///< a ring blob passed levels 6-7 (else: H + model check only)
  /// Always true for the canonical H: the deck yaw is known modulo 180 degrees; T_C_D is the
  /// solution chosen by continuity (tracking) or the deck-x-up preference.
  bool yaw_ambiguous_180 = true;
  Pose T_C_D_mirror;                   ///< the other IPPE solution (the tilt mirror), when computed
  double mirror_cost_ratio = 0.0;      ///< cost(chosen) / cost(mirror): near 1 = ambiguous tilt
  double reprojection_rms_px = 0.0;    ///< RMS of the H-corner residuals of the final pose
  double h_size_px = 0.0;              ///< the H's diagonal in the image (range indicator)
  bool tracked = false;                ///< found by the tracking mode (model-based path or ROI search)
  bool model_tracked = false;          ///< vspeed: found by the model-based tracking (no steps 1-4; decimation 0)
  int decimation = 1;                  ///< working-image decimation that found it
  int attempts = 0;                    ///< runs of steps 1-5 (a region at a decimation) this frame
  bool zone_first = false;             ///< found inside a zone box of the zone-first search
  bool ring_fallback = false;          ///< its pose started from the ring's ellipse (robust pass), not the H's signature
  bool bar_marks = false;              ///< found by the robust bar-test marks pass (not the paper's threshold)
  // vrobust2: the H-edge consistency of the accepted pose (robust.cpp edge_consistency_ok).
  int h_lines_measured = 0;            ///< H outline edges measured as lines (of 12)
  int h_lines_inconsistent = 0;        ///< ... whose samples lie off the pose's projected edge (> consistency limit)
  // vquad: the pose came from the partly measured helipad (partial_pose.cpp: H edges, square sides,
  // ring points, fewer than 6 refined H corners allowed).
  bool partial_pose = false;
  // vsquare: the pose started from the heliport square's outline (robust.cpp square_hypothesis).
  bool square_outline = false;
  // vspeed4: found by the quick first try of an attempt (DetectorParams::quick_first_try).
  bool quick_try = false;
  // vspeed5: a whole-frame attempt's full run was skipped after its quick try saw marks too small
  // (DetectorParams::quick_skip_when_too_small): the helipad was searched finer at once.
  bool quick_skipped = false;
  // vcont: the ring where the pose puts it (robust.cpp ring_shape_ok): its centre line's offset
  // from the pose's mid circle along 32 deck radii, relative to the mid radius, fitted by a scale,
  // a shift and an ellipticity (the quadrupole's amplitude). 0 probes: not measured.
  int ring_shape_probes = 0;           ///< clean radial probes kept (of 32)
  double ring_ellipticity = 0.0;       ///< the ring's ellipticity against the pose's, relative
  double ring_ellipticity_sigma = 0.0; ///< its standard error (the probes' scatter about the fit)
  double ring_scale_error = 0.0;       ///< the ring's mean radius against the pose's, relative
  // vcont: of a partial pose (lead: every partial pose, not only square-outline ones), the H's notch edges (the bars' inner sides, the
  // crossbar's edges; of 6) measured as lines about the pose's (else 0).
  int h_notch_lines = 0;
  // vcont: ... and its notch's grid points with a verdict (paint or bare pad), and of them paint
  // (DetectorParams::verify_notch_paint; else 0).
  int h_notch_points = 0;
  int h_notch_paint = 0;
  std::array<int, kLevelCount> rejections{};  ///< candidates rejected at each level this frame
  StageTimes times;
};

/// Intermediate images of the last detect() call (working resolution), kept when requested: the
/// paper's figures 14 (intensity x zone), 15 (marks threshold), 17 (ring blob), 18 (H blob).
struct DebugImages {
  cv::Mat intensity_zone;
  cv::Mat marks;
  cv::Mat ring_blob;
  cv::Mat h_blob;
  cv::Mat zone;
  std::array<cv::Mat, 3> bar_marks;  ///< the robust pass's marks, one per band of bar widths (when it ran)
  int decimation = 1;
  /// The selected H's signature extrema, full-resolution pixels (figure 19's purple minima); kept
  /// on every detection, the images only with set_keep_debug(true).
  std::array<Vec2, 4> signature_maxima_px{};
  std::array<Vec2, 4> signature_minima_px{};
};

/// A mark blob of steps 1-3 with its level-1 and level-2 features (what the classifier sees).
struct MarkBlob {
  int euler_number = 1;                 ///< 1 - significant holes
  std::array<double, 7> log_hu{};       ///< log_hu_moments() of the blob
  Vec2 centroid_px = Vec2::Zero();      ///< full-resolution pixels
  double area_px = 0;                   ///< net area, full-resolution px^2
};

class Detector {
 public:
  /// Throws InputError if the parameters, the camera or the classifier are invalid.
  Detector(DetectorParams params, CameraModel camera, MlpClassifier classifier);
  ~Detector();
  Detector(const Detector&) = delete;
  Detector& operator=(const Detector&) = delete;
  Detector(Detector&&) noexcept;
  Detector& operator=(Detector&&) noexcept;

  /// Detects the helipad in an 8-bit, 3-channel BGR image of the camera's size. Throws InputError
  /// if the image's size or type does not match; otherwise never throws for any pixel content.
  Detection detect(const cv::Mat& bgr);
  /// Runs steps 1-3 on the whole image at `decimation` (1, 2 or 4) and returns every mark blob
  /// (for tools/vision/train_classifier: the classifier is trained on what the detector sees).
  void collect_mark_blobs(const cv::Mat& bgr, int decimation, std::vector<MarkBlob>& out);
  /// Forgets the previous detection (tracking mode starts from a full search again).
  void reset_tracking();
  /// Keep the intermediate images of each call (costs time; for --debug).
  void set_keep_debug(bool keep);
  const DebugImages& debug() const;

  const DetectorParams& params() const;
  const CameraModel& camera() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace shipland::vision
