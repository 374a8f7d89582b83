#include "shipland/vision/ellipse_fit.hpp"

#include <cmath>
#include <numbers>

#include <Eigen/Dense>

namespace shipland::vision::detail {

bool fit_ellipse_direct(const std::vector<cv::Point>& pts, cv::RotatedRect& e) {
  const std::size_t n = pts.size();
  if (n < 6) return false;
  // Centre and scale (unit RMS radius) for conditioning: the scatter matrices hold 4th powers.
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
  const double s = std::sqrt(r2 / static_cast<double>(n));
  // Scatter matrices S1 = D1'D1, S2 = D1'D2, S3 = D2'D2 with D1 = [x^2 xy y^2], D2 = [x y 1].
  Eigen::Matrix3d S1 = Eigen::Matrix3d::Zero(), S2 = Eigen::Matrix3d::Zero(), S3 = Eigen::Matrix3d::Zero();
  for (const cv::Point& p : pts) {
    const double x = (p.x - mx) / s, y = (p.y - my) / s;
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
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> qs((Eigen::Matrix2d() << A, 0.5 * B, 0.5 * B, C).finished());
  const Eigen::Vector2d lam = qs.eigenvalues();
  const double k1 = -Fc / lam(0), k2 = -Fc / lam(1);
  if (!(k1 > 0) || !(k2 > 0)) return false;
  const Eigen::Vector2d u = qs.eigenvectors().col(0);
  const double w = 2.0 * s * std::sqrt(k1), h = 2.0 * s * std::sqrt(k2);
  const double cx = mx + s * x0, cy = my + s * y0;
  const double ang = std::atan2(u.y(), u.x()) * 180.0 / std::numbers::pi;
  if (!std::isfinite(w) || !std::isfinite(h) || !std::isfinite(cx) || !std::isfinite(cy)) return false;
  e = cv::RotatedRect(cv::Point2f(static_cast<float>(cx), static_cast<float>(cy)),
                      cv::Size2f(static_cast<float>(w), static_cast<float>(h)), static_cast<float>(ang));
  return true;
}

}  // namespace shipland::vision::detail
