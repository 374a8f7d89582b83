#include "shipland/vision/reconstruction.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <Eigen/Dense>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace shipland::vision {

namespace {

Mat3 skew(const Vec3& v) {
  Mat3 m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// Similarity that moves the points' centroid to the origin and their mean distance to sqrt(2).
Mat3 normalising_transform(const Vec2* p, int n) {
  Vec2 c = Vec2::Zero();
  for (int i = 0; i < n; ++i) c += p[i];
  c /= n;
  double d = 0;
  for (int i = 0; i < n; ++i) d += (p[i] - c).norm();
  d /= n;
  const double s = d > 0 ? std::sqrt(2.0) / d : 1.0;
  Mat3 T;
  T << s, 0, -s * c.x(), 0, s, -s * c.y(), 0, 0, 1;
  return T;
}


// vspeed7: a 9 x 9 symmetric positive definite matrix's Cholesky factor L (M = L L^T, in the lower
// triangle of a) and inverse iteration with it (homography_dlt).
struct Chol9 {
  double a[9][9];
  double inv_diag[9];  // vspeed8: 1 / L(j, j): the substitutions multiply (their divisions were most of their time)
  bool factor() {
    for (int j = 0; j < 9; ++j) {
      double d = a[j][j];
      for (int k = 0; k < j; ++k) d -= a[j][k] * a[j][k];
      if (!(d > 0)) return false;
      const double l = std::sqrt(d);
      a[j][j] = l;
      inv_diag[j] = 1.0 / l;
      for (int i = j + 1; i < 9; ++i) {
        double s = a[i][j];
        for (int k = 0; k < j; ++k) s -= a[i][k] * a[j][k];
        a[i][j] = s / l;
      }
    }
    return true;
  }
  void solve(double* x) const {  // x <- M^-1 x
    for (int i = 0; i < 9; ++i) {
      double s = x[i];
      for (int k = 0; k < i; ++k) s -= a[i][k] * x[k];
      x[i] = s * inv_diag[i];
    }
    for (int i = 8; i >= 0; --i) {
      double s = x[i];
      for (int k = i + 1; k < 9; ++k) s -= a[k][i] * x[k];
      x[i] = s * inv_diag[i];
    }
  }
  // The unit eigenvector of M's smallest eigenvalue by inverse iteration from a fixed start (made
  // orthogonal to the unit vector `away`, if given): at most max_solves solves, fewer once a solve
  // changes no component by more than change_tol (vspeed8; after two solves at least; 0: all).
  // Returns the solves done, 0 if the vector vanished.
  int smallest(double* x, int max_solves, double change_tol, const double* away = nullptr) const {
    for (int k = 0; k < 9; ++k) x[k] = 1.0 + 0.125 * k;  // not orthogonal to any eigenvector in practice
    for (int it = 0; it < max_solves; ++it) {
      if (away) {
        double p = 0;
        for (int k = 0; k < 9; ++k) p += x[k] * away[k];
        for (int k = 0; k < 9; ++k) x[k] -= p * away[k];
      }
      std::array<double, 9> before;
      std::copy(x, x + 9, before.begin());
      solve(x);
      double n2 = 0;
      for (int k = 0; k < 9; ++k) n2 += x[k] * x[k];
      if (!(n2 > 0) || !std::isfinite(n2)) return 0;
      const double inv = 1.0 / std::sqrt(n2);
      double change = 0;
      for (int k = 0; k < 9; ++k) {
        x[k] *= inv;
        change = std::max(change, std::abs(x[k] - before[static_cast<std::size_t>(k)]));
      }
      if (it >= 1 && change <= change_tol) return it + 1;
    }
    return max_solves;
  }
};
}  // namespace

bool homography_dlt(const Vec2* xy, const Vec2* uv, int n, Mat3& H) {
  if (n < 4) return false;
  const Mat3 Ta = normalising_transform(xy, n), Tb = normalising_transform(uv, n);
  // Accumulate A^T A (9 x 9) instead of A: no allocation for any n.
  Eigen::Matrix<double, 9, 9> AtA = Eigen::Matrix<double, 9, 9>::Zero();
  for (int i = 0; i < n; ++i) {
    const Vec3 a = Ta * Vec3(xy[i].x(), xy[i].y(), 1.0);
    const Vec3 b = Tb * Vec3(uv[i].x(), uv[i].y(), 1.0);
    Eigen::Matrix<double, 9, 1> r1, r2;
    r1 << 0, 0, 0, -b.z() * a.x(), -b.z() * a.y(), -b.z() * a.z(), b.y() * a.x(), b.y() * a.y(), b.y() * a.z();
    r2 << b.z() * a.x(), b.z() * a.y(), b.z() * a.z(), 0, 0, 0, -b.x() * a.x(), -b.x() * a.y(), -b.x() * a.z();
    AtA += r1 * r1.transpose() + r2 * r2.transpose();
  }
  // vspeed7: the eigenvectors by inverse iteration (a symmetric eigen-solver's Householder
  // tridiagonalisation and QR sweeps took ~5% of a 640 x 480 frame: four homographies per
  // detection). M = AtA + delta I (delta = 1e-13 x its largest diagonal, which lies between
  // lambda_8 / 9 and lambda_8) is factored once (Cholesky); each solve multiplies the smallest
  // eigenvalue's direction by (lambda_1 + delta) / (lambda_0 + delta) relative to any other
  // (~1e11 for 4 points, where lambda_0 = 0; ~1e4-1e6 for 12 noisy points): four solves give it to
  // rounding. Degenerate configurations (collinear points) leave two near-zero eigenvalues:
  // lambda_1 is the smallest with h deflated (M + scale h h^T), from three more solves and its
  // Rayleigh quotient (which converges from above, fastest where lambda_1 is near zero).
  // Where a factor fails (a non-positive pivot) the eigen-solver decides, as before.
  // vspeed8: the iteration stops once a solve moves no component of h by more than 1e-14 (the
  // next would move it by that times the ratio above: converged after 2 solves for 4 points, 3-4
  // for 12, so 3 and 4-5 are done, the last to see the change; at most 8 as before), the deflated one after 3 solves (where lambda_1 is near zero its vector converges
  // at once; elsewhere the quotient, an upper bound of lambda_1, only has to exceed the limit).
  // The result is checked: its eigen-residual |AtA h - rho h| must be <= 1e-8 of q - rho, q the
  // quotient above, an upper bound of lambda_1 (so h is within ~1e-8 (q - rho) / (lambda_1 - rho)
  // rad of the eigenvector, ~1e-8 unless lambda_1 and lambda_2 nearly coincide; at convergence
  // ~1e-14), else the eigen-solver decides.
  const double scale = std::max(1.0, AtA.diagonal().maxCoeff());
  Eigen::Matrix<double, 9, 1> h;
  bool solved = false;
  {
    Chol9 M;
    for (int c = 0; c < 9; ++c)
      for (int r = 0; r < 9; ++r) M.a[r][c] = AtA(r, c) + (r == c ? 1e-13 * scale : 0.0);
    std::array<double, 9> x{}, v1{};
    if (M.factor() && M.smallest(x.data(), 8, 1e-14) > 0) {
      Chol9 D;
      for (int c = 0; c < 9; ++c)
        for (int r = 0; r < 9; ++r) D.a[r][c] = AtA(r, c) + (r == c ? 1e-13 * scale : 0.0) + scale * x[static_cast<std::size_t>(r)] * x[static_cast<std::size_t>(c)];
      if (D.factor() && D.smallest(v1.data(), 3, 0.0, x.data()) > 0) {
        double q = 0;
        for (int r = 0; r < 9; ++r)
          for (int c = 0; c < 9; ++c) q += v1[static_cast<std::size_t>(r)] * AtA(r, c) * v1[static_cast<std::size_t>(c)];
        if (q <= 1e-12 * scale) return false;  // degenerate
        // The eigen-residual of h (rho: its Rayleigh quotient).
        std::array<double, 9> y{};
        double rho = 0;
        for (int r = 0; r < 9; ++r) {
          for (int c = 0; c < 9; ++c) y[static_cast<std::size_t>(r)] += AtA(r, c) * x[static_cast<std::size_t>(c)];
          rho += x[static_cast<std::size_t>(r)] * y[static_cast<std::size_t>(r)];
        }
        double res2 = 0;
        for (int r = 0; r < 9; ++r) {
          const double e = y[static_cast<std::size_t>(r)] - rho * x[static_cast<std::size_t>(r)];
          res2 += e * e;
        }
        const double gap = q - rho;
        if (gap > 0 && res2 <= 1e-16 * gap * gap) {
          for (int k = 0; k < 9; ++k) h(k) = x[static_cast<std::size_t>(k)];
          solved = true;
        }
      }
    }
  }
  if (!solved) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> es(AtA);
    if (es.info() != Eigen::Success) return false;
    h = es.eigenvectors().col(0);
    if (es.eigenvalues()(1) <= 1e-12 * std::max(1.0, es.eigenvalues()(8))) return false;
  }
  Mat3 Hn;
  Hn << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
  H = Tb.inverse() * Hn * Ta;
  if (std::abs(H(2, 2)) > 1e-300) H /= H(2, 2);
  return H.allFinite();
}

