// Comparison of a detection with the render stage's ground truth, shared by the vision tests and the
// evaluation tools (header-only: the vision library itself does not depend on render).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "shipland/core/pose.hpp"
#include "shipland/render/truth.hpp"
#include "shipland/vision/detector.hpp"
#include "shipland/vision/reconstruction.hpp"

namespace shipland::vision::testing {

/// Largest error (px) of the square's four corners against the truth, allowing the 180-degree
/// relabelling of the H (corner k may be the truth's corner k + 2).
inline double corner_error_px(const Detection& d, const render::GroundTruth& t) {
  double e0 = 0, e1 = 0;
  for (std::size_t k = 0; k < 4; ++k) {
    e0 = std::max(e0, (d.corners_px[k] - t.corners_px[k]).norm());
    e1 = std::max(e1, (d.corners_px[k] - t.corners_px[(k + 2) % 4]).norm());
  }
  return std::min(e0, e1);
}

/// Mean side (px) of the true square in the image.
inline double side_px(const render::GroundTruth& t) {
  double s = 0;
  for (std::size_t k = 0; k < 4; ++k) s += 0.25 * (t.corners_px[k] - t.corners_px[(k + 1) % 4]).norm();
  return s;
}

/// The rotation error (deg) of a detection against the truth, modulo the H's 180-degree symmetry.
inline double angle_error_deg(const Detection& d, const render::GroundTruth& t) {
  const Pose alt = rotated_180_about_deck_z(d.T_C_D);
  return std::min(pose_difference(d.T_C_D, t.T_C_D).rotation_rad, pose_difference(alt, t.T_C_D).rotation_rad) * 180.0 / std::numbers::pi;
}

/// The pose's error against the truth in the parametrisation of Detection::covariance, modulo the
/// H's 180-degree symmetry (the estimate's half turn about deck z when that is nearer the truth; a
/// half turn about deck z leaves t_C_D and the left perturbation in C unchanged, so the covariance
/// applies to either): (t_est - t_true [m]; the rotation vector of R_est R_true^T, in C [rad]).
inline Eigen::Matrix<double, 6, 1> pose_error_vector(const Pose& est, const Pose& truth) {
  const Pose alt = rotated_180_about_deck_z(est);
  const Pose& e = pose_difference(est, truth).rotation_rad <= pose_difference(alt, truth).rotation_rad ? est : alt;
  Eigen::Matrix<double, 6, 1> v;
  v.head<3>() = e.t - truth.t;
  const Eigen::AngleAxisd aa(Mat3(e.R * truth.R.transpose()));
  v.tail<3>() = aa.angle() * aa.axis();
  return v;
}

/// Normalised estimation error squared e^T P^-1 e of a detection against the truth (by LDLT, no
/// inverse): chi-square with 6 degrees of freedom (mean 6) when the covariance is honest. NaN when
/// the covariance is not positive definite.
inline double nees(const Detection& d, const render::GroundTruth& t) {
  const Eigen::LDLT<Mat6> ldlt(d.covariance);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return std::nan("");
  const Eigen::Matrix<double, 6, 1> e = pose_error_vector(d.T_C_D, t.T_C_D);
  return e.dot(ldlt.solve(e));
}

/// 99.9 % quantile of chi-square with 6 degrees of freedom: a NEES above it is a pose error the
/// covariance says should happen once in a thousand (an EKF's chi-square gate at that level would
/// refuse the measurement, or worse, accept it with too much weight).
inline constexpr double kChi2Dof6Q999 = 22.458;

/// The reported 1-sigma of the rotation (deg): the root of the rotation block's largest eigenvalue.
inline double angle_sigma_deg(const Detection& d) {
  const Eigen::SelfAdjointEigenSolver<Mat3> es(Mat3(d.covariance.bottomRightCorner<3, 3>()));
  return std::sqrt(std::max(0.0, es.eigenvalues().maxCoeff())) * 180.0 / std::numbers::pi;
}

}  // namespace shipland::vision::testing
