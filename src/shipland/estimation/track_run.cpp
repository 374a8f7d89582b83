#include "shipland/estimation/track_run.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "shipland/core/error.hpp"
#include "shipland/estimation/measurement.hpp"

namespace shipland::estimation {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

const std::vector<std::string> kRequired{"t",      "detected", "x_C_D",  "y_C_D",  "z_C_D",  "qw_C_D",
                                         "qx_C_D", "qy_C_D",   "qz_C_D", "x_W_H",  "y_W_H",  "z_W_H",
                                         "qw_W_H", "qx_W_H",   "qy_W_H", "qz_W_H"};
const std::array<const char*, kDofs> kTruthCols{"x_W_D_true",    "y_W_D_true",     "z_W_D_true",
                                                "roll_W_D_true", "pitch_W_D_true", "yaw_W_D_true"};

/// Names of the optional full detector covariance columns: the upper triangle of the 6x6
/// covariance of T_C_D (measurement.hpp convention, order dp_x, dp_y, dp_z, dphi_x, dphi_y, dphi_z),
/// cov_C_D_<i><j> for 0 <= i <= j <= 5, in m^2, m rad and rad^2.
std::vector<std::string> cov_columns() {
  std::vector<std::string> c;
  for (int i = 0; i < 6; ++i)
    for (int j = i; j < 6; ++j) c.push_back(fmt::format("cov_C_D_{}{}", i, j));
  return c;
}

Pose pose_from_row(const Table& tb, std::size_t r, const std::string& frames, const std::string& source) {
  auto v = [&](const std::string& c) { return tb.col(c)[r]; };
  const Vec3 t(v("x_" + frames), v("y_" + frames), v("z_" + frames));
  const Quat q(v("qw_" + frames), v("qx_" + frames), v("qy_" + frames), v("qz_" + frames));
  if (!(q.norm() > 0.5 && q.norm() < 2.0))
    throw InputError(fmt::format("{}: line {}: quaternion qw..qz_{} has norm {:.3g}, expected a unit quaternion",
                                 source, r + 2, frames, q.norm()));
  return Pose::from_xyz_quat(t, q);
}

void require_finite_cells(const Table& tb, std::size_t r, const std::vector<std::string>& cols,
                          const std::string& source, const char* why) {
  for (const auto& c : cols)
    if (!std::isfinite(tb.col(c)[r]))
      throw InputError(fmt::format("{}: line {}: column '{}' is {} {}", source, r + 2, c, tb.col(c)[r], why));
}

}  // namespace

Vec6 pose_error(const Vec6& est, const Vec6& truth) {
  Vec6 e = est - truth;
  for (int j = 3; j < kDofs; ++j) e[j] = wrap_angle(e[j]);
  return e;
}