Vec2 apply_homography(const Mat3& H, const Vec2& xy) {
  const Vec3 p = H * Vec3(xy.x(), xy.y(), 1.0);
  return p.head<2>() / p.z();
}

bool paper_pose_from_square(const CameraModel& camera, const std::array<Vec2, 4>& corners_px, double L,
                            Pose& T_C_D) {
  // Equations 2-3 (pinhole): x_i = z_i * ray_i with ray_i = ((u - cx)/fx, (v - cy)/fy, 1), after the
  // lens distortion is removed; the unknowns are the four depths z_i.
  std::array<Vec3, 4> ray;
  for (int i = 0; i < 4; ++i) {
    const Vec2 xn = camera.normalized_from_pixel(corners_px[static_cast<std::size_t>(i)]);
    ray[static_cast<std::size_t>(i)] = Vec3(xn.x(), xn.y(), 1.0);
  }
  if (!(L > 0)) return false;
  // Starting depths: the homography of the square (deck plane -> normalised image) gives each
  // corner's depth up to one scale (its third row), which the side length L fixes. With exact
  // corners this is already the solution; with measured ones the equations refine it.
  std::array<Vec2, 4> xy, xn;
  for (int i = 0; i < 4; ++i) {
    const double sx = (i == 0 || i == 1) ? 1.0 : -1.0, sy = (i == 0 || i == 3) ? 1.0 : -1.0;
    xy[static_cast<std::size_t>(i)] = Vec2(0.5 * sx * L, 0.5 * sy * L);
    xn[static_cast<std::size_t>(i)] = ray[static_cast<std::size_t>(i)].head<2>();
  }
  Mat3 Hn;
  if (!homography_dlt(xy.data(), xn.data(), 4, Hn)) return false;
  Eigen::Vector4d z;
  for (int i = 0; i < 4; ++i) z(i) = Hn.row(2).dot(Vec3(xy[static_cast<std::size_t>(i)].x(), xy[static_cast<std::size_t>(i)].y(), 1.0));
  if (z(0) < 0) z = -z;
  if ((z.array() <= 0).any()) return false;
  double side = 0;
  for (int i = 0; i < 4; ++i) side += (z(i) * ray[static_cast<std::size_t>(i)] - z((i + 1) % 4) * ray[static_cast<std::size_t>((i + 1) % 4)]).norm();
  z *= 4.0 * L / side;
  // Equation 4 for the six pairs (four sides L, two diagonals L sqrt 2) and equation 5 for the four
  // right angles, in metres; Levenberg-Marquardt on the depths (measured corners make the ten
  // equations inconsistent, and plain Gauss-Newton can oscillate near fronto-parallel views).
  constexpr int kPairs[6][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {0, 2}, {1, 3}};
  const auto equations = [&](const Eigen::Vector4d& zz, Eigen::Matrix<double, 10, 1>& r,
                             Eigen::Matrix<double, 10, 4>& J) {
    J.setZero();
    std::array<Vec3, 4> X;
    for (int i = 0; i < 4; ++i) X[static_cast<std::size_t>(i)] = zz(i) * ray[static_cast<std::size_t>(i)];
    for (int p = 0; p < 6; ++p) {
      const int i = kPairs[p][0], j = kPairs[p][1];
      const Vec3 d = X[static_cast<std::size_t>(i)] - X[static_cast<std::size_t>(j)];
      const double len = std::max(d.norm(), 1e-300);
      r(p) = len - (p < 4 ? L : L * std::sqrt(2.0));
      J(p, i) = d.dot(ray[static_cast<std::size_t>(i)]) / len;
      J(p, j) = -d.dot(ray[static_cast<std::size_t>(j)]) / len;
    }
    for (int j = 0; j < 4; ++j) {  // the right angle at corner j between its neighbours i and k
      const int i = (j + 3) % 4, k = (j + 1) % 4;
      const Vec3 a = X[static_cast<std::size_t>(i)] - X[static_cast<std::size_t>(j)];
      const Vec3 b = X[static_cast<std::size_t>(k)] - X[static_cast<std::size_t>(j)];
      r(6 + j) = a.dot(b) / L;
      J(6 + j, i) = ray[static_cast<std::size_t>(i)].dot(b) / L;
      J(6 + j, k) = ray[static_cast<std::size_t>(k)].dot(a) / L;
      J(6 + j, j) = -ray[static_cast<std::size_t>(j)].dot(a + b) / L;
    }
  };
  Eigen::Matrix<double, 10, 1> r, r_try;
  Eigen::Matrix<double, 10, 4> J, J_try;
  equations(z, r, J);
  double cost = r.squaredNorm(), lambda = 1e-3;
  bool converged = false;
  for (int it = 0; it < 100 && !converged; ++it) {
    Eigen::Matrix4d A = J.transpose() * J;
    A.diagonal() *= 1.0 + lambda;
    const Eigen::Vector4d dz = A.ldlt().solve(-J.transpose() * r);
    if (!dz.allFinite()) return false;
    equations(z + dz, r_try, J_try);
    if (r_try.squaredNorm() <= cost) {
      z += dz;
      r = r_try;
      J = J_try;
      converged = cost - r.squaredNorm() <= 1e-14 * cost || dz.norm() < 1e-9 * z.norm();
      cost = r.squaredNorm();
      lambda = std::max(lambda / 4, 1e-9);
    } else {
      lambda *= 8;
      converged = lambda > 1e8;  // no descent left
    }
  }
  const double rms_m = std::sqrt(cost / 10.0);
  if (!converged || (z.array() <= 0).any() || rms_m > 0.15 * L) return false;  // not a square at all
  std::array<Vec3, 4> X;
  Vec3 c = Vec3::Zero();
  for (int i = 0; i < 4; ++i) {
    X[static_cast<std::size_t>(i)] = z(i) * ray[static_cast<std::size_t>(i)];
    c += 0.25 * X[static_cast<std::size_t>(i)];
  }
  // Deck axes: x toward the corners 0-1 (x = +S/2), y toward the corners 0-3 (y = +S/2).
  const Vec3 ex = (0.5 * (X[0] + X[1]) - c).normalized();
  const Vec3 ey_raw = 0.5 * (X[0] + X[3]) - c;
  const Vec3 ez = ex.cross(ey_raw).normalized();
  if (ez.dot(c) <= 0) return false;  // the deck's z must point away from the camera
  T_C_D.R.col(0) = ex;
  T_C_D.R.col(1) = ez.cross(ex);
  T_C_D.R.col(2) = ez;
  T_C_D.t = c;
  return T_C_D.R.allFinite() && T_C_D.t.allFinite();
}

namespace {

// t of a planar pose with known R, by linear least squares on the normalised image points:
// (R x + t)_x - u (R x + t)_z = 0 and the same for v, for every point.
bool translation_for_rotation(const Mat3& R, const Vec3* x_D, const Vec2* xn, int n, Vec3& t) {
  Mat3 A = Mat3::Zero();
  Vec3 rhs = Vec3::Zero();
  for (int i = 0; i < n; ++i) {
    Eigen::Matrix<double, 2, 3> P;
    P << 1, 0, -xn[i].x(), 0, 1, -xn[i].y();
    const Vec3 Rx = R * x_D[i];
    A += P.transpose() * P;
    rhs -= P.transpose() * (P * Rx);
  }
  const Eigen::LDLT<Mat3> ldlt(A);
  if (ldlt.info() != Eigen::Success) return false;
  t = ldlt.solve(rhs);
  return t.allFinite();
}

}  // namespace

