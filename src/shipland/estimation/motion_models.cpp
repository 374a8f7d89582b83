#include "shipland/estimation/motion_models.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <fmt/format.h>
#include <unsupported/Eigen/MatrixFunctions>

#include "shipland/core/error.hpp"

namespace shipland::estimation {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

void require_positive(double v, const std::string& name) {
  if (!(v > 0.0) || !std::isfinite(v))
    throw InputError(fmt::format("{}: expected a positive finite number, got {}", name, v));
}

double factorial(int n) {
  double f = 1.0;
  for (int i = 2; i <= n; ++i) f *= i;
  return f;
}

}  // namespace

void DeckMotionPrior::check() const {
  for (int i = 0; i < kDofs; ++i) require_positive(sigma[i], fmt::format("motion.sigma.{}", kDofNames[i]));
  require_positive(peak_frequency_hz, "motion.peak_frequency_hz");
  for (int i = 0; i < kDofs; ++i)
    if (!(peak_frequency_hz_dof[i] >= 0.0) || !std::isfinite(peak_frequency_hz_dof[i]))
      throw InputError(fmt::format("motion.peak_frequency_hz_dof.{}: expected >= 0 (0 = the common peak), got {}",
                                   kDofNames[i], peak_frequency_hz_dof[i]));
}

void Poly5Params::check() const {
  require_positive(psd_factor, "poly5.psd_factor");
  for (int i = 0; i < kDofs; ++i)
    if (!(psd_override[i] >= 0.0) || !std::isfinite(psd_override[i]))
      throw InputError(fmt::format("poly5.psd_override.{}: expected >= 0, got {}", kDofNames[i], psd_override[i]));
  for (int i = 0; i < kDofs; ++i)
    if (!(frequency_hz[i] >= 0.0) || !std::isfinite(frequency_hz[i]))
      throw InputError(fmt::format("poly5.frequency_hz.{}: expected >= 0 (0 = the peak), got {}", kDofNames[i],
                                   frequency_hz[i]));
}

void HarmonicParams::check() const {
  for (int k = 0; k < kOscillators; ++k) require_positive(frequency_ratios[k], fmt::format("harmonic.frequency_ratios[{}]", k));
  for (int i = 0; i < kDofs; ++i)
    for (int k = 0; k < kOscillators; ++k)
      if (!(frequencies_hz[i][k] >= 0.0) || !std::isfinite(frequencies_hz[i][k]))
        throw InputError(fmt::format("harmonic.frequencies_hz.{}[{}]: expected >= 0 (0 = from the peak), got {}",
                                     kDofNames[i], k, frequencies_hz[i][k]));
  if (!(damping_ratio > 0.0 && damping_ratio < 1.0))
    throw InputError(fmt::format("harmonic.damping_ratio: expected 0 < zeta < 1, got {}", damping_ratio));
  for (int i = 0; i < kDofs; ++i) {
    double sum = 0.0;
    for (int k = 0; k < kOscillators; ++k) {
      const double z = damping_ratios[i][k], v = variance_shares[i][k];
      if (!(z >= 0.0 && z < 1.0))
        throw InputError(fmt::format("harmonic.damping_ratios.{}[{}]: expected 0 <= zeta < 1 (0 = damping_ratio), got {}",
                                     kDofNames[i], k, z));
      if (!(v >= 0.0) || !std::isfinite(v))
        throw InputError(fmt::format("harmonic.variance_shares.{}[{}]: expected >= 0, got {}", kDofNames[i], k, v));
      sum += v;
    }
    if (!std::isfinite(sum)) throw InputError(fmt::format("harmonic.variance_shares.{}: not finite", kDofNames[i]));
  }
  require_positive(bias_psd_factor, "harmonic.bias_psd_factor");
  require_positive(frequency_window_s, "harmonic.frequency_window_s");
  require_positive(frequency_update_s, "harmonic.frequency_update_s");
  require_positive(frequency_min_hz, "harmonic.frequency_min_hz");
  if (!(frequency_max_hz > frequency_min_hz))
    throw InputError(fmt::format("harmonic.frequency_max_hz: expected > frequency_min_hz ({}), got {}",
                                 frequency_min_hz, frequency_max_hz));
}

void poly5_discretize(double dt, double q, Eigen::Matrix<double, 5, 5>& Phi, Eigen::Matrix<double, 5, 5>& Q) {
  // Powers dt^0 .. dt^9.
  std::array<double, 10> p{};
  p[0] = 1.0;
  for (int k = 1; k < 10; ++k) p[k] = p[k - 1] * dt;
  Phi.setZero();
  for (int i = 0; i < 5; ++i)
    for (int j = i; j < 5; ++j) Phi(i, j) = p[j - i] / factorial(j - i);
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) {
      const int e = 9 - i - j;
      Q(i, j) = q * p[e] / (factorial(4 - i) * factorial(4 - j) * e);
    }
}

