#pragma once
// The peer comparison (docs/peers.md): seeded poses, the three targets rendered at each pose in the
// same conditions, every detector run on its target's image, errors against the ground truth, and
// the summary table (detection rate, pose error, wrong poses, time per frame).
#include <cstdint>
#include <limits>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "peer_detectors.hpp"
#include "peer_targets.hpp"
#include "shipland/core/camera.hpp"
#include "shipland/core/helipad.hpp"
#include "shipland/core/pose.hpp"
#include "shipland/render/effects.hpp"
#include "shipland/render/frame.hpp"
#include "shipland/render/rasterizer.hpp"
#include "shipland/render/scenario.hpp"
#include "shipland/render/truth.hpp"

namespace shipland::peers {

/// A range of poses: distance |t_C_D| / S uniform in [min, max], tilt of the optical axis from the
/// deck normal uniform in [0, max_tilt], tilt direction and image rotation (yaw) uniform over the
/// circle, the pad centre moved off the principal point by up to `centre_offset_frac` of the
/// half-image. Poses whose square corners are not all in the image (2 px margin) are redrawn.
struct PoseRange {
  std::string name = "paper";
  double min_sizes = 2.0;
  double max_sizes = 8.0;
  double max_tilt_deg = 45.0;
  double centre_offset_frac = 0.5;
  int count = 500;
  void check() const;
};

struct PoseSample {
  Pose T_C_D;
  double distance_sizes = 0.0;
  double tilt_deg = 0.0;
  std::uint64_t seed = 0;  ///< this frame's seed
  bool has_spec = false;   ///< an effect condition: `spec` holds the render stage's frame (scene, effects)
  render::FrameSpec spec;
};

/// `range.count` poses, reproducible from `seed`; also returns how many draws were rejected.
std::vector<PoseSample> sample_poses(const PoseRange& range, const CameraModel& camera, double size_m,
                                     std::uint64_t seed, int* rejected = nullptr);

/// One detector's result on one frame, scored against the truth.
struct FrameScore {
  std::string detector;
  double distance_sizes = 0.0;
  double tilt_deg = 0.0;
  bool found = false;           ///< the detector reported a target
  bool wrong = false;           ///< ... but with another id or a corner off by > 5% of the target's size in the image
  double position_error_pct = 0.0;  ///< |t_est - t_true| / |t_true|, % (correct detections)
  double angle_error_deg = 0.0;     ///< rotation angle of R_est^T R_true (modulo the H's 180 deg for the helipad)
  double corner_error_frac = 0.0;   ///< max corner distance / mean side of the square in the image
  double side_px = 0.0;             ///< mean side of the square in the image, px
  double time_ms = 0.0;
  std::string reason;               ///< the detector's reason when nothing was found
  /// villum: with the detector's covariance P (correct detections only, else NaN): the normalised
  /// error e^T P^-1 e (6 on average if P is honest; e = (t_est - t_true, rotation vector of
  /// R_est R_true^T)), and the position error P predicts, sqrt(trace P_tt) / |t_true|, %.
  double nees = std::numeric_limits<double>::quiet_NaN();
  double predicted_position_pct = std::numeric_limits<double>::quiet_NaN();
};

/// Scores detection `d` against `truth`; `yaw_mod_180`: the target is symmetric under a half turn.
FrameScore score(const std::string& detector, const PeerDetection& d, const render::GroundTruth& truth,
                 int expected_id, bool yaw_mod_180);

/// A detector's summary over a set of frames.
struct Summary {
  std::string detector;
  int frames = 0;
  int correct = 0;       ///< found and not wrong
  int wrong = 0;         ///< false / wrong poses
  double detection_rate = 0.0;       ///< correct / frames
  double position_rms_pct = 0.0;     ///< RMS over correct detections, % of distance
  double angle_rms_low_deg = 0.0;    ///< tilt < 20 deg
  double angle_rms_high_deg = 0.0;   ///< tilt >= 20 deg
  int n_low = 0, n_high = 0;
  /// Corner noise that would explain the position RMS through the fronto-parallel Cramer-Rao closed
  /// form sigma_z / z = z sigma / (sqrt2 f S) (vision-peers.md 4.2): RMS over frames of
  /// (error / distance) sqrt2 side_px, px. Only a scale for comparison with 4.2's 0.1 - 1 px.
  double equivalent_corner_noise_px = 0.0;
  double time_median_ms = 0.0;
  double time_p90_ms = 0.0;
  /// villum: over the correct detections with a covariance: mean NEES (6 = honest; lower =
  /// conservative) and the position RMS over the RMS the covariance predicts; NaN without.
  double mean_nees = std::numeric_limits<double>::quiet_NaN();
  double position_rms_over_predicted = std::numeric_limits<double>::quiet_NaN();
  std::map<std::string, int> misses;  ///< reason -> frames without a detection
  nlohmann::ordered_json to_json() const;
};
Summary summarize(const std::string& detector, const std::vector<FrameScore>& scores);

/// A condition of the images. "clean": the target alone on the plain deck colour, no effect.
/// Otherwise the render stage's scenario sampler (render/scenario.hpp) draws the pose, the scene
/// around the pad (deck, hangar, decoys, contamination, shadows) and the effects of each frame, and
/// all three targets are rendered in that same frame (the helipad's layers replaced by the tag's).
struct Condition {
  std::string name = "clean";
  bool clean = true;
  render::ScenarioParams scenario;  ///< effect conditions only (its pose ranges are overridden by the PoseRange)
};
/// Names (configuration, not measured values):
/// - "clean": the target alone on the plain deck colour;
/// - "scene": data/scenarios/paper_range.yaml's deck around the pad (sea, hangar, edge lines, 2 grey
///   regions), no effect; every condition below has this scene too;
/// - "photometric": illumination 0.3-2x, gradient 0-0.3, read noise 3 + shot noise 4 DN, motion
///   blur 0-3 px (data/scenarios/moderate.yaml's values);
/// - "shadows": 1-2 hard shadows at 0.4-0.7 brightness;
/// - "contamination": wear 0.1-0.3, 1-3 dirt patches, 1-2 scratches;
/// - "occlusion": 5-25% of the square hidden by one object;
/// - "moderate": everything of data/scenarios/moderate.yaml at once (its ranges start at 0);
/// - villum, one effect each (issue 5's list): "illumination" 0.3-2x alone, "noise" read noise
///   sigma 5 DN alone, "blur" motion blur 3 px alone.
/// Throws InputError for another name.
Condition condition_by_name(const std::string& name);
std::vector<std::string> condition_names();

/// The frames of `range` in `condition`: clean -> sample_poses; else the scenario's own sampler
/// (index 0, 1, ...) keeping the frames whose square is wholly in the image (2 px margin);
/// `rejected` counts the others.
std::vector<PoseSample> sample_frames(const PoseRange& range, const Condition& condition, const CameraModel& camera,
                                      double size_m, std::uint64_t seed, int* rejected = nullptr);

/// Renders each target at a pose in a condition. Owns the rasteriser and the scenes.
class TargetRenderer {
 public:
  TargetRenderer(const CameraModel& camera, const HelipadGeometry& helipad, const TagLook& tag_look);
  /// Renders `target` at `sample` into `image_bgr` and returns the ground truth of its square. With
  /// a frame spec it follows FrameRenderer::render step for step (same seeds, same effect calls) so
  /// that the helipad image is bit for bit the render stage's own frame.
  render::GroundTruth render(Target target, const PoseSample& sample, cv::Mat& image_bgr);
  const TagBitmap& april_bitmap() const { return april_; }
  const TagBitmap& aruco_bitmap_() const { return aruco_; }

