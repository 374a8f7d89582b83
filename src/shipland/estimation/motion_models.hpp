#pragma once
// Per-DOF motion models of the deck pose T_W_D (x, y, z in m; roll, pitch, yaw in rad), each a
// linear SDE  dx/dt = A x + G w  with scalar white noise w of power spectral density q, discretised
// exactly for any time step: Phi = exp(A dt), Q = int_0^dt Phi(s) G q G^T Phi(s)^T ds.
//
//  * Poly5Model: the paper's model d^5 x_i / dt^5 = 0 (seed, eq. 6) made stochastic (white noise on
//    the fifth derivative, "white-noise crackle"). Per DOF the state is [x, x', x'', x''', x''''];
//    Phi and Q in closed form (reference §4.3): Phi_ij = dt^(j-i)/(j-i)!,
//    Q_ij = q dt^(9-i-j) / ((4-i)! (4-j)! (9-i-j)).
//  * HarmonicModel: beyond the paper, built for prediction. Per DOF, a mean b (random walk) plus
//    kOscillators damped oscillators p_k'' = -w_k^2 p_k - 2 zeta w_k p_k' + w_k(t); the measured DOF
//    is b + sum_k p_k. State [b, p_1, p_1', p_2, p_2', p_3, p_3']. Phi of an oscillator in closed
//    form, its Q by Van Loan's matrix exponential (exact up to double rounding).
#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace shipland::estimation {

inline constexpr int kDofs = 6;  ///< x, y, z, roll, pitch, yaw of T_W_D
inline constexpr std::array<const char*, kDofs> kDofNames{"x", "y", "z", "roll", "pitch", "yaw"};
inline bool is_angle_dof(int dof) { return dof >= 3; }

/// What the models assume about the deck's motion, per DOF. The defaults describe the paper's
/// motion-platform case (FFG-7, sea state 6 scaled by 1/90 in position and 1/3 in angle); they are
/// configuration (an estimate), not measured values.
struct DeckMotionPrior {
  /// Standard deviation of each DOF's motion about its mean (m for x, y, z; rad for the angles).
  std::array<double, kDofs> sigma{0.004, 0.006, 0.012, 0.035, 0.012, 0.006};
  /// Dominant frequency of the motion (Hz). The paper's ships move at 0.07-0.13 Hz.
  double peak_frequency_hz = 0.10;
  /// Per-DOF dominant frequency (Hz), e.g. from the sea state's response spectrum; 0 = use
  /// peak_frequency_hz.
  std::array<double, kDofs> peak_frequency_hz_dof{0, 0, 0, 0, 0, 0};
  double peak_hz(int dof) const { return peak_frequency_hz_dof[dof] > 0.0 ? peak_frequency_hz_dof[dof] : peak_frequency_hz; }
  /// Throws InputError naming the parameter unless every value is positive and finite.
  void check() const;
};

/// The paper's polynomial model.
struct Poly5Params {
  /// Noise PSD on the 5th derivative, per DOF, q_i = psd_factor * sigma_i^2 * (2 pi f_i)^9 (f_i the
  /// peak frequency or frequency_hz[i])
  /// (units m^2/s^9 or rad^2/s^9) unless psd_override[i] > 0. Dimensionless factor, default tuned
  /// for filtering at 20 Hz on narrow-band deck motion (configuration, see docs/estimation.md:
  /// the sweep there gives the lowest estimate RMSE and NEES ~ 6 near 5).
  double psd_factor = 5.0;
  std::array<double, kDofs> psd_override{0, 0, 0, 0, 0, 0};
  /// Per-DOF frequency f_i (Hz) in q_i instead of the prior's peak frequency; 0 = the peak. `track
  /// --scenario` sets it to the mean frequency (first spectral moment / variance) of the sea
  /// state's spectrum of that DOF, so that q follows the spectrum's width, not only its peak.
  std::array<double, kDofs> frequency_hz{0, 0, 0, 0, 0, 0};
  void check() const;
};

struct HarmonicParams {
  static constexpr int kOscillators = 3;
  /// Oscillator frequencies as ratios of the peak frequency (default 0.7, 1.0, 1.3: with a 0.10 Hz
  /// peak they span the paper's 0.07-0.13 Hz band). Used unless frequencies_hz[dof][k] > 0.
  std::array<double, kOscillators> frequency_ratios{0.7, 1.0, 1.3};
  /// Explicit frequencies (Hz) per DOF and oscillator; 0 = from the peak frequency and the ratios.
  std::array<std::array<double, kOscillators>, kDofs> frequencies_hz{};
  /// Damping ratio of every oscillator (dimensionless, 0 < zeta < 1) unless damping_ratios[dof][k] > 0.
  double damping_ratio = 0.05;
  /// Per DOF and oscillator damping ratio (0 = damping_ratio), e.g. from fit_oscillators().
  std::array<std::array<double, kOscillators>, kDofs> damping_ratios{};
  /// Per DOF, the share of the DOF's variance sigma_i^2 carried by each oscillator (>= 0, normalised
  /// to sum 1; all 0 = equal shares), e.g. from fit_oscillators().
  std::array<std::array<double, kOscillators>, kDofs> variance_shares{};
  /// Random-walk PSD of each DOF's mean, as a fraction of sigma_i^2 per second (1/s).
  double bias_psd_factor = 1e-4;
  /// Online frequency estimation (AR(2) fit on the filtered motion of each DOF); the oscillators
  /// are re-centred on the estimated frequency with the same ratios.
  bool estimate_frequency = false;
  double frequency_window_s = 60.0;      ///< length of the fitted history (s)
  double frequency_update_s = 10.0;      ///< how often the frequencies are re-estimated (s)
  double frequency_min_hz = 0.04;        ///< estimates are clamped into [min, max] (Hz)
  double frequency_max_hz = 0.40;
  void check() const;
};