std::vector<TrackInput> read_track_inputs(const Table& tb, const std::string& source) {
  for (const auto& c : kRequired)
    if (!tb.has(c))
      throw InputError(fmt::format("{}: missing column '{}' (a tracking file needs: t, detected, x/y/z_C_D, "
                                   "qw/qx/qy/qz_C_D, x/y/z_W_H, qw/qx/qy/qz_W_H)", source, c));
  if (tb.rows() == 0) throw InputError(fmt::format("{}: no data rows", source));
  int truth_cols = 0;
  for (const char* c : kTruthCols) truth_cols += tb.has(c) ? 1 : 0;
  if (truth_cols != 0 && truth_cols != kDofs)
    throw InputError(fmt::format("{}: the truth columns must be all six of x_W_D_true ... yaw_W_D_true or none",
                                 source));
  const bool has_sp = tb.has("sigma_pos_m"), has_sa = tb.has("sigma_ang_rad");
  const std::vector<std::string> covc = cov_columns();
  int cov_cols = 0;
  for (const auto& c : covc) cov_cols += tb.has(c) ? 1 : 0;
  if (cov_cols != 0 && cov_cols != static_cast<int>(covc.size()))
    throw InputError(fmt::format("{}: the covariance columns must be all 21 of cov_C_D_00 ... cov_C_D_55 or none "
                                 "(found {})", source, cov_cols));
  std::vector<TrackInput> out(tb.rows());
  const std::vector<std::string> cd{"x_C_D", "y_C_D", "z_C_D", "qw_C_D", "qx_C_D", "qy_C_D", "qz_C_D"};
  const std::vector<std::string> wh{"t", "detected", "x_W_H", "y_W_H", "z_W_H", "qw_W_H", "qx_W_H", "qy_W_H", "qz_W_H"};
  for (std::size_t r = 0; r < tb.rows(); ++r) {
    TrackInput& in = out[r];
    require_finite_cells(tb, r, wh, source, "but must be a finite number on every row");
    in.t = tb.col("t")[r];
    if (r > 0 && !(in.t > out[r - 1].t))
      throw InputError(fmt::format("{}: line {}: timestamps must increase strictly, but t = {} follows t = {}",
                                   source, r + 2, in.t, out[r - 1].t));
    const double d = tb.col("detected")[r];
    if (d != 0.0 && d != 1.0)
      throw InputError(fmt::format("{}: line {}: 'detected' must be 0 or 1, got {}", source, r + 2, d));
    in.detected = d == 1.0;
    in.T_W_H = pose_from_row(tb, r, "W_H", source);
    if (in.detected) {
      require_finite_cells(tb, r, cd, source, "but must be a finite number where detected = 1");
      in.T_C_D = pose_from_row(tb, r, "C_D", source);
    }
    if (in.detected && cov_cols > 0) {
      require_finite_cells(tb, r, covc, source, "but must be a finite number where detected = 1");
      std::size_t c = 0;
      for (int i = 0; i < 6; ++i)
        for (int j = i; j < 6; ++j) in.cov_C_D(i, j) = in.cov_C_D(j, i) = tb.col(covc[c++])[r];
      Eigen::LLT<Mat6> llt(in.cov_C_D);
      if (llt.info() != Eigen::Success)
        throw InputError(fmt::format("{}: line {}: cov_C_D_00 ... cov_C_D_55 is not a positive definite covariance",
                                     source, r + 2));
      in.has_cov = true;
    }
    in.sigma_pos_m = has_sp ? tb.col("sigma_pos_m")[r] : kNan;
    in.sigma_ang_rad = has_sa ? tb.col("sigma_ang_rad")[r] : kNan;
    if (in.detected) {
      for (const char* c : {"sigma_pos_m", "sigma_ang_rad"})
        if (tb.has(c) && !(tb.col(c)[r] > 0.0))
          throw InputError(fmt::format("{}: line {}: column '{}' must be > 0 where detected = 1, got {}", source,
                                       r + 2, c, tb.col(c)[r]));
    }
    if (truth_cols == kDofs) {
      in.has_truth = true;
      for (int j = 0; j < kDofs; ++j) in.truth[j] = tb.col(kTruthCols[j])[r];
      if (!in.truth.allFinite()) in.has_truth = false;  // truth unknown on this row
    }
  }
  return out;
}

