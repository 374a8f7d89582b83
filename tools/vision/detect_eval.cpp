// Evaluation campaigns of the helipad detector on render datasets (docs/vision.md "Measured"):
//   build/tools/vision/detect_eval [--per-case 100] [--negatives 5000] [--paper-frames 300] [--seed 1]
//                                  [--out out/vision_eval.json]
// 1. detection rate, wrong poses and pose error against distance, 2 to 30 helipad sizes (tilt 0-45
//    degrees, any yaw, the default deck scene);
// 2. the rate with each hard effect at moderate strength (3-8 sizes);
// 3. false positives on negative images (render's scenes without helipad, with decoys);
// 4. the paper's stationary tests (figures 24-29): the pad about 6 sizes away parallel to the image
//    plane and about 3 sizes away tilted, with sensor noise: mean and standard deviation of x, y, z
//    and of roll, pitch, yaw.
// A detection is a wrong pose (counted as a false positive) when a square corner is off by more
// than 5% of the square's size in the image.
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <functional>
#include <tuple>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "shipland/core/random.hpp"
#include "shipland/io/files.hpp"
#include "shipland/io/progress.hpp"
#include "shipland/render/frame.hpp"
#include "shipland/render/helipad_renderer.hpp"
#include "shipland/vision/detector.hpp"
#include "shipland/vision/testing/campaign_stream.hpp"
#include "shipland/vision/testing/truth_check.hpp"

using namespace shipland;

namespace {

using shipland::vision::testing::corner_error_px;
using shipland::vision::testing::side_px;

constexpr double kDeg = std::numbers::pi / 180.0;
// lead: a "correct" pose (corners within 5 % of the side) can still be degrees off in angle (a
// 4.9 deg pose of frame 59 under occlusion passed it). The largest angle error of the correct poses
// and the count over this bound make such poses visible (--suspect-angle-deg); our correct poses are
// typically below 0.4 deg. A diagnostic, not part of the rate.
double g_suspect_angle_deg = 1.0;

struct Tally {
  int frames = 0, detected = 0, wrong = 0;
  double sum_pos_rel2 = 0, sum_rot2 = 0, sum_corner = 0;
  double max_chi2 = 0;  // vcont: the largest chi2/dof of the pose fit over the correct detections
  double max_ring_ell = 0, max_ring_ell_low = 0;  // vcont: the largest ring ellipticity (Detection::ring_ellipticity) over them
  double max_angle_deg = 0;  // lead: the largest angle error of the correct detections (modulo the H's 180 deg)
  int over_angle = 0;        // lead: correct detections more than g_suspect_angle_deg off
  // lead: the reported covariance against the truth over the correct detections: NEES (chi-square 6
  // if honest), summed over those with a usable covariance, and the count above its 99.9 % quantile.
  double sum_nees = 0;
  int n_nees = 0, over_nees = 0;
  nlohmann::json json() const {
    const int ok = std::max(1, detected - wrong);
    return {{"frames", frames},
            {"detected", detected},
            {"rate", frames ? static_cast<double>(detected - wrong) / frames : 0.0},
            {"wrong_poses", wrong},
            {"position_rms_percent_of_distance", 100 * std::sqrt(sum_pos_rel2 / ok)},
            {"angle_rms_deg", std::sqrt(sum_rot2 / ok) / kDeg},
            {"max_angle_error_deg_correct", max_angle_deg},
            {"correct_over_suspect_angle", over_angle},
            {"mean_nees_correct", n_nees ? sum_nees / n_nees : std::nan("")},
            {"correct_over_nees_999", over_nees},
            {"mean_corner_error_px", sum_corner / ok},
            {"max_chi2_per_dof_correct", max_chi2},
            {"max_ring_ellipticity_correct", max_ring_ell},
            {"max_ring_ellipticity_low_correct", max_ring_ell_low}};
  }
};

Pose mod_180(const Pose& est, const Pose& truth) {
  const Pose alt = vision::rotated_180_about_deck_z(est);
  return pose_difference(est, truth).rotation_rad <= pose_difference(alt, truth).rotation_rad ? est : alt;
}

void score(Tally& t, const vision::Detection& d, const render::GroundTruth& truth) {
  ++t.frames;
  if (!d.detected) return;
  ++t.detected;
  const double ce = corner_error_px(d, truth);
  if (!(ce <= 0.05 * side_px(truth))) {
    ++t.wrong;
    return;
  }
  const PoseDifference e = pose_difference(mod_180(d.T_C_D, truth.T_C_D), truth.T_C_D);
  t.sum_pos_rel2 += std::pow(e.translation_m / truth.T_C_D.t.norm(), 2);
  t.sum_rot2 += e.rotation_rad * e.rotation_rad;
  t.max_angle_deg = std::max(t.max_angle_deg, e.rotation_rad / kDeg);
  if (e.rotation_rad / kDeg > g_suspect_angle_deg) ++t.over_angle;
  const double nees = vision::testing::nees(d, truth);
  if (std::isfinite(nees)) t.sum_nees += nees, ++t.n_nees;
  if (!(nees <= vision::testing::kChi2Dof6Q999)) ++t.over_nees;  // NaN: no usable covariance
  t.sum_corner += ce;
  t.max_chi2 = std::max(t.max_chi2, d.pose_chi2_per_dof);
  t.max_ring_ell = std::max(t.max_ring_ell, d.ring_ellipticity);
  t.max_ring_ell_low = std::max(t.max_ring_ell_low, d.ring_ellipticity - vision::DetectorParams{}.verify_ring_ellipticity_sigmas * d.ring_ellipticity_sigma);
}

}  // namespace

