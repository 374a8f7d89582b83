# The default `shipland track` scenario (what `shipland demo` runs, step "track"): the whole chain
# sea -> platform -> render -> detect -> filter for the paper's motion-platform case (FFG-7 frigate, sea
# state 6, waves at 60 deg, scaled 1/90 in position and 1/3 in angle, the achieved platform pose as the
# truth: the paper's figure 30 case), seen from 1 m by the paper's camera (19 cm helipad).
# Values are configuration (estimates) except detector_covariance_scale, which was measured (see
# docs/estimation.md). Units: SI (m, s, rad, Hz) except the sea stage's wave_dir_deg and speed_kn.
scenario:
  duration_s: 120
  rate_hz: 20
  seed: 1
  measurements: rendered       # render stage image -> vision stage detector; "simulated" = noise model below
  helipad_size_m: 0.19
  effects:                     # sensor noise on the rendered frames (render stage EffectParams)
    read_noise_dn: 2.0
    shot_noise_dn: 3.0
  truth:
    source: platform           # sea -> platform stage (achieved pose); "sea" = scaled deck motion; "sinusoids"
    sea:
      sea_state: 6
      wave_dir_deg: 60         # direction the waves come from, relative to the bow (0 = following seas)
      speed_kn: 0
      model: spectral
    scale_position: 0.0111111  # the paper's platform scaling (1/90 positions, 1/3 angles) about the mean
    scale_angle: 0.333333
    prior_from_sea_state: true # tracker motion prior (sigma, peak frequency per DOF) from the response spectrum
    spectrum_fit:              # harmonic oscillators fitted to the Welch PSD of an independent sea realisation
      enabled: true
      seed: 1000003            # the calibration realisation's own seed (never the scenario's)
      duration_s: 1800
      bandwidth_factor: 0.43   # tuned on held-out seeds 2-8 (docs/estimation.md "Tuning"), not on seed 1
      poly5_mean_frequency: true  # poly5's q from the spectrum's mean frequency per DOF (not the peak)
  sim:                         # helicopter and (for measurements: simulated) detector noise model
    camera_height_m: 1.0
    hover_drift_m: 0.01
    heli_sigma_pos_m: 0.001
    heli_sigma_ang_rad: 0.001
    detector_sigma_pos_m: 0.002   # detector noise at 1 m (estimate until the vision stage measures it)
    detector_sigma_ang_rad: 0.01
    reference_range_m: 1.0
    p_missing: 0.2
    burst_interval_s: 30
    burst_length_s: 2
    outlier_fraction: 0.02      # simulated measurements only (rendered frames: the detector's own errors)
    outlier_pos_m: 0.2
    outlier_ang_rad: 0.35
    yaw_flip_probability: 0.1   # the H's 180 deg symmetry (simulated measurements only)
model: harmonic                 # beyond the paper (bridges the 2 s bursts); poly5 = the paper's model
poly5:
  psd_factor: 3                 # with the spectrum's mean frequency; tuned on held-out seeds 2-8 (sweep 1-10)
filter:
  gate_probability: 0.999999    # chi^2_6 gate 35.9 (tuned on held-out seeds 2-8: the 0.999 gate rejected good
                                # detections after bursts and restarted the track; gross outliers still fail it)
measurement:
  heli_sigma_pos_m: 0.001
  heli_sigma_ang_rad: 0.001
  latency_s: 0.05
  detector_covariance_scale: 2.0  # measured: e^T R^-1 e of the detections vs truth is 9.6 at scale 1
  # Per-DOF calibration of the world covariance (x y z roll pitch yaw), an estimate: the mean e_j^2/R_jj
  # of the detections vs truth on held-out seeds 2-8 (summary.json measurement_variance_ratio).
  world_variance_scale: [0.99, 1.01, 0.96, 1.17, 1.12, 1.34]
