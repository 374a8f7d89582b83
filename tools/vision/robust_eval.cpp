// Robustness campaign of the helipad detector (docs/vision.md "Robustness"): for each hard effect
// at moderate strength (render scenes at 3-8 helipad sizes, tilt 0-45 deg, any yaw, the frames
// drawn like detect_eval's), the detection rate, the wrong poses, which path found the helipad
// (the paper's threshold or the bar-test fallback), the rejections per level of the tree and the
// reasons of the misses, and the time per frame of each path; then negatives with decoys.
//   build/tools/vision/robust_eval [--per-case 200] [--negatives 1000] [--seed 7] [--baseline]
//                                  [--cases shadows,contamination,...] [--dump DIR] [--dump-max N] [--dump-found] [--out FILE]
// --baseline runs the detector as before the robustness work (no bar-test pass, global model
// check), so before/after come from the same frames in one binary.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <ctime>
#include <functional>
#include <map>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cmd_detect.hpp"  // apps/shipland: the helipad files' loader
#include "shipland/core/error.hpp"
#include "shipland/core/random.hpp"
#include "shipland/io/files.hpp"
#include "shipland/io/progress.hpp"
#include "shipland/render/frame.hpp"
#include "shipland/render/helipad_renderer.hpp"
#include "shipland/vision/detector.hpp"
#include "shipland/vision/reconstruction.hpp"
#include "shipland/vision/testing/campaign_stream.hpp"
#include "shipland/vision/testing/looks.hpp"
#include "shipland/vision/testing/truth_check.hpp"

using namespace shipland;