int planar_pose_candidates(const CameraModel& camera, const Vec3* points_D, const Vec2* points_px, int n,
                           std::array<Pose, 2>& T_C_D, std::array<double, 2>& rms_px) {
  constexpr int kMax = 64;
  if (n < 4 || n > kMax) return 0;
  // IPPE (Collins & Bartoli 2014), derived for this code: the homography H (deck plane -> normalised
  // image) and its Jacobian J at the deck origin p0 = H(0, 0). With t = z0 (p0, 1) and
  // P = [I2 | -p0], z0 J = P R[:, 0:2]. An orthonormal Rv whose third column is (p0, 1)/|.| turns it
  // into z0 J = B Q_top with B = P Rv[:, 0:2] and Q = Rv^T R[:, 0:2] (orthonormal columns): hence
  // 1/z0 = the largest singular value of A = B^-1 J, Q_top = z0 A, and Q's last row b satisfies
  // b b^T = I - Q_top^T Q_top, known up to its sign: the two solutions. t then by least squares.
  std::array<Vec2, kMax> xy, xn;
  for (int i = 0; i < n; ++i) {
    xy[static_cast<std::size_t>(i)] = points_D[i].head<2>();
    xn[static_cast<std::size_t>(i)] = camera.normalized_from_pixel(points_px[i]);
  }
  Mat3 H;
  if (!homography_dlt(xy.data(), xn.data(), n, H)) return 0;
  if (!(std::abs(H(2, 2)) > 1e-300)) return 0;
  H /= H(2, 2);
  const Vec2 p0(H(0, 2), H(1, 2));
  Eigen::Matrix2d J;
  J << H(0, 0) - H(2, 0) * p0.x(), H(0, 1) - H(2, 1) * p0.x(), H(1, 0) - H(2, 0) * p0.y(), H(1, 1) - H(2, 1) * p0.y();
  const Vec3 v3 = Vec3(p0.x(), p0.y(), 1.0).normalized();
  const Vec3 v1 = Vec3::UnitY().cross(v3).normalized();  // v3 is never along y (its z is >= 1/|.|)
  const Vec3 v2 = v3.cross(v1);
  Eigen::Matrix<double, 2, 3> P;
  P << 1, 0, -p0.x(), 0, 1, -p0.y();
  Eigen::Matrix2d B;
  B.col(0) = P * v1;
  B.col(1) = P * v2;
  if (!(std::abs(B.determinant()) > 1e-300)) return 0;
  const Eigen::Matrix2d A = B.inverse() * J;
  // Largest singular value of the 2x2 A in closed form.
  const Eigen::Matrix2d AtA = A.transpose() * A;
  const double tr = AtA.trace(), det = AtA.determinant();
  const double gamma = std::sqrt(std::max(0.0, 0.5 * tr + std::sqrt(std::max(0.0, 0.25 * tr * tr - det))));
  if (!(gamma > 1e-300)) return 0;
  const Eigen::Matrix2d Qt = A / gamma;
  const Eigen::Matrix2d M = Eigen::Matrix2d::Identity() - Qt.transpose() * Qt;
  Vec2 b(std::sqrt(std::max(0.0, M(0, 0))), std::sqrt(std::max(0.0, M(1, 1))));
  if (M(0, 1) < 0) b.y() = -b.y();
  Mat3 Rv;
  Rv.col(0) = v1;
  Rv.col(1) = v2;
  Rv.col(2) = v3;
  int count = 0;
  for (int s = 0; s < 2; ++s) {
    const double sign = s == 0 ? 1.0 : -1.0;
    Eigen::Matrix<double, 3, 2> Q;
    Q.topRows<2>() = Qt;
    Q.row(2) = sign * b.transpose();
    Pose T;
    T.R.leftCols<2>() = Rv * Q;
    // Re-orthonormalise (Q's columns are orthonormal only up to rounding), then the third axis.
    const Vec3 r1 = T.R.col(0).normalized();
    const Vec3 r2 = (T.R.col(1) - r1.dot(T.R.col(1)) * r1).normalized();
    T.R.col(0) = r1;
    T.R.col(1) = r2;
    T.R.col(2) = r1.cross(r2);
    if (!T.R.allFinite() || !translation_for_rotation(T.R, points_D, xn.data(), n, T.t) || T.t.z() <= 0) continue;
    double ss = 0;
    bool front = true;
    for (int i = 0; i < n && front; ++i) {
      Vec2 uv;
      front = camera.project(T * points_D[i], uv);
      ss += (uv - points_px[i]).squaredNorm();
    }
    if (!front) continue;
    T_C_D[static_cast<std::size_t>(count)] = T;
    rms_px[static_cast<std::size_t>(count)] = std::sqrt(ss / (2.0 * n));
    ++count;
  }
  if (count == 2 && rms_px[1] < rms_px[0]) {
    std::swap(T_C_D[0], T_C_D[1]);
    std::swap(rms_px[0], rms_px[1]);
  }
  return count;
}

int planar_pose_candidates(const CameraModel& camera, const std::vector<Vec3>& points_D,
                           const std::vector<Vec2>& points_px, std::array<Pose, 2>& T_C_D,
                           std::array<double, 2>& rms_px) {
  if (points_px.size() != points_D.size()) return 0;
  return planar_pose_candidates(camera, points_D.data(), points_px.data(), static_cast<int>(points_D.size()), T_C_D,
                                rms_px);
}

void PoseObservations::clear() {
  points_D.clear();
  points_px.clear();
  edge_px.clear();
  edge_normal.clear();
  edge_radius_m.clear();
  lines.clear();
  point_sigma_px = 1.0;
  edge_sigma_px = 2.0;
  sigmas_known = false;
  robust_k_sigma = 0.0;
  line_systematic_px = 0.0;
  line_systematic_from_fit = false;
}

int PoseObservations::line_sample_count() const {
  int n = 0;
  for (const LineObservation& l : lines) n += l.count;
  return n;
}

namespace {

// A residual's row: 6 pose + 3 dilation-tensor columns + (vbias) the square's edge bias + (lead) the
// square's share of the marks' anisotropy.
constexpr int kStates = 11;
using Row8 = Eigen::Matrix<double, 1, kStates>;
using Mat8 = Eigen::Matrix<double, kStates, kStates>;
using Vec8 = Eigen::Matrix<double, kStates, 1>;
// The fitted shifts: the marks' tensor (a, b, c); the square's edge bias s (its mean over
// directions) and kappa, the ratio of the square's anisotropic shift to the marks' (square_shift).
using Dil = Eigen::Matrix<double, 5, 1>;

// The marks' dilation along the outward unit normal o: o^T D o with D = [[a, b], [b, c]], and its
// gradient with respect to (a, b, c).
Vec3 dilation_gradient(const Vec2& o) { return Vec3(o.x() * o.x(), 2.0 * o.x() * o.y(), o.y() * o.y()); }
// The anisotropic part of the marks' dilation along o, o^T D o - tr(D) / 2, as the gradient q with
// respect to (a, b, c): (ox^2 - 1/2, 2 ox oy, oy^2 - 1/2).
Vec3 anisotropy_gradient(const Vec2& o) { return Vec3(o.x() * o.x() - 0.5, 2.0 * o.x() * o.y(), o.y() * o.y() - 0.5); }
// lead: the square side's shift along its bright -> dark unit normal o, px: s + kappa (o^T D o -
// tr(D) / 2). Motion blur widens every step across its path and not along it, the marks' and the
// square's alike; the marks' tensor D measures its direction and length, and kappa (fitted) how much
// more or less the square's step (other levels through the same response) moves under it. Without
// it (PoseObservations::square_bias_anisotropic false) the shift is s alone (kappa unused).
double square_shift(const Vec2& o, const Dil& dil, bool anisotropic) {
  return anisotropic ? dil(3) + dil(4) * anisotropy_gradient(o).dot(dil.head<3>()) : dil(3);
}
using Mat36 = Eigen::Matrix<double, 3, 6>;
enum Group { kPointRow = 0, kEdgeRow = 1, kLineRow = 2 };

// Lower Cholesky factor of a 2x2 positive semi-definite matrix (zero where it is singular).
Eigen::Matrix2d cholesky2(const Eigen::Matrix2d& C) {
  Eigen::Matrix2d L = Eigen::Matrix2d::Zero();
  const double l00 = std::sqrt(std::max(0.0, C(0, 0)));
  if (l00 <= 1e-300) {
    L(1, 1) = std::sqrt(std::max(0.0, C(1, 1)));
    return L;
  }
  L(0, 0) = l00;
  L(1, 0) = C(1, 0) / l00;
  L(1, 1) = std::sqrt(std::max(0.0, C(1, 1) - L(1, 0) * L(1, 0)));
  return L;
}

// vspeed6: CameraModel::project and normalized_from_pixel for the LM's residuals, inlined for a
// camera without distortion (the same operations in the same order as camera.cpp: the same
// numbers), the camera's own functions otherwise. They were calls into another translation unit,
// each testing the five distortion coefficients again, 2-3 per residual and iteration.
class ResidualCamera {
 public:
  explicit ResidualCamera(const CameraModel& c)
      : camera_(c), pinhole_(!c.has_distortion()), fx_(c.fx_px), fy_(c.fy_px), cx_(c.cx_px), cy_(c.cy_px) {}
  bool project(const Vec3& p, Vec2& uv, Eigen::Matrix<double, 2, 3>* J) const {
    if (!pinhole_) return camera_.project(p, uv, J);
    if (!(p.z() > 1e-9)) return false;
    const double iz = 1.0 / p.z();
    const Vec2 xn(p.x() * iz, p.y() * iz);
    uv = Vec2(fx_ * xn.x() + cx_, fy_ * xn.y() + cy_);
    if (J) *J << fx_ * iz, 0, -fx_ * xn.x() * iz, 0, fy_ * iz, -fy_ * xn.y() * iz;
    return true;
  }
  Vec2 normalized_from_pixel(const Vec2& uv) const {
    if (!pinhole_) return camera_.normalized_from_pixel(uv);
    return Vec2((uv.x() - cx_) / fx_, (uv.y() - cy_) / fy_);
  }
  bool pinhole() const { return pinhole_; }
  // vspeed9: project() of a pinhole camera for p.z() > 1e-9 with iz = 1 / p.z() computed by the
  // caller (the same operations after it).
  void project_pinhole(const Vec3& p, double iz, Vec2& uv, Eigen::Matrix<double, 2, 3>& J) const {
    const Vec2 xn(p.x() * iz, p.y() * iz);
    uv = Vec2(fx_ * xn.x() + cx_, fy_ * xn.y() + cy_);
    J << fx_ * iz, 0, -fx_ * xn.x() * iz, 0, fy_ * iz, -fy_ * xn.y() * iz;
  }