Table inputs_to_table(const std::vector<TrackInput>& inputs) {
  const bool truth = std::any_of(inputs.begin(), inputs.end(), [](const TrackInput& i) { return i.has_truth; });
  std::vector<std::string> names = kRequired;
  names.push_back("sigma_pos_m");
  names.push_back("sigma_ang_rad");
  const bool cov = std::any_of(inputs.begin(), inputs.end(), [](const TrackInput& i) { return i.has_cov; });
  const std::vector<std::string> covc = cov_columns();
  if (cov) names.insert(names.end(), covc.begin(), covc.end());
  if (truth)
    for (const char* c : kTruthCols) names.push_back(c);
  Table t(names);
  t.reserve(inputs.size());
  std::vector<double> row(names.size());
  for (const auto& in : inputs) {
    const Quat qd = in.T_C_D.quaternion(), qh = in.T_W_H.quaternion();
    std::size_t c = 0;
    row[c++] = in.t;
    row[c++] = in.detected ? 1.0 : 0.0;
    for (double v : {in.T_C_D.t.x(), in.T_C_D.t.y(), in.T_C_D.t.z(), qd.w(), qd.x(), qd.y(), qd.z()})
      row[c++] = in.detected ? v : kNan;
    for (double v : {in.T_W_H.t.x(), in.T_W_H.t.y(), in.T_W_H.t.z(), qh.w(), qh.x(), qh.y(), qh.z()}) row[c++] = v;
    double sp = in.sigma_pos_m, sa = in.sigma_ang_rad;
    if (in.has_cov) {
      sp = std::sqrt(in.cov_C_D.topLeftCorner<3, 3>().trace() / 3.0);
      sa = std::sqrt(in.cov_C_D.bottomRightCorner<3, 3>().trace() / 3.0);
    }
    row[c++] = in.detected ? sp : kNan;
    row[c++] = in.detected ? sa : kNan;
    if (cov) {
      // A detected row without a full covariance (mixed inputs) is written with its isotropic one.
      const Mat6 C = in.has_cov ? in.cov_C_D : isotropic_pose_covariance(sp, sa);
      for (int a = 0; a < 6; ++a)
        for (int b = a; b < 6; ++b) row[c++] = in.detected ? C(a, b) : kNan;
    }
    if (truth)
      for (int j = 0; j < kDofs; ++j) row[c++] = in.has_truth ? in.truth[j] : kNan;
    t.add_row(row);
  }
  return t;
}

TrackRunParams::TrackRunParams() : T_H_C(default_camera_mount()) {}

void TrackRunParams::check() const {
  tracker.check();
  quiescence.check();
  auto nonneg = [](double v, const char* n) {
    if (!(v >= 0.0) || !std::isfinite(v)) throw InputError(fmt::format("{}: expected >= 0, got {}", n, v));
  };
  nonneg(heli_sigma_pos_m, "measurement.heli_sigma_pos_m");
  nonneg(heli_sigma_ang_rad, "measurement.heli_sigma_ang_rad");
  nonneg(latency_s, "measurement.latency_s");
  nonneg(quiescence_interval_s, "quiescence.interval_s");
  if (!(detector_covariance_scale > 0.0) || !std::isfinite(detector_covariance_scale))
    throw InputError(fmt::format("measurement.detector_covariance_scale: expected > 0, got {}", detector_covariance_scale));
  for (int j = 0; j < kDofs; ++j)
    if (!(world_variance_scale[j] > 0.0) || !std::isfinite(world_variance_scale[j]))
      throw InputError(fmt::format("measurement.world_variance_scale.{}: expected > 0, got {}", kDofNames[j],
                                   world_variance_scale[j]));
  if (!(default_sigma_pos_m > 0.0))
    throw InputError(fmt::format("measurement.default_sigma_pos_m: expected > 0, got {}", default_sigma_pos_m));
  if (!(default_sigma_ang_rad > 0.0))
    throw InputError(fmt::format("measurement.default_sigma_ang_rad: expected > 0, got {}", default_sigma_ang_rad));
  for (double h : horizons_s)
    if (!(h > 0.0 && h <= 30.0)) throw InputError(fmt::format("prediction.horizons_s: expected 0 < h <= 30, got {}", h));
}

