#include "shipland/vision/reconstruction.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "shipland/core/helipad.hpp"
#include "shipland/core/random.hpp"

namespace shipland::vision {
namespace {

// A random pose of the deck in front of the camera: 2-8 sizes away, tilted up to 50 degrees.
Pose random_pose(Rng& rng, double size_m) {
  const double dist = rng.uniform(2.0, 8.0) * size_m;
  const Vec3 rpy(rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6), rng.uniform(-3.1, 3.1));
  Pose T = Pose::from_xyz_rpy(Vec3(rng.uniform(-0.1, 0.1) * dist, rng.uniform(-0.1, 0.1) * dist, dist), rpy);
  return T;
}

CameraModel distorted_camera() {
  CameraModel c = CameraModel::paper_default();
  c.distortion = {-0.12, 0.05, 0.001, -0.0008, 0.0};
  return c;
}

TEST(Reconstruction, HomographyRoundTripsRandomPlaneMaps) {
  Rng rng(21, 0);
  for (int trial = 0; trial < 100; ++trial) {
    Mat3 H0;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) H0(r, c) = rng.normal();
    H0(2, 2) = 5.0;
    H0(2, 0) *= 0.1;
    H0(2, 1) *= 0.1;
    std::array<Vec2, 8> xy, uv;
    for (int i = 0; i < 8; ++i) {
      xy[static_cast<std::size_t>(i)] = Vec2(rng.uniform(-1, 1), rng.uniform(-1, 1));
      uv[static_cast<std::size_t>(i)] = apply_homography(H0, xy[static_cast<std::size_t>(i)]);
    }
    Mat3 H;
    ASSERT_TRUE(homography_dlt(xy.data(), uv.data(), 8, H));
    for (int i = 0; i < 20; ++i) {
      const Vec2 p(rng.uniform(-1, 1), rng.uniform(-1, 1));
      EXPECT_LT((apply_homography(H, p) - apply_homography(H0, p)).norm(), 1e-8 * (1 + apply_homography(H0, p).norm()));
    }
  }
  // Collinear points are degenerate.
  std::array<Vec2, 4> line{Vec2(0, 0), Vec2(1, 1), Vec2(2, 2), Vec2(3, 3)};
  Mat3 H;
  EXPECT_FALSE(homography_dlt(line.data(), line.data(), 4, H));
}

