// Detection against global illumination (docs/vision.md "Measured figures"): the same frames
// (render scenes at 3-8 helipad sizes, tilt 0-45 deg, any yaw, drawn as robust_eval draws them)
// rendered at each gain of --gains, and per gain the detection rate, wrong poses, position and
// mean signed range error (the estimated distance's bias), angle RMS, the reasons of the misses, and what the camera leaves of the marks' contrast: the
// median output value of the pad's ground and of the marks at the true pose (bilinear samples on
// the bars' centre lines and between the ring and the square's corners), and the fraction of
// frames whose marks are less than min_mark_contrast above the ground (no threshold can separate
// them there: the physical limit of an intensity-based detector).
//   build/tools/vision/illumination_sweep [--gains 0.3,0.5,0.7,1,1.5,2] [--per-gain 200] [--seed 7]
//                                         [--no-upper-split] [--no-square-bias] [--no-square-edges] [--verbose]
// --no-upper-split runs the detector without the marks' second threshold (before/after);
// --no-square-bias without the square's fitted edge bias (DetectorParams::estimate_square_edge_bias).
// Also per gain: the mean NEES of the reported covariance against the truth (6 if honest) and the
// mean fitted square edge bias (Detection::square_edge_bias_px).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>

#include "shipland/core/random.hpp"
#include "shipland/render/frame.hpp"
#include "shipland/render/helipad_renderer.hpp"
#include "shipland/vision/detector.hpp"
#include "shipland/vision/reconstruction.hpp"
#include "shipland/vision/testing/campaign_stream.hpp"
#include "shipland/vision/testing/truth_check.hpp"