 private:
  CameraModel camera_;
  HelipadGeometry helipad_;
  TagBitmap april_, aruco_;
  TagLook tag_look_;
  render::Rasterizer raster_;
  render::Effects effects_;
  cv::Mat mask_;
  render::DeckScene helipad_scene_, april_scene_, aruco_scene_;
};

/// One detector in the comparison, with the target it looks at.
struct Contender {
  std::string name;
  Target target;
  int expected_id = -1;
  std::unique_ptr<PeerDetector> detector;
};

/// The contenders of the run: ours (when shipland::vision is built; see our_detector.cpp), AprilTag
/// 3 with quad_decimate 2 and 1, ArUco.
std::vector<Contender> make_contenders(const CameraModel& camera, double size_m);

struct RunConfig {
  std::vector<std::pair<PoseRange, Condition>> cells;  ///< the (poses, condition) pairs to run
  std::uint64_t seed = 1;
  bool progress = true;
  /// villum: cell i's frames come from seed + 1000 * key, key = cell_keys[i] (its place in the full
  /// run's list, so a run of some conditions has the full run's frames), or i when empty.
  std::vector<int> cell_keys;
  bool per_frame_json = false;  ///< every frame's score in the JSON (result_json)
};

/// Everything measured: per (range, condition) the scores of every contender.
struct RunResult {
  struct Cell {
    std::string range, condition;
    int rejected_draws = 0;
    std::vector<std::vector<FrameScore>> scores;  ///< per contender
    std::vector<Summary> summaries;
  };
  std::vector<std::string> contenders;
  std::vector<Cell> cells;
};
RunResult run_comparison(const RunConfig& config, const CameraModel& camera, const HelipadGeometry& helipad);

/// The table as Markdown (one row per range x condition x contender).
std::string markdown_table(const RunResult& result);
/// villum: ours against each peer on the frames both detect correctly (position RMS and angle RMS
/// over all tilts of each, same frames), as Markdown; empty without "ours".
std::string common_frames_table(const RunResult& result);
nlohmann::ordered_json result_json(const RunResult& result, const RunConfig& config, const CameraModel& camera,
                                   const HelipadGeometry& helipad);
/// Figures: detection rate vs distance (all clean frames), position and angle error vs tilt (clean,
/// paper range); written as PNG into `dir` (names returned).
std::vector<std::string> write_figures(const RunResult& result, const std::string& dir);

}  // namespace shipland::peers