// vspeed7: homography_dlt's inverse iteration against the normalised DLT's smallest singular vector
// from a symmetric eigen-solver (what it computed before), on exact and noisy correspondences of 4,
// 8 and 12 points; configurations with three of four points collinear are degenerate.
// gap = lambda_8 / lambda_1 of the normalised A^T A (the smallest singular vector's sensitivity).
Mat3 reference_dlt(const std::vector<Vec2>& xy, const std::vector<Vec2>& uv, double& gap) {
  const auto normalising = [](const std::vector<Vec2>& p) {
    Vec2 c = Vec2::Zero();
    for (const Vec2& q : p) c += q;
    c /= static_cast<double>(p.size());
    double d = 0;
    for (const Vec2& q : p) d += (q - c).norm();
    d /= static_cast<double>(p.size());
    const double s = std::sqrt(2.0) / d;
    Mat3 T;
    T << s, 0, -s * c.x(), 0, s, -s * c.y(), 0, 0, 1;
    return T;
  };
  const Mat3 Ta = normalising(xy), Tb = normalising(uv);
  Eigen::Matrix<double, 9, 9> AtA = Eigen::Matrix<double, 9, 9>::Zero();
  for (std::size_t i = 0; i < xy.size(); ++i) {
    const Vec3 a = Ta * Vec3(xy[i].x(), xy[i].y(), 1.0), b = Tb * Vec3(uv[i].x(), uv[i].y(), 1.0);
    Eigen::Matrix<double, 9, 1> r1, r2;
    r1 << 0, 0, 0, -b.z() * a.x(), -b.z() * a.y(), -b.z() * a.z(), b.y() * a.x(), b.y() * a.y(), b.y() * a.z();
    r2 << b.z() * a.x(), b.z() * a.y(), b.z() * a.z(), 0, 0, 0, -b.x() * a.x(), -b.x() * a.y(), -b.x() * a.z();
    AtA += r1 * r1.transpose() + r2 * r2.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> es(AtA);
  const Eigen::Matrix<double, 9, 1> h = es.eigenvectors().col(0);
  gap = es.eigenvalues()(8) / (es.eigenvalues()(1) - es.eigenvalues()(0));
  Mat3 Hn;
  Hn << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
  Mat3 H = Tb.inverse() * Hn * Ta;
  return H / H(2, 2);
}

TEST(Reconstruction, HomographyIsTheNormalisedDltsLeastSquaresSolution) {
  Rng rng(23, 0);
  double worst = 0;
  for (int trial = 0; trial < 300; ++trial) {
    Mat3 H0;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) H0(r, c) = rng.normal();
    H0(2, 2) = 5.0;
    H0(2, 0) *= 0.1;
    H0(2, 1) *= 0.1;
    const int n = trial % 3 == 0 ? 4 : trial % 3 == 1 ? 8 : 12;
    const double noise = (trial / 3) % 2 == 0 ? 0.0 : 1e-3;  // in units of the image's spread
    std::vector<Vec2> xy, uv;
    for (int i = 0; i < n; ++i) {
      xy.emplace_back(rng.uniform(-1, 1), rng.uniform(-1, 1));
      uv.push_back(apply_homography(H0, xy.back()) + noise * Vec2(rng.normal(), rng.normal()));
    }
    Mat3 H;
    ASSERT_TRUE(homography_dlt(xy.data(), uv.data(), n, H));
    double gap = 0;
    const Mat3 R = reference_dlt(xy, uv, gap);
    // Relative to the solution's own sensitivity to rounding (~1e-16 x gap, in either method).
    const double rel = (H - R).norm() / R.norm() / gap;
    worst = std::max(worst, rel);
    EXPECT_LT(rel, 1e-12) << "trial " << trial << " n " << n << " gap " << gap;
  }
  std::printf("homography vs eigen-solver DLT: worst relative difference / gap %.2e\n", worst);
  // Three of four points on a line, and all of twelve: degenerate.
  const std::array<Vec2, 4> three{Vec2(0, 0), Vec2(1, 0.5), Vec2(2, 1), Vec2(0.3, 2)};
  Mat3 Hs;
  Hs << 20, 3, 10, -2, 18, 10, 0.01, 0.02, 1;
  std::array<Vec2, 4> image;
  for (int i = 0; i < 4; ++i) image[static_cast<std::size_t>(i)] = apply_homography(Hs, three[static_cast<std::size_t>(i)]);
  Mat3 H;
  EXPECT_FALSE(homography_dlt(three.data(), image.data(), 4, H));
  std::array<Vec2, 12> line_xy, line_uv;
  for (int i = 0; i < 12; ++i) {
    line_xy[static_cast<std::size_t>(i)] = Vec2(0.1 * i, 0.2 * i - 0.5);
    line_uv[static_cast<std::size_t>(i)] = Vec2(3.0 * i + 1.0, 7.0 * (i % 5));
  }
  EXPECT_FALSE(homography_dlt(line_xy.data(), line_uv.data(), 12, H));
}

TEST(Reconstruction, PaperEquationsRecoverThePoseFromExactSquareCorners) {
  const HelipadGeometry g;
  Rng rng(22, 0);
  for (const CameraModel& cam : {CameraModel::paper_default(), distorted_camera()}) {
    for (int trial = 0; trial < 200; ++trial) {
      const Pose T = random_pose(rng, g.size_m);
      std::array<Vec2, 4> px;
      const auto sq = g.square_corners_D();
      for (int k = 0; k < 4; ++k) ASSERT_TRUE(cam.project(T * sq[static_cast<std::size_t>(k)], px[static_cast<std::size_t>(k)]));
      Pose out;
      ASSERT_TRUE(paper_pose_from_square(cam, px, g.size_m, out)) << trial;
      const PoseDifference d = pose_difference(out, T);
      EXPECT_LT(d.translation_m, 1e-9);
      EXPECT_LT(d.rotation_rad, 1e-8);
    }
  }
}

PoseObservations observations(const CameraModel& cam, const Pose& T, const HelipadGeometry& g, Rng& rng,
                              double sigma_px, int ring_points) {
  PoseObservations obs;
  for (const Vec3& p : g.h_corners_D()) {
    Vec2 uv;
    cam.project(T * p, uv);
    obs.points_D.push_back(p);
    obs.points_px.push_back(uv + Vec2(rng.normal(0, sigma_px), rng.normal(0, sigma_px)));
  }
  for (int k = 0; k < ring_points; ++k) {
    const double phi = 2 * M_PI * k / ring_points, rho = k % 2 ? g.ring_outer_m() : g.ring_inner_m();
    Vec2 uv, uv2;
    cam.project(T * Vec3(rho * std::cos(phi), rho * std::sin(phi), 0), uv);
    cam.project(T * Vec3(1.01 * rho * std::cos(phi), 1.01 * rho * std::sin(phi), 0), uv2);
    const Vec2 n = (uv2 - uv).normalized();
    // Noise along the normal, and a slide along the edge that must not matter.
    obs.edge_px.push_back(uv + n * rng.normal(0, sigma_px) + Vec2(-n.y(), n.x()) * rng.uniform(-1, 1));
    obs.edge_normal.push_back(n);
    obs.edge_radius_m.push_back(rho);
  }
  return obs;
}