namespace {

using shipland::vision::testing::corner_error_px;
using shipland::vision::testing::side_px;

constexpr double kDeg = std::numbers::pi / 180.0;

// CPU time of this thread, ms (the shared machine is loaded: wall time is not a measure).
double cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// NaN (null in the JSON) when empty.
double mean(const std::vector<double>& v) {
  double s = 0;
  for (const double x : v) s += x;
  return v.empty() ? std::nan("") : s / static_cast<double>(v.size());
}

struct CaseTally {
  int frames = 0, correct = 0, wrong = 0, by_fallback = 0, by_ring = 0, by_partial = 0, by_square = 0;
  double sum_pos_rel2 = 0, sum_rot2 = 0;  // over the correct detections: (error / distance)^2, rad^2
  double max_ring_ellipticity = 0, max_ring_ellipticity_low = 0;  // vcont: over the correct detections (Detection::ring_ellipticity)
  double max_angle_deg = 0;  // lead: the largest angle error of the correct detections (modulo the H's 180 deg)
  int over_angle = 0;        // lead: correct detections more than --suspect-angle-deg off
  // lead: the reported covariance against the truth over the correct detections (NEES, chi-square 6
  // if honest): its mean, its median, and how many are above the 99.9 % quantile (of all, and of the
  // robust pass's: bar marks, ring fallback, partial or square-outline poses); what an EKF fed with these poses would get.
  std::vector<double> nees;
  int over_nees = 0, over_nees_robust = 0;
  std::array<long, vision::kLevelCount> rejections{};
  std::map<std::string, int> reasons;
  std::vector<double> t_paper, t_fallback, t_missed, fallback_part;
  nlohmann::json json() const {
    nlohmann::json rej, why;
    for (int l = 0; l < vision::kLevelCount; ++l) rej[vision::level_name(l)] = rejections[static_cast<std::size_t>(l)];
    for (const auto& [r, n] : reasons) why[r] = n;
    return {{"frames", frames},
            {"rate", frames ? static_cast<double>(correct) / frames : 0.0},
            {"correct", correct},
            {"wrong_poses", wrong},
            {"position_rms_percent_of_distance", 100 * std::sqrt(sum_pos_rel2 / std::max(1, correct))},
            {"angle_rms_deg", std::sqrt(sum_rot2 / std::max(1, correct)) / kDeg},
            {"max_angle_error_deg_correct", max_angle_deg},
            {"correct_over_suspect_angle", over_angle},
            {"mean_nees_correct", mean(nees)},
            {"median_nees_correct", nees.empty() ? std::nan("") : median(nees)},
            {"correct_over_nees_999", over_nees},
            {"robust_path_correct_over_nees_999", over_nees_robust},
            {"found_by_bar_marks", by_fallback},
            {"found_by_ring_fallback", by_ring},
            {"found_by_partial_pose", by_partial},
            {"found_by_square_outline", by_square},
            {"max_ring_ellipticity_correct", max_ring_ellipticity},
            {"max_ring_ellipticity_low_correct", max_ring_ellipticity_low},
            {"rejections", rej},
            {"missed_reasons", why},
            {"median_cpu_ms_paper_path", median(t_paper)},
            {"median_cpu_ms_robust_path", median(t_fallback)},
            {"median_cpu_ms_missed", median(t_missed)},
            {"median_ms_in_fallback", median(fallback_part)}};
  }
};

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  int per_case = 200, negatives = 1000;
  std::uint64_t seed = 7;
  bool baseline = false, verbose = false, no_partial = false, no_incomplete = false, no_square = false, no_square_bias = false;
  bool no_square_edges = false, no_dilation = false, square_bias_isotropic = false, square_blur_share = false;
  bool no_complete = false, no_band = false, no_occluded = false;  // vocc
  int dump_max = 20;                                                 // vocc: --dump-max N missed frames per case
  bool dump_found = false;                                           // lead: --dump-found, found frames too
  bool no_open_quads = false;                                        // vocc: --no-open-quads (square_open_quads off)
  bool no_merge = false, no_quarter = false, no_border = false;      // lead: --no-merge, --no-quarter, --no-border-edges
  bool no_border_tilt = false;                                          // vocc9: --no-border-tilt
  std::optional<double> border_tilt_others_deg;                         // review15 S2: --border-tilt-others DEG
  bool no_ring_local = false;                                        // lead: --no-ring-local-ground (verify_ring_local_ground off)
  bool no_quarter_occluder = false, no_quarter_completions = false;  // vocc7: --no-quarter-occluder, --no-quarter-completions
  int pad_colour = -1;                                               // vcont4: --no-pad-colour 0, lead: --pad-colour 1, else the look's file
  int pad_by_border = -1;                                            // vcont4: --no-pad-by-border 0, lead: --pad-by-border 1, else the look's file
  bool no_colour_any_light = false;                                  // vshad5: --no-colour-any-light
  bool no_marks_any_light = false;                                   // vshad6: --no-marks-any-light
  bool no_pad_ray = false;                                           // vshad6: --no-pad-ray
  bool no_pair_dirt = false;                                         // vpair1: --no-pair-dirt
  bool no_notch_robust = false;                                      // vshad6: --no-notch-robust
  bool no_notch_local_light = false;                                 // vshad7: --no-notch-local-light
  double border_max_minority = std::nan("");                         // vshad5: --border-max-minority F (else the default; check() refuses a bad one)
  bool no_foreign = false;                                           // vocc: --no-foreign-colour (foreign_colour_covered off)
  bool no_sparse_h = false;                                          // lead
  std::string look_name = "paper";                                   // lead: --look
  int zone_hull = -1;                                                // lead: --zone-hull 1, --no-zone-hull 0, else the look's
  double sq_bad = -1, sq_cov = -1, sq_rms = -1, sq_yaw_all = -1;
  std::string negative_effect;
  std::optional<vision::RingEllipseFit> ring_fit;
  double max_aniso = -1, max_bias = -1;  // lead
  std::optional<double> line_systematic;  // lead: --line-systematic PX (pose_line_systematic_px)
  bool no_line_systematic_fit = false;   // lead: --no-line-systematic-fit (pose_line_systematic_from_fit false)
  double max_ring_ell = -1;               // vcont: verify_ring_max_ellipticity (--no-ring-shape: the check off)
  bool no_ring_shape = false;
  int notch_min_lines = -1;  // vcont: verify_notch_min_lines (0: the rule off)
  int notch_paint_min = -1;  // vcont: verify_notch_paint_min_points (--no-notch-paint: the check off)
  bool no_notch_paint = false;
  bool no_remeasure = false, no_sides_at_pose = false;  // vcont
  bool no_occluder_corners = false;                      // vcont3
  bool no_dense_h = false;                               // vocc4
  bool no_measured_square = false;                       // vocc5
  bool no_ramp_cut = false;                              // vocc6: --no-ramp-cut (square_ramp_cut_px 0)
  bool no_edge_lines = false;                            // vocc8: --no-edge-lines (square_edge_lines false)
  std::optional<int> ramp_cut_px;                        // lead: --ramp-cut PX (square_ramp_cut_px; off by default)
  bool no_quick_unfiltered = false;                      // vspeed11
  int occ_min_covered = -1, occ_pairs_min = -1, occ_h_min = -1;  // vocc
  double occ_max_rms = -1;
  // lead: a "correct" pose (corners within 5 % of the side) can still be degrees off in angle (a
  // 4.9 deg pose of detect_eval's occlusion frame 59 passed it): correct poses more than this are
  // counted and printed as "suspect pose" lines (a diagnostic, not part of the rate; our correct
  // poses are typically below 0.4 deg).
  double suspect_angle_deg = 1.0;
  double max_rms = 0, verify_rms = 0, robust_k = -1, line_max = -1, bad_lines = -1, bar_ratio = -1, size_min = 3.0, size_max = 8.0;
  std::string out = "out/robust_eval.json", dump, cases_arg;
  std::vector<int> only_frames;  // vocc: --frames a,b,...: detect only these frame numbers of each case (the others drawn, not rendered)
  std::vector<int> only_negatives;  // vshad5: --negative-frames a,b,...: render and detect only these negatives (the others drawn, not rendered)
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--baseline") {
      baseline = true;
      continue;
    }
    if (a == "--verbose") {
      verbose = true;
      continue;
    }
    if (a == "--no-incomplete-lines") {  // vquad: without verify_lines_when_incomplete
      no_incomplete = true;
      continue;
    }
    if (a == "--no-square-edges") {  // lead: the pose without the square's sides (use_square_edges false)
      no_square_edges = true;
      continue;
    }
    if (a == "--square-bias-isotropic") {  // lead: one scalar square edge bias (square_edge_bias_anisotropic false)
      square_bias_isotropic = true;
      continue;
    }
    if (a == "--square-blur-share") {  // lead: the square's sides take the marks' blur (square_edge_bias_anisotropic true)
      square_blur_share = true;
      continue;
    }
    if (a == "--no-dilation") {  // lead: the marks' dilation not fitted (estimate_dilation false)
      no_dilation = true;
      continue;
    }
    if (a == "--no-square-bias") {  // lead: the square's sides fitted undilated (estimate_square_edge_bias false)
      no_square_bias = true;
      continue;
    }
    if (a == "--no-square") {  // vsquare: without the square-outline hypothesis (the detector before vsquare)
      no_square = true;
      continue;
    }
    if (a == "--no-complete") {  // vocc: without the squares completed from three sides
      no_complete = true;
      continue;
    }
    if (a == "--no-band") {  // vocc: without the pad-band mask
      no_band = true;
      continue;
    }
    if (a == "--no-ring-shape") {  // vcont: without the ring's shape check (ring_shape_ok)
      no_ring_shape = true;
      continue;
    }
    if (a == "--no-notch-paint") {  // vcont: without the paint-in-the-notch check (notch_paint_ok)
      no_notch_paint = true;
      continue;
    }
    if (a == "--no-quick-unfiltered") {  // vspeed11: the quick try's step 3 once, with the median (quick_unfiltered_marks)
      no_quick_unfiltered = true;
      continue;
    }
    if (a == "--no-dense-h") {  // vocc4: the quarter test does not stand for the H's minimum counts (verify_dense_h)
      no_dense_h = true;
      continue;
    }
    if (a == "--no-edge-lines") {  // vocc8: no square from the pad's sides' edge lines (square_edge_lines false)
      no_edge_lines = true;
      continue;
    }
    if (a == "--no-ramp-cut") {  // vocc6: the band readings are not traced again without a light occluder's border ramps (square_ramp_cut_px 0)
      no_ramp_cut = true;
      continue;
    }
    if (a == "--no-measured-square") {  // vocc5: the occluded-H rules and the dense H test only from the square's outline (occluded_rules_on_measured_square)
      no_measured_square = true;
      continue;
    }
    if (a == "--no-occluder-corners") {  // vcont3: the partial pose's corner limit on all corners (occluder_corners_set_aside)
      no_occluder_corners = true;
      continue;
    }
    if (a == "--no-remeasure") {  // vcont: off H edges of partial poses not measured again (verify_remeasure_off_edges)
      no_remeasure = true;
      continue;
    }
    if (a == "--no-sides-at-pose") {  // vcont: the square's sides only where the corners predict them (square_edges_at_pose)
      no_sides_at_pose = true;
      continue;
    }
    if (a == "--no-pad-colour" || a == "--pad-colour") {  // vcont4: without / lead: with the pad's colour model (pad_colour_covered)
      pad_colour = a == "--pad-colour" ? 1 : 0;
      continue;
    }
    if (a == "--no-pad-by-border" || a == "--pad-by-border") {  // vcont4: the square's pad always the upper level / lead: voted by the border (square_pad_by_border)
      pad_by_border = a == "--pad-by-border" ? 1 : 0;
      continue;
    }
    if (a == "--no-marks-any-light") {  // vshad6: the marks' median level only (marks_level_any_light)
      no_marks_any_light = true;
      continue;
    }
    if (a == "--no-notch-robust") {  // vshad6: the notch's paint test on partial poses only (verify_notch_paint_robust)
      no_notch_robust = true;
      continue;
    }
    if (a == "--no-notch-local-light") {  // vshad7: the notch test's bare pad at the ring's ground (verify_notch_paint_local_light)
      no_notch_local_light = true;
      continue;
    }
    if (a == "--no-pair-dirt") {  // vpair1: dark off-colour insides of the H-edge pairs contradict (pair_dirt_covered)
      no_pair_dirt = true;
      continue;
    }
    if (a == "--no-pad-ray") {  // vshad6: the colour limit also on the pad's ray (pad_ray_not_foreign)
      no_pad_ray = true;
      continue;
    }
    if (a == "--no-colour-any-light") {  // vshad5: the pad's colour model in the supporting samples' light only (pad_colour_any_light)
      no_colour_any_light = true;
      continue;
    }
    if (a == "--border-max-minority" && i + 1 < argc) {  // vshad5: the border vote's guard (square_border_max_minority; 1/3: unguarded)
      border_max_minority = std::stod(argv[++i]);
      continue;
    }
    if (a == "--no-foreign-colour") {  // vocc: without the foreign-colour rule (foreign_colour_covered)
      no_foreign = true;
      continue;
    }
    if (a == "--no-open-quads") {  // vocc: without the U quads of the square outline (square_open_quads)
      no_open_quads = true;
      continue;
    }
    if (a == "--no-ring-local-ground") {  // lead: the global model check's ring samples against the global ground only
      no_ring_local = true;
      continue;
    }
    if (a == "--no-merge") {  // lead: without the hull of two pieces (square_merge_pieces)
      no_merge = true;
      continue;
    }
    if (a == "--no-quarter") {  // lead: without the quarter test's poses (square_quarter_test)
      no_quarter = true;
      continue;
    }
    if (a == "--no-quarter-occluder") {  // vocc7: the quarter test without the occluder's colour (square_quarter.occluder_colour)
      no_quarter_occluder = true;
      continue;
    }
    if (a == "--no-quarter-completions") {  // vocc7: the quarter test on 4-side quads only (square_quarter_completions)
      no_quarter_completions = true;
      continue;
    }
    if (a == "--no-border-edges") {  // lead: without setting aside H edges along an occluder's border (partial_border_edges)
      no_border = true;
      continue;
    }
    if (a == "--no-border-tilt") {  // vocc9: H lines at an angle to their edges not set aside (partial_border_tilt_deg 0)
      no_border_tilt = true;
      continue;
    }
    if (a == "--no-occluded") {  // vocc: without the occluded-H rules (occluded_edges_covered)
      no_occluded = true;
      continue;
    }
    if (a == "--zone-hull" || a == "--no-zone-hull") {  // lead: step 2 fills the zone blobs' convex hulls, or their holes only (zone_fill_convex)
      zone_hull = a == "--zone-hull" ? 1 : 0;
      continue;
    }
    if (a == "--look" && i + 1 < argc) {  // lead: the helipad's look (render::HelipadLook) for the positives
      look_name = argv[++i];
      continue;
    }
    if (a == "--no-sparse-h") {  // lead: without vcont's sparse-H evidence rule (sparse_h_evidence)
      no_sparse_h = true;
      continue;
    }
    if (a == "--no-partial") {  // vquad: without the partial-helipad pose and the dark-covered rule (the detector before vquad)
      no_partial = true;
      continue;
    }
    if (a == "--help") {
      std::printf("robust_eval [--per-case N] [--negatives N] [--seed S] [--baseline] [--no-partial] [--no-square] [--no-complete] [--no-band] [--no-occluded] [--no-open-quads] [--no-merge] [--no-quarter] [--no-quarter-occluder] [--no-quarter-completions] [--no-border-edges] [--no-border-tilt] [--border-tilt-others DEG] [--no-ring-local-ground] [--no-foreign-colour] [--no-sparse-h] [--zone-hull|--no-zone-hull] [--occluded-min-covered N] [--occluded-pairs-min N] [--occluded-max-rms PX] [--occluded-h-min N] [--ring-fit conic|direct|opencv] [--no-square-bias] [--no-square-edges] [--no-dilation] [--square-bias-isotropic|--square-blur-share] [--max-anisotropy PX] [--max-square-bias PX] [--line-systematic PX] [--no-line-systematic-fit] [--max-ring-ellipticity F] [--no-ring-shape] [--notch-min-lines N] [--no-notch-paint] [--notch-paint-min N] [--no-remeasure] [--no-sides-at-pose] [--no-occluder-corners] [--no-dense-h] [--no-measured-square] [--no-ramp-cut|--ramp-cut PX] [--no-edge-lines] [--no-quick-unfiltered] [--no-pad-colour|--pad-colour] [--no-pad-by-border|--pad-by-border] [--border-max-minority F] [--no-colour-any-light] [--no-marks-any-light] [--no-pad-ray] [--no-pair-dirt] [--no-notch-robust] [--no-notch-local-light] [--negative-effect contamination|occlusion|shadows] [--look paper|helideck_green|dark_on_light] [--square-bad-lines F] [--square-covered-min F] [--square-corner-rms PX] [--square-yaw-all F] [--suspect-angle-deg DEG] [--verbose] [--cases a,b] [--frames n,m] [--negative-frames n,m] [--dump DIR] [--dump-max N] [--dump-found] [--out FILE]\n");
      return 0;
    }
    if (i + 1 >= argc) return std::fprintf(stderr, "robust_eval: %s needs a value\n", a.c_str()), 2;
    try {
      if (a == "--per-case") per_case = std::stoi(argv[++i]);
      else if (a == "--negatives") negatives = std::stoi(argv[++i]);
      else if (a == "--seed") seed = std::stoull(argv[++i]);
      else if (a == "--cases") cases_arg = argv[++i];
      else if (a == "--frames")
        for (const std::string& f : split(argv[++i])) only_frames.push_back(std::stoi(f));
      else if (a == "--negative-frames")
        for (const std::string& f : split(argv[++i])) only_negatives.push_back(std::stoi(f));
      else if (a == "--dump") dump = argv[++i];
      else if (a == "--dump-max") dump_max = std::stoi(argv[++i]);
      else if (a == "--dump-found") dump_found = true;
      else if (a == "--max-rms") max_rms = std::stod(argv[++i]);
      else if (a == "--line-max") line_max = std::stod(argv[++i]);
      else if (a == "--bad-lines") bad_lines = std::stod(argv[++i]);
      else if (a == "--robust-k") robust_k = std::stod(argv[++i]);
      else if (a == "--verify-max-rms") verify_rms = std::stod(argv[++i]);
      else if (a == "--bar-ratio") bar_ratio = std::stod(argv[++i]);
      else if (a == "--square-bad-lines") sq_bad = std::stod(argv[++i]);      // vsquare: square_max_bad_line_fraction
      else if (a == "--square-covered-min") sq_cov = std::stod(argv[++i]);    // square_covered_min_fraction
      else if (a == "--square-corner-rms") sq_rms = std::stod(argv[++i]);     // square_max_corner_rms_px
      else if (a == "--square-yaw-all") sq_yaw_all = std::stod(argv[++i]);    // square_min_h_fraction_all
      else if (a == "--negative-effect") negative_effect = argv[++i];
      else if (a == "--max-ring-ellipticity") max_ring_ell = std::stod(argv[++i]);
      else if (a == "--notch-min-lines") notch_min_lines = std::stoi(argv[++i]);  // vcont: verify_notch_min_lines (0: off)
      else if (a == "--notch-paint-min") notch_paint_min = std::stoi(argv[++i]);  // vcont: verify_notch_paint_min_points
      else if (a == "--max-anisotropy") max_aniso = std::stod(argv[++i]);  // lead: max_mark_dilation_anisotropy_px
      else if (a == "--max-square-bias") max_bias = std::stod(argv[++i]);  // lead: max_square_edge_bias_px
      else if (a == "--line-systematic") line_systematic = std::stod(argv[++i]);  // lead: pose_line_systematic_px
      else if (a == "--ramp-cut") ramp_cut_px = std::stoi(argv[++i]);  // lead: square_ramp_cut_px (bad values go to check())
      else if (a == "--no-line-systematic-fit") no_line_systematic_fit = true;
      else if (a == "--occluded-min-covered") occ_min_covered = std::stoi(argv[++i]);  // vocc: occluded_edge_min_covered
      else if (a == "--occluded-pairs-min") occ_pairs_min = std::stoi(argv[++i]);      // occluded_pairs_min_support
      else if (a == "--occluded-max-rms") occ_max_rms = std::stod(argv[++i]);          // occluded_max_corner_rms_px
      else if (a == "--occluded-h-min") occ_h_min = std::stoi(argv[++i]);              // occluded_h_min_support
      else if (a == "--ring-fit") {  // lead: the ring fallback's ellipse fit
        const std::string v = argv[++i];
        if (v == "conic") ring_fit = vision::RingEllipseFit::kConic;
        else if (v == "direct") ring_fit = vision::RingEllipseFit::kDirect;
        else if (v == "opencv") ring_fit = vision::RingEllipseFit::kOpenCv;
        else return std::fprintf(stderr, "robust_eval: --ring-fit conic|direct|opencv, got '%s'\n", v.c_str()), 2;
      }         // contamination | occlusion: decoys under dirt / an occluder
      else if (a == "--sizes") {
        const auto v = split(argv[++i]);
        if (v.size() != 2) return std::fprintf(stderr, "robust_eval: --sizes MIN,MAX\n"), 2;
        size_min = std::stod(v[0]);
        size_max = std::stod(v[1]);
      }
      else if (a == "--suspect-angle-deg") suspect_angle_deg = std::stod(argv[++i]);  // lead: deg, > 0
      else if (a == "--border-tilt-others") border_tilt_others_deg = std::stod(argv[++i]);  // review15 S2: checked by check()
      else if (a == "--out") out = argv[++i];
      else return std::fprintf(stderr, "robust_eval: unknown option %s\n", a.c_str()), 2;
    } catch (const std::exception&) {
      return std::fprintf(stderr, "robust_eval: bad value for %s\n", a.c_str()), 2;
    }
  }
  if (per_case < 0 || negatives < 0) return std::fprintf(stderr, "robust_eval: counts must be >= 0\n"), 2;
  if (!(suspect_angle_deg > 0) || !std::isfinite(suspect_angle_deg))
    return std::fprintf(stderr, "robust_eval: --suspect-angle-deg must be a finite angle > 0 deg, got %g\n", suspect_angle_deg), 2;
  for (const int f : only_frames)
    if (f < 0 || f >= per_case) return std::fprintf(stderr, "robust_eval: --frames %d is not a frame of 0..%d (--per-case)\n", f, per_case - 1), 2;
  for (const int f : only_negatives)
    if (f < 0 || f >= negatives) return std::fprintf(stderr, "robust_eval: --negative-frames %d is not a negative of 0..%d (--negatives)\n", f, negatives - 1), 2;
  cv::setNumThreads(1);
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  vision::DetectorParams params;
  if (baseline) {
    params.bar_marks_fallback = false;
    params.local_model_check = false;
  }
  if (no_incomplete) params.verify_lines_when_incomplete = false;
  if (no_square) params.square_outline = false;
  if (no_complete) params.square_complete_sides = false;
  if (no_band) params.square_pad_band = false;
  if (no_occluded) params.occluded_edges_covered = false;
  if (no_open_quads) params.square_open_quads = false;
  if (no_merge) params.square_merge_pieces = false;
  if (no_ring_local) params.verify_ring_local_ground = false;
  if (no_quarter) params.square_quarter_test = false;
  if (no_quarter_occluder) params.square_quarter.occluder_colour = false;
  if (no_quarter_completions) params.square_quarter_completions = false;
  if (no_border) params.partial_border_edges = false;
  if (no_border_tilt) params.partial_border_tilt_deg = 0.0;  // vocc9
  if (border_tilt_others_deg) params.partial_border_tilt_others_deg = *border_tilt_others_deg;  // review15 S2 (45: off in effect)
  if (no_foreign) params.foreign_colour_covered = false;
  if (no_sparse_h) params.sparse_h_evidence = false;
  if (occ_min_covered >= 0) params.occluded_edge_min_covered = occ_min_covered;
  if (occ_pairs_min >= 0) params.occluded_pairs_min_support = occ_pairs_min;
  if (occ_max_rms >= 0) params.occluded_max_corner_rms_px = occ_max_rms;
  if (occ_h_min >= 0) params.occluded_h_min_support = occ_h_min;
  if (ring_fit) params.ring_ellipse_fit = *ring_fit;
  if (no_square_bias) params.estimate_square_edge_bias = false;
  if (no_square_edges) params.use_square_edges = false;
  if (no_dilation) params.estimate_dilation = false;
  if (max_aniso > 0) params.max_mark_dilation_anisotropy_px = max_aniso;
  if (max_ring_ell > 0) params.verify_ring_max_ellipticity = max_ring_ell;
  if (no_ring_shape) params.verify_ring_shape = false;
  if (notch_min_lines >= 0) params.verify_notch_min_lines = notch_min_lines;
  if (notch_paint_min >= 0) params.verify_notch_paint_min_points = notch_paint_min;
  if (no_notch_paint) params.verify_notch_paint = false;
  if (no_remeasure) params.verify_remeasure_off_edges = false;  // vcont
  if (no_occluder_corners) params.occluder_corners_set_aside = false;  // vcont3
  if (no_dense_h) params.verify_dense_h = false;  // vocc4
  if (no_measured_square) params.occluded_rules_on_measured_square = false;  // vocc5
  if (no_ramp_cut) params.square_ramp_cut_px = 0;                             // vocc6
  if (no_edge_lines) params.square_edge_lines = false;                        // vocc8
  if (no_quick_unfiltered) params.quick_unfiltered_marks = false;  // vspeed11
  if (no_sides_at_pose) params.square_edges_at_pose = false;    // vcont
  if (max_bias > 0) params.max_square_edge_bias_px = max_bias;
  if (line_systematic) params.pose_line_systematic_px = *line_systematic;  // a bad value goes to check()
  if (ramp_cut_px) params.square_ramp_cut_px = *ramp_cut_px;
  if (no_line_systematic_fit) params.pose_line_systematic_from_fit = false;
  if (sq_bad >= 0) params.square_max_bad_line_fraction = sq_bad;
  if (sq_cov >= 0) params.square_covered_min_fraction = sq_cov;
  if (sq_rms > 0) params.square_max_corner_rms_px = sq_rms;
  if (sq_yaw_all >= 0) params.square_min_h_fraction_all = sq_yaw_all;
  // lead: each look with the detector settings of its helipad file in data/vision/helipads, read
  // by the CLI's own loader (everything but the geometry: the looks render the canonical one).
  render::HelipadLook look = render::HelipadLook::paper();
  if (look_name == "helideck_green") look = render::HelipadLook::helideck_green();
  else if (look_name == "dark_on_light") look = render::HelipadLook::dark_on_light();
  else if (look_name != "paper") return std::fprintf(stderr, "robust_eval: --look paper|helideck_green|dark_on_light\n"), 2;
  try {
    const HelipadGeometry geometry = params.helipad;
    app::load_helipad_file(std::filesystem::path(data_dir()) / "vision" / "helipads" / vision::testing::helipad_file_of(look), params);
    params.helipad = geometry;
  } catch (const std::exception& e) {
    return std::fprintf(stderr, "robust_eval: %s\n", e.what()), 2;
  }
  if (zone_hull >= 0) params.zone_fill_convex = zone_hull == 1;
  // After the helipad file, which sets the pad's colour model (helideck_green.yaml: on).
  if (pad_colour >= 0) params.pad_colour_covered = pad_colour == 1;
  if (pad_by_border >= 0) params.square_pad_by_border = pad_by_border == 1;
  if (no_colour_any_light) params.pad_colour_any_light = false;
  if (no_marks_any_light) params.marks_level_any_light = false;
  if (no_pad_ray) params.pad_ray_not_foreign = false;
  if (no_pair_dirt) params.pair_dirt_covered = false;
  if (no_notch_robust) params.verify_notch_paint_robust = false;
  if (no_notch_local_light) params.verify_notch_paint_local_light = false;
  if (!std::isnan(border_max_minority)) params.square_border_max_minority = border_max_minority;
  // lead: after the helipad file too (printed_dark.yaml: square_blur_share on).
  if (square_bias_isotropic) params.square_edge_bias_anisotropic = false;
  if (square_blur_share) params.square_edge_bias_anisotropic = true;
  if (!negative_effect.empty() && negative_effect != "contamination" && negative_effect != "occlusion" && negative_effect != "shadows")
    return std::fprintf(stderr, "robust_eval: --negative-effect contamination|occlusion|shadows\n"), 2;
  try {
    params.check();
  } catch (const std::exception& e) {
    return std::fprintf(stderr, "robust_eval: %s\n", e.what()), 2;
  }
  if (no_partial) {
    params.partial_pose = false;
    params.verify_dark_is_covered = false;
  }
  if (max_rms > 0) params.max_reprojection_rms_px = max_rms;
  if (verify_rms > 0) params.verify_max_rms_px = verify_rms;
  if (robust_k >= 0) params.pose_robust_k_sigma = robust_k;
  if (line_max > 0) params.verify_line_max_px = line_max;
  if (bad_lines >= 0) params.verify_max_bad_line_fraction = bad_lines;
  if (bar_ratio >= 0) params.bar_mark_ratio = bar_ratio;
  vision::Detector detector(params, camera, vision::MlpClassifier::load(vision::MlpClassifier::default_path()));
  const std::vector<std::pair<std::string, std::function<void(render::FrameSpec&)>>> all_cases{
      {"clean", [](render::FrameSpec&) {}},
      {"illumination_0.3x", [](render::FrameSpec& s) { s.effects.illumination = 0.3; }},
      {"illumination_2x", [](render::FrameSpec& s) { s.effects.illumination = 2.0; }},
      {"shadows", [](render::FrameSpec& s) { s.scene.shadows = 2; }},
      {"noise_sigma_5", [](render::FrameSpec& s) { s.effects.read_noise_dn = 5.0; }},
      {"blur_3px", [](render::FrameSpec& s) { s.effects.motion_blur_px = 3.0; }},
      {"occlusion_25", [](render::FrameSpec& s) { s.effects.occlusion_fraction = 0.25; }},
      {"contamination", [](render::FrameSpec& s) { s.scene.dirt_blobs = 6; }},
  };
  if (!dump.empty()) detector.set_keep_debug(true);
  const auto wanted = split(cases_arg);
  cv::Mat img;
  nlohmann::json result;
  result["baseline"] = baseline;
  result["seed"] = seed;
  result["look"] = look_name;
  if (!only_frames.empty()) result["frames_only"] = only_frames;  // a partial run says so
  if (!only_negatives.empty()) result["negatives_only"] = only_negatives;
  for (std::size_t ci = 0; ci < all_cases.size(); ++ci) {
    const auto& [name, apply] = all_cases[ci];
    if (!wanted.empty() && std::find(wanted.begin(), wanted.end(), name) == wanted.end()) continue;
    Rng rng(seed, 100 + ci);  // each case its own stream: adding a case does not move the others
    CaseTally t;
    int dumped = 0;
    for (int n = 0; n < per_case; ++n) {
      render::FrameSpec spec;
      spec.T_C_D = render::look_at_pad(rng.uniform(size_min, size_max) * spec.geometry.size_m, rng.uniform(0, 45) * kDeg,
                                       rng.uniform(0, 2 * std::numbers::pi), rng.uniform(0, 2 * std::numbers::pi));
      spec.seed = rng.next_u64();
      spec.scene.look = look;
      apply(spec);
      if (!only_frames.empty() && std::find(only_frames.begin(), only_frames.end(), n) == only_frames.end()) continue;
      const auto r = renderer.render(spec, img);
      const double c0 = cpu_ms();
      const vision::Detection d = detector.detect(img);
      const double cpu = cpu_ms() - c0;
      ++t.frames;
      for (int l = 0; l < vision::kLevelCount; ++l) t.rejections[static_cast<std::size_t>(l)] += d.rejections[static_cast<std::size_t>(l)];
      const bool ok = d.detected && corner_error_px(d, r.truth) <= 0.05 * side_px(r.truth);
      double angle_err_deg = 0;  // vocc: for --verbose
      double nees_value = std::nan("");  // lead: for --verbose
      if (d.detected && !ok) ++t.wrong;
      if (ok) {
        ++t.correct;
        // The pose error modulo the H's 180-degree symmetry.
        const Pose alt = vision::rotated_180_about_deck_z(d.T_C_D);
        const Pose& est = pose_difference(d.T_C_D, r.truth.T_C_D).rotation_rad <= pose_difference(alt, r.truth.T_C_D).rotation_rad ? d.T_C_D : alt;
        const PoseDifference e = pose_difference(est, r.truth.T_C_D);
        t.sum_pos_rel2 += std::pow(e.translation_m / r.truth.T_C_D.t.norm(), 2);
        t.sum_rot2 += e.rotation_rad * e.rotation_rad;
        angle_err_deg = e.rotation_rad / kDeg;
        t.max_angle_deg = std::max(t.max_angle_deg, angle_err_deg);
        nees_value = vision::testing::nees(d, r.truth);
        if (std::isfinite(nees_value)) t.nees.push_back(nees_value);
        const bool over_nees = !(nees_value <= vision::testing::kChi2Dof6Q999);  // NaN: no usable covariance
        t.over_nees += over_nees;
        t.over_nees_robust += over_nees && (d.bar_marks || d.ring_fallback || d.partial_pose || d.square_outline);
        if (angle_err_deg > suspect_angle_deg) {
          ++t.over_angle;
          std::fprintf(stderr, "suspect pose: %s frame %d, correct by its corners but %.2f deg off, reported 1-sigma %.2f deg, NEES %.1f (partial %d, square %d, bar %d)\n",
                       name.c_str(), n, angle_err_deg, vision::testing::angle_sigma_deg(d), nees_value, d.partial_pose, d.square_outline, d.bar_marks);
        }
        t.max_ring_ellipticity = std::max(t.max_ring_ellipticity, d.ring_ellipticity);
        t.max_ring_ellipticity_low = std::max(t.max_ring_ellipticity_low, d.ring_ellipticity - vision::DetectorParams{}.verify_ring_ellipticity_sigmas * d.ring_ellipticity_sigma);
      }
      if (ok && d.bar_marks) ++t.by_fallback;
      if (ok && d.ring_fallback) ++t.by_ring;
      if (ok && d.partial_pose) ++t.by_partial;
      if (ok && d.square_outline) ++t.by_square;
      if (d.detected) (d.bar_marks ? t.t_fallback : t.t_paper).push_back(cpu);
      else t.t_missed.push_back(cpu);
      t.fallback_part.push_back(d.times.fallback_ms);
      if (!d.detected) ++t.reasons[d.reason];
      if (verbose) {
        std::string rej;
        for (int l = 0; l < vision::kLevelCount; ++l) rej += fmt::format(" {}", d.rejections[static_cast<std::size_t>(l)]);
        std::fprintf(stderr, "%s %03d: %s%s (angle error %.3f deg, NEES %.1f, dilation %.2f +- %.2f px, square bias %.2f +- %.2f px, dec %d, bar %d, ring %d, partial %d, square %d, rms %.3f, chi2 %.2f, refined %d, outliers %d, lines %d bad %d) rejections%s\n",
                     name.c_str(), n, ok ? "ok" : (d.detected ? "WRONG" : "missed: "), d.reason, angle_err_deg, nees_value, d.mark_dilation_px, d.mark_dilation_anisotropy_px, d.square_edge_bias_px, d.square_edge_bias_anisotropy_px, d.decimation, d.bar_marks,
                     d.ring_fallback, d.partial_pose, d.square_outline, d.reprojection_rms_px, d.pose_chi2_per_dof, d.h_corners_refined, d.pose_outliers_dropped,
                     d.h_lines_measured, d.h_lines_inconsistent, rej.c_str());
        std::fprintf(stderr, "    square bias %.3f px, mark dilation %.3f (anisotropy %.3f) px, ring ellipticity %.4f +- %.4f scale %.4f (%d probes), notch lines %d, notch points %d paint %d\n", d.square_edge_bias_px, d.mark_dilation_px, d.mark_dilation_anisotropy_px, d.ring_ellipticity, d.ring_ellipticity_sigma, d.ring_scale_error, d.ring_shape_probes, d.h_notch_lines, d.h_notch_points, d.h_notch_paint);
      }
      if (d.detected && !ok) {
        ++t.reasons["WRONG POSE"];
        vision::Detection dm = d;
        const auto sq = spec.geometry.square_corners_D();
        for (std::size_t k = 0; k < 4; ++k) camera.project(d.T_C_D_mirror * sq[k], dm.corners_px[k]);
        std::fprintf(stderr, "wrong pose: %s frame %d, corner error %.1f px of %.1f (mirror %.1f, cost ratio %.2f), bar %d ring %d square %d, rms %.2f, refined %d, ring edges %d\n",
                     name.c_str(), n, corner_error_px(d, r.truth), side_px(r.truth), corner_error_px(dm, r.truth), d.mirror_cost_ratio,
                     d.bar_marks, d.ring_fallback, d.square_outline, d.reprojection_rms_px, d.h_corners_refined, d.ring_edge_points);
        if (!dump.empty()) {
          io::ensure_directory(dump);
          cv::imwrite(fmt::format("{}/WRONG_{}_{:03d}.png", dump, name, n), img);
        }
      }
      if (!dump.empty() && (!ok || dump_found) && dumped < dump_max) {
        io::ensure_directory(dump);
        cv::imwrite(fmt::format("{}/{}_{:03d}.png", dump, name, n), img);
        if (!detector.debug().marks.empty())
        {
          cv::Mat big;
          cv::resize(detector.debug().marks, big, cv::Size(), detector.debug().decimation, detector.debug().decimation, cv::INTER_NEAREST);
          cv::imwrite(fmt::format("{}/{}_{:03d}_marks.png", dump, name, n), big);
          for (std::size_t b = 0; b < 3; ++b) {
            if (detector.debug().bar_marks[b].empty()) continue;
            cv::resize(detector.debug().bar_marks[b], big, cv::Size(), detector.debug().decimation, detector.debug().decimation, cv::INTER_NEAREST);
            cv::imwrite(fmt::format("{}/{}_{:03d}_bar{}.png", dump, name, n, b), big);
          }
        }
        ++dumped;
      }
    }
    result["effects"][name] = t.json();
    std::printf("%-18s %s\n", name.c_str(), t.json().dump().c_str());
    std::fflush(stdout);
  }
  if (negatives > 0) {
    Rng rng(seed, 99);
    using vision::testing::NegativeEffect;
    const NegativeEffect neg_effect = negative_effect == "contamination" ? NegativeEffect::kContamination
                                      : negative_effect == "occlusion"   ? NegativeEffect::kOcclusion
                                      : negative_effect == "shadows"     ? NegativeEffect::kShadows
                                                                         : NegativeEffect::kNone;
    int fp = 0;
    std::vector<double> times;
    io::Progress progress("robust_eval: negatives", static_cast<std::size_t>(negatives));
    for (int n = 0; n < negatives; ++n) {
      // vsquare: the first decoy (where the heliport would be) under dirt or an occluder, as the
      // helipad is in the contamination and occlusion cases (the stream is the tests' too).
      render::FrameSpec spec = vision::testing::next_robust_eval_negative(rng, neg_effect);
      spec.scene.look = look;  // lead: --look's colours for the decoys too (their pads, rings and H's)
      if (!only_negatives.empty() && std::find(only_negatives.begin(), only_negatives.end(), n) == only_negatives.end()) continue;
      const auto rr = renderer.render(spec, img);
      const double c0 = cpu_ms();
      const vision::Detection d = detector.detect(img);
      times.push_back(cpu_ms() - c0);
      fp += d.detected;
      if (d.detected && verbose) {  // lead: which decoys the frame holds
        std::string kinds;
        for (const std::string& k : rr.decoys) kinds += " " + k;
        std::fprintf(stderr, "negative %05d: decoys%s, mark dilation %.3f (anisotropy %.3f) px, square bias %.3f px, ring ellipticity %.4f +- %.4f scale %.4f (%d probes), notch lines %d, notch points %d paint %d\n", n, kinds.c_str(), d.mark_dilation_px, d.mark_dilation_anisotropy_px, d.square_edge_bias_px, d.ring_ellipticity, d.ring_ellipticity_sigma, d.ring_scale_error, d.ring_shape_probes, d.h_notch_lines, d.h_notch_points, d.h_notch_paint);
      }
      if (d.detected && verbose)
        std::fprintf(stderr, "negative %05d: FALSE POSITIVE (dec %d, bar %d, ring %d, partial %d, square %d, rms %.3f, chi2 %.2f, refined %d, outliers %d, lines %d bad %d)\n", n,
                     d.decimation, d.bar_marks, d.ring_fallback, d.partial_pose, d.square_outline, d.reprojection_rms_px, d.pose_chi2_per_dof, d.h_corners_refined,
                     d.pose_outliers_dropped, d.h_lines_measured, d.h_lines_inconsistent);
      if (d.detected && !dump.empty()) {
        io::ensure_directory(dump);
        cv::imwrite(fmt::format("{}/negative_{:05d}.png", dump, n), img);
      }
      progress.update(static_cast<std::size_t>(n + 1));
    }
    result["negatives"] = {{"frames", negatives}, {"false_positives", fp}, {"median_cpu_ms", median(times)}};
    std::printf("negatives: %d false positives in %d frames, median %.3f ms CPU\n", fp, negatives, median(times));
  }
  io::write_json_file(out, result);
  std::printf("robust_eval: wrote %s\n", out.c_str());
  return 0;
}
