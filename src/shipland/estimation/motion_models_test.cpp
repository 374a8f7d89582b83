// Exactness of the discretisations: Phi is a semigroup (Phi(a+b) = Phi(a) Phi(b)), Q composes as
// Q(a+b) = Phi(b) Q(a) Phi(b)^T + Q(b), and Q equals the integral of Phi G q G^T Phi^T computed
// numerically (composite Simpson on a fine grid, Phi from the matrix exponential of A).
#include "shipland/estimation/motion_models.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>
#include <unsupported/Eigen/MatrixFunctions>

#include "shipland/core/random.hpp"

namespace shipland::estimation {
namespace {

template <int N>
Eigen::Matrix<double, N, N> simpson_q(const Eigen::Matrix<double, N, N>& A, const Eigen::Matrix<double, N, 1>& G, double q,
                                      double dt, int intervals = 2000) {
  Eigen::Matrix<double, N, N> sum = Eigen::Matrix<double, N, N>::Zero();
  const double h = dt / intervals;
  for (int i = 0; i <= intervals; ++i) {
    const Eigen::Matrix<double, N, N> Phi = (A * (i * h)).exp();
    const double w = (i == 0 || i == intervals) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    sum += w * Phi * G * q * G.transpose() * Phi.transpose();
  }
  return sum * h / 3.0;
}

double rel_err(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) { return (a - b).norm() / b.norm(); }

TEST(Poly5, PhiAndQAreExactForRandomSteps) {
  Eigen::Matrix<double, 5, 5> A = Eigen::Matrix<double, 5, 5>::Zero();
  for (int i = 0; i < 4; ++i) A(i, i + 1) = 1.0;
  const Eigen::Matrix<double, 5, 1> G = Eigen::Matrix<double, 5, 1>::Unit(4);
  Rng rng(7);
  for (int c = 0; c < 20; ++c) {
    const double dt = rng.uniform(0.01, 3.0), q = std::exp(rng.uniform(-10, 2));
    Eigen::Matrix<double, 5, 5> Phi, Q;
    poly5_discretize(dt, q, Phi, Q);
    EXPECT_LT(rel_err(Phi, (A * dt).exp()), 1e-12) << dt;
    EXPECT_LT(rel_err(Q, simpson_q<5>(A, G, q, dt)), 1e-9) << dt;
  }
}

TEST(Poly5, SemigroupAndQComposition) {
  Rng rng(8);
  for (int c = 0; c < 50; ++c) {
    const double a = rng.uniform(0.001, 2.0), b = rng.uniform(0.001, 2.0), q = rng.uniform(0.1, 5.0);
    Eigen::Matrix<double, 5, 5> Pa, Qa, Pb, Qb, Pab, Qab;
    poly5_discretize(a, q, Pa, Qa);
    poly5_discretize(b, q, Pb, Qb);
    poly5_discretize(a + b, q, Pab, Qab);
    EXPECT_LT(rel_err(Pab, Pb * Pa), 1e-13);
    EXPECT_LT(rel_err(Qab, Pb * Qa * Pb.transpose() + Qb), 1e-12);
  }
}

TEST(Oscillator, PhiAndQAreExact) {
  Rng rng(9);
  for (int c = 0; c < 30; ++c) {
    const double w = 2 * std::numbers::pi * rng.uniform(0.05, 0.5), zeta = rng.uniform(0.01, 0.5);
    const double q = rng.uniform(0.01, 2.0), dt = rng.uniform(0.01, 10.0);
    Eigen::Matrix2d A;
    A << 0, 1, -w * w, -2 * zeta * w;
    Eigen::Matrix2d Phi, Q;
    oscillator_discretize(dt, w, zeta, q, Phi, Q);
    EXPECT_LT(rel_err(Phi, (A * dt).exp()), 1e-11);
    EXPECT_LT(rel_err(Q, simpson_q<2>(A, Eigen::Vector2d(0, 1), q, dt)), 1e-8);
    // Composition.
    const double b = rng.uniform(0.01, 5.0);
    Eigen::Matrix2d Pb, Qb, Pab, Qab;
    oscillator_discretize(b, w, zeta, q, Pb, Qb);
    oscillator_discretize(dt + b, w, zeta, q, Pab, Qab);
    EXPECT_LT(rel_err(Pab, Pb * Phi), 1e-11);
    EXPECT_LT(rel_err(Qab, Pb * Q * Pb.transpose() + Qb), 1e-10);
  }
}

TEST(Oscillator, LongStepTendsToStationaryCovariance) {
  const double w = 0.7, zeta = 0.1, q = 0.3;
  Eigen::Matrix2d Phi, Q;
  oscillator_discretize(2000.0, w, zeta, q, Phi, Q);
  EXPECT_LT(rel_err(Q, oscillator_stationary_covariance(w, zeta, q)), 1e-9);
}

TEST(HarmonicModel, StationaryVarianceOfTheSumIsTheConfiguredSigma) {
  DeckMotionPrior prior;
  HarmonicParams hp;
  HarmonicModel m(prior, hp);
  HarmonicModel::Vec x;
  HarmonicModel::Mat P;
  for (int dof = 0; dof < kDofs; ++dof) {
    m.prior(dof, 0.0, 0.0, x, P);
    const double var = (m.position_row(dof) * P * m.position_row(dof).transpose())(0, 0);
    EXPECT_NEAR(std::sqrt(var), prior.sigma[dof], 1e-12 * prior.sigma[dof]);
  }
}

// Per-oscillator shares and damping: each oscillator's stationary variance is its share of sigma^2.
TEST(HarmonicModel, VarianceSharesAndDampingPerOscillator) {
  DeckMotionPrior prior;
  HarmonicParams hp;
  hp.damping_ratios[2] = {0.3, 0.1, 0.2};
  hp.variance_shares[2] = {2.0, 1.0, 1.0};  // normalised to 0.5, 0.25, 0.25
  HarmonicModel m(prior, hp);
  HarmonicModel::Vec x;
  HarmonicModel::Mat P;
  m.prior(2, 0.0, 0.0, x, P);
  const double s2 = prior.sigma[2] * prior.sigma[2];
  const std::array<double, 3> want{0.5, 0.25, 0.25};
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(P(1 + 2 * k, 1 + 2 * k), want[k] * s2, 1e-12 * s2);
    EXPECT_DOUBLE_EQ(m.damping_ratio(2, k), hp.damping_ratios[2][k]);
  }
  EXPECT_DOUBLE_EQ(m.damping_ratio(0, 1), hp.damping_ratio);  // 0 = the common damping ratio
  EXPECT_DOUBLE_EQ(m.variance_share(0, 1), 1.0 / 3.0);       // all 0 = equal shares
}

// One-sided PSD per Hz of a damped oscillator driven by white noise of PSD q (stationary variance
// q / (4 zeta w^3)): S(f) = 2 q / ((w^2 - W^2)^2 + (2 zeta w W)^2), W = 2 pi f.
double oscillator_psd(double f_hz, double f0_hz, double zeta, double var) {
  const double w = 2 * std::numbers::pi * f0_hz, W = 2 * std::numbers::pi * f_hz;
  const double q = 4 * zeta * w * w * w * var;
  return 2.0 * q / ((w * w - W * W) * (w * w - W * W) + 4 * zeta * zeta * w * w * W * W);
}

// fit_oscillators on the spectrum of three well separated narrow oscillators recovers their
// frequencies, variances and (with the flat-band factor) damping of the right order; the total
// variance is the spectrum's integral. Seeded random cases.
TEST(FitOscillators, RecoversSeparatedOscillators) {
  Rng rng(21);
  for (int c = 0; c < 20; ++c) {
    const std::array<double, 3> f0{rng.uniform(0.05, 0.07), rng.uniform(0.12, 0.15), rng.uniform(0.25, 0.3)};
    const std::array<double, 3> var{1.0, 1.0, 1.0};  // equal variances: the equal-variance bands isolate them
    const double zeta = rng.uniform(0.005, 0.01);
    std::vector<double> f, psd;
    for (int i = 0; i <= 40000; ++i) {
      const double fi = i * 1e-5;  // 0 .. 0.4 Hz
      f.push_back(fi);
      double s = 0.0;
      for (int k = 0; k < 3; ++k) s += oscillator_psd(fi, f0[k], zeta, var[k]);
      psd.push_back(s);
    }
    const OscillatorFit fit = fit_oscillators(f, psd);
    EXPECT_NEAR(fit.variance, 3.0, 0.1);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(fit.frequency_hz[k], f0[k], 0.03 * f0[k]) << c << " " << k;
      EXPECT_NEAR(fit.variance_share[k], 1.0 / 3.0, 1e-9);
      EXPECT_GT(fit.damping_ratio[k], 0.0);
      EXPECT_LE(fit.damping_ratio[k], 0.5);
    }
  }
}