// Central differences (step 1e-7) of the pose residuals along the pose's coordinate k: 0-2 the
// translation (m), 3-5 a rotation vector (rad) applied on the left, as the LM perturbs the pose.
bool numeric_column(const CameraModel& cam, const PoseObservations& obs, const Pose& T, int k, Eigen::VectorXd& num) {
  constexpr double h = 1e-7;
  Pose Tp = T, Tm = T;
  if (k < 3) {
    Tp.t(k) += h;
    Tm.t(k) -= h;
  } else {
    Vec3 w = Vec3::Zero();
    w(k - 3) = h;
    Tp.R = rotation_from_vector(w) * T.R;
    Tm.R = rotation_from_vector(-w) * T.R;
  }
  Eigen::VectorXd rp, rm;
  if (!pose_residuals(cam, obs, Tp, rp, nullptr) || !pose_residuals(cam, obs, Tm, rm, nullptr)) return false;
  num = (rp - rm) / (2 * h);
  return true;
}

TEST(Reconstruction, AnalyticJacobianMatchesNumericDifferences) {
  const HelipadGeometry g;
  Rng rng(23, 0);
  const CameraModel cam = distorted_camera();
  for (int trial = 0; trial < 20; ++trial) {
    const Pose T = random_pose(rng, g.size_m);
    const PoseObservations obs = observations(cam, T, g, rng, 0.05, 16);
    Eigen::VectorXd r0;
    Eigen::MatrixXd J;
    ASSERT_TRUE(pose_residuals(cam, obs, T, r0, &J));
    for (int k = 0; k < 6; ++k) {
      Eigen::VectorXd num;
      ASSERT_TRUE(numeric_column(cam, obs, T, k, num));
      // Point rows exactly; edge rows up to the neglected turn of the normal and slide of the closest
      // point, both multiplied by the residual (0.05 px here).
      EXPECT_LT((num - J.col(k)).cwiseAbs().maxCoeff(), 2e-3 * (1 + J.col(k).cwiseAbs().maxCoeff())) << k;
    }
  }
}

// vspeed8: the line rows (their Jacobian written out without K's and the skew matrices' zeros):
// the H's 12 outline edges as lines of 6 noisy samples each (undistorted pixels), and the edge
// points, against central differences of the residuals.
TEST(Reconstruction, LineRowsJacobianMatchesNumericDifferences) {
  const HelipadGeometry g;
  Rng rng(29, 0);
  const CameraModel cam = distorted_camera();
  const auto corners = g.h_corners_D();
  for (int trial = 0; trial < 20; ++trial) {
    const Pose T = random_pose(rng, g.size_m);
    PoseObservations obs = observations(cam, T, g, rng, 0.05, 8);
    obs.points_D.clear();
    obs.points_px.clear();
    for (int e = 0; e < 12; ++e) {
      LineObservation L;
      L.a_D = corners[static_cast<std::size_t>(e)];
      L.b_D = corners[static_cast<std::size_t>((e + 1) % 12)];
      constexpr int kSamples = 6;
      std::array<Vec2, kSamples> q;
      for (int s = 0; s < kSamples; ++s) {
        const Vec3 X = T * (L.a_D + (s + 0.5) / kSamples * (L.b_D - L.a_D));
        q[static_cast<std::size_t>(s)] = Vec2(cam.fx_px * X.x() / X.z() + cam.cx_px, cam.fy_px * X.y() / X.z() + cam.cy_px) +
                                         Vec2(rng.normal(0, 0.1), rng.normal(0, 0.1));
        L.centroid_px += q[static_cast<std::size_t>(s)] / kSamples;
      }
      for (const Vec2& p : q) L.scatter += (p - L.centroid_px) * (p - L.centroid_px).transpose();
      L.count = kSamples;
      L.sigma_px = 0.5 + 0.1 * e;
      obs.lines.push_back(L);
    }
    Eigen::VectorXd r0;
    Eigen::MatrixXd J;
    ASSERT_TRUE(pose_residuals(cam, obs, T, r0, &J));
    ASSERT_EQ(r0.size(), 8 + 3 * 12);
    for (int k = 0; k < 6; ++k) {
      Eigen::VectorXd num;
      ASSERT_TRUE(numeric_column(cam, obs, T, k, num));
      // The line rows are exact derivatives (only the differences' truncation and rounding).
      const Eigen::VectorXd dl = num.tail(36) - J.col(k).tail(36);
      EXPECT_LT(dl.cwiseAbs().maxCoeff(), 1e-4 * (1 + J.col(k).tail(36).cwiseAbs().maxCoeff())) << k;
      const Eigen::VectorXd de = num.head(8) - J.col(k).head(8);
      EXPECT_LT(de.cwiseAbs().maxCoeff(), 2e-3 * (1 + J.col(k).head(8).cwiseAbs().maxCoeff())) << k;
    }
  }
}

