// Pose accuracy of the helipad detector against the truth, by distance (docs/vision.md "Pose
// accuracy"):
//   build/tools/vision/pose_eval [--per-distance 60] [--seed 1] [--quiet]
// Clean renders and renders with sensor noise (read and shot 1-5 DN) and motion blur 0-2 px (options),
// the paper camera, the pad centred, tilt 0-45 degrees, any yaw, at 3 to 30 helipad sizes. Per
// distance and condition: detection rate, position RMS (% of the distance), angle RMS (tilt below
// and from 20 degrees), the equivalent corner noise of docs/peers.md, the covariance's consistency
// (mean NEES of e^T P^-1 e, 6 if honest; the ratio of the measured position RMS to the predicted
// one), and the median time of step 5 (pose_ms of the detector's StageTimes).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "shipland/core/random.hpp"
#include "shipland/io/progress.hpp"
#include "shipland/render/effects.hpp"
#include "shipland/render/helipad_renderer.hpp"
#include "shipland/vision/detector.hpp"
#include "shipland/vision/reconstruction.hpp"
#include "shipland/vision/testing/truth_check.hpp"

using namespace shipland;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct Bin {
  int frames = 0, detected = 0, n_low = 0, n_high = 0;
  double pos2 = 0, low2 = 0, high2 = 0, eq2 = 0, nees = 0, pred_pos2 = 0, dil_marks = 0, dil_square = 0;
  std::vector<double> pose_ms;
};

double rms(double s2, int n) { return n > 0 ? std::sqrt(s2 / n) : std::nan(""); }

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Pose accuracy of the helipad detector against the truth, by distance"};
  int per_distance = 60;
  std::uint64_t seed = 1;
  bool quiet = false, no_dilation = false;
  double blur_max_px = 2.0, noise_max_dn = 5.0;
  app.add_option("--per-distance", per_distance, "frames per distance and condition")->check(CLI::Range(1, 100000));
  app.add_option("--seed", seed, "seed of the poses and the noise");
  app.add_flag("--quiet", quiet, "no progress on stderr");
  app.add_flag("--no-dilation", no_dilation, "do not fit the marks' dilation (DetectorParams::estimate_dilation)");
  app.add_option("--blur-max", blur_max_px, "motion blur of the noisy condition, uniform 0..this px")->check(CLI::Range(0.0, 20.0));
  app.add_option("--noise-max", noise_max_dn, "read and shot noise of the noisy condition, uniform 1..this DN")->check(CLI::Range(1.0, 50.0));
  CLI11_PARSE(app, argc, argv);

  const CameraModel camera = CameraModel::paper_default();
  const HelipadGeometry pad;
  render::HelipadRenderer renderer(camera);
  vision::DetectorParams params;
  params.estimate_dilation = !no_dilation;
  vision::Detector det(params, camera,
                       vision::MlpClassifier::load(vision::MlpClassifier::default_path()));
  render::Effects fx;
  const std::vector<double> distances{3, 4, 5, 6, 8, 10, 12, 15, 20, 25, 30};
  io::Progress progress("pose_eval", 2 * distances.size() * static_cast<std::size_t>(per_distance), !quiet);
  std::size_t done = 0;
  cv::Mat img;
  std::printf("| condition | distance (sizes) | square (px) | frames | detected | position RMS (%% of distance) | "
              "angle RMS tilt < 20 (deg) | angle RMS tilt >= 20 (deg) | equivalent corner noise (px) | mean NEES (6) | "
              "position RMS / predicted | pose step median (ms) | mean marks' dilation / anisotropy (px) |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (int cond = 0; cond < 2; ++cond) {
    for (double dist : distances) {
      Rng rng(seed, static_cast<std::uint64_t>(1000 * cond + dist));
      Bin b;
      double side_px = 0;
      for (int i = 0; i < per_distance; ++i) {
        const double tilt = rng.uniform(0.0, 45.0) * kDeg;
        const Pose T = render::look_at_pad(dist * pad.size_m, tilt, rng.uniform(0, 2 * std::numbers::pi),
                                           rng.uniform(0, 2 * std::numbers::pi));
        const auto truth = renderer.render(T, pad, render::HelipadLook::paper(), img);
        if (cond == 1) {
          render::EffectParams p;
          p.read_noise_dn = rng.uniform(1.0, noise_max_dn);
          p.shot_noise_dn = rng.uniform(1.0, noise_max_dn);
          p.motion_blur_px = rng.uniform(0.0, blur_max_px);
          p.motion_blur_angle_rad = rng.uniform(0, std::numbers::pi);
          fx.apply(p, img, rng);
        }
        const double side = 0.25 * ((truth.corners_px[0] - truth.corners_px[1]).norm() + (truth.corners_px[1] - truth.corners_px[2]).norm() +
                                    (truth.corners_px[2] - truth.corners_px[3]).norm() + (truth.corners_px[3] - truth.corners_px[0]).norm());
        side_px += side / per_distance;
        ++b.frames;
        const vision::Detection d = det.detect(img);
        progress.update(++done);
        if (!d.detected) continue;
        const Eigen::Matrix<double, 6, 1> e = vision::testing::pose_error_vector(d.T_C_D, T);  // modulo the H's half turn
        if (e.head<3>().norm() > 0.05 * T.t.norm()) continue;  // a wrong pose, not an accuracy figure
        ++b.detected;
        const double pos_rel = e.head<3>().norm() / T.t.norm();
        b.pos2 += pos_rel * pos_rel;
        b.eq2 += std::pow(pos_rel * std::sqrt(2.0) * side, 2);
        b.pred_pos2 += d.covariance.topLeftCorner<3, 3>().trace() / T.t.squaredNorm();
        const double ang = e.tail<3>().norm() / kDeg;
        if (tilt < 20 * kDeg) {
          b.low2 += ang * ang;
          ++b.n_low;
        } else {
          b.high2 += ang * ang;
          ++b.n_high;
        }
        b.nees += e.dot(d.covariance.ldlt().solve(e));
        b.pose_ms.push_back(d.times.pose_ms);
        b.dil_marks += d.mark_dilation_px;
        b.dil_square += d.mark_dilation_anisotropy_px;
      }
      std::sort(b.pose_ms.begin(), b.pose_ms.end());
      const double med = b.pose_ms.empty() ? std::nan("") : b.pose_ms[b.pose_ms.size() / 2];
      std::printf("%s\n", fmt::format("| {} | {:.0f} | {:.0f} | {} | {:.1f}% | {:.4f} | {:.3f} | {:.3f} | {:.3f} | {:.2f} | {:.2f} | {:.3f} | {:.3f} / {:.3f} |",
                                      cond == 0 ? "clean" : "noise + blur", dist, side_px, b.frames,
                                      100.0 * b.detected / b.frames, 100 * rms(b.pos2, b.detected),
                                      rms(b.low2, b.n_low), rms(b.high2, b.n_high), rms(b.eq2, b.detected),
                                      b.detected ? b.nees / b.detected : std::nan(""),
                                      std::sqrt(b.pos2 / std::max(1e-300, b.pred_pos2)), med,
                                      b.dil_marks / std::max(1, b.detected), b.dil_square / std::max(1, b.detected))
                              .c_str());
    }
  }
  progress.finish();
  return 0;
}
