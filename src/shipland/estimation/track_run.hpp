#pragma once
// A whole tracking run over a file's worth of frames (what `shipland track` does): measurements
// in the camera plus the helicopter's navigation pose -> world measurement and covariance -> the
// DeckTracker, with camera latency, then the per-row estimate, predictions at fixed horizons, the
// quiescent-window indicator and, where the truth is known, errors, NEES and RMSE figures.
//
// Timing model: row i's image is taken at t_i and its detection becomes available at t_i + latency;
// the estimate written for row k is the real-time one, using every detection available by t_k,
// predicted to t_k. With latency 0 it is the posterior at t_k.
#include <array>
#include <functional>
#include <string>
#include <vector>

#include "shipland/core/pose.hpp"
#include "shipland/core/table.hpp"
#include "shipland/estimation/tracker.hpp"

namespace shipland::estimation {

/// One input frame (a row of the tracking file).
struct TrackInput {
  double t = 0.0;
  bool detected = false;
  Pose T_C_D;
  Pose T_W_H;
  double sigma_pos_m = 0.0;    ///< detector's position sigma (NaN: use the run's default)
  double sigma_ang_rad = 0.0;  ///< detector's angle sigma (NaN: use the run's default)
  /// The detector's full pose covariance (measurement.hpp convention), used instead of the sigmas.
  bool has_cov = false;
  Mat6 cov_C_D = Mat6::Zero();
  bool has_truth = false;
  Vec6 truth = Vec6::Zero();
};

/// Reads and validates a tracking table (spec/conventions.md "Deck tracking files"; beyond it, the
/// optional full detector covariance columns cov_C_D_00 ... cov_C_D_55, the upper triangle). Throws
/// InputError naming `source`, the line and the column for missing columns, unsorted timestamps,
/// detected values other than 0/1, NaN where a value is required (C_D where detected = 1, W_H and t
/// always), non-unit-convertible quaternions and non-positive sigmas.
std::vector<TrackInput> read_track_inputs(const Table& table, const std::string& source);

/// The tracking-file table of inputs (the inverse of read_track_inputs): sigma columns from the
/// sigmas, or from a full covariance as sqrt(trace / 3) of its position and angle blocks; truth
/// columns when any row has the truth; the 21 covariance columns cov_C_D_<i><j> (i <= j) when any
/// row has a full covariance, so that a re-run from the file is exact.
Table inputs_to_table(const std::vector<TrackInput>& inputs);

struct TrackRunParams {
  TrackerParams tracker;
  Pose T_H_C;                            ///< camera mount (default: top toward the nose)
  double heli_sigma_pos_m = 0.001;       ///< helicopter navigation position sigma (m)
  double heli_sigma_ang_rad = 0.001;     ///< helicopter navigation attitude sigma (rad)
  double default_sigma_pos_m = 0.002;    ///< detector sigma when the file has none (m)
  double default_sigma_ang_rad = 0.01;   ///< (rad)
  /// Multiplies every detector covariance (file sigmas squared or the detector's own matrix);
  /// >= 1 inflates an optimistic detector (dimensionless, > 0).
  double detector_covariance_scale = 1.0;
  /// Per-DOF calibration of the world measurement covariance: R_ij *= sqrt(s_i s_j) (x..yaw; > 0;
  /// 1 = none). What `measurement_variance_ratio` measures against the truth; a fitted value is an
  /// estimate of the detector's per-DOF error, to be documented as such.
  std::array<double, kDofs> world_variance_scale{1, 1, 1, 1, 1, 1};
  double latency_s = 0.0;                ///< camera + detection latency (s, >= 0)
  /// Pick the H's 180 deg yaw solution nearer the predicted deck yaw (before the track starts:
  /// nearer the helicopter's heading).
  bool resolve_yaw_symmetry = true;
  std::vector<double> horizons_s{1.0, 2.0, 5.0, 10.0};  ///< prediction horizons (s, > 0, <= 30)
  QuiescenceParams quiescence;
  /// The quiescent-window search runs every this many seconds of file time (s, >= 0; 0 = every row).
  double quiescence_interval_s = 0.5;
  TrackRunParams();
  void check() const;
};

struct TrackRow {
  double t = 0.0;
  bool has_meas = false;
  Vec6 meas = Vec6::Zero();       ///< world measurement xyz_rpy(T_W_D) (when has_meas)
  Mat6 meas_cov = Mat6::Zero();   ///< its propagated covariance R
  UpdateResult update;            ///< what the filter did with this row's detection
  bool yaw_flipped = false;       ///< the detection was turned by pi (H symmetry)
  /// The filter's posterior at this row's detection time right after fusing it (available only
  /// latency_s later: not the real-time estimate, the latency-free figure), when fused.
  bool has_post = false;
  Vec6 post = Vec6::Zero();
  bool has_est = false;
  PoseEstimate est;               ///< real-time estimate at t
  std::vector<PoseEstimate> pred; ///< predictions made at t for t + horizons_s[j]
  bool has_quiescence = false;
  QuiescenceResult quiescence;
};

struct TrackRun {
  std::vector<TrackRow> rows;
  std::string model;
  double gate_threshold = 0.0;
};

TrackRun run_track(const std::vector<TrackInput>& inputs, const TrackRunParams& params,
                   const std::function<void(std::size_t)>& progress = {});

/// Figures of a run against the truth (where known).
struct TrackStats {
  std::array<double, kDofs> rmse_meas{};  ///< measurement vs truth, over rows with a measurement
  std::array<double, kDofs> rmse_meas_fused{};  ///< the same over the measurements the filter fused
  std::array<double, kDofs> rmse_est{};   ///< estimate vs truth, over rows after `skip_s`
  std::array<double, kDofs> rmse_est_fused{};  ///< the same over the rows whose detection was fused
  /// The same over "tracking" rows: a detection was fused within the last 0.25 s and no gap between
  /// fused detections in the last 1 s exceeded 0.5 s (so the rows inside and just after a burst
  /// without detection are left out; what the filter does between detections, not across bursts).
  std::array<double, kDofs> rmse_est_tracking{};
  std::size_t n_est_tracking = 0;
  /// The posterior at the fused detections' own times (TrackRow::post), after `skip_s`.
  std::array<double, kDofs> rmse_post{};
  std::size_t n_post = 0;
  std::size_t n_meas = 0, n_est = 0;
  double nees_mean = 0.0;   ///< 6-D pose NEES at the rows, mean (chi^2_6 expected 6)
  double nis_mean = 0.0;    ///< NIS of the fused updates, mean (chi^2_6 expected 6)
  /// Mean of e^T R^-1 e of the measurements against the truth (6 if R is right; the factor by which
  /// the stated measurement covariance is too small when above 6). Over non-outlier-gated rows.
  double meas_nees_mean = 0.0;
  /// Per DOF, mean of e_j^2 / R_jj over the same measurements: the factor by which the stated
  /// variance of that DOF is too small (1 = right). What a per-DOF covariance calibration fits.
  std::array<double, kDofs> meas_variance_ratio{};
  std::size_t detections = 0, fused = 0, pending = 0, rejected_outlier = 0, rejected_other = 0, reinitialized = 0,
              yaw_flips = 0;
  /// prediction RMSE [horizon][dof] and of the vertical speed [horizon], vs truth.
  std::vector<std::array<double, kDofs>> pred_rmse;
  std::vector<double> pred_rmse_vz;
  std::vector<std::size_t> pred_n;
  bool has_truth = false;
};

/// `skip_s`: the start-up time excluded from the estimate figures (filter convergence).
TrackStats track_stats(const std::vector<TrackInput>& inputs, const TrackRun& run, const TrackRunParams& params,
                       double skip_s = 10.0);

/// Deck vertical speed truth by central differences of z (m/s) at each row (NaN where unknown).
std::vector<double> truth_vertical_speed(const std::vector<TrackInput>& inputs);

/// Error of an estimate vs truth with the angles wrapped.
Vec6 pose_error(const Vec6& est, const Vec6& truth);

}  // namespace shipland::estimation