// lead (review13 S1): the Jacobian's columns of the fitted shifts, the marks' tensor (a, b, c), the
// square's bias s and its blur share kappa, against central differences of the residuals, at shifts
// away from zero (kappa couples the square's rows to (a, b, c)); H lines in dilation group 1, the
// square's sides in group 2, the ring's edge points. With the blur share off, kappa's column is zero.
TEST(Reconstruction, TheShiftsColumnsOfTheJacobianMatchNumericalDerivatives) {
  const HelipadGeometry g;
  Rng rng(41, 0);
  const CameraModel cam = CameraModel::paper_default();
  const auto corners = g.h_corners_D();
  const double h = 0.5 * g.size_m;
  const std::array<Vec3, 4> sq{Vec3(h, h, 0), Vec3(-h, h, 0), Vec3(-h, -h, 0), Vec3(h, -h, 0)};
  for (int trial = 0; trial < 10; ++trial) {
    const Pose T = random_pose(rng, g.size_m);
    PoseObservations obs = observations(cam, T, g, rng, 0.05, 24);
    obs.estimate_dilation = true;
    obs.square_bias_anisotropic = trial % 5 != 4;
    const auto add_line = [&](const Vec3& a, const Vec3& b, int group, const Vec2& outward) {
      LineObservation L;
      L.a_D = a;
      L.b_D = b;
      for (int s = 0; s < 5; ++s) {
        Vec2 q;
        cam.project(T * (a + (s + 0.5) / 5 * (b - a)), q);
        L.centroid_px += (q + Vec2(rng.normal(0, 0.2), rng.normal(0, 0.2))) / 5;
      }
      L.scatter = Eigen::Matrix2d::Identity() * 0.01;
      L.count = 5;
      L.sigma_px = 0.3;
      L.dilation_group = group;
      L.outward = outward.normalized();
      obs.lines.push_back(L);
    };
    for (int e = 0; e < 12; ++e)
      add_line(corners[static_cast<std::size_t>(e)], corners[static_cast<std::size_t>((e + 1) % 12)], 1, Vec2(rng.normal(0, 1), rng.normal(0, 1)));
    for (int e = 0; e < 4; ++e) add_line(sq[static_cast<std::size_t>(e)], sq[static_cast<std::size_t>((e + 1) % 4)], 2, Vec2(rng.normal(0, 1), rng.normal(0, 1)));
    Eigen::Matrix<double, 5, 1> shifts;
    shifts << rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(-1.0, 1.0);
    Eigen::VectorXd r, rp, rm;
    Eigen::MatrixXd J;
    ASSERT_TRUE(pose_residuals_at_shifts(cam, obs, T, shifts, r, &J));
    ASSERT_EQ(J.cols(), 11);
    for (int k = 0; k < 5; ++k) {
      const double eps = 1e-6;
      Eigen::Matrix<double, 5, 1> sp = shifts, sm = shifts;
      sp(k) += eps;
      sm(k) -= eps;
      ASSERT_TRUE(pose_residuals_at_shifts(cam, obs, T, sp, rp, nullptr));
      ASSERT_TRUE(pose_residuals_at_shifts(cam, obs, T, sm, rm, nullptr));
      const Eigen::VectorXd num = (rp - rm) / (2 * eps);
      EXPECT_LT((num - J.col(6 + k)).cwiseAbs().maxCoeff(), 1e-5 * (1 + J.col(6 + k).cwiseAbs().maxCoeff())) << trial << " column " << 6 + k;
      EXPECT_GT(J.col(6 + k).cwiseAbs().maxCoeff(), k == 4 && !obs.square_bias_anisotropic ? -1.0 : 1e-3) << trial << " column " << 6 + k;
    }
    if (!obs.square_bias_anisotropic) {
      EXPECT_EQ(J.col(10).cwiseAbs().maxCoeff(), 0.0) << trial;
    }
  }
}

