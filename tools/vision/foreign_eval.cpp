// The helipad detector on the foreign generator's frames (tools/vision/foreign_render.hpp; docs/
// vision.md "Measured figures"): frames that do not come from the render stage, over the paper's
// range (2-8 helipad sizes, tilt 0-45 deg, any yaw, the pad up to 0.5 of the half-image off
// centre), in three conditions: "ideal" (canonical colours, linear camera, nothing else: checks
// the generator), "look" (the random non-canonical look alone: yellowish worn H, darker ring,
// tinted pad, textured deck) and "real" (the random look and the random camera: gamma, gain,
// vignetting, colour cast, motion blur, noise, JPEG), and the hard effects of that generator on
// "real" frames (foreign_render.hpp ForeignEffects, unlike the render stage's): "occluded" (an
// object in front hiding 25 % of the square), "dirty" (4-8 stains of oil, rubber or grime on the
// pad) and "shadowed" (a cast shadow's edge or band across the pad). Per condition and distance band: detection
// rate, wrong poses (a corner off by > 5% of the square's side), position RMS (% of distance),
// angle RMS, mean NEES of the reported covariance, and the reasons of the misses.
//   build/tools/vision/foreign_eval [--per-band 60] [--seed 1] [--conditions a,b] [--hard-on real|ideal] [--dump DIR] [--no-square-bias]
//     [--no-measured-square] [--square-blur-share] [--no-quarter-occluder] [--no-quarter-completions] [--no-ramp-cut]
//     [--no-marks-any-light] [--no-notch-robust] [--no-pad-ray] [--verbose] [--frames n,m]
// (also the mean signed range error and the fitted square edge bias, Detection::square_edge_bias_px)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "foreign_render.hpp"
#include "shipland/core/random.hpp"
#include "shipland/vision/detector.hpp"
#include "shipland/vision/reconstruction.hpp"

using namespace shipland;

