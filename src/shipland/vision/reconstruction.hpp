#pragma once
// 3-D reconstruction of the heliport (paper step 5, and beyond it). Pure functions of pixel
// measurements and the camera model: no images here.
//  - homography_dlt(): normalised DLT homography (deck plane (x, y) in metres -> pixels).
//  - paper_pose_from_square(): the paper's equations 2-5: the four square corners' depths from the
//    pinhole model and the known square (sides L, right angles), then the deck frame from them.
//  - planar_pose_candidates(): both IPPE solutions (Collins & Bartoli 2014) of a planar target.
//  - refine_pose(): Levenberg-Marquardt on the reprojection error of point correspondences and of
//    edge points known to lie on deck circles (the ring), with the pose covariance.
// Pixels are distorted image pixels unless a name says "undistorted"; the camera model converts.
#include <array>
#include <vector>

#include "shipland/core/camera.hpp"
#include "shipland/core/pose.hpp"

namespace shipland::vision {

using Mat6 = Eigen::Matrix<double, 6, 6>;

/// Homography H with uv ~ H (x, y, 1) from n >= 4 correspondences (normalised DLT, Hartley &
/// Zisserman alg. 4.2). Returns false if degenerate.
bool homography_dlt(const Vec2* plane_xy, const Vec2* image_uv, int n, Mat3& H);
/// Applies a homography to a plane point.
Vec2 apply_homography(const Mat3& H, const Vec2& xy);

/// The paper's reconstruction: from the four square corners in the image (deck order, distorted
/// pixels) and the side length, solves equations 2-5 for the corners' 3-D positions in C (depths
/// by Gauss-Newton on the six distances and four right angles, starting from the mean depth
/// f L / side_px), then builds T_C_D: origin at the corners' mean, x toward corners 0-1, z = x cross y
/// pointing away from the camera. Returns false if the solution does not converge.
bool paper_pose_from_square(const CameraModel& camera, const std::array<Vec2, 4>& corners_px, double side_m,
                            Pose& T_C_D);

/// Both IPPE solutions for points on the deck plane (z_D = 0), sorted by reprojection error
/// (first = smaller): our own closed form (Collins & Bartoli 2014) on the homography of the
/// undistorted points, fixed-size, no allocation (n <= 64). Returns the number of solutions (0 on
/// failure; near fronto-parallel the two coincide). rms_px receives each solution's RMS
/// reprojection error (per coordinate, distorted pixels).
int planar_pose_candidates(const CameraModel& camera, const Vec3* points_D, const Vec2* points_px, int n,
                           std::array<Pose, 2>& T_C_D, std::array<double, 2>& rms_px);
int planar_pose_candidates(const CameraModel& camera, const std::vector<Vec3>& points_D,
                           const std::vector<Vec2>& points_px, std::array<Pose, 2>& T_C_D,
                           std::array<double, 2>& rms_px);

/// A straight edge of the deck's marks or of the heliport square seen in the image: the deck line
/// through a_D and b_D (z_D = 0) and the moments of its edge samples in UNDISTORTED pixels (the
/// pinhole image K [R | t], where a deck line stays a line). The samples enter the fit as their
/// distances to the projected line; the moments hold them exactly: sum of r^2 over the samples =
/// count d^2 + n^T scatter n, with d the line's distance from the centroid and n its unit normal.
struct LineObservation {
  Vec3 a_D = Vec3::Zero();
  Vec3 b_D = Vec3::Zero();
  Vec2 centroid_px = Vec2::Zero();                 ///< mean of the samples, undistorted px
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();  ///< sum of (p - centroid)(p - centroid)^T, px^2
  int count = 0;                                   ///< samples (>= 2)
  double sigma_px = 1.0;                           ///< noise of one sample across the edge, px (> 0)
  /// Whether a fitted edge shift moves this edge (PoseObservations::estimate_dilation): 0 no; 1 the
  /// marks' dilation tensor (the H), `outward` = the unit image normal from the mark toward the
  /// ground; 2 (vbias) the heliport square's edge bias, one scalar shared by the square's sides,
  /// `outward` = the unit image normal from the side's brighter region toward its darker one (a
  /// concave camera response makes the bright side of a blurred or anti-aliased step look larger:
  /// the pad against a darker deck moves outward, against a brighter deck inward).
  int dilation_group = 0;
  Vec2 outward = Vec2::Zero();
};

/// Measurements for the refinement. Point correspondences (deck point, its pixel), straight edges
/// (LineObservation), and edge points: a pixel on the image of the deck circle of radius
/// edge_radius_m[i] around the deck origin, with the edge's unit normal in the image (for its sign);
/// their residual is the distance to that image along its normal at the closest point (the curve's
/// normal under the current pose). Every residual is divided by its sigma; with sigmas_known the
/// sigmas are the noise (the covariance is (J^T J)^-1, inflated by the chi-square per degree of
/// freedom when that is above 1), otherwise they are relative weights and the noise scale is
/// estimated from the residuals (PoseFit::covariance).
struct PoseObservations {
  std::vector<Vec3> points_D;
  std::vector<Vec2> points_px;
  std::vector<Vec2> edge_px;
  std::vector<Vec2> edge_normal;
  std::vector<double> edge_radius_m;
  std::vector<LineObservation> lines;
  double point_sigma_px = 1.0;  ///< of a point coordinate, px (> 0)
  /// Of an edge point across the edge, px (> 0). The default 2 weighs an edge point half as much as
  /// a point coordinate (edge points are many and correlated along an edge).
  double edge_sigma_px = 2.0;
  bool sigmas_known = false;
  /// Beyond the pose, fit the marks' dilation: how far the image moves a mark edge outward of the
  /// mark (edge points: along edge_normal; lines of dilation_group 1), o^T D o px for the outward
  /// normal o, D = [[a, b], [b, c]] (direction-dependent: motion blur widens the edges across
  /// its path only). Blur through a non-linear camera response, blooming or the paint make bright
  /// marks look wider than they are; without this the pose's scale and tilt take it up. a, b, c
  /// have zero-mean priors of dilation_prior_px; the pose covariance includes their uncertainty.
  /// vbias: with it, lines of dilation_group 2 (the heliport square's sides) are moved by one more
  /// fitted scalar, the square's edge bias b px along their `outward` (bright -> dark), prior
  /// dilation_prior_px too (PoseFit::square_bias_px). Without it the four sides' shift under a
  /// non-linear response (0.06-0.09 px at 1.5-2x illumination in the render) became a range bias.
  /// lead: with estimate_dilation, the square's edge bias is direction-dependent like the marks':
  /// s + kappa (o^T D o - tr(D) / 2) px along the side's bright -> dark normal o, D the marks' fitted
  /// tensor, kappa fitted (prior zero, square_blur_ratio_prior). Motion blur moves every step across
  /// its path and not along it; the marks measure its direction and length, kappa scales it to the
  /// square's levels. One scalar s turned the difference into tilt (the printed pad under 3 px blur:
  /// 0.35 deg angle RMS, mean NEES 458; 0.05 deg without the sides). false = kappa 0 (vbias).
  bool square_bias_anisotropic = false;
  double square_blur_ratio_prior = 1.0;  ///< lead: kappa's prior sigma (dimensionless, > 0; DetectorParams::square_blur_ratio_prior)
  bool estimate_dilation = false;
  double dilation_prior_px = 0.2;
  /// vrobust2: robust loss (Huber) of the fit, in units of each measurement's sigma; 0 = least
  /// squares. A line's measure is its samples' RMS distance to the projected line / sigma_px, an
  /// edge point's and a point coordinate's its residual / sigma; beyond robust_k_sigma the cost grows
  /// linearly (2 k u - k^2 instead of u^2), so a line bent by dirt or an occluder's edge taken for a
  /// mark's pulls the pose with a bounded force (Huber 1964; IRLS weights k / u inside the LM).
  double robust_k_sigma = 0.0;
  /// lead: a systematic error of each straight edge: the part of a line's error that its samples
  /// share (a shadow over part of the pad, the deck's texture, the camera's response at that line's
  /// contrast), which more samples do not average away. It enters the covariance only, as a random
  /// offset of each line at its centroid and a random tilt (an error growing linearly to its ends),
  /// each of sigma max(line_systematic_px, the fit's estimate when line_systematic_from_fit) px:
  /// PoseFit::covariance gains H^-1 E H^-1 (the sandwich of the fit's normal matrix H with the
  /// lines' extra variance E). The estimates are the method of moments on the lines' offsets and
  /// tilts at the fit, with their leverages (PoseFit::line_systematic_px, line_systematic_tilt_px).
  /// The fit itself is unchanged.
  double line_systematic_px = 0.0;  ///< px, >= 0 (0 = no floor)
  bool line_systematic_from_fit = false;