// vspeed9: the LM's staged edge rows (their divisions and roots two points at a time) and its lines'
// constants computed once per fit give the same residuals and Jacobian, bit for bit, as the single
// pass that computes each row on its own: it runs for more than 128 edge points or 64 lines, so the
// same observations with 90 more edge points and 60 more lines (appended: the rows of the first ones
// keep their places among the points' and edges' rows, the lines' rows come last) take it.
TEST(Reconstruction, StagedResidualsEqualTheSinglePassBitForBit) {
  const HelipadGeometry g;
  Rng rng(31, 0);
  const CameraModel cam = CameraModel::paper_default();  // the staged rows are for a pinhole camera
  const auto corners = g.h_corners_D();
  for (int trial = 0; trial < 20; ++trial) {
    const Pose T = random_pose(rng, g.size_m);
    PoseObservations obs = observations(cam, T, g, rng, 0.05, 48);
    obs.estimate_dilation = trial % 2 == 0;
    const auto add_line = [&](PoseObservations& o, const Vec3& a, const Vec3& b, double sigma) {
      LineObservation L;
      L.a_D = a;
      L.b_D = b;
      for (int s = 0; s < 5; ++s) {
        Vec2 q;
        cam.project(T * (a + (s + 0.5) / 5 * (b - a)), q);
        q += Vec2(rng.normal(0, 0.1), rng.normal(0, 0.1));
        L.centroid_px += q / 5;
        L.scatter += Vec2(rng.normal(0, 1), rng.normal(0, 1)) * Vec2(rng.normal(0, 1), rng.normal(0, 1)).transpose();
      }
      L.scatter = (L.scatter * L.scatter.transpose()).eval();  // positive semi-definite
      L.count = 5;
      L.sigma_px = sigma;
      L.dilation_group = 1;
      L.outward = Vec2(0.6, 0.8);
      o.lines.push_back(L);
    };
    for (int e = 0; e < 12; ++e)
      add_line(obs, corners[static_cast<std::size_t>(e)], corners[static_cast<std::size_t>((e + 1) % 12)], 0.5 + 0.1 * e);
    PoseObservations big = obs;
    const PoseObservations more = observations(cam, T, g, rng, 0.05, 90);
    big.edge_px.insert(big.edge_px.end(), more.edge_px.begin(), more.edge_px.end());
    big.edge_normal.insert(big.edge_normal.end(), more.edge_normal.begin(), more.edge_normal.end());
    big.edge_radius_m.insert(big.edge_radius_m.end(), more.edge_radius_m.begin(), more.edge_radius_m.end());
    for (int e = 0; e < 60; ++e) add_line(big, corners[static_cast<std::size_t>(e % 12)], corners[static_cast<std::size_t>((e + 5) % 12)], 0.7);
    ASSERT_GT(big.edge_px.size(), 128u);
    ASSERT_GT(big.lines.size(), 64u);
    Eigen::VectorXd r, rb;
    Eigen::MatrixXd J, Jb;
    ASSERT_TRUE(pose_residuals(cam, obs, T, r, &J));
    ASSERT_TRUE(pose_residuals(cam, big, T, rb, &Jb));
    const int n_pe = 2 * static_cast<int>(obs.points_D.size()) + static_cast<int>(obs.edge_px.size());
    const int n_l = 3 * static_cast<int>(obs.lines.size());
    const int big_lines_start = 2 * static_cast<int>(big.points_D.size()) + static_cast<int>(big.edge_px.size());
    ASSERT_EQ(r.size(), n_pe + n_l);
    int differ = 0;
    for (int i = 0; i < n_pe + n_l; ++i) {
      const int ib = i < n_pe ? i : big_lines_start + (i - n_pe);
      differ += r(i) != rb(ib);
      for (int k = 0; k < 6; ++k) differ += J(i, k) != Jb(ib, k);
    }
    EXPECT_EQ(differ, 0) << trial;
  }
}

TEST(Reconstruction, IppeAndRefinementRecoverRandomPosesAndPickTheTrueMirror) {
  const HelipadGeometry g;
  Rng rng(24, 0);
  const CameraModel cam = distorted_camera();
  int wrong_mirror = 0, tilted = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Pose T = random_pose(rng, g.size_m);
    const PoseObservations obs = observations(cam, T, g, rng, 0.2, 32);
    std::array<Pose, 2> cand;
    std::array<double, 2> rms{};
    const int n = planar_pose_candidates(cam, obs.points_D, obs.points_px, cand, rms);
    ASSERT_GE(n, 1);
    std::array<PoseFit, 2> fit;
    int best = 0;
    for (int s = 0; s < n; ++s) ASSERT_TRUE(refine_pose(cam, obs, cand[static_cast<std::size_t>(s)], fit[static_cast<std::size_t>(s)]));
    if (n == 2 && fit[1].cost < fit[0].cost) best = 1;
    const PoseDifference d = pose_difference(cand[static_cast<std::size_t>(best)], T);
    const double tilt = std::acos(std::clamp(T.R(2, 2), -1.0, 1.0));
    if (tilt > 0.35) {  // beyond 20 degrees the mirror must never win
      ++tilted;
      wrong_mirror += d.rotation_rad > 0.1;
    }
    if (d.rotation_rad < 0.1) {
      EXPECT_LT(d.translation_m, 0.01 * T.t.norm()) << trial;
      EXPECT_NEAR(fit[static_cast<std::size_t>(best)].point_rms_px, 0.2, 0.1);
    }
  }
  EXPECT_GT(tilted, 100);
  EXPECT_EQ(wrong_mirror, 0);
}