 private:
  const CameraModel& camera_;
  bool pinhole_;
  double fx_, fy_, cx_, cy_;
};

// vspeed8: the edge points' normalised image coordinates, constant over a fit: computed once per
// refine_pose (the same values normalized_from_pixel gives in every evaluation) into a buffer on the
// stack (no allocation); more points than kMaxEdgeXn are normalised in each evaluation, as before.
// vspeed9: also each line's constants (LineConst: the scatter's Cholesky factor, 1 / sigma and
// sqrt(count), the same values for_each_residual computed in every evaluation), for at most
// kMaxLineConst lines (more: computed in each evaluation, as before); and drop_outliers uses them too.
constexpr std::size_t kMaxEdgeXn = 256;
constexpr std::size_t kMaxStagedEdges = 128;  // for_each_residual's staged edge rows (buffer on the stack)
constexpr std::size_t kMaxLineConst = 64;
struct LineConst {
  Eigen::Matrix2d lc;  // cholesky2(scatter): scatter = lc lc^T
  double w = 0;        // 1 / sigma_px
  double sq = 0;       // sqrt(count)
};
LineConst line_const_of(const LineObservation& L) {
  LineConst c;
  c.lc = cholesky2(L.scatter);
  c.w = 1.0 / L.sigma_px;
  c.sq = std::sqrt(static_cast<double>(L.count));
  return c;
}
struct FitConst {
  std::array<Vec2, kMaxEdgeXn> xn;
  std::array<LineConst, kMaxLineConst> lines;
  const Vec2* edge_xn = nullptr;     // xn.data() once filled, else null
  const LineConst* line = nullptr;   // lines.data() once filled, else null
  FitConst(const FitConst&) = delete;  // the pointers point into this object's own arrays
  FitConst& operator=(const FitConst&) = delete;
  FitConst(const CameraModel& camera_model, const PoseObservations& obs) {
    if (obs.edge_px.size() <= kMaxEdgeXn) {
      const ResidualCamera camera(camera_model);
      for (std::size_t i = 0; i < obs.edge_px.size(); ++i) xn[i] = camera.normalized_from_pixel(obs.edge_px[i]);
      edge_xn = xn.data();
    }
    if (obs.lines.size() <= kMaxLineConst) {
      for (std::size_t j = 0; j < obs.lines.size(); ++j) lines[j] = line_const_of(obs.lines[j]);
      line = lines.data();
    }
  }
};

// vspeed9: out[i] = num / den[i] (num_each: num[i] / den[i]) and out[i] = sqrt(in[i]) for i < n,
// two at a time (SSE2's divpd / sqrtpd: the same correctly rounded results as one at a time, for
// half the divider's turns). The LM's residuals wait mostly on their divisions and roots.
inline void divide_all(double num, const double* den, double* out, std::size_t n) {
  std::size_t i = 0;
#if defined(__SSE2__)
  const __m128d a = _mm_set1_pd(num);
  for (; i + 2 <= n; i += 2) _mm_storeu_pd(out + i, _mm_div_pd(a, _mm_loadu_pd(den + i)));
#endif
  for (; i < n; ++i) out[i] = num / den[i];
}
inline void sqrt_all(const double* in, double* out, std::size_t n) {
  std::size_t i = 0;
#if defined(__SSE2__)
  for (; i + 2 <= n; i += 2) _mm_storeu_pd(out + i, _mm_sqrt_pd(_mm_loadu_pd(in + i)));
#endif
  for (; i < n; ++i) out[i] = std::sqrt(in[i]);
}

// Visits every residual (divided by its sigma) with its Jacobian row and group; returns false if a
// point is behind the camera. edge_xn: the edge points' normalised coordinates (FitConst), or null.
// The fit's state: the pose, the marks' dilation tensor (a, b, c) (PoseFit::dilation_px) and the
// square's edge bias (PoseFit::square_bias_px, square_blur_ratio) in dil = (a, b, c, s, kappa).
// line_const: the lines' LineConst (FitConst), or null.
// lines_only: only the lines' rows (the covariance's shared line errors, after the fit).
template <typename Visit>
bool for_each_residual(const CameraModel& camera_model, const PoseObservations& obs, const Pose& T, const Dil& dil,
                       const Vec2* edge_xn, const LineConst* line_const, Visit&& visit, bool lines_only = false) {
  const ResidualCamera camera(camera_model);
  Eigen::Matrix<double, 2, 3> Jp;
  Vec2 uv;
  const double wp = 1.0 / obs.point_sigma_px;
  for (std::size_t i = 0; i < (lines_only ? 0 : obs.points_D.size()); ++i) {
    const Vec3 Rp = T.R * obs.points_D[i];
    if (!camera.project(Rp + T.t, uv, &Jp)) return false;
    Eigen::Matrix<double, 2, kStates> J = Eigen::Matrix<double, 2, kStates>::Zero();
    J.leftCols<3>() = wp * Jp;
    J.middleCols<3>(3) = -wp * Jp * skew(Rp);
    const Vec2 r = wp * (uv - obs.points_px[i]);
    visit(kPointRow, r.x(), J.row(0));
    visit(kPointRow, r.y(), J.row(1));
  }
  const Vec3 e3_D = T.R.col(2);  // the deck normal in C
  const double plane_offset = e3_D.dot(T.t);
  const double we = 1.0 / obs.edge_sigma_px;
  // An edge point's row in three stages (vspeed8: with edge_xn, each stage runs over all points
  // before the next: every stage is a chain of a division and a square root or two, which a
  // whole row per point left waiting on each other; the stages of different points overlap. The
  // same operations on the same values, the rows visited in the same order. A point that fails
  // makes the whole evaluation fail either way).
  // 1. The circle's point at the azimuth of the measured edge point through the deck plane.
  const auto azimuth = [&](std::size_t i, Vec2& cs) {
    // Closest point of the deck circle to the measured edge point, through the deck plane.
    const Vec2 xn = edge_xn ? edge_xn[i] : camera.normalized_from_pixel(obs.edge_px[i]);
    const Vec3 d(xn.x(), xn.y(), 1.0);
    const double den = e3_D.dot(d);
    if (std::abs(den) < 1e-12) return false;
    const Vec3 p_D = T.R.transpose() * ((plane_offset / den) * d - T.t);
    // The circle's point at the azimuth phi of p_D: (cos phi, sin phi) = p_D.xy / |p_D.xy| (vspeed:
    // no atan2 / sin / cos per residual and iteration; phi is undefined only at the centre).
    const double r_D = std::sqrt(p_D.x() * p_D.x() + p_D.y() * p_D.y());
    const double cphi = r_D > 1e-300 ? p_D.x() / r_D : 1.0, sphi = r_D > 1e-300 ? p_D.y() / r_D : 0.0;
    cs = Vec2(cphi, sphi);
    return true;
  };
  // 2. Its projection and the image normal there.
  const auto projection = [&](std::size_t i, const Vec2& cs, Vec3& Rq, Vec2& uv_q, Eigen::Matrix<double, 2, 3>& Jq,
                              Vec2& nrm) {
    const double cphi = cs.x(), sphi = cs.y();
    const double rho = obs.edge_radius_m[i];
    Rq = T.R * Vec3(rho * cphi, rho * sphi, 0.0);
    if (!camera.project(Rq + T.t, uv_q, &Jq)) return false;
    // The normal of the projected circle at phi (perspective does not keep the radial direction
    // normal to the image of a circle): the image of the circle's tangent, turned a quarter.
    const Vec2 tangent = Jq * (T.R * Vec3(-sphi, cphi, 0.0));
    if (tangent.squaredNorm() < 1e-300) return false;
    nrm = Vec2(tangent.y(), -tangent.x()).normalized();
    if (nrm.dot(obs.edge_normal[i]) < 0) nrm = -nrm;
    return true;
  };
  // 3. The row.
  const auto edge_row = [&](std::size_t i, const Vec3& Rq, const Vec2& uv_q, const Eigen::Matrix<double, 2, 3>& Jq,
                            const Vec2& nrm) {
    const Eigen::RowVector2d n = nrm.transpose();
    // The marks' dilation moves the measured edge by dil(0) along its outward normal (from the mark
    // to the ground, edge_normal): the model point minus the corrected measurement.
    Row8 J = Row8::Zero();
    J.leftCols<3>() = we * n * Jq;
    J.middleCols<3>(3) = -we * n * Jq * skew(Rq);
    double r = n.dot(uv_q - obs.edge_px[i]);
    if (obs.estimate_dilation) {
      const double cd = nrm.dot(obs.edge_normal[i]);
      const Vec3 gd = dilation_gradient(obs.edge_normal[i]);
      r += cd * gd.dot(dil.head<3>());
      J.middleCols<3>(6) = we * cd * gd.transpose();
    }
    visit(kEdgeRow, we * r, J);
  };
  struct EdgeStage {
    Vec2 cs, uv, nrm;
    Vec3 Rq;
    Eigen::Matrix<double, 2, 3> Jp;
  };
  const std::size_t n_edges = lines_only ? 0 : obs.edge_px.size();
  if (edge_xn && n_edges <= kMaxStagedEdges && camera.pinhole()) {
    // vspeed9: stages 1 and 2 with their divisions and square roots two points at a time
    // (divide_all, sqrt_all), each between the operations before and after it as in azimuth() and
    // projection() above: the same operations on the same values.
    std::array<EdgeStage, kMaxStagedEdges> st;
    alignas(16) std::array<double, kMaxStagedEdges> va{}, vb;  // (va zeroed: the compiler cannot see it is filled first)
    // 1. azimuth(): den, plane_offset / den, p_D, r_D = sqrt(.), (cos, sin) = p_D.xy / r_D.
    for (std::size_t i = 0; i < n_edges; ++i) {
      const Vec2& xn = edge_xn[i];
      const Vec3 d(xn.x(), xn.y(), 1.0);
      va[i] = e3_D.dot(d);
      if (std::abs(va[i]) < 1e-12) return false;
    }
    divide_all(plane_offset, va.data(), vb.data(), n_edges);
    for (std::size_t i = 0; i < n_edges; ++i) {
      const Vec2& xn = edge_xn[i];
      const Vec3 d(xn.x(), xn.y(), 1.0);
      const Vec3 p_D = T.R.transpose() * (vb[i] * d - T.t);
      st[i].cs = p_D.head<2>();
      va[i] = p_D.x() * p_D.x() + p_D.y() * p_D.y();
    }
    sqrt_all(va.data(), vb.data(), n_edges);
    for (std::size_t i = 0; i < n_edges; ++i) {
      const double r_D = vb[i];
      // (p_D.x / r_D, p_D.y / r_D) as one packet division (Eigen's), (1, 0) at the centre.
      st[i].cs = r_D > 1e-300 ? Vec2(st[i].cs / r_D) : Vec2(1.0, 0.0);
    }
    // 2. projection(): Rq, the point in C (z > 1e-9), 1 / z, its projection and Jacobian, the
    // circle's image tangent, the normal = the tangent turned / its norm.
    for (std::size_t i = 0; i < n_edges; ++i) {
      const double cphi = st[i].cs.x(), sphi = st[i].cs.y();
      const double rho = obs.edge_radius_m[i];
      st[i].Rq = T.R * Vec3(rho * cphi, rho * sphi, 0.0);
      va[i] = (st[i].Rq + T.t).z();
      if (!(va[i] > 1e-9)) return false;
    }
    divide_all(1.0, va.data(), vb.data(), n_edges);
    for (std::size_t i = 0; i < n_edges; ++i) {
      const double cphi = st[i].cs.x(), sphi = st[i].cs.y();
      camera.project_pinhole(st[i].Rq + T.t, vb[i], st[i].uv, st[i].Jp);
      const Vec2 tangent = st[i].Jp * (T.R * Vec3(-sphi, cphi, 0.0));
      va[i] = tangent.squaredNorm();
      if (va[i] < 1e-300) return false;
      st[i].nrm = Vec2(tangent.y(), -tangent.x());
    }
    sqrt_all(va.data(), vb.data(), n_edges);
    for (std::size_t i = 0; i < n_edges; ++i) {
      // normalized(): the vector / sqrt(its squared norm), which is the tangent's (> 0 here).
      Vec2 nrm = st[i].nrm / vb[i];
      if (nrm.dot(obs.edge_normal[i]) < 0) nrm = -nrm;
      st[i].nrm = nrm;
    }
    for (std::size_t i = 0; i < n_edges; ++i) edge_row(i, st[i].Rq, st[i].uv, st[i].Jp, st[i].nrm);
  } else if (edge_xn && n_edges <= kMaxStagedEdges) {
    std::array<EdgeStage, kMaxStagedEdges> st;
    for (std::size_t i = 0; i < n_edges; ++i)
      if (!azimuth(i, st[i].cs)) return false;
    for (std::size_t i = 0; i < n_edges; ++i)
      if (!projection(i, st[i].cs, st[i].Rq, st[i].uv, st[i].Jp, st[i].nrm)) return false;
    for (std::size_t i = 0; i < n_edges; ++i) edge_row(i, st[i].Rq, st[i].uv, st[i].Jp, st[i].nrm);
  } else {
    for (std::size_t i = 0; i < n_edges; ++i) {
      EdgeStage e;
      if (!azimuth(i, e.cs) || !projection(i, e.cs, e.Rq, e.uv, e.Jp, e.nrm)) return false;
      edge_row(i, e.Rq, e.uv, e.Jp, e.nrm);
    }
  }
  if (obs.lines.empty()) return true;
  // vspeed8: the products with K = [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] (CameraModel::K) and with
  // the skew matrices written out without their zero entries: every entry below is the sum of the
  // same two nonzero products as in the matrix expressions before (adding a zero product leaves a
  // sum as it was, and a sum of two terms does not depend on their order), so the same numbers. The
  // two entries with three nonzero products keep Eigen's order: its product's third row sums
  // t0 + (t1 + t2), the row vector times matrix (t0 + t1) + t2 (checked bit for bit against the
  // expressions: the campaigns' outputs are identical).
  const double fx = camera_model.fx_px, fy = camera_model.fy_px, cx = camera_model.cx_px, cy = camera_model.cy_px;
  // -K skew(v) (the last column's (2, 2) entry is zero).
  const auto minus_k_skew = [&](const Vec3& v, Mat3& N) {
    const double x = v.x(), y = v.y(), z = v.z();
    N << cx * y, fx * z - cx * x, -(fx * y), cy * y - fy * z, -(cy * x), fy * x, y, -x, 0.0;
  };
  for (std::size_t line = 0; line < obs.lines.size(); ++line) {
    const LineObservation& L = obs.lines[line];
    // The deck line's image in undistorted pixels: l = (K A) x (K B), scaled to a unit normal.
    const Vec3 RA = T.R * L.a_D, RB = T.R * L.b_D;
    const Vec3 A = RA + T.t, B = RB + T.t;
    if (A.z() <= 1e-9 || B.z() <= 1e-9) return false;
    const Vec3 a(fx * A.x() + cx * A.z(), fy * A.y() + cy * A.z(), A.z());
    const Vec3 b(fx * B.x() + cx * B.z(), fy * B.y() + cy * B.z(), B.z());
    const Vec3 l = a.cross(b);
    const double s = l.head<2>().norm();
    if (s < 1e-300) return false;
    const Vec3 lh = l / s;
    // dl = -skew(b) dA + skew(a) dB with dA = [K | -K skew(RA)], dB = [K | -K skew(RB)].
    Mat3 NA, NB;
    minus_k_skew(RA, NA);
    minus_k_skew(RB, NB);
    Mat36 dl;
    dl.col(0) << 0.0, a.z() * fx - b.z() * fx, b.y() * fx - a.y() * fx;
    dl.col(1) << b.z() * fy - a.z() * fy, 0.0, a.x() * fy - b.x() * fy;
    dl.col(2) << (b.z() * cy - b.y()) + (a.y() - a.z() * cy), (b.x() - b.z() * cx) + (a.z() * cx - a.x()),
        (b.y() * cx - b.x() * cy) + (a.x() * cy - a.y() * cx);
    for (int j = 0; j < 3; ++j) {
      const double pa0 = NA(0, j), pa1 = NA(1, j), pa2 = NA(2, j), pb0 = NB(0, j), pb1 = NB(1, j), pb2 = NB(2, j);
      dl.col(3 + j) << (b.z() * pa1 - b.y() * pa2) + (a.y() * pb2 - a.z() * pb1),
          (b.x() * pa2 - b.z() * pa0) + (a.z() * pb0 - a.x() * pb2), (b.y() * pa0 - b.x() * pa1) + (a.x() * pb1 - a.y() * pb0);
    }
    // dlh = (I - lh p^T) dl / s with p = (lh.x, lh.y, 0): its third column is (0, 0, 1).
    const double m00 = 1.0 - lh.x() * lh.x(), m01 = -(lh.x() * lh.y()), m10 = -(lh.y() * lh.x()), m11 = 1.0 - lh.y() * lh.y();
    const double m20 = -(lh.z() * lh.x()), m21 = -(lh.z() * lh.y());
    // (vspeed9: the 18 numerators first, then their divisions by s two at a time: the same values.)
    alignas(16) std::array<double, 18> q;  // dlh(r, j) = q[6 r + j]
    for (int j = 0; j < 6; ++j) {
      q[static_cast<std::size_t>(j)] = m00 * dl(0, j) + m01 * dl(1, j);
      q[static_cast<std::size_t>(6 + j)] = m10 * dl(0, j) + m11 * dl(1, j);
      q[static_cast<std::size_t>(12 + j)] = m20 * dl(0, j) + (m21 * dl(1, j) + dl(2, j));
    }
    {
      std::size_t k = 0;
#if defined(__SSE2__)
      const __m128d sv = _mm_set1_pd(s);
      for (; k < 18; k += 2) _mm_store_pd(q.data() + k, _mm_div_pd(_mm_load_pd(q.data() + k), sv));
#endif
      for (; k < 18; ++k) q[k] /= s;
    }
    Mat36 dlh;
    for (int j = 0; j < 6; ++j)
      for (int r = 0; r < 3; ++r) dlh(r, j) = q[static_cast<std::size_t>(6 * r + j)];
    const LineConst lcst = line_const ? line_const[line] : line_const_of(L);
    const double w = lcst.w;
    // Sum over the samples of (n.q + l2)^2 = count d^2 + n^T scatter n, d = n.centroid + l2:
    // three rows, the offset at the centroid, and the normal against the scatter's Cholesky factor.
    const double sq = lcst.sq;
    // A dilation moves every sample by dil along the line's outward direction: only the offset changes.
    const Eigen::RowVector3d cd(L.centroid_px.x(), L.centroid_px.y(), 1.0);
    const bool dg = obs.estimate_dilation && L.dilation_group == 1;
    Row8 J = Row8::Zero();
    {
      const double c0 = w * sq * cd(0), c1 = w * sq * cd(1), c2 = w * sq * cd(2);
      for (int j = 0; j < 6; ++j) J(j) = (c0 * dlh(0, j) + c1 * dlh(1, j)) + c2 * dlh(2, j);
    }
    double r1 = cd.dot(lh);
    if (dg) {
      const double no = lh.head<2>().dot(L.outward);
      const Vec3 gd = dilation_gradient(L.outward);
      r1 -= no * gd.dot(dil.head<3>());
      J.middleCols<3>(6) = -w * sq * no * gd.transpose();
    } else if (obs.estimate_dilation && L.dilation_group == 2) {
      // vbias: the square's side, moved by the edge bias along its bright -> dark normal; lead: and
      // by kappa times the marks' anisotropic dilation (square_shift).
      const double no = lh.head<2>().dot(L.outward);
      r1 -= no * square_shift(L.outward, dil, obs.square_bias_anisotropic);
      J(9) = -w * sq * no;
      if (obs.square_bias_anisotropic) {
        const Vec3 qa = anisotropy_gradient(L.outward);
        J(10) = -w * sq * no * qa.dot(dil.head<3>());
        J.middleCols<3>(6) = -w * sq * no * dil(4) * qa.transpose();
      }
    }
    visit(kLineRow, w * sq * r1, J);
    const Eigen::Matrix2d& Lc = lcst.lc;  // scatter = Lc Lc^T
    const Eigen::Matrix<double, 2, 6> dn = dlh.topRows<2>();
    for (int k = 0; k < 2; ++k) {
      const Eigen::RowVector2d lk = Lc.col(k).transpose();
      J.setZero();
      J.leftCols<6>() = w * lk * dn;
      visit(kLineRow, w * lk.dot(lh.head<2>().transpose()), J);
    }
  }
  return true;
}

struct Normal {
  Mat8 H = Mat8::Zero();
  Vec8 g = Vec8::Zero();
  double cost = 0;
  std::array<double, 3> ss{};  // per group, sigma-scaled
};

bool normal_equations(const CameraModel& camera, const PoseObservations& obs, const Pose& T, const Dil& dil,
                      const FitConst& fc, Normal& ne) {
  ne = Normal{};
  const double kr = obs.robust_k_sigma;
  // Adds rows with the IRLS weight of their measure u (Huber: 1 within k, k / u beyond) and the
  // measure's robust cost n rho(u), rho(u) = u^2 within k, 2 k u - k^2 beyond (n = samples).
  const auto add = [&](int group, const double* r, const Row8* J, int rows, double u, double n) {
    const double w = (kr > 0 && u > kr) ? kr / u : 1.0;
    double ss = 0;
    for (int i = 0; i < rows; ++i) {
      // vspeed5: only the upper triangle, which is all that is read (refine_pose's selfadjointView),
      // and no products with the row's zero entries (adding a zero leaves the sums as they were):
      // the same sums, bit for bit, as the weighted outer product w J^T J and w J^T r, whose
      // entries are (w J_a) J_b and (w J_a) r.
      // Every row has the pose's 6 columns; the dilation tensor's 3 and the square bias' 2 only
      // for some kinds of row: their blocks are skipped where those columns are zero.
      // (vspeed5: written out over the upper triangle's entries, H(a, b) += (w J_a) J_b for a <= b,
      // instead of the blocks' full outer products: the same products and sums per entry.)
      const Row8& Ji = J[i];
      const Row8 wJ = w * Ji;
      double* H = ne.H.data();  // column-major: H(a, b) = H[b * kStates + a]
      const auto add_columns = [&](int b0, int b1, int a_end) {  // columns b0 <= b < b1, rows a <= min(b, a_end)
        for (int b = b0; b < b1; ++b) {
          const double jb = Ji(b);
          double* col = H + b * kStates;
          const int a1 = std::min(b, a_end);
          for (int a = 0; a <= a1; ++a) col[a] += wJ(a) * jb;
        }
      };
      add_columns(0, 6, 5);
      if (Ji(6) != 0.0 || Ji(7) != 0.0 || Ji(8) != 0.0) add_columns(6, 9, 8);
      if (Ji(9) != 0.0 || Ji(10) != 0.0) add_columns(9, 11, 10);
      for (int a = 0; a < kStates; ++a) ne.g(a) += wJ(a) * r[i];
      ss += r[i] * r[i];
    }
    const double c = (kr > 0 && u > kr) ? n * (2.0 * kr * u - kr * kr) : ss;
    ne.cost += c;
    ne.ss[static_cast<std::size_t>(group)] += ss;
  };
  // A line's three rows come one after the other (offset, then the scatter's two): buffered, so
  // that the line is weighted as one measure (its samples' RMS distance in sigmas).
  std::array<double, 3> lr{};
  std::array<Row8, 3> lJ;
  int nl = 0;
  std::size_t line = 0;
  const bool ok = for_each_residual(camera, obs, T, dil, fc.edge_xn, fc.line, [&](int group, double r, const Row8& J) {
    if (group != kLineRow) {
      add(group, &r, &J, 1, std::abs(r), 1.0);
      return;
    }
    lr[static_cast<std::size_t>(nl)] = r;
    lJ[static_cast<std::size_t>(nl)] = J;
    if (++nl < 3) return;
    const double n = static_cast<double>(obs.lines[line++].count);
    add(group, lr.data(), lJ.data(), 3, std::sqrt((lr[0] * lr[0] + lr[1] * lr[1] + lr[2] * lr[2]) / n), n);
    nl = 0;
  });
  // The dilations' and the square bias' prior (zero, dilation_prior_px) and kappa's (zero,
  // square_blur_ratio_prior), which also keep an unused one determined.
  for (int k = 0; k < 5; ++k) {
    const double wd = 1.0 / (k < 4 ? obs.dilation_prior_px : obs.square_blur_ratio_prior);
    ne.H(6 + k, 6 + k) += wd * wd;
    ne.g(6 + k) += wd * wd * dil(k);
    ne.cost += wd * wd * dil(k) * dil(k);
  }
  return ok;
}

// lead: the lines' shared errors (PoseObservations::line_systematic_px / _from_fit), summed once
// at the fitted pose (review14 S4: not in every step); [0] their offsets, [1] their tilts. Over
// each line's offset row (sqrt(n) d / sigma) and turn row (its tilt times w sqrt(sum t^2)), with
// the row's IRLS weight w and its extra variance per px^2 of shared error v (n / sigma^2 for the
// offset; n / (3 sigma^2) for the tilt, an error growing linearly to the line's ends): sum
// w j^T j, sum w^2 v j^T j (upper triangles), sum w r^2, sum w v, and the lines counted.
constexpr int kMinSharedLines = 6;
struct SharedSums {
  Mat8 g = Mat8::Zero();
  Mat8 m = Mat8::Zero();
  double r2 = 0, v = 0, w = 0;
  int lines = 0;
};

bool shared_line_sums(const CameraModel& camera, const PoseObservations& obs, const Pose& T, const Dil& dil, const FitConst& fc,
                      std::array<SharedSums, 2>& shared) {
  shared = {};
  const double kr = obs.robust_k_sigma;
  std::array<double, 3> lr{};
  std::array<Row8, 3> lJ;
  int nl = 0;
  std::size_t line = 0;
  return for_each_residual(
      camera, obs, T, dil, fc.edge_xn, fc.line,
      [&](int group, double r, const Row8& J) {
        if (group != kLineRow) return;
        lr[static_cast<std::size_t>(nl)] = r;
        lJ[static_cast<std::size_t>(nl)] = J;
        if (++nl < 3) return;
        nl = 0;
        const std::size_t l = line++;
        const LineObservation& L = obs.lines[l];
        const double n = static_cast<double>(L.count);
        const double u = std::sqrt((lr[0] * lr[0] + lr[1] * lr[1] + lr[2] * lr[2]) / n);
        const double wr = (kr > 0 && u > kr) ? kr / u : 1.0;
        const auto add_shared = [&](SharedSums& sh, const Row8& j, double res, double v) {
          for (int b = 0; b < kStates; ++b) {
            if (j(b) == 0.0) continue;
            for (int a = 0; a <= b; ++a) {
              sh.g(a, b) += wr * j(a) * j(b);
              sh.m(a, b) += wr * wr * v * j(a) * j(b);
            }
          }
          sh.r2 += wr * res * res;
          sh.v += wr * v;
          sh.w += wr;
          ++sh.lines;
        };
        const double s2 = L.sigma_px * L.sigma_px;
        add_shared(shared[0], lJ[0], lr[0], n / s2);
        // The turn: the scatter's two rows w Lc^T n turned onto the samples' own direction (the
        // scatter's major axis u, eigenvalue l1 = sum of t^2 along it): w sqrt(l1) u^T n, the
        // line's tilt in radians times w sqrt(l1). The combination c = sqrt(l1) Lc^-1 u is a unit
        // vector. A shared error e t / h along the line (h = sqrt(3 l1 / n), the half-length of
        // evenly spread samples) adds n e^2 / (3 sigma^2) to that row's variance.
        const Eigen::Matrix2d& S = L.scatter;
        const double ha = 0.5 * (S(0, 0) - S(1, 1)), hb = S(0, 1);
        const double l1 = 0.5 * (S(0, 0) + S(1, 1)) + std::sqrt(ha * ha + hb * hb);
        const Eigen::Matrix2d& Lc = fc.line ? fc.line[l].lc : cholesky2(S);
        const Vec2 u_a(hb, l1 - S(0, 0)), u_b(l1 - S(1, 1), hb);  // both solve (S - l1 I) u = 0
        Vec2 dir = u_a.squaredNorm() >= u_b.squaredNorm() ? u_a : u_b;
        const double dn = dir.norm();
        if (dn > 0 && l1 > 0 && Lc(0, 0) > 1e-12 * std::sqrt(l1) && Lc(1, 1) > 1e-12 * std::sqrt(l1)) {
          dir /= dn;
          // c = sqrt(l1) Lc^-1 u by forward substitution (Lc lower triangular).
          const double c0 = std::sqrt(l1) * dir.x() / Lc(0, 0);
          const double c1 = (std::sqrt(l1) * dir.y() - Lc(1, 0) * c0) / Lc(1, 1);
          add_shared(shared[1], c0 * lJ[1] + c1 * lJ[2], c0 * lr[1] + c1 * lr[2], n / (3.0 * s2));
        }
      },
      true);
}

Pose perturbed(const Pose& T, const Eigen::Matrix<double, 6, 1>& d) {
  Pose out;
  out.t = T.t + d.head<3>();
  out.R = rotation_from_vector(d.tail<3>()) * T.R;
  return out;
}

}  // namespace