void oscillator_discretize(double dt, double w, double zeta, double q, Eigen::Matrix2d& Phi, Eigen::Matrix2d& Q) {
  // Phi in closed form (underdamped): with a = zeta w, wd = w sqrt(1 - zeta^2),
  // Phi = e^{-a dt} [[c + a s/wd, s/wd], [-w^2 s/wd, c - a s/wd]].
  const double a = zeta * w, wd = w * std::sqrt(1.0 - zeta * zeta);
  const double e = std::exp(-a * dt), c = std::cos(wd * dt), s = std::sin(wd * dt);
  Phi << e * (c + a * s / wd), e * s / wd, -e * w * w * s / wd, e * (c - a * s / wd);
  // Q by Van Loan: exp([[-A, G q G^T], [0, A^T]] dt) = [[., F12], [0, F22]], Phi = F22^T, Q = Phi F12.
  Eigen::Matrix2d A;
  A << 0.0, 1.0, -w * w, -2.0 * zeta * w;
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  M.topLeftCorner<2, 2>() = -A * dt;
  M(1, 3) = q * dt;
  M.bottomRightCorner<2, 2>() = A.transpose() * dt;
  const Eigen::Matrix4d F = M.exp();
  Q = F.bottomRightCorner<2, 2>().transpose() * F.topRightCorner<2, 2>();
  Q = 0.5 * (Q + Q.transpose()).eval();
}

Eigen::Matrix2d oscillator_stationary_covariance(double w, double zeta, double q) {
  Eigen::Matrix2d P = Eigen::Matrix2d::Zero();
  P(0, 0) = q / (4.0 * zeta * w * w * w);
  P(1, 1) = q / (4.0 * zeta * w);
  return P;
}

OscillatorFit fit_oscillators(const std::vector<double>& f, const std::vector<double>& psd, double bandwidth_factor,
                              double zeta_min, double zeta_max) {
  constexpr int K = HarmonicParams::kOscillators;
  if (f.size() != psd.size() || f.size() < 2 * K + 1)
    throw InputError(fmt::format("fit_oscillators: expected matching frequency and PSD arrays of >= {} points, got {} "
                                 "and {}", 2 * K + 1, f.size(), psd.size()));
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (!(psd[i] >= 0.0) || !std::isfinite(psd[i]))
      throw InputError(fmt::format("fit_oscillators: psd[{}] = {}, expected >= 0", i, psd[i]));
    if (i > 0 && !(f[i] > f[i - 1]))
      throw InputError(fmt::format("fit_oscillators: frequencies must increase, f[{}] = {} after {}", i, f[i], f[i - 1]));
  }
  if (!(bandwidth_factor > 0.0) || !(zeta_min > 0.0 && zeta_max > zeta_min && zeta_max < 1.0))
    throw InputError(fmt::format("fit_oscillators: bad bandwidth_factor {} or zeta range [{}, {}]", bandwidth_factor,
                                 zeta_min, zeta_max));
  // Trapezoidal cells between successive points: variance, first and second moments of each cell,
  // with the cell's variance placed at its midpoint.
  const std::size_t n = f.size() - 1;
  std::vector<double> v(n), fm(n);
  double total = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    v[i] = 0.5 * (psd[i] + psd[i + 1]) * (f[i + 1] - f[i]);
    fm[i] = 0.5 * (f[i] + f[i + 1]);
    total += v[i];
  }
  if (!(total > 0.0)) throw InputError("fit_oscillators: the spectrum has no variance");
  OscillatorFit out;
  out.variance = total;
  double m1 = 0.0;
  for (std::size_t i = 0; i < n; ++i) m1 += v[i] * fm[i];
  out.mean_frequency_hz = m1 / total;
  // Walk the cells, splitting a cell's variance across a band edge in proportion.
  std::array<double, K> s0{}, s1{}, s2{};
  int band = 0;
  double acc = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    double left = v[i];
    while (left > 0.0) {
      const double edge = band < K - 1 ? total * (band + 1) / K : std::numeric_limits<double>::infinity();
      const double take = std::min(left, edge - acc);
      s0[band] += take;
      s1[band] += take * fm[i];
      s2[band] += take * fm[i] * fm[i];
      acc += take;
      left -= take;
      if (left > 1e-15 * total && band < K - 1) ++band;
      else break;
    }
  }
  for (int k = 0; k < K; ++k) {
    const double mean = s0[k] > 0.0 ? s1[k] / s0[k] : f.front();
    const double var = s0[k] > 0.0 ? std::max(0.0, s2[k] / s0[k] - mean * mean) : 0.0;
    out.frequency_hz[k] = std::max(mean, 1e-6);
    out.damping_ratio[k] = std::clamp(bandwidth_factor * std::sqrt(var) / out.frequency_hz[k], zeta_min, zeta_max);
    out.variance_share[k] = s0[k] / total;
  }
  return out;
}