// vspeed3: the mirror's LM against its rival (LmRival) stops early but decides as the full LM does.
TEST(Reconstruction, RivalStopDecidesAsTheFullRefinement) {
  const HelipadGeometry g;
  Rng rng(27, 0);
  const CameraModel cam = distorted_camera();
  int pairs = 0, abandoned = 0, merged = 0, it_full = 0, it_rival = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Pose T = random_pose(rng, g.size_m);
    const PoseObservations obs = observations(cam, T, g, rng, 0.2, 32);
    std::array<Pose, 2> cand;
    std::array<double, 2> rms{};
    if (planar_pose_candidates(cam, obs.points_D, obs.points_px, cand, rms) != 2) continue;
    ++pairs;
    std::array<PoseFit, 2> fit;
    Pose first = cand[0], full = cand[1], early = cand[1];
    ASSERT_TRUE(refine_pose(cam, obs, first, fit[0]));
    ASSERT_TRUE(refine_pose(cam, obs, full, fit[1]));
    LmRival rival;
    rival.T_C_D = first;
    rival.cost = fit[0].cost;
    rival.abandon_ratio = 100.0;
    rival.abandon_after = 2;
    rival.merge_px = 0.02;
    PoseFit fe;
    ASSERT_TRUE(refine_pose(cam, obs, early, fe, 0.05, 15, 1e-3, &rival));
    it_full += fit[1].iterations;
    it_rival += fe.iterations;
    // The same winning pose (when both runs of the mirror reach the first's minimum, either copy of
    // it may win by rounding), and the mirror's cost where it stopped bounds its minimum's from above.
    const Pose& chosen_full = fit[1].cost < fit[0].cost ? full : first;
    const Pose& chosen_early = fe.cost < fit[0].cost ? early : first;
    EXPECT_LT(pose_difference(chosen_early, chosen_full).rotation_rad, 1e-4) << trial;
    EXPECT_LT(pose_difference(chosen_early, chosen_full).translation_m, 1e-4 * T.t.norm()) << trial;
    EXPECT_GE(fe.cost, fit[1].cost * (1 - 1e-9)) << trial;
    if (fe.rival_stop == PoseFit::RivalStop::kAbandoned) {
      ++abandoned;
      EXPECT_GT(fe.cost, 100.0 * fit[0].cost);
      EXPECT_GE(fit[1].cost, fit[0].cost * (1 - 1e-6)) << trial;  // the full LM does no better than the first
    } else if (fe.rival_stop == PoseFit::RivalStop::kMerged) {
      ++merged;
      EXPECT_LT(pose_difference(early, first).rotation_rad, 1e-3) << trial;
      EXPECT_NEAR(fe.cost, fit[0].cost, 1e-2 * fit[0].cost + 1e-9) << trial;
    } else {
      EXPECT_LT(pose_difference(early, full).rotation_rad, 1e-6) << trial;  // no early stop: the same LM
    }
  }
  std::printf("rival stop: %d pairs, %d abandoned, %d merged, LM iterations %d -> %d\n", pairs, abandoned, merged, it_full, it_rival);
  EXPECT_GT(pairs, 200);
  EXPECT_GT(abandoned, 20);
  EXPECT_LT(it_rival, it_full);
}