  void clear();
  int line_sample_count() const;
  /// Independent scalar measurements (point coordinates, edge points, line samples).
  int measurement_count() const {
    return 2 * static_cast<int>(points_D.size()) + static_cast<int>(edge_px.size()) + line_sample_count();
  }
  /// Rows of pose_residuals(): 2 per point, 1 per edge point, 3 per line (its offset, its turn and
  /// the samples' own scatter about their best line, which no pose changes).
  int residual_count() const {
    return 2 * static_cast<int>(points_D.size()) + static_cast<int>(edge_px.size()) + 3 * static_cast<int>(lines.size());
  }
};

struct PoseFit {
  double cost = 0.0;            ///< sum of squared residuals, each divided by its sigma
  double point_rms_px = 0.0;    ///< RMS of the point residuals (per coordinate), px
  double edge_rms_px = 0.0;     ///< RMS of the edge residuals, px
  double line_rms_px = 0.0;     ///< RMS distance of the line samples to their projected lines, px
  double chi2_per_dof = 0.0;    ///< cost / (measurements - 6)
  int iterations = 0;
  bool converged = false;
  /// Covariance of the pose perturbation (dt_x, dt_y, dt_z [m]; dtheta_x, dtheta_y, dtheta_z [rad]):
  /// t_C_D + dt and R_C_D <- Exp(dtheta) R_C_D (rotation vector in C). (J^T J)^-1 of the
  /// sigma-scaled residuals times s^2: with sigmas_known s^2 = max(1, chi2_per_dof); otherwise
  /// s^2 = max(pixel_sigma_floor_px^2, chi2_per_dof) (the sigmas then being in px, 1 for a point).
  Mat6 covariance = Mat6::Identity();
  double sigma_px = 0.0;        ///< the noise scale s used
  Vec3 dilation_px = Vec3::Zero();  ///< the marks' fitted dilation tensor (a, b, c), px; zero unless estimated
  double square_bias_px = 0.0;      ///< vbias: the square's sides' fitted edge bias (bright side grows), px, mean over directions; 0 unless estimated
  double square_blur_ratio = 0.0;   ///< lead: kappa (PoseObservations::square_bias_anisotropic); 0 unless estimated
  double square_bias_anisotropy_px = 0.0;  ///< lead: half the square bias' spread over directions, |kappa| x the marks' anisotropy, px
  /// lead: the lines' systematic offset that the covariance includes (PoseObservations::
  /// line_systematic_px, line_systematic_from_fit), px; 0 when neither is asked for.
  double line_systematic_px = 0.0;
  /// lead: the same for the lines' shared tilts, as a shared error at each line's ends, px.
  double line_systematic_tilt_px = 0.0;
  /// vspeed3: why the iterations ended early against a rival (LmRival); kNone = the LM's own stop.
  enum class RivalStop { kNone, kAbandoned, kMerged };
  RivalStop rival_stop = RivalStop::kNone;
};

/// vspeed3: the other solution of a two-fold ambiguity (the two IPPE poses), already refined.
/// Refining the second one only has to decide between them, so its LM may stop early:
/// - abandoned: after abandon_after iterations its cost is still above abandon_ratio x the rival's
///   (the LM's cost never rises, so the rival wins; the cost reported is where it stopped, an upper
///   bound of its minimum's);
/// - merged: an accepted step brings the pose within merge_px of the rival's (the same image-motion
///   bound as step_tol_px): both descend into the same minimum.
/// A field at 0 turns its test off.
struct LmRival {
  Pose T_C_D;
  double cost = 0.0;
  double abandon_ratio = 0.0;
  int abandon_after = 2;
  double merge_px = 0.0;
};

/// Levenberg-Marquardt refinement of T_C_D in place (at most max_iterations). It stops when an
/// accepted step moves the model's image by less than step_tol_px (an upper bound over the model's
/// points, dilation included) or no longer lowers the cost, or when `rival` (optional) decides
/// the comparison first (LmRival, PoseFit::rival_stop). Returns false if the pose leaves the
/// camera's front (a point behind it) or the normal equations are singular.
bool refine_pose(const CameraModel& camera, const PoseObservations& obs, Pose& T_C_D, PoseFit& fit,
                 double pixel_sigma_floor_px = 0.05, int max_iterations = 15, double step_tol_px = 1e-3,
                 const LmRival* rival = nullptr);

/// Drops the measurements the fitted pose T explains badly (a shadow's or a deck line's edge taken
/// for the pad's, dirt on a mark): a line whose samples' RMS distance to its image exceeds
/// max(k_sigma x its sigma, min_px), an edge point farther than max(k_sigma x edge_sigma_px, min_px).
/// Points are kept. Returns how many measurements were dropped (no allocation). fit: refine_pose's
/// result at T_C_D, whose fitted shifts (the marks' dilation, the square's edge bias and blur share)
/// the residuals take (review13 S5: the whole fit, so that no shift can be left out).
int drop_outliers(const CameraModel& camera, const Pose& T_C_D, const PoseFit& fit, double k_sigma, double min_px,
                  PoseObservations& obs);

/// Stacked residuals (each divided by its sigma) and their Jacobian (rows = residual_count()) at T_C_D, the perturbation as in
/// PoseFit::covariance. Returns false if a point is behind the camera. Exposed for the tests.
bool pose_residuals(const CameraModel& camera, const PoseObservations& obs, const Pose& T_C_D, Eigen::VectorXd& r,
                    Eigen::MatrixXd* J);
/// The same at fitted shifts (a, b, c, s, kappa): the marks' dilation tensor (PoseFit::dilation_px),
/// the square's edge bias (square_bias_px) and its blur share (square_blur_ratio), with all 11 columns
/// of the Jacobian (the pose's 6, then the shifts'). Exposed for the tests (review13 S1).
bool pose_residuals_at_shifts(const CameraModel& camera, const PoseObservations& obs, const Pose& T_C_D,
                              const Eigen::Matrix<double, 5, 1>& shifts, Eigen::VectorXd& r, Eigen::MatrixXd* J);

/// Rotation matrix of the rotation vector w (Rodrigues).
Mat3 rotation_from_vector(const Vec3& w);

/// The pose turned 180 degrees about the deck's z axis (the H's symmetry).
Pose rotated_180_about_deck_z(const Pose& T_C_D);

}  // namespace shipland::vision
