#include "shipland/vision/ellipse_fit.hpp"

#include <cmath>
#include <numbers>

#include <Eigen/Dense>

namespace shipland::vision::detail {
namespace {

// Centring and scaling of a point set for conditioning (the scatter matrices hold 4th powers):
// u = (p - m) / s, with s the RMS distance from the mean m. False for fewer than 6 points or all
// points equal.
struct Normaliser {
  double mx = 0, my = 0, s = 1;
};

bool normalise(const std::vector<cv::Point>& pts, Normaliser& nz) {
  const std::size_t n = pts.size();
  if (n < 6) return false;
  double mx = 0, my = 0;
  for (const cv::Point& p : pts) {
    mx += p.x;
    my += p.y;
  }
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double r2 = 0;
  for (const cv::Point& p : pts) r2 += (p.x - mx) * (p.x - mx) + (p.y - my) * (p.y - my);
  if (!(r2 > 0)) return false;
  nz = {mx, my, std::sqrt(r2 / static_cast<double>(n))};
  return true;
}

// The ellipse (u - u0)' Q (u - u0) = k in normalised coordinates, Q = [A B/2; B/2 C], as a
// RotatedRect in pixels (width along `angle`). False unless it is a real, finite ellipse.
bool to_rotated_rect(double A, double B, double C, double u0, double v0, double k, const Normaliser& nz,
                     cv::RotatedRect& e) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> qs((Eigen::Matrix2d() << A, 0.5 * B, 0.5 * B, C).finished());
  const Eigen::Vector2d lam = qs.eigenvalues();
  const double k1 = k / lam(0), k2 = k / lam(1);
  if (!(k1 > 0) || !(k2 > 0)) return false;
  const Eigen::Vector2d dir = qs.eigenvectors().col(0);
  const double w = 2.0 * nz.s * std::sqrt(k1), h = 2.0 * nz.s * std::sqrt(k2);
  const double cx = nz.mx + nz.s * u0, cy = nz.my + nz.s * v0;
  const double ang = std::atan2(dir.y(), dir.x()) * 180.0 / std::numbers::pi;
  if (!std::isfinite(w) || !std::isfinite(h) || !std::isfinite(cx) || !std::isfinite(cy)) return false;
  e = cv::RotatedRect(cv::Point2f(static_cast<float>(cx), static_cast<float>(cy)),
                      cv::Size2f(static_cast<float>(w), static_cast<float>(h)), static_cast<float>(ang));
  return true;
}

// Solves the symmetric normal equations N x = r (fixed size, no allocation); false when N is
// rank-deficient relative to its scale (points on a lower-order curve).
template <int K>
bool solve_normal(const Eigen::Matrix<double, K, K>& N, const Eigen::Matrix<double, K, 1>& r,
                  Eigen::Matrix<double, K, 1>& x) {
  const Eigen::LDLT<Eigen::Matrix<double, K, K>> ldlt(N);
  if (ldlt.info() != Eigen::Success) return false;
  const auto d = ldlt.vectorD();
  if (!(d.minCoeff() > 1e-12 * d.cwiseAbs().maxCoeff())) return false;
  x = ldlt.solve(r);
  return x.allFinite();
}

}  // namespace