/// Oscillators that reproduce a measured or modelled power spectral density of one DOF (beyond the
/// paper). The spectrum is cut into kOscillators bands of equal variance; each band gets one
/// oscillator at its variance-weighted mean frequency f_k, carrying the band's variance, with damping
/// zeta_k = bandwidth_factor * s_k / f_k (s_k the band's spectral standard deviation: for a flat band
/// of width w and bandwidth_factor sqrt(3) the oscillator's half-power bandwidth 2 zeta f is w),
/// clamped into [zeta_min, zeta_max].
struct OscillatorFit {
  std::array<double, HarmonicParams::kOscillators> frequency_hz{};
  std::array<double, HarmonicParams::kOscillators> damping_ratio{};
  std::array<double, HarmonicParams::kOscillators> variance_share{};
  double variance = 0.0;  ///< total variance of the spectrum (units^2)
  double mean_frequency_hz = 0.0;  ///< first spectral moment / variance (Hz)
};
/// `freq_hz` increasing, `psd` one-sided (units^2/Hz) at those frequencies (>= 0, not all 0); the
/// variance is integrated with the trapezoidal rule. Throws InputError on bad input.
OscillatorFit fit_oscillators(const std::vector<double>& freq_hz, const std::vector<double>& psd,
                              double bandwidth_factor = 1.7320508075688772, double zeta_min = 0.02,
                              double zeta_max = 0.5);

/// Closed-form discretisation of the poly5 chain for PSD q and step dt >= 0.
void poly5_discretize(double dt, double q, Eigen::Matrix<double, 5, 5>& Phi, Eigen::Matrix<double, 5, 5>& Q);

/// Exact discretisation of one damped oscillator (omega rad/s, zeta, PSD q on the acceleration).
void oscillator_discretize(double dt, double omega_rad_s, double zeta, double q, Eigen::Matrix2d& Phi,
                           Eigen::Matrix2d& Q);

/// Stationary covariance of one damped oscillator: diag(q / (4 zeta w^3), q / (4 zeta w)).
Eigen::Matrix2d oscillator_stationary_covariance(double omega_rad_s, double zeta, double q);

class Poly5Model {
 public:
  static constexpr int kStates = 5;
  using Mat = Eigen::Matrix<double, kStates, kStates>;
  using Vec = Eigen::Matrix<double, kStates, 1>;
  using Row = Eigen::Matrix<double, 1, kStates>;

  Poly5Model(const DeckMotionPrior& prior, const Poly5Params& params);
  static const char* name() { return "poly5"; }
  void discretize(int dof, double dt, Mat& Phi, Mat& Q) const;
  Row position_row(int) const { return Row::Unit(0); }
  Row velocity_row(int) const { return Row::Unit(1); }
  /// Prior for the DOF before its first measurement: mean at `position` (variance
  /// `position_var`), derivatives 0 with sigma_i (2 pi f)^k.
  void prior(int dof, double position, double position_var, Vec& x, Mat& P) const;
  /// Index of the state that carries the DOF's mean angle (wrapped to (-pi, pi]).
  static constexpr int kMeanState = 0;
  double psd(int dof) const { return q_[dof]; }
  int version() const { return 0; }

 private:
  DeckMotionPrior prior_;
  std::array<double, kDofs> q_{};
};

class HarmonicModel {
 public:
  static constexpr int kOsc = HarmonicParams::kOscillators;
  static constexpr int kStates = 1 + 2 * kOsc;
  using Mat = Eigen::Matrix<double, kStates, kStates>;
  using Vec = Eigen::Matrix<double, kStates, 1>;
  using Row = Eigen::Matrix<double, 1, kStates>;

  HarmonicModel(const DeckMotionPrior& prior, const HarmonicParams& params);
  static const char* name() { return "harmonic"; }
  void discretize(int dof, double dt, Mat& Phi, Mat& Q) const;
  Row position_row(int) const;
  Row velocity_row(int) const;
  void prior(int dof, double position, double position_var, Vec& x, Mat& P) const;
  static constexpr int kMeanState = 0;

  /// Oscillator frequencies of a DOF (Hz).
  const std::array<double, kOsc>& frequencies_hz(int dof) const { return freq_hz_[dof]; }
  double damping_ratio(int dof, int k) const { return zeta_[dof][k]; }
  double variance_share(int dof, int k) const { return share_[dof][k]; }
  /// Re-centres a DOF's oscillators on `peak_hz` with the configured ratios (clamped into the
  /// configured range); bumps version() so cached transition matrices are recomputed.
  void set_peak_frequency(int dof, double peak_hz);
  double oscillator_psd(int dof, int k) const { return q_[dof][k]; }
  int version() const { return version_; }
  const HarmonicParams& params() const { return params_; }

 private:
  void set_psd(int dof);
  DeckMotionPrior prior_;
  HarmonicParams params_;
  std::array<std::array<double, kOsc>, kDofs> freq_hz_{};
  std::array<std::array<double, kOsc>, kDofs> q_{};
  std::array<std::array<double, kOsc>, kDofs> zeta_{};
  std::array<std::array<double, kOsc>, kDofs> share_{};
  std::array<double, kDofs> bias_q_{};
  int version_ = 0;
};

}  // namespace shipland::estimation