bool pose_residuals(const CameraModel& camera, const PoseObservations& obs, const Pose& T, Eigen::VectorXd& r,
                    Eigen::MatrixXd* J) {
  const int m = obs.residual_count();
  r.resize(m);
  if (J) J->resize(m, 6);
  int k = 0;
  // vspeed9: with the fit's constants, as refine_pose evaluates them (up to kMaxStagedEdges edge
  // points and kMaxLineConst lines; more take the single pass, which the tests compare it with).
  const FitConst fc(camera, obs);
  return for_each_residual(camera, obs, T, Dil::Zero(), fc.edge_xn, fc.line, [&](int, double ri, const Row8& Ji) {
    r(k) = ri;
    if (J) J->row(k) = Ji.leftCols<6>();
    ++k;
  });
}

bool pose_residuals_at_shifts(const CameraModel& camera, const PoseObservations& obs, const Pose& T, const Dil& shifts,
                              Eigen::VectorXd& r, Eigen::MatrixXd* J) {
  const int m = obs.residual_count();
  r.resize(m);
  if (J) J->resize(m, kStates);
  int k = 0;
  const FitConst fc(camera, obs);
  return for_each_residual(camera, obs, T, shifts, fc.edge_xn, fc.line, [&](int, double ri, const Row8& Ji) {
    r(k) = ri;
    if (J) J->row(k) = Ji;
    ++k;
  });
}

