// `shipland track`: the deck-pose tracker of the paper's section "State Estimation: Kalman Filter".
//   shipland track --measurements FILE.csv --out DIR [--config FILE.yaml] [--model poly5|harmonic] [--json]
//   shipland track --scenario FILE.yaml --out DIR [--model ...]
// Input and outputs as spec/conventions.md "Deck tracking files": track.csv (t, then per DOF of
// x, y, z, roll, pitch, yaw: <dof>_meas, <dof>_est, <dof>_sigma and <dof>_true where the truth is
// known), summary.json (RMSE per DOF, NEES/NIS, counts, prediction RMSE table for both models),
// fig30_<dof>.png (the paper's figure 30 for every DOF), prediction_error.png, quiescence.csv,
// updates.csv (what the filter did with every detection: status, NIS, gate).
// With --scenario the measurements are simulated (measurements.csv is written too; see
// docs/estimation.md for what the simulator is and is not).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <optional>

#include <fmt/format.h>

#include "registry.hpp"
#include "shipland/core/error.hpp"
#include "shipland/estimation/measurement.hpp"
#include "shipland/estimation/simulation.hpp"
#include "shipland/estimation/track_run.hpp"
#include "shipland/io/csv.hpp"
#include "shipland/io/files.hpp"
#include "shipland/io/plot.hpp"
#include "shipland/io/progress.hpp"
#include "shipland/io/yaml.hpp"
#include "shipland/sea/deck_motion.hpp"
#include "shipland/sea/encounter.hpp"
#include "shipland/sea/response.hpp"
#include "shipland/sea/statistics.hpp"
#include "shipland/platform/geometry.hpp"
#include "shipland/platform/kinematics.hpp"
#include "shipland/platform/pipeline.hpp"
#include "shipland/platform/scaling.hpp"
#include "shipland/render/effects.hpp"
#include "shipland/render/helipad_renderer.hpp"
#include "shipland/vision/classifier.hpp"
#include "shipland/vision/detector.hpp"