// ---- Poly5Model --------------------------------------------------------------------------------

Poly5Model::Poly5Model(const DeckMotionPrior& prior, const Poly5Params& params) : prior_(prior) {
  prior.check();
  params.check();
  for (int i = 0; i < kDofs; ++i) {
    const double w = kTwoPi * (params.frequency_hz[i] > 0.0 ? params.frequency_hz[i] : prior.peak_hz(i));
    q_[i] = params.psd_override[i] > 0.0 ? params.psd_override[i]
                                         : params.psd_factor * prior.sigma[i] * prior.sigma[i] * std::pow(w, 9);
  }
}

void Poly5Model::discretize(int dof, double dt, Mat& Phi, Mat& Q) const { poly5_discretize(dt, q_[dof], Phi, Q); }

void Poly5Model::prior(int dof, double position, double position_var, Vec& x, Mat& P) const {
  const double w = kTwoPi * prior_.peak_hz(dof);
  x.setZero();
  x[0] = position;
  P.setZero();
  P(0, 0) = position_var;
  double s = prior_.sigma[dof];
  for (int k = 1; k < kStates; ++k) {
    s *= w;
    P(k, k) = s * s;
  }
}

// ---- HarmonicModel -----------------------------------------------------------------------------

HarmonicModel::HarmonicModel(const DeckMotionPrior& prior, const HarmonicParams& params)
    : prior_(prior), params_(params) {
  prior.check();
  params.check();
  for (int i = 0; i < kDofs; ++i) {
    double share_sum = 0.0;
    for (int k = 0; k < kOsc; ++k) share_sum += params.variance_shares[i][k];
    for (int k = 0; k < kOsc; ++k) {
      freq_hz_[i][k] = params.frequencies_hz[i][k] > 0.0 ? params.frequencies_hz[i][k]
                                                        : params.frequency_ratios[k] * prior.peak_hz(i);
      zeta_[i][k] = params.damping_ratios[i][k] > 0.0 ? params.damping_ratios[i][k] : params.damping_ratio;
      share_[i][k] = share_sum > 0.0 ? params.variance_shares[i][k] / share_sum : 1.0 / kOsc;
    }
    set_psd(i);
    bias_q_[i] = params.bias_psd_factor * prior.sigma[i] * prior.sigma[i];
  }
}

void HarmonicModel::set_psd(int dof) {
  // Oscillator k carries share_k of the DOF's variance sigma^2: q_k = 4 zeta_k w_k^3 sigma^2 share_k
  // (stationary variance q / (4 zeta w^3), reference §4.3).
  const double var = prior_.sigma[dof] * prior_.sigma[dof];
  for (int k = 0; k < kOsc; ++k) {
    const double w = kTwoPi * freq_hz_[dof][k];
    q_[dof][k] = 4.0 * zeta_[dof][k] * w * w * w * var * share_[dof][k];
  }
}

void HarmonicModel::set_peak_frequency(int dof, double peak_hz) {
  for (int k = 0; k < kOsc; ++k)
    freq_hz_[dof][k] = std::clamp(params_.frequency_ratios[k] * peak_hz, params_.frequency_min_hz, params_.frequency_max_hz);
  set_psd(dof);
  ++version_;
}

void HarmonicModel::discretize(int dof, double dt, Mat& Phi, Mat& Q) const {
  Phi.setZero();
  Q.setZero();
  Phi(0, 0) = 1.0;
  Q(0, 0) = bias_q_[dof] * dt;
  Eigen::Matrix2d Pk, Qk;
  for (int k = 0; k < kOsc; ++k) {
    oscillator_discretize(dt, kTwoPi * freq_hz_[dof][k], zeta_[dof][k], q_[dof][k], Pk, Qk);
    Phi.block<2, 2>(1 + 2 * k, 1 + 2 * k) = Pk;
    Q.block<2, 2>(1 + 2 * k, 1 + 2 * k) = Qk;
  }
}

HarmonicModel::Row HarmonicModel::position_row(int) const {
  Row h = Row::Zero();
  h[0] = 1.0;
  for (int k = 0; k < kOsc; ++k) h[1 + 2 * k] = 1.0;
  return h;
}

HarmonicModel::Row HarmonicModel::velocity_row(int) const {
  Row h = Row::Zero();
  for (int k = 0; k < kOsc; ++k) h[2 + 2 * k] = 1.0;
  return h;
}

void HarmonicModel::prior(int dof, double position, double position_var, Vec& x, Mat& P) const {
  x.setZero();
  x[0] = position;
  P.setZero();
  P(0, 0) = position_var;
  for (int k = 0; k < kOsc; ++k)
    P.block<2, 2>(1 + 2 * k, 1 + 2 * k) =
        oscillator_stationary_covariance(kTwoPi * freq_hz_[dof][k], zeta_[dof][k], q_[dof][k]);
}

}  // namespace shipland::estimation