bool refine_pose(const CameraModel& camera, const PoseObservations& obs, Pose& T, PoseFit& fit,
                 double sigma_floor_px, int max_iterations, double step_tol_px, const LmRival* rival) {
  fit = PoseFit{};
  const int m = obs.measurement_count();
  if (m < 6 || !(obs.point_sigma_px > 0) || !(obs.edge_sigma_px > 0)) return false;
  double extent_m = 0;  // the largest distance of a model point from the deck origin
  for (const LineObservation& L : obs.lines) {
    if (L.count < 2 || !(L.sigma_px > 0)) return false;
    extent_m = std::max({extent_m, L.a_D.norm(), L.b_D.norm()});
  }
  for (const Vec3& p : obs.points_D) extent_m = std::max(extent_m, p.norm());
  for (double r : obs.edge_radius_m) extent_m = std::max(extent_m, r);
  if (!(obs.dilation_prior_px > 0) || !(obs.square_blur_ratio_prior > 0) || !(obs.line_systematic_px >= 0)) return false;
  const double f_px = std::max(camera.fx_px, camera.fy_px);
  Dil dil = Dil::Zero();
  const FitConst fc(camera, obs);
  Normal ne;
  if (!normal_equations(camera, obs, T, dil, fc, ne)) return false;
  const auto full = [](const Mat8& upper) {
    Mat8 Hf = upper.selfadjointView<Eigen::Upper>();
    return Hf;
  };
  Mat8 H = full(ne.H);
  // Marquardt's damping relative to each parameter's own curvature, from nearly Gauss-Newton
  // (vspeed: before, 1e-4 x the mean diagonal, which in these units, metres and radians against
  // pixels, damped the first steps ~1e4-fold and took ~15 iterations to reach the minimum).
  double lambda = 1e-3;
  // The image motion of a pose change (dt, dtheta) and a dilation change, bounded: a model point p
  // (|p| <= extent) moves by at most |dt| + |dtheta| extent in C, i.e. by at most 2 f / z_near
  // times that in the image (field of view <= 90 degrees); the dilation moves edges by at most the
  // largest change of a, b, c (x 2).
  const auto motion_bound_px = [&](const Vec3& dt, const Vec3& dtheta, const Dil& ddil) {
    const double z_near = std::max(T.t.z() - extent_m, 0.1 * T.t.z());
    // kappa (dimensionless) moves the square's sides by at most its change times the marks'
    // anisotropy, and a change of D by kappa times the change of D's anisotropy (review13).
    const double anisotropy_px = std::hypot(0.5 * (dil(0) - dil(2)), dil(1));
    const double d_anisotropy_px = std::hypot(0.5 * (ddil(0) - ddil(2)), ddil(1));
    return 2.0 * f_px / std::max(z_near, 1e-9) * (dt.norm() + dtheta.norm() * extent_m) +
           2.0 * ddil.head<4>().cwiseAbs().maxCoeff() + std::abs(ddil(4)) * anisotropy_px + std::abs(dil(4)) * d_anisotropy_px;
  };
  int it = 0;
  for (; it < max_iterations; ++it) {
    // vspeed3: against a rival solution, stop once the comparison is decided (LmRival).
    if (rival && rival->abandon_ratio > 0 && it >= rival->abandon_after && ne.cost > rival->abandon_ratio * rival->cost) {
      fit.rival_stop = PoseFit::RivalStop::kAbandoned;
      break;
    }
    Mat8 A = H;
    A.diagonal() += lambda * (Vec8::Ones() + H.diagonal());
    const Vec8 d = A.ldlt().solve(-ne.g);
    if (!d.allFinite()) return false;
    const Pose trial = perturbed(T, d.head<6>());
    const Dil dil_trial = dil + d.tail<5>();
    Normal nt;
    const bool ok = normal_equations(camera, obs, trial, dil_trial, fc, nt);
    if (ok && nt.cost <= ne.cost) {
      T = trial;
      dil = dil_trial;
      // The step's image motion, bounded.
      const double motion_px = motion_bound_px(d.head<3>(), d.segment<3>(3), d.tail<5>());
      const bool small = motion_px < step_tol_px && lambda < 0.1;  // a small undamped step: converged
      const bool flat = ne.cost - nt.cost <= 1e-12 * std::max(ne.cost, 1e-30);
      ne = nt;
      H = full(ne.H);
      lambda = std::max(lambda / 4.0, 1e-15);
      if (small || flat) {
        fit.converged = true;
        break;
      }
      if (rival && rival->merge_px > 0) {
        // The perturbation that takes the rival to T (as in perturbed(): t + dt, Exp(dtheta) R).
        const Eigen::AngleAxisd dR(Mat3(T.R * rival->T_C_D.R.transpose()));
        const Vec3 dtheta = dR.angle() * dR.axis();
        const Vec3 dt = T.t - rival->T_C_D.t;
        if (motion_bound_px(dt, dtheta, Dil::Zero()) < rival->merge_px) {
          fit.rival_stop = PoseFit::RivalStop::kMerged;
          ++it;
          break;
        }
      }
    } else {
      lambda *= 8.0;
      if (lambda > 1e12) {
        fit.converged = true;  // no further descent: at a minimum within numerical precision
        break;
      }
    }
  }
  fit.iterations = it;
  fit.cost = ne.cost;
  const int n_point_rows = 2 * static_cast<int>(obs.points_D.size());
  const int n_edge = static_cast<int>(obs.edge_px.size());
  const int n_line = obs.line_sample_count();
  fit.point_rms_px = n_point_rows > 0 ? std::sqrt(ne.ss[kPointRow] / n_point_rows) * obs.point_sigma_px : 0.0;
  fit.edge_rms_px = n_edge > 0 ? std::sqrt(ne.ss[kEdgeRow] / n_edge) * obs.edge_sigma_px : 0.0;
  if (n_line > 0) {
    // Unscaled: each line's share of the sigma-scaled sum times its sigma^2 is not separable after
    // the fact, so recompute it at the final pose.
    double ss = 0;
    const Mat3 K = camera.K();
    for (const LineObservation& L : obs.lines) {
      const Vec3 a = K * (T.R * L.a_D + T.t), b = K * (T.R * L.b_D + T.t);
      const Vec3 l = a.cross(b);
      const Vec3 lh = l / std::max(1e-300, l.head<2>().norm());
      double d = lh.head<2>().dot(L.centroid_px) + lh.z();
      if (obs.estimate_dilation && L.dilation_group == 1) d -= lh.head<2>().dot(L.outward) * dilation_gradient(L.outward).dot(dil.head<3>());
      if (obs.estimate_dilation && L.dilation_group == 2) d -= lh.head<2>().dot(L.outward) * square_shift(L.outward, dil, obs.square_bias_anisotropic);
      ss += L.count * d * d + lh.head<2>().dot(L.scatter * lh.head<2>());
    }
    fit.line_rms_px = std::sqrt(ss / n_line);
  }
  const double dof = std::max(1, m - 6);
  fit.chi2_per_dof = ne.cost / dof;
  const double s2 = obs.sigmas_known ? std::max(1.0, fit.chi2_per_dof)
                                     : std::max(sigma_floor_px * sigma_floor_px, fit.chi2_per_dof);
  fit.sigma_px = std::sqrt(s2);
  fit.dilation_px = dil.head<3>();
  fit.square_bias_px = dil(3);
  fit.square_blur_ratio = dil(4);
  fit.square_bias_anisotropy_px = std::abs(dil(4)) * std::hypot(0.5 * (dil(0) - dil(2)), dil(1));
  // The pose's block of the inverse: the dilations marginalised (their uncertainty widens the pose's).
  const Eigen::LDLT<Mat8> ldlt(H);
  if (ldlt.info() != Eigen::Success) return false;
  const Mat8 Hinv = ldlt.solve(Mat8::Identity());
  fit.covariance = s2 * Hinv.topLeftCorner<6, 6>();
  // lead: the lines' shared offsets and tilts (PoseObservations::line_systematic_px). A line's
  // offset row (whitened: sqrt(n) d / sigma) has the variance 1 + v sys^2 instead of 1 (v = n /
  // sigma^2), its turn row 1 + n sys^2 / (3 sigma^2); the estimate's covariance is then
  // H^-1 (H + sys^2 M) H^-1 (SharedSums::m: the rows' outer products times v and their IRLS
  // weight squared; a sandwich: the fit's weights, the model's noise).
  // Not for a rival's refinement (LmRival: the mirror solution, which rarely wins; review14 S4:
  // the lines' pass cost 3-4 % of a frame's time when run for both solutions).
  if ((obs.line_systematic_px > 0 || obs.line_systematic_from_fit) && rival == nullptr) {
    std::array<SharedSums, 2> shared;
    if (!shared_line_sums(camera, obs, T, dil, fc, shared)) return false;
    double excess = 0;  // the cost the shared errors explain, above the rows' noise
    for (int k = 0; k < 2; ++k) {
      const SharedSums& sh = shared[static_cast<std::size_t>(k)];
      const Mat8 G = full(sh.g), M = full(sh.m);
      double tau2 = 0;
      // The method of moments (DerSimonian & Laird 1986, the spread between studies) with the
      // rows' leverages h = w j H^-1 j^T, to first order: E[w r^2] ~ (1 - h)(1 + v tau^2), so
      // tau^2 = (sum w r^2 - sum w (1 - h)) / sum w v (1 - h), the sums of w h and w v h being the
      // traces of H^-1 G and H^-1 M. Only from kMinSharedLines lines (review14 S2: a few lines'
      // estimate is at the mercy of one).
      if (obs.line_systematic_from_fit && sh.lines >= kMinSharedLines) {
        const double free = sh.w - (Hinv * G).trace();
        const double spread = sh.v - (Hinv * M).trace();
        if (free > 0 && spread > 0) tau2 = std::max(0.0, (sh.r2 - free) / spread);
        excess += tau2 * spread;
      }
      const double sys2 = std::max(obs.line_systematic_px * obs.line_systematic_px, tau2);
      (k == 0 ? fit.line_systematic_px : fit.line_systematic_tilt_px) = std::sqrt(sys2);
      if (sys2 > 0) fit.covariance += sys2 * (Hinv * M * Hinv).topLeftCorner<6, 6>();
    }
    // review14 S1: the noise scale's inflation without the shared errors' part of the cost (it is
    // in the term above; counted in s2 too, it was counted twice).
    if (excess > 0 && obs.sigmas_known) {
      const double s2_noise = std::max(1.0, (ne.cost - excess) / dof);
      fit.covariance += (s2_noise - s2) * Hinv.topLeftCorner<6, 6>();
    }
  }
  fit.covariance = 0.5 * (fit.covariance + fit.covariance.transpose()).eval();
  return T.R.allFinite() && T.t.allFinite() && fit.covariance.allFinite();
}