using namespace shipland;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Luma (Rec. 601, as the detector's intensity) of the BGR image at pixel uv, bilinear; < 0 outside.
double luma_at(const cv::Mat& bgr, const Vec2& uv) {
  const double x = uv.x(), y = uv.y();
  if (!(x >= 0 && y >= 0 && x < bgr.cols - 1 && y < bgr.rows - 1)) return -1;
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const double fx = x - x0, fy = y - y0;
  const auto l = [&](int xx, int yy) {
    const auto& p = bgr.at<cv::Vec3b>(yy, xx);
    return 0.114 * p[0] + 0.587 * p[1] + 0.299 * p[2];
  };
  return (1 - fy) * ((1 - fx) * l(x0, y0) + fx * l(x0 + 1, y0)) + fy * ((1 - fx) * l(x0, y0 + 1) + fx * l(x0 + 1, y0 + 1));
}

// The truth of the H's half turn nearer the estimate (the helipad is symmetric under it).
Pose est_truth(const vision::Detection& d, const Pose& truth) {
  const Pose alt = vision::rotated_180_about_deck_z(truth);
  return pose_difference(d.T_C_D, alt).rotation_rad < pose_difference(d.T_C_D, truth).rotation_rad ? alt : truth;
}

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

std::vector<double> parse_list(const std::string& s) {
  std::vector<double> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) out.push_back(std::stod(item));
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Detection rate of the helipad detector against global illumination, same frames at every gain"};
  std::string gains_arg = "0.3,0.5,0.7,1,1.5,2";
  int per_gain = 200;
  std::uint64_t seed = 7;
  bool no_split = false, no_square_bias = false, no_square = false, verbose = false;
  app.add_option("--gains", gains_arg, "comma-separated illumination gains (render EffectParams::illumination, 0.05-5)");
  app.add_option("--per-gain", per_gain, "frames per gain (the same poses and scenes at every gain)")->check(CLI::Range(1, 100000));
  app.add_option("--seed", seed, "seed of the poses and scenes");
  app.add_flag("--no-upper-split", no_split, "detector without the marks' second threshold (DetectorParams::marks_upper_split)");
  app.add_flag("--no-square-bias", no_square_bias, "square's sides fitted undilated (DetectorParams::estimate_square_edge_bias false)");
  app.add_flag("--no-square-edges", no_square, "pose without the square's sides (DetectorParams::use_square_edges false)");
  app.add_flag("--verbose", verbose, "one line per missed frame on stderr");
  CLI11_PARSE(app, argc, argv);
  std::vector<double> gains;
  try {
    gains = parse_list(gains_arg);
  } catch (const std::exception&) {
    std::fprintf(stderr, "illumination_sweep: bad --gains '%s'\n", gains_arg.c_str());
    return 2;
  }
  for (double g : gains)
    if (!(g >= 0.05 && g <= 5.0)) return std::fprintf(stderr, "illumination_sweep: gain %g outside 0.05-5\n", g), 2;
  if (gains.empty()) return std::fprintf(stderr, "illumination_sweep: no gains\n"), 2;
  cv::setNumThreads(1);

  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  vision::DetectorParams params;
  params.marks_upper_split = !no_split;
  params.estimate_square_edge_bias = !no_square_bias;
  params.use_square_edges = !no_square;
  vision::Detector detector(params, camera, vision::MlpClassifier::load(vision::MlpClassifier::default_path()));
  const HelipadGeometry pad;
  // Deck points of the marks (the bars' centre lines) and of the bare ground (between the ring and
  // the square's corners), metres.
  std::vector<Vec3> mark_pts, ground_pts;
  const double S = pad.size_m, yb = 0.1125 * S;
  for (int k = -4; k <= 4; ++k) {
    mark_pts.emplace_back(0.045 * k * S, yb, 0.0);
    mark_pts.emplace_back(0.045 * k * S, -yb, 0.0);
  }
  for (int sx : {-1, 1})
    for (int sy : {-1, 1})
      for (double f : {0.40, 0.44}) ground_pts.emplace_back(sx * f * S, sy * f * S, 0.0);
  const double min_step = params.min_mark_contrast * 255.0;

  std::printf("| gain | frames | detected | wrong poses | position RMS (%% of distance) | mean range error (%% of distance) | angle RMS (deg) | mean NEES (6) | marks' dilation (px, mean) | square edge bias (px, mean) | pad ground (DN, median) | "
              "marks (DN, median) | frames with marks < %.0f DN above the ground | misses by reason |\n|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n",
              min_step);
  cv::Mat img;
  for (double gain : gains) {
    Rng rng(seed, 300);  // the same frames at every gain
    int correct = 0, wrong = 0, flat = 0;
    double pos2 = 0, rot2 = 0, range_bias = 0, nees = 0, square_bias = 0, mark_dilation = 0;
    int n_nees = 0;
    std::vector<double> ground_med, marks_med;
    std::map<std::string, int> reasons;
    for (int n = 0; n < per_gain; ++n) {
      render::FrameSpec spec = vision::testing::random_view_between(rng, 3.0, 8.0);
      spec.effects.illumination = gain;
      const auto r = renderer.render(spec, img);
      std::vector<double> g, m;
      for (const Vec3& p : ground_pts) {
        Vec2 uv;
        if (camera.project(r.truth.T_C_D * p, uv) && luma_at(img, uv) >= 0) g.push_back(luma_at(img, uv));
      }
      for (const Vec3& p : mark_pts) {
        Vec2 uv;
        if (camera.project(r.truth.T_C_D * p, uv) && luma_at(img, uv) >= 0) m.push_back(luma_at(img, uv));
      }
      const double gm = median(g), mm = median(m);
      ground_med.push_back(gm);
      marks_med.push_back(mm);
      if (mm - gm < min_step) ++flat;
      const vision::Detection d = detector.detect(img);
      const bool ok = d.detected && vision::testing::corner_error_px(d, r.truth) <= 0.05 * vision::testing::side_px(r.truth);
      if (d.detected && !ok) ++wrong;
      if (ok) {
        ++correct;
        const Pose alt = vision::rotated_180_about_deck_z(d.T_C_D);
        const Pose& est = pose_difference(d.T_C_D, r.truth.T_C_D).rotation_rad <= pose_difference(alt, r.truth.T_C_D).rotation_rad ? d.T_C_D : alt;
        const PoseDifference e = pose_difference(est, r.truth.T_C_D);
        pos2 += std::pow(e.translation_m / r.truth.T_C_D.t.norm(), 2);
        range_bias += (est.t.norm() - r.truth.T_C_D.t.norm()) / r.truth.T_C_D.t.norm();
        rot2 += e.rotation_rad * e.rotation_rad;
        square_bias += d.square_edge_bias_px;
        mark_dilation += d.mark_dilation_px;
        // NEES in the covariance's parameters (t_C_D [m], rotation vector in C [rad]).
        Eigen::Matrix<double, 6, 1> err;
        err.head<3>() = d.T_C_D.t - est_truth(d, r.truth.T_C_D).t;
        const Eigen::AngleAxisd aa(Mat3(d.T_C_D.R * est_truth(d, r.truth.T_C_D).R.transpose()));
        err.tail<3>() = aa.angle() * aa.axis();
        const Eigen::LDLT<vision::Mat6> ldlt(d.covariance);
        if (ldlt.info() == Eigen::Success && ldlt.isPositive()) {
          nees += err.dot(ldlt.solve(err));
          ++n_nees;
        }
      } else {
        ++reasons[d.detected ? "WRONG POSE" : d.reason];
        if (verbose)
          std::fprintf(stderr, "gain %.2f frame %03d (%.1f sizes, tilt %.0f deg): %s; ground %.0f marks %.0f DN\n", gain, n,
                       r.truth.T_C_D.t.norm() / spec.geometry.size_m, std::acos(std::min(1.0, std::abs(r.truth.T_C_D.R(2, 2)))) / kDeg,
                       d.detected ? "WRONG POSE" : d.reason, gm, mm);
      }
    }
    std::string why;
    for (const auto& [k, v] : reasons) why += (why.empty() ? "" : "; ") + k + ": " + std::to_string(v);
    std::printf("| %.2f | %d | %.3f | %d | %.4f | %+.4f | %.3f | %.2f | %+.3f | %+.3f | %.0f | %.0f | %d | %s |\n", gain, per_gain, static_cast<double>(correct) / per_gain, wrong,
                100 * std::sqrt(pos2 / std::max(1, correct)), 100 * range_bias / std::max(1, correct), std::sqrt(rot2 / std::max(1, correct)) / kDeg,
                n_nees > 0 ? nees / n_nees : std::nan(""), mark_dilation / std::max(1, correct), square_bias / std::max(1, correct), median(ground_med), median(marks_med), flat,
                why.c_str());
    std::fflush(stdout);
  }
  return 0;
}