int main(int argc, char** argv) {
  CLI::App app{"The helipad detector on frames of the foreign generator (not the render stage)"};
  int per_band = 60;
  std::uint64_t seed = 1;
  std::string dump;
  app.add_option("--per-band", per_band, "frames per condition and distance band")->check(CLI::Range(1, 100000));
  app.add_option("--seed", seed, "seed of the poses, looks and cameras");
  bool no_square_bias = false;
  app.add_flag("--no-square-bias", no_square_bias, "square's sides fitted undilated (DetectorParams::estimate_square_edge_bias false)");
  bool no_measured_square = false;
  app.add_flag("--no-measured-square", no_measured_square, "the occluded-H rules and the dense H test only from the square's outline (DetectorParams::occluded_rules_on_measured_square false)");
  bool square_blur_share = false;
  app.add_flag("--square-blur-share", square_blur_share, "the square's sides take the marks' blur (DetectorParams::square_edge_bias_anisotropic true; off by default)");
  bool no_quarter_occluder = false, no_quarter_completions = false;  // vocc7
  app.add_flag("--no-quarter-occluder", no_quarter_occluder, "the quarter test without the occluder's colour (DetectorParams::square_quarter.occluder_colour false)");
  app.add_flag("--no-quarter-completions", no_quarter_completions, "the quarter test on 4-side quads only (DetectorParams::square_quarter_completions false)");
  bool no_border_tilt = false;  // vocc9
  app.add_flag("--no-border-tilt", no_border_tilt, "H lines at an angle to their edges not set aside as an occluder's border (DetectorParams::partial_border_tilt_deg 0)");
  bool no_ramp_cut = false;
  bool no_edge_lines = false;  // vocc8
  app.add_flag("--no-edge-lines", no_edge_lines, "no square from the pad's sides' edge lines (DetectorParams::square_edge_lines false)");  // vocc8
  app.add_flag("--no-ramp-cut", no_ramp_cut, "the band readings not traced again without a light occluder's border ramps (DetectorParams::square_ramp_cut_px 0)");
  bool no_marks_any_light = false, no_notch_robust = false, no_pad_ray = false;  // vshad6's rules (lead: the switches here too)
  app.add_flag("--no-marks-any-light", no_marks_any_light, "the H-edge pairs' marks level from the marks' median only (DetectorParams::marks_level_any_light false)");
  app.add_flag("--no-notch-robust", no_notch_robust, "the notch's paint test on partial poses only (DetectorParams::verify_notch_paint_robust false)");
  bool no_notch_local_light = false;  // vshad7
  app.add_flag("--no-notch-local-light", no_notch_local_light,
               "the notch test's bare pad at the ring's ground, not each point's light (DetectorParams::verify_notch_paint_local_light false)");
  app.add_flag("--no-pad-ray", no_pad_ray, "the absolute colour limit also on the pad's ray (DetectorParams::pad_ray_not_foreign false)");
  app.add_option("--dump", dump, "write the missed and wrong frames (PNG) into this folder");
  bool verbose = false;
  app.add_flag("--verbose", verbose, "one line per frame on stderr: band, frame, found/missed/WRONG, reason, the H's hidden fraction, rod or blob, angle error");
  std::vector<int> only_frames;
  app.add_option("--frames", only_frames, "detect only these frame numbers of each band (the others are rendered, not detected)")->delimiter(',');
  // lead: each condition keeps its own streams whichever are chosen.
  const std::vector<std::string> all_conditions{"ideal", "look", "real", "occluded", "dirty", "shadowed"};
  std::vector<std::string> conditions = all_conditions;
  app.add_option("--conditions", conditions, "conditions to run, comma-separated")->delimiter(',')->check(CLI::IsMember(all_conditions));
  // lead: the hard effects on the real look and camera (default) or on the ideal frames (canonical
  // look, linear camera: the effect alone, as the render stage's robust_eval cases are).
  std::string hard_on = "real";
  app.add_option("--hard-on", hard_on, "base of occluded, dirty, shadowed: real or ideal")->check(CLI::IsMember({"real", "ideal"}));
  CLI11_PARSE(app, argc, argv);
  cv::setNumThreads(1);
  if (!dump.empty()) std::filesystem::create_directories(dump);
  const CameraModel camera = CameraModel::paper_default();
  const HelipadGeometry pad;
  foreign::ForeignRenderer renderer(camera, pad);
  vision::DetectorParams params;
  params.estimate_square_edge_bias = !no_square_bias;
  params.occluded_rules_on_measured_square = !no_measured_square;
  params.square_edge_bias_anisotropic = square_blur_share;
  params.square_quarter.occluder_colour = !no_quarter_occluder;
  params.square_quarter_completions = !no_quarter_completions;
  if (no_ramp_cut) params.square_ramp_cut_px = 0;
  if (no_border_tilt) params.partial_border_tilt_deg = 0;  // vocc9
  if (no_edge_lines) params.square_edge_lines = false;  // vocc8
  if (no_marks_any_light) params.marks_level_any_light = false;
  if (no_notch_robust) params.verify_notch_paint_robust = false;
  if (no_notch_local_light) params.verify_notch_paint_local_light = false;
  if (no_pad_ray) params.pad_ray_not_foreign = false;
  vision::Detector det(params, camera, vision::MlpClassifier::load(vision::MlpClassifier::default_path()));
  const std::vector<std::pair<double, double>> bands{{2, 3}, {3, 4}, {4, 5}, {5, 6}, {6, 8}};
  const double deg = std::numbers::pi / 180.0;
  std::printf("| condition | distance (sizes) | frames | detected | wrong poses | position RMS (%% of distance) | mean range error (%% of distance) | angle RMS (deg) | mean NEES (6) | square edge bias (px, mean) | max chi2/dof | misses |\n"
              "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n");
  cv::Mat img;
  for (const std::string& cond_name : conditions) {
    const char* cond = cond_name.c_str();
    const auto cond_index = static_cast<std::uint64_t>(std::find(all_conditions.begin(), all_conditions.end(), cond_name) - all_conditions.begin());
    const bool hard = cond_index >= 3;
    double occlusion_sum = 0;
    int h_half_seen = 0, h_half_seen_found = 0;  // occluded: frames with at most half the H hidden, and found
    for (std::size_t b = 0; b < bands.size(); ++b) {
      Rng rng(seed, 1000 * cond_index + b);
      int found = 0, wrong = 0, n_nees = 0;
      double pos2 = 0, ang2 = 0, nees = 0, range_err = 0, square_bias = 0, max_chi2 = 0;
      std::map<std::string, int> misses;
      for (int n = 0; n < per_band; ++n) {
        const Pose T = foreign::sample_pose(rng, camera, pad, bands[b].first, bands[b].second, 45.0, 0.5);
        const bool ideal = cond_name == "ideal" || (hard && hard_on == "ideal");
        const foreign::ForeignLook look = ideal ? foreign::ForeignLook::canonical() : foreign::ForeignLook::random(rng);
        const foreign::ForeignCamera cam = cond_name == "real" || (hard && !ideal) ? foreign::ForeignCamera::random(rng) : foreign::ForeignCamera{};
        foreign::ForeignEffects fx;
        if (cond_name == "occluded") fx.occlusion_fraction = 0.25;
        if (cond_name == "dirty") fx.stains = 4 + static_cast<int>(rng.below(5));
        if (cond_name == "shadowed") fx.shadow = true;
        const foreign::ForeignEffectsReport fr = renderer.render(T, look, cam, fx, rng, img);
        occlusion_sum += fr.occlusion_reached;
        const bool h_half = cond_name == "occluded" && fr.h_hidden <= 0.5;
        if (!only_frames.empty() && std::find(only_frames.begin(), only_frames.end(), n) == only_frames.end()) continue;
        if (verbose) std::fprintf(stderr, "--- %s band %zu frame %03d\n", cond, b, n);
        const vision::Detection d = det.detect(img);
        bool ok = false;
        if (d.detected) {
          const auto truth = renderer.square_corners_px(T);
          double side = 0, worst = 1e30;
          for (int k = 0; k < 4; ++k) side += 0.25 * (truth[static_cast<std::size_t>(k)] - truth[static_cast<std::size_t>((k + 1) % 4)]).norm();
          for (int shift : {0, 2}) {
            double w = 0;
            for (int k = 0; k < 4; ++k)
              w = std::max(w, (d.corners_px[static_cast<std::size_t>((k + shift) % 4)] - truth[static_cast<std::size_t>(k)]).norm());
            worst = std::min(worst, w);
          }
          ok = worst <= 0.05 * side;
          if (!ok) ++wrong;
        } else {
          ++misses[d.reason];
        }
        h_half_seen += h_half;
        if (ok) {
          h_half_seen_found += h_half;
          ++found;
          const Pose alt = vision::rotated_180_about_deck_z(T);
          const Pose& truth = pose_difference(d.T_C_D, T).rotation_rad <= pose_difference(d.T_C_D, alt).rotation_rad ? T : alt;
          const PoseDifference e = pose_difference(d.T_C_D, truth);
          pos2 += std::pow(e.translation_m / T.t.norm(), 2);
          ang2 += e.rotation_rad * e.rotation_rad;
          range_err += (d.T_C_D.t.norm() - T.t.norm()) / T.t.norm();
          square_bias += d.square_edge_bias_px;
          max_chi2 = std::max(max_chi2, d.pose_chi2_per_dof);
          Eigen::Matrix<double, 6, 1> err;
          err.head<3>() = d.T_C_D.t - truth.t;
          const Eigen::AngleAxisd aa(d.T_C_D.R * truth.R.transpose());
          err.tail<3>() = aa.angle() * aa.axis();
          const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(d.covariance);
          if (ldlt.info() == Eigen::Success && ldlt.isPositive()) {
            nees += err.dot(ldlt.solve(err));
            ++n_nees;
          }
        }
        if (verbose) {
          double ang = 0;
          if (d.detected) {
            const Pose alt = vision::rotated_180_about_deck_z(T);
            ang = std::min(pose_difference(d.T_C_D, T).rotation_rad, pose_difference(d.T_C_D, alt).rotation_rad) / deg;
          }
          std::fprintf(stderr, "%s band %zu frame %03d: %s%s (h hidden %.2f, %s, angle error %.3f deg, partial %d, square %d, ring %d, bar %d, rms %.3f, lines %d bad %d)\n", cond, b, n,
                       ok ? "ok" : (d.detected ? "WRONG" : "missed: "), d.detected ? "" : d.reason, fr.h_hidden, fr.occluder_is_rod ? "rod" : "blob", ang,
                       d.partial_pose, d.square_outline, d.ring_fallback, d.bar_marks, d.reprojection_rms_px, d.h_lines_measured, d.h_lines_inconsistent);
        }
        if (!ok && !dump.empty()) cv::imwrite(fmt::format("{}/{}_{}_{:03d}{}.png", dump, cond, b, n, d.detected ? "_WRONG" : ""), img);
      }
      std::string why;
      for (const auto& [k, v] : misses) why += (why.empty() ? "" : "; ") + k + ": " + std::to_string(v);
      std::printf("| %s | %.0f-%.0f | %d | %.3f | %d | %.4f | %+.4f | %.3f | %.2f | %+.3f | %.2f | %s |\n", cond, bands[b].first, bands[b].second, per_band,
                  static_cast<double>(found) / per_band, wrong, found ? 100 * std::sqrt(pos2 / found) : std::nan(""),
                  found ? 100 * range_err / found : std::nan(""), found ? std::sqrt(ang2 / found) / deg : std::nan(""),
                  n_nees ? nees / n_nees : std::nan(""), found ? square_bias / found : std::nan(""), max_chi2, why.c_str());
      std::fflush(stdout);
    }
    if (cond_name == "occluded")
      std::fprintf(stderr, "foreign_eval: occluded: mean fraction of the square's image hidden %.3f; %d frames with at most half the H hidden, %d of them found\n",
                   occlusion_sum / (per_band * static_cast<double>(bands.size())), h_half_seen, h_half_seen_found);
  }
  return 0;
}