TrackRun run_track(const std::vector<TrackInput>& inputs, const TrackRunParams& p,
                   const std::function<void(std::size_t)>& progress) {
  p.check();
  DeckTracker tracker(p.tracker);
  TrackRun run;
  run.model = to_string(p.tracker.model);
  run.gate_threshold = tracker.gate_threshold();
  const std::size_t n = inputs.size();
  run.rows.resize(n);
  const Mat6 cov_W_H = isotropic_pose_covariance(p.heli_sigma_pos_m, p.heli_sigma_ang_rad);
  // Horizons that are all multiples of the first are predicted with one series (one discretisation).
  const double h0 = p.horizons_s.empty() ? 1.0 : p.horizons_s.front();
  bool series = !p.horizons_s.empty();
  int series_n = 0;
  for (double h : p.horizons_s) {
    const double k = h / h0;
    series = series && std::abs(k - std::round(k)) < 1e-9;
    series_n = std::max(series_n, static_cast<int>(std::lround(k)));
  }

  auto fuse = [&](std::size_t i) {
    const TrackInput& in = inputs[i];
    TrackRow& row = run.rows[i];
    if (!in.detected) return;
    const double sp = std::isfinite(in.sigma_pos_m) ? in.sigma_pos_m : p.default_sigma_pos_m;
    const double sa = std::isfinite(in.sigma_ang_rad) ? in.sigma_ang_rad : p.default_sigma_ang_rad;
    Pose T_C_D = in.T_C_D;
    if (p.resolve_yaw_symmetry) {
      // The branch nearer the predicted deck yaw; before the track starts, nearer the helicopter's
      // heading (it approaches with its nose along the deck's forward axis).
      const double yaw_pred = tracker.initialized() ? tracker.estimate_at(std::max(in.t, tracker.time())).mean[5]
                                                    : in.T_W_H.rpy()[2];
      T_C_D = resolve_yaw_symmetry(in.T_W_H, p.T_H_C, in.T_C_D, yaw_pred, &row.yaw_flipped);
    }
    const WorldDeckMeasurement wm =
        deck_in_world(in.T_W_H, cov_W_H, p.T_H_C, T_C_D,
                      p.detector_covariance_scale * (in.has_cov ? in.cov_C_D : isotropic_pose_covariance(sp, sa)));
    row.has_meas = true;
    row.meas = wm.z;
    row.meas_cov = wm.R;
    for (int a = 0; a < kDofs; ++a)
      for (int b = 0; b < kDofs; ++b)
        row.meas_cov(a, b) *= std::sqrt(p.world_variance_scale[a] * p.world_variance_scale[b]);
    row.update = tracker.update(DeckMeasurement{in.t, wm.z, row.meas_cov});
    if (row.update.accepted && tracker.initialized() && tracker.time() == in.t) {
      row.has_post = true;
      row.post = tracker.estimate_at(in.t).mean;
    }
  };

  std::size_t next = 0;
  double next_quiet_t = -std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < n; ++k) {
    TrackRow& row = run.rows[k];
    row.t = inputs[k].t;
    // Fuse every detection whose result has arrived by t_k (in time order).
    while (next < n && inputs[next].t + p.latency_s <= row.t + 1e-9) fuse(next++);
    if (!tracker.initialized()) continue;
    const double t_eval = std::max(row.t, tracker.time());
    row.has_est = true;
    row.est = tracker.estimate_at(t_eval);
    row.pred.resize(p.horizons_s.size());
    if (series) {
      tracker.predict_series(t_eval, h0, series_n, [&](int j, const PoseEstimate& e) {
        for (std::size_t hi = 0; hi < p.horizons_s.size(); ++hi)
          if (std::lround(p.horizons_s[hi] / h0) == j) row.pred[hi] = e;
      });
    } else {
      for (std::size_t hi = 0; hi < p.horizons_s.size(); ++hi) row.pred[hi] = tracker.estimate_at(t_eval + p.horizons_s[hi]);
    }
    if (row.t >= next_quiet_t) {
      row.has_quiescence = true;
      row.quiescence = tracker.quiescence(t_eval, p.quiescence);
      next_quiet_t = row.t + p.quiescence_interval_s;
    }
    if (progress) progress(k + 1);
  }
  return run;
}

std::vector<double> truth_vertical_speed(const std::vector<TrackInput>& in) {
  std::vector<double> vz(in.size(), kNan);
  for (std::size_t i = 1; i + 1 < in.size(); ++i)
    if (in[i - 1].has_truth && in[i + 1].has_truth)
      vz[i] = (in[i + 1].truth[2] - in[i - 1].truth[2]) / (in[i + 1].t - in[i - 1].t);
  return vz;
}