int main(int argc, char** argv) {
  int per_case = 100, negatives = 5000, paper_frames = 300;
  std::uint64_t seed = 1;
  std::string out = "out/vision_eval.json";
  // --robust-k / --verify-max-rms / --incomplete-lines 0|1 / --square-outline 0|1: the detector's
  // pose_robust_k_sigma / verify_max_rms_px / verify_lines_when_incomplete / square_outline, so that
  // before/after of those settings run in one binary on the same frames.
  vision::DetectorParams params;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) return std::fprintf(stderr, "detect_eval: %s needs a value\n", a.c_str()), 2;
    try {
      if (a == "--per-case") per_case = std::stoi(argv[++i]);
      else if (a == "--negatives") negatives = std::stoi(argv[++i]);
      else if (a == "--paper-frames") paper_frames = std::stoi(argv[++i]);
      else if (a == "--seed") seed = std::stoull(argv[++i]);
      else if (a == "--out") out = argv[++i];
      else if (a == "--robust-k") params.pose_robust_k_sigma = std::stod(argv[++i]);
      else if (a == "--verify-max-rms") params.verify_max_rms_px = std::stod(argv[++i]);
      else if (a == "--incomplete-lines") params.verify_lines_when_incomplete = std::stoi(argv[++i]) != 0;  // vquad: 0 = off
      else if (a == "--square-outline") params.square_outline = std::stoi(argv[++i]) != 0;  // vsquare: 0 = off (the detector before vsquare)
      else if (a == "--max-square-bias") params.max_square_edge_bias_px = std::stod(argv[++i]);  // lead: px; 1e9 = no gate
      else if (a == "--max-ring-ellipticity") params.verify_ring_max_ellipticity = std::stod(argv[++i]);  // vcont: relative
      else if (a == "--ring-shape") params.verify_ring_shape = std::stoi(argv[++i]) != 0;  // vcont: 0 = off
      else if (a == "--foreign-colour") params.foreign_colour_covered = std::stoi(argv[++i]) != 0;  // vocc: 0 = off
      else if (a == "--open-quads") params.square_open_quads = std::stoi(argv[++i]) != 0;  // vocc: 0 = off
      else if (a == "--notch-min-lines") params.verify_notch_min_lines = std::stoi(argv[++i]);  // vcont: 0 = the notch rule off
      else if (a == "--notch-paint") params.verify_notch_paint = std::stoi(argv[++i]) != 0;  // vcont: 0 = the paint check off
      else if (a == "--remeasure") params.verify_remeasure_off_edges = std::stoi(argv[++i]) != 0;  // vcont: 0 = off edges not measured again
      else if (a == "--border-tilt") params.partial_border_tilt_deg = std::stod(argv[++i]);  // vocc9: deg; 0 = H lines at an angle to their edges not set aside
      else if (a == "--occluder-corners") params.occluder_corners_set_aside = std::stoi(argv[++i]) != 0;  // vcont3: 0 = corner limit on all corners
      else if (a == "--dense-h") params.verify_dense_h = std::stoi(argv[++i]) != 0;  // vocc4: 0 = the H's minimum counts without the quarter test
      else if (a == "--ramp-cut") params.square_ramp_cut_px = std::stoi(argv[++i]);  // vocc6: 0 = off
      else if (a == "--measured-square") params.occluded_rules_on_measured_square = std::stoi(argv[++i]) != 0;  // vocc5: 0 = the occluded-H rules only from the square's outline
      else if (a == "--square-blur-share") params.square_edge_bias_anisotropic = std::stoi(argv[++i]) != 0;  // lead: 1 = the square's sides take the marks' blur (default 0)
      else if (a == "--pad-colour") params.pad_colour_covered = std::stoi(argv[++i]) != 0;  // vcont4: 0 = the pad's colour model off
      else if (a == "--pad-by-border") params.square_pad_by_border = std::stoi(argv[++i]) != 0;  // vcont4: 0 = the square's pad always the upper level
      else if (a == "--sides-at-pose") params.square_edges_at_pose = std::stoi(argv[++i]) != 0;  // vcont: 0 = the square's sides only from the corners
      else if (a == "--max-anisotropy") params.max_mark_dilation_anisotropy_px = std::stod(argv[++i]);  // lead: px; 1e9 = no gate
      else if (a == "--suspect-angle-deg") g_suspect_angle_deg = std::stod(argv[++i]);  // lead: deg, > 0
      else return std::fprintf(stderr, "detect_eval: unknown option %s\n", a.c_str()), 2;
    } catch (const std::exception&) {
      return std::fprintf(stderr, "detect_eval: bad value for %s\n", a.c_str()), 2;
    }
  }
  if (!(g_suspect_angle_deg > 0) || !std::isfinite(g_suspect_angle_deg))
    return std::fprintf(stderr, "detect_eval: --suspect-angle-deg must be a finite angle > 0 deg, got %g\n", g_suspect_angle_deg), 2;
  cv::setNumThreads(1);
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  const vision::MlpClassifier clf = vision::MlpClassifier::load(vision::MlpClassifier::default_path());
  vision::Detector detector(params, camera, clf);
  Rng rng(seed, 0);
  cv::Mat img;
  nlohmann::json result;
  const auto random_spec = [&](double dist_sizes) { return vision::testing::random_view(rng, dist_sizes); };
  // 1. Rate against distance.
  {
    const std::vector<double> dists{2, 3, 4, 5, 6, 8, 10, 12, 15, 20, 25, 30};
    io::Progress progress("detect_eval: distance", dists.size() * per_case);
    std::size_t done = 0;
    for (double dist : dists) {
      Tally t;
      for (int n = 0; n < per_case; ++n) {
        const auto spec = random_spec(dist);
        const auto r = renderer.render(spec, img);
        score(t, detector.detect(img), r.truth);
        progress.update(++done);
      }
      result["distance"][fmt::format("{:g}", dist)] = t.json();
      std::printf("distance %5.1f sizes (square %5.1f px): %s\n", dist, camera.fx_px / dist, t.json().dump().c_str());
    }
  }
  // 2. Hard effects at moderate strength, 3-8 sizes.
  {
    std::vector<std::pair<std::string, std::function<void(render::FrameSpec&)>>> cases{
        {"clean", [](render::FrameSpec&) {}},
        {"illumination_0.3x", [](render::FrameSpec& s) { s.effects.illumination = 0.3; }},
        {"illumination_2x", [](render::FrameSpec& s) { s.effects.illumination = 2.0; }},
        {"shadows", [](render::FrameSpec& s) { s.scene.shadows = 2; }},
        {"noise_sigma_5", [](render::FrameSpec& s) { s.effects.read_noise_dn = 5.0; }},
        {"blur_3px", [](render::FrameSpec& s) { s.effects.motion_blur_px = 3.0; }},
        {"occlusion_25", [](render::FrameSpec& s) { s.effects.occlusion_fraction = 0.25; }},
        {"contamination", [](render::FrameSpec& s) { s.scene.dirt_blobs = 6; }},
    };
    for (const auto& [name, apply] : cases) {
      Tally t;
      for (int n = 0; n < per_case; ++n) {
        auto spec = random_spec(rng.uniform(3.0, 8.0));
        apply(spec);
        const auto r = renderer.render(spec, img);
        score(t, detector.detect(img), r.truth);
      }
      result["effects"][name] = t.json();
      std::printf("effect %-18s: %s\n", name.c_str(), t.json().dump().c_str());
    }
  }
  // 3. Negatives with decoys.
  {
    int fp = 0;
    io::Progress progress("detect_eval: negatives", static_cast<std::size_t>(negatives));
    for (int n = 0; n < negatives; ++n) {
      auto spec = random_spec(rng.uniform(2.0, 10.0));
      spec.scene.helipad = false;
      spec.scene.decoys = 1 + static_cast<int>(rng.below(4));
      renderer.render(spec, img);
      fp += detector.detect(img).detected;
      progress.update(static_cast<std::size_t>(n + 1));
    }
    result["negatives"] = {{"frames", negatives}, {"false_positives", fp}};
    std::printf("negatives: %d false positives in %d frames\n", fp, negatives);
  }
  // 4. The paper's stationary tests, with sensor noise (read 2 DN + shot 2 DN).
  for (const auto& [name, dist, tilt_deg] : {std::tuple<std::string, double, double>{"parallel_6_sizes", 6.0, 0.0},
                                             std::tuple<std::string, double, double>{"tilted_3_sizes", 3.0, 30.0}}) {
    render::FrameSpec spec;
    spec.T_C_D = render::look_at_pad(dist * spec.geometry.size_m, tilt_deg * kDeg, 0.6, 0.0);
    spec.effects.read_noise_dn = 2.0;
    spec.effects.shot_noise_dn = 2.0;
    Eigen::Matrix<double, 6, 1> sum = Eigen::Matrix<double, 6, 1>::Zero(), sum2 = sum;
    int found = 0;
    detector.reset_tracking();
    for (int n = 0; n < paper_frames; ++n) {
      spec.seed = seed * 1000 + static_cast<std::uint64_t>(n);
      const auto r = renderer.render(spec, img, n > 0);
      const auto d = detector.detect(img);
      if (!d.detected) continue;
      ++found;
      const Eigen::Matrix<double, 6, 1> v = mod_180(d.T_C_D, r.truth.T_C_D).xyz_rpy();
      sum += v;
      sum2 += v.cwiseProduct(v);
    }
    const Eigen::Matrix<double, 6, 1> mean = sum / std::max(1, found);
    const Eigen::Matrix<double, 6, 1> sd = (sum2 / std::max(1, found) - mean.cwiseProduct(mean)).cwiseMax(0.0).cwiseSqrt();
    const Eigen::Matrix<double, 6, 1> truth = spec.T_C_D.xyz_rpy();
    result["paper_table"][name] = {{"frames", paper_frames},
                                   {"detected", found},
                                   {"truth_xyz_m_rpy_rad", {truth(0), truth(1), truth(2), truth(3), truth(4), truth(5)}},
                                   {"mean_xyz_m_rpy_rad", {mean(0), mean(1), mean(2), mean(3), mean(4), mean(5)}},
                                   {"sd_xyz_mm", {1e3 * sd(0), 1e3 * sd(1), 1e3 * sd(2)}},
                                   {"sd_rpy_deg", {sd(3) / kDeg, sd(4) / kDeg, sd(5) / kDeg}}};
    std::printf("paper table %-18s: %d/%d detected; sd x y z %.3f %.3f %.3f mm; sd roll pitch yaw %.3f %.3f %.3f deg\n",
                name.c_str(), found, paper_frames, 1e3 * sd(0), 1e3 * sd(1), 1e3 * sd(2), sd(3) / kDeg, sd(4) / kDeg,
                sd(5) / kDeg);
  }
  io::write_json_file(out, result);
  std::printf("detect_eval: wrote %s\n", out.c_str());
  return 0;
}