TEST(Reconstruction, CovarianceMatchesTheScatterOfNoisyEstimates) {
  // Monte Carlo: the predicted covariance (sigma^2 (J^T J)^-1) against the sample covariance of
  // the estimates over many noise draws, per degree of freedom.
  const HelipadGeometry g;
  const CameraModel cam = CameraModel::paper_default();
  Rng pose_rng(25, 0);
  const Pose T = Pose::from_xyz_rpy(Vec3(0.02, -0.03, 0.8), Vec3(0.3, -0.2, 0.7));
  Rng rng(26, 0);
  const int trials = 400;
  Eigen::Matrix<double, 6, Eigen::Dynamic> err(6, trials);
  Mat6 predicted = Mat6::Zero();
  for (int i = 0; i < trials; ++i) {
    const PoseObservations obs = observations(cam, T, g, rng, 0.3, 0);
    Pose est = T;
    PoseFit fit;
    ASSERT_TRUE(refine_pose(cam, obs, est, fit, 0.01));
    err.col(i).head<3>() = est.t - T.t;
    const Eigen::AngleAxisd aa(est.R * T.R.transpose());
    err.col(i).tail<3>() = aa.angle() * aa.axis();
    predicted += fit.covariance / trials;
  }
  const Mat6 sample = err * err.transpose() / trials;
  for (int k = 0; k < 6; ++k) {
    const double ratio = std::sqrt(sample(k, k) / predicted(k, k));
    EXPECT_GT(ratio, 0.8) << k;
    EXPECT_LT(ratio, 1.25) << k;
  }
}