TrackStats track_stats(const std::vector<TrackInput>& inputs, const TrackRun& run, const TrackRunParams& p,
                       double skip_s) {
  TrackStats s;
  const std::size_t H = p.horizons_s.size();
  s.pred_rmse.assign(H, {});
  s.pred_rmse_vz.assign(H, 0.0);
  s.pred_n.assign(H, 0);
  std::array<double, kDofs> se_meas{}, se_est{}, se_fused{};
  std::size_t n_fused_truth = 0, n_est_fused = 0;
  std::array<double, kDofs> se_est_fused{}, se_est_tracking{}, se_post{};
  // Times of fused detections (in arrival order), for the "tracking rows" figure.
  std::vector<double> fused_t;
  double max_gap_window_s = 1.0, max_gap_s = 0.5, fresh_s = 0.25;
  double nees_sum = 0.0, nis_sum = 0.0, mnees_sum = 0.0;
  std::size_t nees_n = 0, nis_n = 0, mnees_n = 0;
  std::array<double, kDofs> mvr_sum{};
  std::vector<double> vz_sum(H, 0.0);
  std::vector<std::size_t> vz_n(H, 0);
  const std::vector<double> vz_true = truth_vertical_speed(inputs);
  std::vector<double> times(inputs.size());
  for (std::size_t i = 0; i < inputs.size(); ++i) times[i] = inputs[i].t;
  const double t0 = inputs.empty() ? 0.0 : inputs.front().t;

  for (std::size_t i = 0; i < run.rows.size(); ++i) {
    const TrackRow& row = run.rows[i];
    const TrackInput& in = inputs[i];
    if (in.detected) ++s.detections;
    if (row.has_meas) {
      const auto st = row.update.status;
      if (st == UpdateStatus::fused) {
        ++s.fused;
        nis_sum += row.update.nis;
        ++nis_n;
      } else if (st == UpdateStatus::initialized) {
        ++s.fused;
      } else if (st == UpdateStatus::pending) {
        ++s.pending;
      } else if (st == UpdateStatus::rejected_outlier) {
        ++s.rejected_outlier;
      } else {
        ++s.rejected_other;
      }
      if (row.update.reinitialized) ++s.reinitialized;
      if (row.yaw_flipped) ++s.yaw_flips;
    }
    if (row.has_meas && row.update.accepted) fused_t.push_back(in.t);
    if (!in.has_truth) continue;
    s.has_truth = true;
    if (row.has_meas) {
      const Vec6 e = pose_error(row.meas, in.truth);
      for (int j = 0; j < kDofs; ++j) se_meas[j] += e[j] * e[j];
      ++s.n_meas;
      if (row.update.accepted) {
        for (int j = 0; j < kDofs; ++j) se_fused[j] += e[j] * e[j];
        ++n_fused_truth;
      }
      Eigen::LLT<Mat6> rl(row.meas_cov);
      if (rl.info() == Eigen::Success) {
        const double v = e.dot(rl.solve(e));
        if (v < 1e4) {  // leave gross outliers out of the noise calibration
          mnees_sum += v;
          ++mnees_n;
          for (int j = 0; j < kDofs; ++j) mvr_sum[j] += e[j] * e[j] / row.meas_cov(j, j);
        }
      }
    }
    if (row.has_post && row.t - t0 >= skip_s) {
      const Vec6 e = pose_error(row.post, in.truth);
      for (int j = 0; j < kDofs; ++j) se_post[j] += e[j] * e[j];
      ++s.n_post;
    }
    if (!row.has_est || row.t - t0 < skip_s) continue;
    const Vec6 e = pose_error(row.est.mean, in.truth);
    for (int j = 0; j < kDofs; ++j) se_est[j] += e[j] * e[j];
    ++s.n_est;
    if (row.has_meas && row.update.accepted) {
      for (int j = 0; j < kDofs; ++j) se_est_fused[j] += e[j] * e[j];
      ++n_est_fused;
    }
    {
      // Detections fused by now, with the latency: those taken at t <= row.t - latency.
      const double t_avail = row.t - p.latency_s + 1e-9;
      const auto end = std::upper_bound(fused_t.begin(), fused_t.end(), t_avail);
      bool tracking = end != fused_t.begin() && t_avail - *(end - 1) <= fresh_s;
      for (auto it = end; tracking && it != fused_t.begin() && *(it - 1) >= t_avail - max_gap_window_s; --it) {
        const double prev = it - 1 == fused_t.begin() ? -1e300 : *(it - 2);
        if (*(it - 1) - prev > max_gap_s) tracking = false;
      }
      if (tracking) {
        for (int j = 0; j < kDofs; ++j) se_est_tracking[j] += e[j] * e[j];
        ++s.n_est_tracking;
      }
    }
    Eigen::LLT<Mat6> llt(row.est.cov);
    if (llt.info() == Eigen::Success) {
      nees_sum += e.dot(llt.solve(e));
      ++nees_n;
    }
    // Predictions made at this row, against the truth at t + h (linear interpolation between rows).
    for (std::size_t hi = 0; hi < H && hi < row.pred.size(); ++hi) {
      const double tt = row.t + p.horizons_s[hi];
      const auto it = std::lower_bound(times.begin(), times.end(), tt);
      if (it == times.end() || it == times.begin()) continue;
      const std::size_t b = static_cast<std::size_t>(it - times.begin()), a = b - 1;
      if (!inputs[a].has_truth || !inputs[b].has_truth) continue;
      const double w = (tt - times[a]) / (times[b] - times[a]);
      Vec6 truth = inputs[a].truth + w * pose_error(inputs[b].truth, inputs[a].truth);
      const Vec6 pe = pose_error(row.pred[hi].mean, truth);
      for (int j = 0; j < kDofs; ++j) s.pred_rmse[hi][j] += pe[j] * pe[j];
      ++s.pred_n[hi];
      const double vz = (1.0 - w) * vz_true[a] + w * vz_true[b];
      if (std::isfinite(vz)) {
        const double ev = row.pred[hi].velocity[2] - vz;
        vz_sum[hi] += ev * ev;
        ++vz_n[hi];
      }
    }
  }
  for (int j = 0; j < kDofs; ++j) {
    s.rmse_meas[j] = s.n_meas ? std::sqrt(se_meas[j] / s.n_meas) : kNan;
    s.rmse_meas_fused[j] = n_fused_truth ? std::sqrt(se_fused[j] / n_fused_truth) : kNan;
    s.rmse_est[j] = s.n_est ? std::sqrt(se_est[j] / s.n_est) : kNan;
    s.rmse_est_fused[j] = n_est_fused ? std::sqrt(se_est_fused[j] / n_est_fused) : kNan;
    s.rmse_est_tracking[j] = s.n_est_tracking ? std::sqrt(se_est_tracking[j] / s.n_est_tracking) : kNan;
    s.rmse_post[j] = s.n_post ? std::sqrt(se_post[j] / s.n_post) : kNan;
  }
  s.nees_mean = nees_n ? nees_sum / nees_n : kNan;
  s.nis_mean = nis_n ? nis_sum / nis_n : kNan;
  s.meas_nees_mean = mnees_n ? mnees_sum / mnees_n : kNan;
  for (int j = 0; j < kDofs; ++j) s.meas_variance_ratio[j] = mnees_n ? mvr_sum[j] / mnees_n : kNan;
  for (std::size_t hi = 0; hi < H; ++hi) {
    for (int j = 0; j < kDofs; ++j)
      s.pred_rmse[hi][j] = s.pred_n[hi] ? std::sqrt(s.pred_rmse[hi][j] / s.pred_n[hi]) : kNan;
    s.pred_rmse_vz[hi] = vz_n[hi] ? std::sqrt(vz_sum[hi] / vz_n[hi]) : kNan;
  }
  return s;
}

}  // namespace shipland::estimation