bool fit_ellipse_direct(const std::vector<cv::Point>& pts, cv::RotatedRect& e) {
  Normaliser nz;
  if (!normalise(pts, nz)) return false;
  // Scatter matrices S1 = D1'D1, S2 = D1'D2, S3 = D2'D2 with D1 = [x^2 xy y^2], D2 = [x y 1].
  Eigen::Matrix3d S1 = Eigen::Matrix3d::Zero(), S2 = Eigen::Matrix3d::Zero(), S3 = Eigen::Matrix3d::Zero();
  for (const cv::Point& p : pts) {
    const double x = (p.x - nz.mx) / nz.s, y = (p.y - nz.my) / nz.s;
    const Eigen::Vector3d d1(x * x, x * y, y * y), d2(x, y, 1.0);
    S1.noalias() += d1 * d1.transpose();
    S2.noalias() += d1 * d2.transpose();
    S3.noalias() += d2 * d2.transpose();
  }
  // T = -S3^-1 S2' (solved, not inverted); M = S1 + S2 T is the reduced scatter matrix.
  const Eigen::LDLT<Eigen::Matrix3d> s3(S3);
  if (s3.info() != Eigen::Success || !(s3.vectorD().minCoeff() > 1e-12 * S3.trace())) return false;
  const Eigen::Matrix3d T = -s3.solve(S2.transpose());
  const Eigen::Matrix3d M = S1 + S2 * T;
  // C1^-1 M with C1 = [0 0 2; 0 -1 0; 2 0 0].
  Eigen::Matrix3d N;
  N.row(0) = 0.5 * M.row(2);
  N.row(1) = -M.row(1);
  N.row(2) = 0.5 * M.row(0);
  const Eigen::EigenSolver<Eigen::Matrix3d> es(N);
  if (es.info() != Eigen::Success) return false;
  // The ellipse is the eigenvector with 4ac - b^2 > 0 (exactly one for an ellipse-like scatter).
  int pick = -1;
  double best = 0;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d v = es.eigenvectors().col(k).real();
    const double cond = 4.0 * v(0) * v(2) - v(1) * v(1);
    if (cond > best) {
      best = cond;
      pick = k;
    }
  }
  if (pick < 0) return false;
  const Eigen::Vector3d a1 = es.eigenvectors().col(pick).real();
  const Eigen::Vector3d a2 = T * a1;
  const double A = a1(0), B = a1(1), C = a1(2), D = a2(0), E = a2(1), F = a2(2);
  // Centre: the gradient of the conic vanishes; then (p - c)' Q (p - c) = -F' with Q = [A B/2; B/2 C].
  const double det = 4.0 * A * C - B * B;
  if (!(det > 0)) return false;
  const double x0 = (B * E - 2.0 * C * D) / det, y0 = (B * D - 2.0 * A * E) / det;
  const double Fc = A * x0 * x0 + B * x0 * y0 + C * y0 * y0 + D * x0 + E * y0 + F;
  return to_rotated_rect(A, B, C, x0, y0, -Fc, nz, e);
}

bool fit_ellipse_conic(const std::vector<cv::Point>& pts, cv::RotatedRect& e) {
  Normaliser nz;
  if (!normalise(pts, nz)) return false;
  // (1) a x^2 + b xy + c y^2 + d x + e y = 1 in the least-squares sense: normal equations.
  Eigen::Matrix<double, 5, 5> N5 = Eigen::Matrix<double, 5, 5>::Zero();
  Eigen::Matrix<double, 5, 1> r5 = Eigen::Matrix<double, 5, 1>::Zero();
  for (const cv::Point& p : pts) {
    const double x = (p.x - nz.mx) / nz.s, y = (p.y - nz.my) / nz.s;
    const Eigen::Matrix<double, 5, 1> d(x * x, x * y, y * y, x, y);
    N5.noalias() += d * d.transpose();
    r5 += d;
  }
  Eigen::Matrix<double, 5, 1> g;
  if (!solve_normal<5>(N5, r5, g)) return false;
  // (2) The centre: grad = 0, i.e. [2a b; b 2c] (x0, y0)' = -(d, e)'.
  const double det = 4.0 * g(0) * g(2) - g(1) * g(1);
  if (!(std::abs(det) > 1e-12 * (g(0) * g(0) + g(1) * g(1) + g(2) * g(2)))) return false;  // a parabola
  const double x0 = (g(1) * g(4) - 2.0 * g(2) * g(3)) / det, y0 = (g(1) * g(3) - 2.0 * g(0) * g(4)) / det;
  // (3) The quadratic part again, about that centre: A dx^2 + B dx dy + C dy^2 = 1.
  Eigen::Matrix3d N3 = Eigen::Matrix3d::Zero();
  Eigen::Vector3d r3 = Eigen::Vector3d::Zero();
  for (const cv::Point& p : pts) {
    const double dx = (p.x - nz.mx) / nz.s - x0, dy = (p.y - nz.my) / nz.s - y0;
    const Eigen::Vector3d d(dx * dx, dx * dy, dy * dy);
    N3.noalias() += d * d.transpose();
    r3 += d;
  }
  Eigen::Vector3d q;
  if (!solve_normal<3>(N3, r3, q)) return false;
  return to_rotated_rect(q(0), q(1), q(2), x0, y0, 1.0, nz, e);
}

}  // namespace shipland::vision::detail