// lead: lines whose samples share an error (a shadow over part of the pad, the deck's texture),
// Monte Carlo: 12 H edges and the square's 4 sides, 24 samples each of 0.1 px noise, every line
// moved by its own offset of sigma 0.15 px, or turned by its own tilt (an error growing linearly
// to sigma 0.15 px at its ends), the marks' dilation and the square's bias fitted. The covariance
// from the samples alone is far too small; with the shared errors' estimates from the fit
// (PoseObservations::line_systematic_from_fit) the mean NEES comes near 6, its degrees of freedom.
// Without shared errors, the estimates leave the covariance nearly as it was.
TEST(Reconstruction, TheLinesSharedOffsetsEstimatedFromTheFitWidenTheCovariance) {
  const HelipadGeometry g;
  const CameraModel cam = CameraModel::paper_default();
  const auto corners = g.h_corners_D();
  const double h = 0.5 * g.size_m;
  const std::array<Vec3, 4> sq{Vec3(h, h, 0), Vec3(-h, h, 0), Vec3(-h, -h, 0), Vec3(h, -h, 0)};
  const Pose T = Pose::from_xyz_rpy(Vec3(0.02, -0.03, 5 * g.size_m), Vec3(0.3, -0.2, 0.7));
  const auto run = [&](double shared_px, double tilt_px, bool from_fit, double& mean_nees, double& mean_sys_px, bool sigmas_known = true) {
    Rng rng(43, 0);
    const int trials = 300;
    mean_nees = mean_sys_px = 0;
    for (int i = 0; i < trials; ++i) {
      PoseObservations obs;
      obs.sigmas_known = sigmas_known;
      obs.estimate_dilation = true;
      obs.line_systematic_from_fit = from_fit;
      const auto add_line = [&](const Vec3& a, const Vec3& b, int group) {
        LineObservation L;
        L.a_D = a;
        L.b_D = b;
        Vec2 qa, qb;
        cam.project(T * a, qa);
        cam.project(T * b, qb);
        const Vec2 t = (qb - qa).normalized(), n(-t.y(), t.x());
        const double offset = rng.normal(0, shared_px), end = rng.normal(0, tilt_px);
        constexpr int kSamples = 24;
        std::array<Vec2, kSamples> q;
        for (int s = 0; s < kSamples; ++s) {
          Vec2 p;
          cam.project(T * (a + (s + 0.5) / kSamples * (b - a)), p);
          q[static_cast<std::size_t>(s)] = p + n * (offset + end * (2.0 * (s + 0.5) / kSamples - 1.0) + rng.normal(0, 0.1));
          L.centroid_px += q[static_cast<std::size_t>(s)] / kSamples;
        }
        for (const Vec2& p : q) L.scatter += (p - L.centroid_px) * (p - L.centroid_px).transpose();
        L.count = kSamples;
        L.sigma_px = 0.1;
        L.dilation_group = group;
        L.outward = n;
        obs.lines.push_back(L);
      };
      for (int e = 0; e < 12; ++e) add_line(corners[static_cast<std::size_t>(e)], corners[static_cast<std::size_t>((e + 1) % 12)], 1);
      for (int e = 0; e < 4; ++e) add_line(sq[static_cast<std::size_t>(e)], sq[static_cast<std::size_t>((e + 1) % 4)], 2);
      Pose est = T;
      PoseFit fit;
      ASSERT_TRUE(refine_pose(cam, obs, est, fit, 0.01)) << i;
      Eigen::Matrix<double, 6, 1> e;
      e.head<3>() = est.t - T.t;
      const Eigen::AngleAxisd aa(est.R * T.R.transpose());
      e.tail<3>() = aa.angle() * aa.axis();
      mean_nees += e.dot(fit.covariance.ldlt().solve(e)) / trials;
      mean_sys_px += (shared_px > 0 ? fit.line_systematic_px : fit.line_systematic_tilt_px) / trials;
    }
  };
  double nees_off = 0, nees_on = 0, nees_none = 0, nees_none_on = 0, sys_off = 0, sys_on = 0, sys_none = 0, sys_none_on = 0;
  double nees_tilt_off = 0, nees_tilt_on = 0, sys_tilt_off = 0, sys_tilt_on = 0;
  run(0.15, 0.0, false, nees_off, sys_off);
  run(0.15, 0.0, true, nees_on, sys_on);
  run(0.0, 0.15, false, nees_tilt_off, sys_tilt_off);
  run(0.0, 0.15, true, nees_tilt_on, sys_tilt_on);
  run(0.0, 0.0, false, nees_none, sys_none);
  run(0.0, 0.0, true, nees_none_on, sys_none_on);
  std::printf("mean NEES: shared offsets 0.15 px %.1f without the estimate, %.2f with it (estimate %.3f px); shared tilts 0.15 px "
              "at the ends %.1f / %.2f (%.3f px); none %.2f / %.2f\n",
              nees_off, nees_on, sys_on, nees_tilt_off, nees_tilt_on, sys_tilt_on, nees_none, nees_none_on);
  // review14 S5: both shared errors at once, and with the noise scale taken from the fit
  // (sigmas_known false) instead of the samples' known sigma.
  double nees_both_off = 0, nees_both_on = 0, sys_both_on = 0, nees_scaled_off = 0, nees_scaled_on = 0, sys_scaled_on = 0, unused = 0;
  run(0.15, 0.15, false, nees_both_off, unused);
  run(0.15, 0.15, true, nees_both_on, sys_both_on);
  run(0.15, 0.0, false, nees_scaled_off, unused, false);
  run(0.15, 0.0, true, nees_scaled_on, sys_scaled_on, false);
  std::printf("mean NEES: both shared errors %.1f / %.2f (offset estimate %.3f px); offsets with the fit's noise scale %.1f / %.2f (%.3f px)\n",
              nees_both_off, nees_both_on, sys_both_on, nees_scaled_off, nees_scaled_on, sys_scaled_on);
  EXPECT_GT(nees_both_off, 30.0);
  EXPECT_GT(nees_both_on, 4.0);
  EXPECT_LT(nees_both_on, 10.0);
  EXPECT_GT(sys_both_on, 0.08);
  EXPECT_LT(sys_both_on, 0.2);
  EXPECT_GT(nees_scaled_off, 30.0);
  EXPECT_GT(nees_scaled_on, 4.0);
  EXPECT_LT(nees_scaled_on, 10.0);
  EXPECT_GT(sys_scaled_on, 0.08);
  EXPECT_LT(sys_scaled_on, 0.2);
  EXPECT_GT(nees_tilt_off, 15.0);
  EXPECT_GT(nees_tilt_on, 4.0);
  EXPECT_LT(nees_tilt_on, 10.0);
  EXPECT_GT(sys_tilt_on, 0.08);
  EXPECT_LT(sys_tilt_on, 0.2);
  EXPECT_EQ(sys_tilt_off, 0.0);
  EXPECT_GT(nees_off, 30.0);
  EXPECT_GT(nees_on, 4.0);
  EXPECT_LT(nees_on, 10.0);
  EXPECT_GT(sys_on, 0.08);
  EXPECT_LT(sys_on, 0.2);
  EXPECT_EQ(sys_off, 0.0);
  EXPECT_GT(nees_none, 4.0);  // the samples' own noise: near 6 either way
  EXPECT_LT(nees_none, 8.0);
  EXPECT_GT(nees_none_on, 0.7 * nees_none);
  EXPECT_LE(nees_none_on, nees_none);
}

TEST(Reconstruction, Rotating180AboutDeckZKeepsTheCentreAndIsAnInvolution) {
  const Pose T = Pose::from_xyz_rpy(Vec3(0.1, 0.2, 1.0), Vec3(0.1, 0.2, 0.3));
  const Pose U = rotated_180_about_deck_z(T);
  EXPECT_LT((U.t - T.t).norm(), 1e-15);
  EXPECT_NEAR(pose_difference(T, U).rotation_rad, M_PI, 1e-9);
  EXPECT_LT(pose_difference(T, rotated_180_about_deck_z(U)).rotation_rad, 1e-12);
  EXPECT_NEAR(U.R.determinant(), 1.0, 1e-12);
}

}  // namespace
}  // namespace shipland::vision