int drop_outliers(const CameraModel& camera, const Pose& T, const PoseFit& fit, double k_sigma, double min_px,
                  PoseObservations& obs) {
  // Per line: the sum of its three rows' squares times sigma^2 is the samples' sum of squared
  // distances; per edge point: its row times sigma.
  const std::size_t n_points = obs.points_D.size(), n_edges = obs.edge_px.size();
  std::size_t row = 0;
  double line_ss = 0;
  bool any = false;
  Dil dil;
  dil << fit.dilation_px, fit.square_bias_px, fit.square_blur_ratio;
  // vspeed9: the fit's constants as in refine_pose (the staged edge rows: the same residuals). The
  // edges are marked only once every row's stages have succeeded (a point behind the camera fails
  // the pass before any is marked).
  const FitConst fc(camera, obs);
  const bool ok = for_each_residual(camera, obs, T, dil, fc.edge_xn, fc.line, [&](int group, double r, const Row8&) {
    if (group == kEdgeRow) {
      const std::size_t i = row - 2 * n_points;
      if (std::abs(r) * obs.edge_sigma_px > std::max(k_sigma * obs.edge_sigma_px, min_px)) {
        obs.edge_radius_m[i] = -1.0;  // marked
        any = true;
      }
    } else if (group == kLineRow) {
      const std::size_t j = (row - 2 * n_points - n_edges) / 3;
      line_ss += r * r;
      if ((row - 2 * n_points - n_edges) % 3 == 2) {
        LineObservation& L = obs.lines[j];
        const double rms_px = L.sigma_px * std::sqrt(line_ss / L.count);
        if (rms_px > std::max(k_sigma * L.sigma_px, min_px)) {
          L.count = 0;  // marked
          any = true;
        }
        line_ss = 0;
      }
    }
    ++row;
  });
  if (!ok || !any) return 0;
  int dropped = 0;
  std::size_t k = 0;
  for (std::size_t i = 0; i < n_edges; ++i) {
    if (obs.edge_radius_m[i] < 0) {
      ++dropped;
      continue;
    }
    obs.edge_px[k] = obs.edge_px[i];
    obs.edge_normal[k] = obs.edge_normal[i];
    obs.edge_radius_m[k] = obs.edge_radius_m[i];
    ++k;
  }
  obs.edge_px.resize(k);
  obs.edge_normal.resize(k);
  obs.edge_radius_m.resize(k);
  k = 0;
  for (std::size_t j = 0; j < obs.lines.size(); ++j) {
    if (obs.lines[j].count == 0) {
      ++dropped;
      continue;
    }
    obs.lines[k++] = obs.lines[j];
  }
  obs.lines.resize(k);
  return dropped;
}

Mat3 rotation_from_vector(const Vec3& w) {
  const double a = w.norm();
  if (a < 1e-300) return Mat3::Identity();
  return Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

Pose rotated_180_about_deck_z(const Pose& T) {
  Pose out = T;
  out.R.col(0) = -T.R.col(0);
  out.R.col(1) = -T.R.col(1);
  return out;
}

}  // namespace shipland::vision