// A flat band of width w at centre fc: with one oscillator per third of the band, each centred on
// its third with damping sqrt(3) s / f where s = (w/3)/sqrt(12).
TEST(FitOscillators, FlatBandIsSplitIntoEqualThirds) {
  std::vector<double> f, psd;
  for (int i = 0; i <= 3000; ++i) {
    f.push_back(i * 1e-4);
    psd.push_back(f.back() >= 0.06 && f.back() <= 0.15 ? 2.0 : 0.0);
  }
  const OscillatorFit fit = fit_oscillators(f, psd);
  EXPECT_NEAR(fit.variance, 2.0 * 0.09, 5e-4);  // trapezoid edge cells: 2e-4
  const std::array<double, 3> centre{0.075, 0.105, 0.135};
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(fit.frequency_hz[k], centre[k], 2e-4);
    EXPECT_NEAR(fit.damping_ratio[k], std::sqrt(3.0) * (0.03 / std::sqrt(12.0)) / centre[k], 3e-3);
  }
  EXPECT_NEAR(fit.mean_frequency_hz, 0.105, 2e-4);
  EXPECT_THROW(fit_oscillators({0.1, 0.2}, {1.0, 1.0}), std::exception);
  EXPECT_THROW(fit_oscillators(f, std::vector<double>(f.size(), 0.0)), std::exception);
}