namespace shipland::app {
namespace {

using namespace shipland::estimation;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kRadToDeg = 180.0 / std::numbers::pi;

// ---- configuration -----------------------------------------------------------------------------

/// What a --scenario file describes besides the tracker: the simulated deck and measurements.
struct ScenarioParams {
  double duration_s = 120.0;  ///< simulated time (s)
  double rate_hz = 20.0;      ///< camera frame rate (Hz)
  /// Deck truth: "platform" (the sea stage's deck motion through the platform stage: scaling, nearest
  /// achievable pose, IK, volts filter, achieved pose = the paper's figure 30 case), "sea" (the sea
  /// stage's deck motion scaled about its mean) or "sinusoids" (0.07-0.13 Hz, the unit tests' stand-in).
  std::string truth_source = "platform";
  /// Measurements: "rendered" (render stage image of the helipad -> vision stage detector, with the
  /// detector's own pose covariance) or "simulated" (the detector noise model of MeasurementSimParams).
  std::string measurements = "rendered";
  double helipad_size_m = 0.19;  ///< the paper's bench helipad (m)
  render::EffectParams effects;  ///< sensor effects on the rendered frames
  sea::SeaScenario sea;       ///< default: FFG-7, sea state 6, beta 60 deg, 0 kn, spectral model
  double scale_position = 1.0 / 90.0;  ///< the paper's platform scaling of the motion about its mean
  double scale_angle = 1.0 / 3.0;
  /// Set the tracker's motion prior (sigma and peak frequency per DOF) from the sea state's response
  /// spectrum (sea::response_statistics), scaled as above.
  bool prior_from_sea_state = true;
  /// With prior_from_sea_state, also fit the harmonic model's oscillators (frequency, damping and
  /// variance share per DOF, estimation::fit_oscillators) to the Welch spectrum of an independent
  /// calibration realisation of the same sea state (its own seed, never the scenario's), scaled.
  bool spectrum_fit = true;
  std::uint64_t spectrum_fit_seed = 1000003;  ///< seed of the calibration realisation
  double spectrum_fit_duration_s = 1800.0;    ///< its length (s, 300..36000)
  /// fit_oscillators bandwidth_factor: 0.43, tuned on held-out seeds 2-8 (docs/estimation.md "Tuning");
  /// sqrt(3) would give the flat-band half-power width, which lets too much noise through.
  double spectrum_fit_bandwidth_factor = 0.43;
  /// Also set the poly5 model's per-DOF frequency in q to the spectrum's mean frequency.
  bool poly5_mean_frequency = true;
  SinusoidMotionParams truth;
  MeasurementSimParams sim;
  ScenarioParams() {
    // Default scenario: the paper's motion platform (FFG-7, sea state 6 scaled 1/90 and 1/3; see
    // estimation::DeckMotionPrior) seen from 1 m by the paper's camera, with realistic trouble.
    sim.p_missing = 0.2;
    sim.burst_interval_s = 30.0;
    sim.burst_length_s = 2.0;
    sim.outlier_fraction = 0.02;
    sim.yaw_flip_probability = 0.1;
    effects.read_noise_dn = 2.0;
    effects.shot_noise_dn = 3.0;
  }
};

void read_array6(io::YamlMap& m, const std::string& key, std::array<double, kDofs>& out) {
  std::vector<double> v;
  if (!m.read(key, v)) return;
  if (v.size() != kDofs)
    throw InputError(fmt::format("{}: expected 6 numbers (x, y, z, roll, pitch, yaw), got {}", m.where(key), v.size()));
  std::copy(v.begin(), v.end(), out.begin());
}

template <std::size_t N>
void read_array(io::YamlMap& m, const std::string& key, std::array<double, N>& out) {
  std::vector<double> v;
  if (!m.read(key, v)) return;
  if (v.size() != N) throw InputError(fmt::format("{}: expected {} numbers, got {}", m.where(key), N, v.size()));
  std::copy(v.begin(), v.end(), out.begin());
}

/// Reads the tracker's keys (model, motion, poly5, harmonic, filter, measurement, prediction,
/// quiescence) from `root`; unknown keys inside each section are errors.
void read_tracking_config(io::YamlMap& root, TrackRunParams& p) {
  std::string model;
  if (root.read("model", model)) p.tracker.model = parse_model_kind(model, root.where("model"));
  {
    auto m = root.child("motion");
    read_array6(m, "sigma", p.tracker.motion.sigma);
    m.read("peak_frequency_hz", p.tracker.motion.peak_frequency_hz);
    read_array6(m, "peak_frequency_hz_dof", p.tracker.motion.peak_frequency_hz_dof);
    m.finish();
  }
  {
    auto m = root.child("poly5");
    m.read("psd_factor", p.tracker.poly5.psd_factor);
    read_array6(m, "psd_override", p.tracker.poly5.psd_override);
    read_array6(m, "frequency_hz", p.tracker.poly5.frequency_hz);
    m.finish();
  }
  {
    auto m = root.child("harmonic");
    auto& h = p.tracker.harmonic;
    read_array(m, "frequency_ratios", h.frequency_ratios);
    {
      auto f = m.child("frequencies_hz");
      for (int j = 0; j < kDofs; ++j) read_array(f, kDofNames[j], h.frequencies_hz[j]);
      f.finish();
    }
    m.read("damping_ratio", h.damping_ratio);
    {
      auto f = m.child("damping_ratios");
      for (int j = 0; j < kDofs; ++j) read_array(f, kDofNames[j], h.damping_ratios[j]);
      f.finish();
    }
    {
      auto f = m.child("variance_shares");
      for (int j = 0; j < kDofs; ++j) read_array(f, kDofNames[j], h.variance_shares[j]);
      f.finish();
    }
    m.read("bias_psd_factor", h.bias_psd_factor);
    m.read("estimate_frequency", h.estimate_frequency);
    m.read("frequency_window_s", h.frequency_window_s);
    m.read("frequency_update_s", h.frequency_update_s);
    m.read("frequency_min_hz", h.frequency_min_hz);
    m.read("frequency_max_hz", h.frequency_max_hz);
    m.finish();
  }
  {
    auto m = root.child("filter");
    m.read("gate_probability", p.tracker.filter.gate_probability);
    m.read("max_consecutive_rejections", p.tracker.filter.max_consecutive_rejections);
    m.read("initial_position_sigma_factor", p.tracker.filter.initial_position_sigma_factor);
    m.finish();
  }
  {
    auto m = root.child("measurement");
    {
      auto c = m.child("camera_mount");
      std::array<double, 3> xyz{p.T_H_C.t.x(), p.T_H_C.t.y(), p.T_H_C.t.z()};
      const Vec3 rpy0 = p.T_H_C.rpy();
      std::array<double, 3> rpy{rpy0.x(), rpy0.y(), rpy0.z()};
      read_array(c, "xyz_m", xyz);
      read_array(c, "rpy_rad", rpy);
      c.finish();
      p.T_H_C = Pose::from_xyz_rpy(Vec3(xyz[0], xyz[1], xyz[2]), Vec3(rpy[0], rpy[1], rpy[2]));
    }
    m.read("heli_sigma_pos_m", p.heli_sigma_pos_m);
    m.read("heli_sigma_ang_rad", p.heli_sigma_ang_rad);
    m.read("default_sigma_pos_m", p.default_sigma_pos_m);
    m.read("default_sigma_ang_rad", p.default_sigma_ang_rad);
    m.read("latency_s", p.latency_s);
    m.read("detector_covariance_scale", p.detector_covariance_scale);
    read_array6(m, "world_variance_scale", p.world_variance_scale);
    m.read("resolve_yaw_symmetry", p.resolve_yaw_symmetry);
    m.finish();
  }
  {
    auto m = root.child("prediction");
    m.read("horizons_s", p.horizons_s);
    m.finish();
  }
  {
    auto m = root.child("quiescence");
    auto& q = p.quiescence;
    m.read("max_roll_rad", q.max_roll_rad);
    m.read("max_pitch_rad", q.max_pitch_rad);
    m.read("max_vertical_speed_m_s", q.max_vertical_speed_m_s);
    m.read("sigma_margin", q.sigma_margin);
    m.read("horizon_s", q.horizon_s);
    m.read("step_s", q.step_s);
    m.read("interval_s", p.quiescence_interval_s);
    m.finish();
  }
}

void read_scenario(io::YamlMap& root, ScenarioParams& s, std::uint64_t& seed) {
  auto m = root.child("scenario");
  m.read("duration_s", s.duration_s);
  m.read("rate_hz", s.rate_hz);
  m.read("seed", seed);
  if (m.read("measurements", s.measurements) && s.measurements != "rendered" && s.measurements != "simulated")
    throw InputError(fmt::format("{}: expected 'rendered' or 'simulated', got '{}'", m.where("measurements"), s.measurements));
  m.read("helipad_size_m", s.helipad_size_m);
  {
    auto e = m.child("effects");
    e.read("read_noise_dn", s.effects.read_noise_dn);
    e.read("shot_noise_dn", s.effects.shot_noise_dn);
    e.read("motion_blur_px", s.effects.motion_blur_px);
    e.read("defocus_sigma_px", s.effects.defocus_sigma_px);
    e.read("illumination", s.effects.illumination);
    e.read("jpeg_quality", s.effects.jpeg_quality);
    e.finish();
    s.effects.check();
  }
  if (!(s.helipad_size_m > 0.0))
    throw InputError(fmt::format("{}: expected > 0, got {}", m.where("helipad_size_m"), s.helipad_size_m));
  {
    auto t = m.child("truth");
    if (t.read("source", s.truth_source) && s.truth_source != "sinusoids" && s.truth_source != "sea" &&
        s.truth_source != "platform")
      throw InputError(fmt::format("{}: expected 'platform', 'sea' or 'sinusoids', got '{}'", t.where("source"),
                                   s.truth_source));
    {
      auto q = t.child("sea");
      q.read("sea_state", s.sea.sea_state);
      double deg = s.sea.wave_dir_rad * 180.0 / std::numbers::pi, kn = s.sea.speed_m_s / sea::kKnot;
      if (q.read("wave_dir_deg", deg)) s.sea.wave_dir_rad = deg * std::numbers::pi / 180.0;
      if (q.read("speed_kn", kn)) s.sea.speed_m_s = kn * sea::kKnot;
      std::string model;
      if (q.read("model", model)) s.sea.model = sea::motion_model_from_string(model, q.where("model"));
      q.finish();
    }
    t.read("scale_position", s.scale_position);
    t.read("scale_angle", s.scale_angle);
    t.read("prior_from_sea_state", s.prior_from_sea_state);
    {
      auto f = t.child("spectrum_fit");
      f.read("enabled", s.spectrum_fit);
      f.read("seed", s.spectrum_fit_seed);
      f.read("duration_s", s.spectrum_fit_duration_s);
      f.read("bandwidth_factor", s.spectrum_fit_bandwidth_factor);
      f.read("poly5_mean_frequency", s.poly5_mean_frequency);
      f.finish();
      if (!(s.spectrum_fit_duration_s >= 300.0 && s.spectrum_fit_duration_s <= 36000.0))
        throw InputError(fmt::format("{}: expected 300 <= d <= 36000 s, got {}", f.where("duration_s"),
                                     s.spectrum_fit_duration_s));
      if (!(s.spectrum_fit_bandwidth_factor > 0.0 && s.spectrum_fit_bandwidth_factor <= 10.0))
        throw InputError(fmt::format("{}: expected 0 < k <= 10, got {}", f.where("bandwidth_factor"),
                                     s.spectrum_fit_bandwidth_factor));
    }
    read_array6(t, "sigma", s.truth.sigma);
    read_array6(t, "mean", s.truth.mean);
    t.read("components", s.truth.components);
    t.read("f_min_hz", s.truth.f_min_hz);
    t.read("f_max_hz", s.truth.f_max_hz);
    t.finish();
  }
  {
    auto c = m.child("sim");
    auto& q = s.sim;
    c.read("camera_height_m", q.camera_height_m);
    c.read("hover_drift_m", q.hover_drift_m);
    c.read("heli_sigma_pos_m", q.heli_sigma_pos_m);
    c.read("heli_sigma_ang_rad", q.heli_sigma_ang_rad);
    c.read("detector_sigma_pos_m", q.detector_sigma_pos_m);
    c.read("detector_sigma_ang_rad", q.detector_sigma_ang_rad);
    c.read("reference_range_m", q.reference_range_m);
    c.read("p_missing", q.p_missing);
    c.read("burst_interval_s", q.burst_interval_s);
    c.read("burst_length_s", q.burst_length_s);
    c.read("outlier_fraction", q.outlier_fraction);
    c.read("outlier_pos_m", q.outlier_pos_m);
    c.read("outlier_ang_rad", q.outlier_ang_rad);
    c.read("yaw_flip_probability", q.yaw_flip_probability);
    c.finish();
  }
  m.finish();
  if (!(s.duration_s > 0.0 && s.duration_s <= 3600.0))
    throw InputError(fmt::format("scenario.duration_s: expected 0 < d <= 3600 s, got {}", s.duration_s));
  if (!(s.rate_hz > 0.0 && s.rate_hz <= 200.0))
    throw InputError(fmt::format("scenario.rate_hz: expected 0 < r <= 200 Hz, got {}", s.rate_hz));
  if (!(s.scale_position > 0.0 && s.scale_position <= 1.0))
    throw InputError(fmt::format("scenario.truth.scale_position: expected 0 < k <= 1, got {}", s.scale_position));
  if (!(s.scale_angle > 0.0 && s.scale_angle <= 1.0))
    throw InputError(fmt::format("scenario.truth.scale_angle: expected 0 < k <= 1, got {}", s.scale_angle));
  s.sea.seed = seed;
  s.sea.check();
  s.truth.check();
  s.sim.check();
}

/// The sea stage's deck motion T_W_D(t), scaled about its mean like the paper's motion platform
/// (positions x scale_position, angles x scale_angle), with its velocity.
DeckTrajectory sea_deck_motion(const ScenarioParams& s) {
  const sea::SeaMotion run = sea::simulate(s.sea, s.duration_s, s.rate_hz);
  DeckTrajectory traj;
  const std::size_t n = run.samples.size();
  Vec6 mean = Vec6::Zero();
  std::vector<Vec6> raw(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& m = run.samples[i];
    raw[i].head<3>() = m.T_W_D.t;
    raw[i].tail<3>() = m.rpy_W_S;  // R_W_D = R_W_S; yaw not wrapped
    mean += raw[i];
  }
  mean /= static_cast<double>(std::max<std::size_t>(n, 1));
  const Vec6 k = (Vec6() << Vec3::Constant(s.scale_position), Vec3::Constant(s.scale_angle)).finished();
  for (std::size_t i = 0; i < n; ++i) {
    const auto& m = run.samples[i];
    Vec6 x = mean + k.cwiseProduct(raw[i] - mean);
    for (int j = 3; j < kDofs; ++j) x[j] = wrap_angle(x[j]);
    Vec6 v;
    v.head<3>() = s.scale_position * m.v_W_D;
    v.tail<3>() = s.scale_angle * (euler_rates_from_body_rates(m.rpy_W_S) * (m.T_W_S.R.transpose() * m.omega_W));
    traj.t.push_back(m.t_s);
    traj.pose.push_back(x);
    traj.velocity.push_back(v);
  }
  return traj;
}

/// The sea stage's deck motion through the platform stage (the paper's figures 10-12): scaled by
/// (scale_position, scale_angle) about the mean, nearest achievable pose, IK, volts filter; the truth
/// is the achieved pose, in W = the platform's neutral frame B (forward, right, down).
DeckTrajectory platform_deck_motion(const ScenarioParams& s, bool quiet) {
  const sea::SeaMotion run = sea::simulate(s.sea, s.duration_s, s.rate_hz);
  std::vector<double> t;
  std::vector<Vec6> deck;
  for (const auto& m : run.samples) {
    t.push_back(m.t_s);
    Vec6 x;
    x.head<3>() = m.T_W_D.t;
    x.tail<3>() = m.rpy_W_S;
    deck.push_back(x);
  }
  platform::ScalingOptions so;
  so.scale << Vec3::Constant(s.scale_position), Vec3::Constant(s.scale_angle);
  const std::vector<Vec6> desired = platform::scale_deck_motion(deck, so);
  const platform::Kinematics kin(platform::PlatformGeometry::ss710_estimate());
  io::Progress bar("track: platform", t.size(), !quiet);
  auto cb = [](std::size_t done, void* ctx) { static_cast<io::Progress*>(ctx)->update(done); };
  const platform::PlatformRun pr = platform::run_platform(kin, t, desired, {}, cb, &bar);
  bar.finish();
  DeckTrajectory traj;
  traj.t = t;
  traj.pose = pr.achieved;
  for (auto& x : traj.pose)
    for (int j = 3; j < kDofs; ++j) x[j] = wrap_angle(x[j]);
  traj.velocity.assign(t.size(), Vec6::Zero());
  for (std::size_t i = 1; i + 1 < t.size(); ++i)
    traj.velocity[i] = pose_error(traj.pose[i + 1], traj.pose[i - 1]) / (t[i + 1] - t[i - 1]);
  return traj;
}

/// Render -> detect: each frame of the simulated flight is rendered by the render stage (the
/// helipad at the true T_C_D, sensor noise effects) and measured by the vision stage's detector.
/// Frames the simulator marks as not detected (dropped, inside a burst) are not processed.
std::vector<TrackInput> rendered_measurements(const std::vector<SimFrame>& frames, const ScenarioParams& s,
                                              const Pose& T_H_C, std::uint64_t seed, bool quiet,
                                              std::size_t& detector_misses) {
  const CameraModel camera = CameraModel::paper_default();
  render::HelipadRenderer renderer(camera);
  render::Effects effects;
  HelipadGeometry pad;
  pad.size_m = s.helipad_size_m;
  vision::DetectorParams dp;
  dp.helipad = pad;
  vision::Detector detector(dp, camera, vision::MlpClassifier::load(vision::MlpClassifier::default_path()));
  Rng rng(seed, 20);
  cv::Mat image;
  std::vector<TrackInput> out(frames.size());
  detector_misses = 0;
  io::Progress bar("track: render + detect", frames.size(), !quiet);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const SimFrame& f = frames[i];
    TrackInput& in = out[i];
    in.t = f.t;
    in.T_W_H = f.T_W_H;
    in.has_truth = true;
    in.truth = f.truth;
    in.sigma_pos_m = in.sigma_ang_rad = kNan;
    bar.update(i + 1);
    if (!f.detected) continue;
    const Pose T_C_D_true = (f.T_W_H_true * T_H_C).inverse() * Pose::from_xyz_rpy(f.truth);
    renderer.render(T_C_D_true, pad, render::HelipadLook{}, image);
    effects.apply(s.effects, image, rng);
    const vision::Detection d = detector.detect(image);
    if (!d.detected) {
      ++detector_misses;
      continue;
    }
    in.detected = true;
    in.T_C_D = d.T_C_D;
    in.has_cov = true;
    in.cov_C_D = d.covariance;
  }
  bar.finish();
  return out;
}

/// The tracker's motion prior from the sea state: per DOF the RMS and the peak of the response
/// spectrum (deck point x, y, z; roll, pitch, yaw), scaled like the motion.
void prior_from_sea_state(const ScenarioParams& s, DeckMotionPrior& prior) {
  const sea::ResponseStatistics r = sea::response_statistics(s.sea);
  const std::array<int, kDofs> channel{7, 8, 9, 3, 4, 5};
  for (int j = 0; j < kDofs; ++j) {
    const double k = is_angle_dof(j) ? s.scale_angle : s.scale_position;
    prior.sigma[j] = std::max(k * r.sigma[channel[j]], is_angle_dof(j) ? 1e-5 : 1e-5);
    if (r.peak_frequency_hz[channel[j]] > 0.0) prior.peak_frequency_hz_dof[j] = r.peak_frequency_hz[channel[j]];
  }
}

/// The harmonic model's oscillators fitted to the sea state's deck-motion spectrum: an independent
/// calibration realisation of the sea stage (seed spectrum_fit_seed, not the scenario's), scaled like
/// the truth, its Welch PSD per DOF (256 s Hann segments at 4 Hz) and fit_oscillators on 0-1 Hz.
void harmonic_from_sea_spectrum(const ScenarioParams& s, HarmonicParams& h, Poly5Params& poly) {
  sea::SeaScenario cal = s.sea;
  cal.seed = s.spectrum_fit_seed;
  constexpr double kRate = 4.0;
  const sea::SeaMotion run = sea::simulate(cal, s.spectrum_fit_duration_s, kRate);
  std::vector<double> x(run.samples.size()), f, psd;
  for (int j = 0; j < kDofs; ++j) {
    const double k = is_angle_dof(j) ? s.scale_angle : s.scale_position;
    for (std::size_t i = 0; i < x.size(); ++i) {
      const auto& m = run.samples[i];
      x[i] = k * (j < 3 ? m.T_W_D.t[j] : m.rpy_W_S[j - 3]);
    }
    sea::welch_psd(x, 1.0 / kRate, 256.0, f, psd);
    std::vector<double> fb, pb;
    for (std::size_t i = 0; i < f.size(); ++i)
      if (f[i] <= 1.0) {
        fb.push_back(f[i]);
        pb.push_back(psd[i]);
      }
    const OscillatorFit fit = fit_oscillators(fb, pb, s.spectrum_fit_bandwidth_factor);
    h.frequencies_hz[j] = fit.frequency_hz;
    h.damping_ratios[j] = fit.damping_ratio;
    h.variance_shares[j] = fit.variance_share;
    if (s.poly5_mean_frequency) poly.frequency_hz[j] = fit.mean_frequency_hz;
  }
}

// ---- outputs -----------------------------------------------------------------------------------

Table track_table(const std::vector<TrackInput>& in, const TrackRun& run, bool has_truth) {
  std::vector<std::string> names{"t"};
  for (const char* d : kDofNames) {
    for (const char* suffix : {"_meas", "_est", "_sigma"}) names.push_back(std::string(d) + suffix);
    if (has_truth) names.push_back(std::string(d) + "_true");
  }
  Table t(names);
  t.reserve(in.size());
  std::vector<double> row(names.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    const TrackRow& r = run.rows[i];
    std::size_t c = 0;
    row[c++] = r.t;
    const Vec6 sig = r.has_est ? r.est.sigma() : Vec6::Constant(kNan);
    for (int j = 0; j < kDofs; ++j) {
      row[c++] = r.has_meas ? r.meas[j] : kNan;
      row[c++] = r.has_est ? r.est.mean[j] : kNan;
      row[c++] = sig[j];
      if (has_truth) row[c++] = in[i].has_truth ? in[i].truth[j] : kNan;
    }
    t.add_row(row);
  }
  return t;
}

Table updates_table(const TrackRun& run) {
  // status: 0 fused, 1 initialized, 2 pending (track start), 3 rejected_outlier, 4 rejected_old,
  // 5 rejected_singular, 6 rejected_invalid (estimation::UpdateStatus order).
  Table t({"t", "status", "nis", "threshold", "reinitialized", "yaw_flipped"});
  for (const auto& r : run.rows) {
    if (!r.has_meas) continue;
    t.add_row({r.t, static_cast<double>(static_cast<int>(r.update.status)), r.update.nis, r.update.threshold,
               r.update.reinitialized ? 1.0 : 0.0, r.yaw_flipped ? 1.0 : 0.0});
  }
  return t;
}

Table quiescence_table(const TrackRun& run) {
  // limiting: 0 none (quiescent), 1 roll, 2 pitch, 3 vertical speed.
  Table t({"t", "quiescent", "window_start_s", "window_end_s", "limiting"});
  for (const auto& r : run.rows) {
    if (!r.has_quiescence) continue;
    const auto& q = r.quiescence;
    const double code = q.limiting_now.empty() ? 0 : q.limiting_now == "roll" ? 1 : q.limiting_now == "pitch" ? 2 : 3;
    t.add_row({r.t, q.quiescent_now ? 1.0 : 0.0, q.window_start_s, q.window_end_s, code});
  }
  return t;
}

void save_fig30(const std::vector<TrackInput>& in, const TrackRun& run, bool has_truth, int dof,
                const std::filesystem::path& path) {
  const double k = is_angle_dof(dof) ? kRadToDeg : 1.0;
  const std::string unit = is_angle_dof(dof) ? "deg" : "m";
  io::Series truth{"truth", {}, {}, "lines", "#1f4fd8", 1.5}, est{"estimate", {}, {}, "lines", "#d62728", 1.5};
  io::Series lo{"estimate - 2 sigma", {}, {}, "lines", "#f4a0a0", 0.8}, hi{"estimate + 2 sigma", {}, {}, "lines", "#f4a0a0", 0.8};
  io::Series meas{"measurement (world frame)", {}, {}, "points", "#17becf", 1.0};
  for (std::size_t i = 0; i < in.size(); ++i) {
    const TrackRow& r = run.rows[i];
    if (has_truth && in[i].has_truth) {
      truth.x.push_back(r.t);
      truth.y.push_back(k * in[i].truth[dof]);
    }
    if (r.has_est) {
      const double s = r.est.sigma()[dof];
      est.x.push_back(r.t);
      est.y.push_back(k * r.est.mean[dof]);
      lo.x.push_back(r.t);
      lo.y.push_back(k * (r.est.mean[dof] - 2 * s));
      hi.x.push_back(r.t);
      hi.y.push_back(k * (r.est.mean[dof] + 2 * s));
    }
    if (r.has_meas) {
      meas.x.push_back(r.t);
      meas.y.push_back(k * r.meas[dof]);
    }
  }
  io::Figure f;
  f.title = fmt::format("Fig. 30 ({} model): deck {} of T_W_D", run.model, kDofNames[dof]);
  io::Panel upper{"truth and estimate with +-2 sigma", "t [s]", fmt::format("{} [{}]", kDofNames[dof], unit), {}};
  if (has_truth) upper.series.push_back(truth);
  upper.series.push_back(est);
  upper.series.push_back(lo);
  upper.series.push_back(hi);
  io::Panel lower{"measurements of the vision system, in the world frame", "t [s]",
                  fmt::format("{} [{}]", kDofNames[dof], unit), {meas}};
  f.panels = {upper, lower};
  io::save_png(f, path);
}

nlohmann::json stats_json(const TrackStats& s, const TrackRunParams& p) {
  nlohmann::json j;
  j["counts"] = {{"detections", s.detections}, {"fused", s.fused}, {"pending_track_start", s.pending}, {"rejected_outlier", s.rejected_outlier},
                 {"rejected_other", s.rejected_other}, {"reinitialized", s.reinitialized},
                 {"yaw_symmetry_flips", s.yaw_flips}};
  j["nis_mean"] = s.nis_mean;
  j["nis_dof"] = 6;
  if (!s.has_truth) return j;
  j["nees_mean"] = s.nees_mean;
  j["measurement_nees_mean"] = s.meas_nees_mean;
  j["measurement_variance_ratio"] = s.meas_variance_ratio;
  j["measurement_variance_ratio_note"] = "per DOF x..yaw, mean of e_j^2 / R_jj of the measurements vs truth (1 = right)";
  j["measurement_nees_note"] = "mean of e^T R^-1 e of the measurements vs truth (6 = stated covariance right)";
  j["nees_dof"] = 6;
  j["tracking_rows"] = s.n_est_tracking;
  j["posterior_note"] = "posterior_at_detections: the filter right after fusing each detection, at the detection's "
                        "own time (known latency_s later; the latency-free figure, vs the measurement_fused RMSE)";
  j["tracking_rows_note"] = "rows with a fused detection in the last 0.25 s and no gap > 0.5 s between fused detections "
                            "in the last 1 s (latency counted): bursts and the recovery just after them are left out";
  j["nees_note"] = "6-D pose NEES (x, y, z, roll, pitch, yaw) at every row after the start-up";
  for (int d = 0; d < kDofs; ++d)
    j["rmse"][kDofNames[d]] = {{"measurement", s.rmse_meas[d]}, {"measurement_fused", s.rmse_meas_fused[d]},
                               {"estimate", s.rmse_est[d]}, {"estimate_at_fused_rows", s.rmse_est_fused[d]},
                               {"estimate_at_tracking_rows", s.rmse_est_tracking[d]},
                               {"posterior_at_detections", s.rmse_post[d]},
                               {"unit", is_angle_dof(d) ? "rad" : "m"}};
  nlohmann::json pr;
  pr["horizons_s"] = p.horizons_s;
  for (int d = 0; d < kDofs; ++d) {
    std::vector<double> v;
    for (std::size_t h = 0; h < p.horizons_s.size(); ++h) v.push_back(s.pred_rmse[h][d]);
    pr[kDofNames[d]] = v;
  }
  pr["vz"] = s.pred_rmse_vz;
  j["prediction_rmse"] = pr;
  return j;
}

/// Indices of `wanted` horizons within the run's horizon grid.
TrackStats select_horizons(const TrackStats& s, const std::vector<double>& grid, const std::vector<double>& wanted) {
  TrackStats o = s;
  o.pred_rmse.clear();
  o.pred_rmse_vz.clear();
  o.pred_n.clear();
  for (double w : wanted) {
    const auto it = std::find_if(grid.begin(), grid.end(), [&](double g) { return std::abs(g - w) < 1e-9; });
    const std::size_t k = static_cast<std::size_t>(it - grid.begin());
    o.pred_rmse.push_back(s.pred_rmse[k]);
    o.pred_rmse_vz.push_back(s.pred_rmse_vz[k]);
    o.pred_n.push_back(s.pred_n[k]);
  }
  return o;
}

void save_prediction_plot(const std::vector<double>& grid, const TrackStats& poly, const TrackStats& harm,
                          const TrackRunParams& p, const std::filesystem::path& path) {
  io::Figure f;
  f.title = "Deck prediction error vs horizon (log10 of RMSE / motion std; 0 = predicting the mean)";
  for (int d : {2, 4, 3}) {
    io::Panel panel{fmt::format("{} of T_W_D", kDofNames[d]), "horizon [s]", "log10(RMSE / std)", {}};
    for (const auto* s : {&poly, &harm}) {
      io::Series ser{s == &poly ? "poly5 (paper)" : "harmonic", {}, {}, "linespoints",
                     s == &poly ? "#d62728" : "#1f4fd8", 1.5};
      for (std::size_t h = 0; h < grid.size(); ++h) {
        const double v = s->pred_rmse[h][d] / p.tracker.motion.sigma[d];
        if (!(v > 0.0)) continue;
        ser.x.push_back(grid[h]);
        ser.y.push_back(std::log10(v));
      }
      panel.series.push_back(ser);
    }
    f.panels.push_back(panel);
  }
  io::save_png(f, path);
}

// ---- the command -------------------------------------------------------------------------------

struct TrackOptions {
  CommonOptions common;
  std::string measurements;
  std::string scenario;
  std::string model;
  bool no_plots = false;
  bool seed_given = false;  ///< --seed on the command line overrides a scenario's seed
};

struct Inputs {
  std::vector<TrackInput> rows;
  std::string source;
  std::optional<Table> simulated;  // the measurements file of a scenario
  std::size_t detector_misses = 0;  // rendered frames in which the detector found nothing
};

Inputs simulate(const ScenarioParams& s, const TrackRunParams& p, std::uint64_t seed, bool quiet) {
  const DeckTrajectory truth = s.truth_source == "platform" ? platform_deck_motion(s, quiet)
                               : s.truth_source == "sea"    ? sea_deck_motion(s)
                                                            : sinusoid_deck_motion(s.truth, s.duration_s, s.rate_hz, seed);
  MeasurementSimParams sim = s.sim;
  if (s.measurements == "rendered") {
    // The detector makes its own errors: no injected outliers or yaw flips on rendered frames.
    sim.outlier_fraction = 0.0;
    sim.yaw_flip_probability = 0.0;
  }
  const auto frames = simulate_measurements(truth, p.T_H_C, sim, seed);
  Inputs in;
  std::string meas = "simulated detector noise model (not rendered images)";
  if (s.measurements == "rendered") {
    std::size_t misses = 0;
    in.rows = rendered_measurements(frames, s, p.T_H_C, seed, quiet, misses);
    in.simulated = inputs_to_table(in.rows);
    in.detector_misses = misses;
    meas = fmt::format("rendered frames (render stage, {:.2f} m helipad, read noise {} DN, shot noise {} DN) measured by "
                       "the vision stage's detector with its pose covariance", s.helipad_size_m,
                       s.effects.read_noise_dn, s.effects.shot_noise_dn);
  } else {
    in.simulated = frames_to_table(frames);
    in.rows = read_track_inputs(*in.simulated, "simulated measurements");
  }
  const std::string sea_case = fmt::format(
      "FFG-7, sea state {}, beta {:.0f} deg (direction waves come from, relative to the bow; 0 = following seas), "
      "{:.1f} kn, {} model", s.sea.sea_state, s.sea.wave_dir_rad * 180.0 / std::numbers::pi,
      s.sea.speed_m_s / sea::kKnot, sea::to_string(s.sea.model));
  if (s.truth_source == "platform")
    in.source = fmt::format("simulation: sea-stage deck motion ({}) through the platform stage (scaled {:.4g} / {:.4g}, "
                            "nearest pose, IK, volts filter; truth = achieved platform pose); {}",
                            sea_case, s.scale_position, s.scale_angle, meas);
  else if (s.truth_source == "sea")
    in.source = fmt::format("simulation: sea-stage deck motion ({}) scaled by {:.4g} / {:.4g}; {}", sea_case,
                            s.scale_position, s.scale_angle, meas);
  else
    in.source = "simulation: sum-of-sinusoids deck truth; " + meas;
  return in;
}

nlohmann::json run_and_write(const Inputs& in, TrackRunParams p, const std::filesystem::path& out, bool quiet,
                             bool plots) {
  io::ensure_directory(out);
  const std::vector<double> table_h = p.horizons_s;
  // The run predicts on a 0.5 s grid up to 10 s (for the plot) plus the table's horizons.
  std::vector<double> grid;
  for (int k = 1; k <= 20; ++k) grid.push_back(0.5 * k);
  for (double h : table_h)
    if (std::none_of(grid.begin(), grid.end(), [&](double g) { return std::abs(g - h) < 1e-9; })) grid.push_back(h);
  std::sort(grid.begin(), grid.end());
  p.horizons_s = grid;

  const bool has_truth = std::any_of(in.rows.begin(), in.rows.end(), [](const auto& r) { return r.has_truth; });
  std::array<TrackRun, 2> runs;
  std::array<TrackStats, 2> stats;
  for (int m = 0; m < 2; ++m) {
    TrackRunParams pm = p;
    pm.tracker.model = m == 0 ? ModelKind::poly5 : ModelKind::harmonic;
    io::Progress progress(fmt::format("track ({})", to_string(pm.tracker.model)), in.rows.size(), !quiet);
    runs[m] = run_track(in.rows, pm, [&](std::size_t k) { progress.update(k); });
    progress.finish();
    stats[m] = track_stats(in.rows, runs[m], pm);
  }
  const int sel = p.tracker.model == ModelKind::poly5 ? 0 : 1;
  const TrackRun& run = runs[sel];

  io::write_csv(out / "track.csv", track_table(in.rows, run, has_truth));
  io::write_csv(out / "quiescence.csv", quiescence_table(run));
  io::write_csv(out / "updates.csv", updates_table(run));
  if (in.simulated) io::write_csv(out / "measurements.csv", *in.simulated);

  nlohmann::json summary;
  summary["model"] = run.model;
  summary["input"] = in.source;
  summary["rows"] = in.rows.size();
  if (in.simulated && in.detector_misses) summary["detector_misses"] = in.detector_misses;
  summary["duration_s"] = in.rows.back().t - in.rows.front().t;
  summary["latency_s"] = p.latency_s;
  summary["gate_threshold"] = run.gate_threshold;
  summary["gate_probability"] = p.tracker.filter.gate_probability;
  {
    // The harmonic model's oscillators as used (fitted to the sea spectrum, configured or default).
    const HarmonicModel hm(p.tracker.motion, p.tracker.harmonic);
    nlohmann::json osc;
    for (int j = 0; j < kDofs; ++j) {
      std::vector<double> fq, z, v;
      for (int k = 0; k < HarmonicModel::kOsc; ++k) {
        fq.push_back(hm.frequencies_hz(j)[k]);
        z.push_back(hm.damping_ratio(j, k));
        v.push_back(hm.variance_share(j, k));
      }
      osc[kDofNames[j]] = {{"frequency_hz", fq}, {"damping_ratio", z}, {"variance_share", v}};
    }
    summary["harmonic_oscillators"] = osc;
    const Poly5Model pm(p.tracker.motion, p.tracker.poly5);
    std::vector<double> q;
    for (int j = 0; j < kDofs; ++j) q.push_back(pm.psd(j));
    summary["poly5_psd"] = q;
    summary["poly5_frequency_hz"] = p.tracker.poly5.frequency_hz;
  }
  summary["motion_prior"] = {{"sigma", p.tracker.motion.sigma}, {"peak_frequency_hz", p.tracker.motion.peak_frequency_hz},
                             {"peak_frequency_hz_dof", p.tracker.motion.peak_frequency_hz_dof}};
  TrackRunParams p_table = p;
  p_table.horizons_s = table_h;
  summary.update(stats_json(select_horizons(stats[sel], grid, table_h), p_table));
  for (int m = 0; m < 2; ++m)  // the same figures for both models on the same input
    summary["both_models"][m == 0 ? "poly5" : "harmonic"] = stats_json(select_horizons(stats[m], grid, table_h), p_table);
  std::size_t quiet_rows = 0, q_rows = 0;
  for (const auto& r : run.rows)
    if (r.has_quiescence) {
      ++q_rows;
      quiet_rows += r.quiescence.quiescent_now ? 1 : 0;
    }
  summary["quiescent_fraction"] = q_rows ? static_cast<double>(quiet_rows) / q_rows : 0.0;
  summary["quiescence_limits"] = {{"max_roll_rad", p.quiescence.max_roll_rad},
                                  {"max_pitch_rad", p.quiescence.max_pitch_rad},
                                  {"max_vertical_speed_m_s", p.quiescence.max_vertical_speed_m_s},
                                  {"sigma_margin", p.quiescence.sigma_margin},
                                  {"source", "STANAG 4154 RMS limits used as instantaneous limits (project choice)"}};
  if (plots) {
    for (int d = 0; d < kDofs; ++d)
      save_fig30(in.rows, run, has_truth, d, out / fmt::format("fig30_{}.png", kDofNames[d]));
    if (has_truth) save_prediction_plot(grid, stats[0], stats[1], p, out / "prediction_error.png");
  }
  io::write_json_file(out / "summary.json", summary);
  return summary;
}

void print_human(const nlohmann::json& s, bool quiet) {
  if (quiet) return;
  say(false, fmt::format("track: model {}, {} rows, {} detections: {} fused, {} rejected as outliers (gate {:.2f})",
                         s["model"].get<std::string>(), s["rows"].get<std::size_t>(),
                         s["counts"]["detections"].get<std::size_t>(), s["counts"]["fused"].get<std::size_t>(),
                         s["counts"]["rejected_outlier"].get<std::size_t>(), s["gate_threshold"].get<double>()));
  if (!s.contains("rmse")) return;
  for (const char* d : kDofNames) {
    const auto& r = s["rmse"][d];
    const bool ang = r["unit"] == "rad";
    const double k = ang ? kRadToDeg : 1000.0;
    const char* u = ang ? "deg" : "mm";
    say(false, fmt::format("  {:<5} RMSE measurement {:7.3f} {} (fused ones {:7.3f})  estimate {:7.3f} {} (at fused "
                           "rows {:7.3f}, tracking rows {:7.3f}; posterior at detections {:7.3f})", d, k * r["measurement"].get<double>(), u,
                           k * r["measurement_fused"].get<double>(), k * r["estimate"].get<double>(), u,
                           k * r["estimate_at_fused_rows"].get<double>(), k * r["estimate_at_tracking_rows"].get<double>(),
                           k * r["posterior_at_detections"].get<double>()));
  }
  say(false, fmt::format("  NEES mean {:.2f} (6-D pose, expected 6), NIS mean {:.2f} (expected 6)",
                         s["nees_mean"].get<double>(), s["nis_mean"].get<double>()));
}

int run_cmd(const TrackOptions& o) {
  if (o.measurements.empty() == o.scenario.empty())
    throw InputError("give exactly one of --measurements FILE.csv or --scenario FILE.yaml");
  TrackRunParams p;
  ScenarioParams sc;
  std::uint64_t seed = o.common.seed;
  if (!o.common.config_path.empty()) {
    auto cfg = io::YamlMap::load_file(o.common.config_path);
    read_tracking_config(cfg, p);
    cfg.finish();
  }
  if (!o.scenario.empty()) {
    auto cfg = io::YamlMap::load_file(o.scenario);
    read_scenario(cfg, sc, seed);
    if (o.seed_given) seed = o.common.seed;
    sc.sea.seed = seed;
    if (sc.truth_source != "sinusoids" && sc.prior_from_sea_state) {
      prior_from_sea_state(sc, p.tracker.motion);
      if (sc.spectrum_fit) harmonic_from_sea_spectrum(sc, p.tracker.harmonic, p.tracker.poly5);
    }
    read_tracking_config(cfg, p);  // an explicit motion: section overrides the sea-state prior
    cfg.finish();
  }
  if (!o.model.empty()) p.tracker.model = parse_model_kind(o.model, "--model");
  p.check();
  Inputs in;
  if (!o.measurements.empty()) {
    const Table t = io::read_csv(o.measurements);
    in.rows = read_track_inputs(t, o.measurements);
    in.source = o.measurements;
  } else {
    in = simulate(sc, p, seed, o.common.quiet || o.common.json);
  }
  const bool quiet = o.common.quiet || o.common.json;
  const auto summary = run_and_write(in, p, o.common.out_dir, quiet, !o.no_plots);
  print_human(summary, quiet);
  say(quiet, fmt::format("track: wrote {}", o.common.out_dir));
  if (o.common.json) std::printf("%s\n", summary.dump(2).c_str());
  return 0;
}

const bool registered_cmd = register_command(Command{
    "track", "track the deck pose T_W_D from camera detections and the helicopter pose (EKF, prediction)", 50,
    [](CLI::App& sub) {
      auto o = std::make_shared<TrackOptions>();
      add_common_options(sub, o->common);
      sub.add_option("--measurements", o->measurements, "tracking file (CSV, spec/conventions.md 'Deck tracking files')");
      sub.add_option("--scenario", o->scenario, "scenario YAML: simulate the deck and the measurements, then track");
      sub.add_option("--model", o->model, "motion model: poly5 (the paper's) or harmonic")
          ->check(CLI::IsMember({"poly5", "harmonic"}));
      sub.add_flag("--no-plots", o->no_plots, "skip the PNG figures");
      CLI::App* subp = &sub;
      return [o, subp] {
        o->seed_given = subp->count("--seed") > 0;
        return run_cmd(*o);
      };
    }});

const bool registered_demo = register_demo_step(DemoStep{50, "track", [](const DemoContext& ctx) {
  // The default scenario is data/estimation/default_scenario.yaml (the same as
  // `shipland track --scenario data/estimation/default_scenario.yaml`), with the demo's seed.
  TrackRunParams p;
  ScenarioParams sc;
  std::uint64_t seed = ctx.seed;
  auto cfg = io::YamlMap::load_file(std::filesystem::path(data_dir()) / "estimation" / "default_scenario.yaml");
  read_scenario(cfg, sc, seed);
  sc.sea.seed = ctx.seed;
  if (sc.truth_source != "sinusoids" && sc.prior_from_sea_state) {
    prior_from_sea_state(sc, p.tracker.motion);
    if (sc.spectrum_fit) harmonic_from_sea_spectrum(sc, p.tracker.harmonic, p.tracker.poly5);
  }
  read_tracking_config(cfg, p);
  cfg.finish();
  p.check();
  const Inputs in = simulate(sc, p, ctx.seed, ctx.quiet);
  const auto summary = run_and_write(in, p, ctx.out / "track", ctx.quiet, true);
  if (ctx.summary) (*ctx.summary)["track"] = summary;
}});

}  // namespace
}  // namespace shipland::app