// poly5's q_i = psd_factor sigma_i^2 (2 pi f_i)^9 with f_i the per-DOF frequency when given.
TEST(Poly5Model, PsdFollowsThePerDofFrequency) {
  DeckMotionPrior prior;
  Poly5Params pp;
  pp.psd_factor = 3.0;
  pp.frequency_hz[2] = 0.2;
  const Poly5Model m(prior, pp);
  const double w = 2 * std::numbers::pi * 0.2, w0 = 2 * std::numbers::pi * prior.peak_hz(0);
  EXPECT_NEAR(m.psd(2), 3.0 * prior.sigma[2] * prior.sigma[2] * std::pow(w, 9), 1e-12 * m.psd(2));
  EXPECT_NEAR(m.psd(0), 3.0 * prior.sigma[0] * prior.sigma[0] * std::pow(w0, 9), 1e-12 * m.psd(0));
  pp.frequency_hz[1] = -1.0;
  EXPECT_THROW(Poly5Model(prior, pp), std::exception);
}

TEST(Params, CheckNamesTheBadValue) {
  HarmonicParams hp;
  hp.damping_ratio = 1.5;
  try {
    hp.check();
    FAIL();
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("harmonic.damping_ratio"), std::string::npos);
  }
  DeckMotionPrior prior;
  prior.sigma[2] = -1;
  EXPECT_THROW(prior.check(), std::exception);
}

}  // namespace
}  // namespace shipland::estimation
