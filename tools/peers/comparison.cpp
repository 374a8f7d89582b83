#include "comparison.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

#include <fmt/format.h>
#include <opencv2/aruco.hpp>

#include "our_detector.hpp"
#include "shipland/core/error.hpp"
#include "shipland/core/random.hpp"
#include "shipland/io/plot.hpp"
#include "shipland/io/progress.hpp"
#include "shipland/render/helipad_renderer.hpp"

namespace shipland::peers {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

double rms(double sum_sq, int n) { return n > 0 ? std::sqrt(sum_sq / n) : std::nan(""); }

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(std::floor(pos));
  const double f = pos - static_cast<double>(i);
  return i + 1 < v.size() ? (1 - f) * v[i] + f * v[i + 1] : v[i];
}

/// The camera turned about its centre so the pad centre (on the optical axis) moves to the image
/// point of normalised coordinates (xn, yn); the distance is unchanged.
Pose turn_camera_to(const Pose& T_C_D, double xn, double yn) {
  const Vec3 target = Vec3(xn, yn, 1.0).normalized();
  const Mat3 R_off = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), target).toRotationMatrix();
  return {R_off * T_C_D.R, R_off * T_C_D.t};
}

}  // namespace

void PoseRange::check() const {
  if (!(min_sizes > 0.0) || !(max_sizes >= min_sizes))
    throw InputError(fmt::format("pose range {}: sizes [{}, {}] must satisfy 0 < min <= max", name, min_sizes, max_sizes));
  if (!(max_tilt_deg >= 0.0 && max_tilt_deg < 80.0))
    throw InputError(fmt::format("pose range {}: max_tilt_deg {} must be in [0, 80)", name, max_tilt_deg));
  if (!(centre_offset_frac >= 0.0 && centre_offset_frac <= 1.0))
    throw InputError(fmt::format("pose range {}: centre_offset_frac {} must be in [0, 1]", name, centre_offset_frac));
  if (count < 1) throw InputError(fmt::format("pose range {}: count {} must be >= 1", name, count));
}

std::vector<PoseSample> sample_poses(const PoseRange& range, const CameraModel& camera, double size_m,
                                     std::uint64_t seed, int* rejected) {
  range.check();
  Rng rng(seed, 0x70656572);  // "peer"
  HelipadGeometry g;
  g.size_m = size_m;
  std::vector<PoseSample> out;
  int rejects = 0;
  const double pi = std::numbers::pi;
  while (static_cast<int>(out.size()) < range.count) {
    const double d = rng.uniform(range.min_sizes, range.max_sizes);
    const double tilt = rng.uniform(0.0, range.max_tilt_deg) / kDeg;
    const double azimuth = rng.uniform(-pi, pi), roll = rng.uniform(-pi, pi);
    const double ou = rng.uniform(-1.0, 1.0) * range.centre_offset_frac, ov = rng.uniform(-1.0, 1.0) * range.centre_offset_frac;
    const std::uint64_t frame_seed = rng.next_u64();
    Pose T = render::look_at_pad(d * size_m, tilt, azimuth, roll);
    T = turn_camera_to(T, ou * 0.5 * camera.width_px / camera.fx_px, ov * 0.5 * camera.height_px / camera.fy_px);
    const render::GroundTruth truth = render::helipad_truth(camera, T, g);
    if (!truth.all_corners_in_image(camera, 2.0)) {
      if (++rejects > 1000 * range.count)
        throw InputError(fmt::format("pose range {}: the square never fits in the image", range.name));
      continue;
    }
    out.push_back({T, truth.distance_sizes, truth.tilt_deg(), frame_seed});
  }
  if (rejected != nullptr) *rejected = rejects;
  return out;
}

FrameScore score(const std::string& detector, const PeerDetection& d, const render::GroundTruth& truth, int expected_id,
                 bool yaw_mod_180) {
  FrameScore s;
  s.detector = detector;
  s.distance_sizes = truth.distance_sizes;
  s.tilt_deg = truth.tilt_deg();
  s.time_ms = d.time_ms;
  double side = 0.0;
  for (int k = 0; k < 4; ++k)
    side += 0.25 * (truth.corners_px[static_cast<std::size_t>(k)] - truth.corners_px[static_cast<std::size_t>((k + 1) % 4)]).norm();
  s.side_px = side;
  s.found = d.found;
  if (!d.found) {
    s.reason = d.reason;
    return s;
  }
  // Corner error: the worst corner, in deck order (for the helipad also with the half turn).
  double best_corner = 1e300;
  for (int shift : {0, 2}) {
    if (shift == 2 && !yaw_mod_180) break;
    double worst = 0.0;
    for (int k = 0; k < 4; ++k)
      worst = std::max(worst, (d.corners_px[static_cast<std::size_t>((k + shift) % 4)] - truth.corners_px[static_cast<std::size_t>(k)]).norm());
    best_corner = std::min(best_corner, worst);
  }
  s.corner_error_frac = best_corner / side;
  PoseDifference e = pose_difference(d.T_C_D, truth.T_C_D);
  if (yaw_mod_180) {
    Pose half_turn;
    half_turn.R = rot_z(std::numbers::pi);
    const PoseDifference e2 = pose_difference(d.T_C_D, truth.T_C_D * half_turn);
    if (e2.rotation_rad < e.rotation_rad) e = e2;
  }
  s.position_error_pct = 100.0 * e.translation_m / truth.T_C_D.t.norm();
  s.angle_error_deg = e.rotation_rad * kDeg;
  s.wrong = (expected_id >= 0 && d.id != expected_id) || s.corner_error_frac > 0.05 || !std::isfinite(s.corner_error_frac);
  if (d.has_covariance && !s.wrong) {
    // The truth of the same half turn as the error above (the H's symmetry).
    Pose T_true = truth.T_C_D;
    if (yaw_mod_180) {
      Pose half_turn;
      half_turn.R = rot_z(std::numbers::pi);
      const Pose alt = truth.T_C_D * half_turn;
      if (pose_difference(d.T_C_D, alt).rotation_rad < pose_difference(d.T_C_D, T_true).rotation_rad) T_true = alt;
    }
    Eigen::Matrix<double, 6, 1> err;
    err.head<3>() = d.T_C_D.t - T_true.t;
    const Eigen::AngleAxisd aa(d.T_C_D.R * T_true.R.transpose());
    err.tail<3>() = aa.angle() * aa.axis();
    const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(d.covariance);
    if (ldlt.info() == Eigen::Success && ldlt.isPositive()) {
      s.nees = err.dot(ldlt.solve(err));
      s.predicted_position_pct = 100.0 * std::sqrt(d.covariance.topLeftCorner<3, 3>().trace()) / truth.T_C_D.t.norm();
    }
  }
  return s;
}

Summary summarize(const std::string& detector, const std::vector<FrameScore>& scores) {
  Summary m;
  m.detector = detector;
  m.frames = static_cast<int>(scores.size());
  double pos_sq = 0.0, low_sq = 0.0, high_sq = 0.0, sigma_sq = 0.0, nees_sum = 0.0, cov_pos_sq = 0.0, cov_pred_sq = 0.0;
  int n_nees = 0;
  std::vector<double> times;
  times.reserve(scores.size());
  for (const FrameScore& s : scores) {
    times.push_back(s.time_ms);
    if (!s.found) {
      ++m.misses[s.reason];
      continue;
    }
    if (s.wrong) {
      ++m.wrong;
      continue;
    }
    ++m.correct;
    pos_sq += s.position_error_pct * s.position_error_pct;
    if (std::isfinite(s.nees)) {
      ++n_nees;
      nees_sum += s.nees;
      cov_pos_sq += s.position_error_pct * s.position_error_pct;
      cov_pred_sq += s.predicted_position_pct * s.predicted_position_pct;
    }
    const double sig = 0.01 * s.position_error_pct * std::sqrt(2.0) * s.side_px;
    sigma_sq += sig * sig;
    if (s.tilt_deg < 20.0) {
      low_sq += s.angle_error_deg * s.angle_error_deg;
      ++m.n_low;
    } else {
      high_sq += s.angle_error_deg * s.angle_error_deg;
      ++m.n_high;
    }
  }
  m.detection_rate = m.frames > 0 ? static_cast<double>(m.correct) / m.frames : 0.0;
  m.position_rms_pct = rms(pos_sq, m.correct);
  m.angle_rms_low_deg = rms(low_sq, m.n_low);
  m.angle_rms_high_deg = rms(high_sq, m.n_high);
  m.equivalent_corner_noise_px = rms(sigma_sq, m.correct);
  m.time_median_ms = percentile(times, 0.5);
  m.time_p90_ms = percentile(times, 0.9);
  if (n_nees > 0) {
    m.mean_nees = nees_sum / n_nees;
    m.position_rms_over_predicted = cov_pred_sq > 0 ? std::sqrt(cov_pos_sq / cov_pred_sq) : std::nan("");
  }
  return m;
}

nlohmann::ordered_json Summary::to_json() const {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr); };
  nlohmann::ordered_json j;
  j["detector"] = detector;
  j["frames"] = frames;
  j["correct"] = correct;
  j["wrong"] = wrong;
  j["detection_rate"] = detection_rate;
  j["position_rms_pct"] = num(position_rms_pct);
  j["angle_rms_tilt_below_20_deg"] = num(angle_rms_low_deg);
  j["angle_rms_tilt_from_20_deg"] = num(angle_rms_high_deg);
  j["frames_tilt_below_20"] = n_low;
  j["frames_tilt_from_20"] = n_high;
  j["equivalent_corner_noise_px"] = num(equivalent_corner_noise_px);
  j["time_median_ms"] = num(time_median_ms);
  j["time_p90_ms"] = num(time_p90_ms);
  j["mean_nees"] = num(mean_nees);
  j["position_rms_over_predicted"] = num(position_rms_over_predicted);
  j["misses"] = misses;
  return j;
}

std::vector<std::string> condition_names() {
  return {"clean", "scene", "photometric", "shadows", "contamination", "occlusion", "moderate", "illumination", "noise", "blur"};
}

Condition condition_by_name(const std::string& name) {
  Condition c;
  c.name = name;
  if (name == "clean") return c;
  c.clean = false;
  render::ScenarioParams& s = c.scenario;
  s.name = name;
  // Each single-effect condition uses moderate.yaml's strength of that effect (or, for shadows,
  // contamination and occlusion, a little more: at least one of them is always present).
  const bool all = name == "moderate";
  if (name == "scene") {
    // data/scenarios/paper_range.yaml: the deck around the pad (sea, hangar, edge lines, 2 grey
    // regions), no effect.
  } else if (name == "photometric" || all) {
    s.illumination = {0.3, 2.0};
    s.gradient = {0, 0.3};
    s.read_noise_dn = {3, 3};
    s.shot_noise_dn = {4, 4};
    s.motion_blur_px = {0, 3};
  }
  if (name == "shadows") {
    s.shadows = {1, 2};
    s.shadow_factor = {0.4, 0.7};
  } else if (name == "contamination") {
    s.wear = {0.1, 0.3};
    s.dirt_blobs = {1, 3};
    s.scratches = {1, 2};
  } else if (name == "occlusion") {
    s.occlusion_fraction = {0.05, 0.25};
  } else if (all) {
    s.decoys = {0, 1};
    s.wear = {0, 0.3};
    s.dirt_blobs = {0, 3};
    s.scratches = {0, 2};
    s.shadows = {0, 1};
    s.shadow_factor = {0.4, 0.7};
    s.occlusion_fraction = {0, 0.25};
  } else if (name == "illumination") {  // villum: the single effects of issue 5's list
    s.illumination = {0.3, 2.0};
  } else if (name == "noise") {
    s.read_noise_dn = {5, 5};
  } else if (name == "blur") {
    s.motion_blur_px = {3, 3};
  } else if (name != "scene" && name != "photometric") {
    throw InputError(fmt::format("condition: '{}': expected one of clean, scene, photometric, shadows, contamination, "
                                 "occlusion, moderate, illumination, noise, blur",
                                 name));
  }
  return c;
}

std::vector<PoseSample> sample_frames(const PoseRange& range, const Condition& condition, const CameraModel& camera,
                                      double size_m, std::uint64_t seed, int* rejected) {
  if (condition.clean) return sample_poses(range, camera, size_m, seed, rejected);
  range.check();
  render::ScenarioParams s = condition.scenario;
  s.camera = camera;
  s.geometry.size_m = size_m;
  s.distance_sizes = {range.min_sizes, range.max_sizes};
  s.tilt_deg = {0.0, range.max_tilt_deg};
  s.centre_offset_frac = range.centre_offset_frac;
  s.require_full_view = true;
  if (range.max_sizes > 10.0) {  // a deck large enough to fill the view at long range
    s.scene.deck_forward_sizes = 3.0;
    s.scene.deck_aft_sizes = 2.5;
    s.scene.deck_half_width_sizes = 2.0;
  }
  s.check();
  std::vector<PoseSample> out;
  int rejects = 0;
  for (std::uint64_t index = 0; static_cast<int>(out.size()) < range.count; ++index) {
    const render::FrameSpec spec = s.sample(seed, index);
    const render::GroundTruth t = render::helipad_truth(camera, spec.T_C_D, s.geometry);
    if (!t.all_corners_in_image(camera, 2.0)) {
      if (++rejects > 1000 * range.count)
        throw InputError(fmt::format("pose range {}: the square never fits in the image", range.name));
      continue;
    }
    PoseSample p{spec.T_C_D, t.distance_sizes, t.tilt_deg(), spec.seed, true, spec};
    out.push_back(p);
  }
  if (rejected != nullptr) *rejected = rejects;
  return out;
}

TargetRenderer::TargetRenderer(const CameraModel& camera, const HelipadGeometry& helipad, const TagLook& tag_look)
    : camera_(camera),
      helipad_(helipad),
      april_(apriltag36h11_bitmap(0)),
      aruco_(aruco_bitmap(cv::aruco::DICT_6X6_250, 0)),
      tag_look_(tag_look),
      raster_(camera) {
  const render::HelipadLook look = render::HelipadLook::paper();
  helipad_scene_ = render::helipad_scene(helipad, look);
  april_scene_ = tag_scene(april_, helipad.size_m, tag_look, look.deck);
  aruco_scene_ = tag_scene(aruco_, helipad.size_m, tag_look, look.deck);
}

render::GroundTruth TargetRenderer::render(Target target, const PoseSample& sample, cv::Mat& image_bgr) {
  if (!sample.has_spec) {
    const render::DeckScene& scene =
        target == Target::kHelipad ? helipad_scene_ : (target == Target::kAprilTag ? april_scene_ : aruco_scene_);
    raster_.render(sample.T_C_D, scene, image_bgr);
    return render::helipad_truth(camera_, sample.T_C_D, helipad_);
  }
  // FrameRenderer::render's steps with the same seeds and streams (render/frame.cpp), the helipad's
  // three layers (square, ring, H) swapped for the tag's two when the target is a tag.
  const render::FrameSpec& spec = sample.spec;
  spec.effects.check();
  Rng scene_rng(spec.scene_seed != 0 ? spec.scene_seed : spec.seed, 1), effect_rng(spec.seed, 2);
  render::BuiltScene built = render::build_scene(spec.scene, spec.geometry, scene_rng);
  if (target != Target::kHelipad && spec.scene.helipad) {
    auto& layers = built.deck.layers;
    const auto first = layers.begin() + built.deck.pad_layer;
    layers.erase(first, first + 3);
    render::DeckScene tag;
    TagLook look = tag_look_;
    // Wear fades the helipad's marks toward the pad; on a tag it fades the ink toward the paper.
    look.black = render::Rgb{look.black.r + spec.scene.wear * (look.white.r - look.black.r),
                             look.black.g + spec.scene.wear * (look.white.g - look.black.g),
                             look.black.b + spec.scene.wear * (look.white.b - look.black.b)};
    add_tag(tag, target == Target::kAprilTag ? april_ : aruco_, spec.geometry.size_m, look);
    layers.insert(layers.begin() + built.deck.pad_layer, tag.layers.begin(), tag.layers.end());
  }
  raster_.render(spec.T_C_D, built.deck, image_bgr);
  mask_.create(image_bgr.size(), CV_8UC1);
  mask_.setTo(0);
  render::draw_boxes(camera_, spec.T_C_D, built.boxes, image_bgr, &mask_);
  if (spec.scene.helipad)
    effects_.occlude(spec.effects, camera_, spec.T_C_D, spec.geometry, image_bgr, mask_, effect_rng);
  const render::GroundTruth truth = render::helipad_truth(camera_, spec.T_C_D, spec.geometry, &mask_, spec.scene.helipad);
  effects_.apply(spec.effects, image_bgr, effect_rng);
  return truth;
}

std::vector<Contender> make_contenders(const CameraModel& camera, double size_m) {
  std::vector<Contender> out;
  // ---- OUR DETECTOR: added here when shipland::vision is in the build (our_detector.cpp). ----
  if (std::unique_ptr<PeerDetector> ours = make_our_detector(camera, size_m))
    out.push_back({"ours", Target::kHelipad, -1, std::move(ours)});
  AprilTagParams ap;
  ap.size_m = size_m;
  out.push_back({"apriltag_d2", Target::kAprilTag, 0, std::make_unique<AprilTagDetector>(camera, ap)});
  ap.quad_decimate = 1.0;
  out.push_back({"apriltag_d1", Target::kAprilTag, 0, std::make_unique<AprilTagDetector>(camera, ap)});
  ArucoParams rp;
  rp.size_m = size_m;
  out.push_back({"aruco", Target::kAruco, 0, std::make_unique<ArucoDetector>(camera, rp)});
  return out;
}

RunResult run_comparison(const RunConfig& config, const CameraModel& camera, const HelipadGeometry& helipad) {
  std::vector<Contender> contenders = make_contenders(camera, helipad.size_m);
  TargetRenderer renderer(camera, helipad, TagLook{});
  RunResult result;
  for (const Contender& c : contenders) result.contenders.push_back(c.name);
  std::size_t total = 0;
  for (const auto& [r, c] : config.cells) total += static_cast<std::size_t>(r.count);
  io::Progress progress("peers", total, config.progress);
  std::size_t done = 0;
  cv::Mat image;
  for (std::size_t ri = 0; ri < config.cells.size(); ++ri) {
    const PoseRange& range = config.cells[ri].first;
    const Condition& condition = config.cells[ri].second;
    int rejected = 0;
    const std::vector<PoseSample> poses =
        sample_frames(range, condition, camera, helipad.size_m,
                      config.seed + 1000 * (config.cell_keys.empty() ? ri : static_cast<std::size_t>(config.cell_keys[ri])), &rejected);
    {
      RunResult::Cell cell;
      cell.range = range.name;
      cell.condition = condition.name;
      cell.rejected_draws = rejected;
      cell.scores.resize(contenders.size());
      for (const PoseSample& pose : poses) {
        // Each target is rendered once per pose and seen by every contender that looks at it.
        for (Target target : {Target::kHelipad, Target::kAprilTag, Target::kAruco}) {
          bool needed = false;
          for (const Contender& c : contenders) needed = needed || c.target == target;
          if (!needed) continue;
          const render::GroundTruth truth = renderer.render(target, pose, image);
          for (std::size_t ci = 0; ci < contenders.size(); ++ci) {
            if (contenders[ci].target != target) continue;
            const PeerDetection d = contenders[ci].detector->detect(image);
            cell.scores[ci].push_back(score(contenders[ci].name, d, truth, contenders[ci].expected_id, target == Target::kHelipad));
          }
        }
        progress.update(++done);
      }
      for (std::size_t ci = 0; ci < contenders.size(); ++ci) cell.summaries.push_back(summarize(contenders[ci].name, cell.scores[ci]));
      result.cells.push_back(std::move(cell));
    }
  }
  progress.finish();
  return result;
}

std::string markdown_table(const RunResult& result) {
  auto f = [](double v, const char* spec) { return std::isfinite(v) ? fmt::format(fmt::runtime(spec), v) : std::string("-"); };
  std::string s =
      "| poses | condition | detector | frames | detected | wrong poses | position RMS (% of distance) | angle RMS, tilt < 20° "
      "(deg) | angle RMS, tilt ≥ 20° (deg) | equivalent corner noise (px) | time median (ms) | time p90 (ms) | mean NEES (6) | "
      "position RMS / predicted |\n"
      "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& cell : result.cells)
    for (const Summary& m : cell.summaries)
      s += fmt::format("| {} | {} | {} | {} | {:.1f}% | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n", cell.range, cell.condition,
                       m.detector, m.frames, 100.0 * m.detection_rate, m.wrong, f(m.position_rms_pct, "{:.3f}"),
                       f(m.angle_rms_low_deg, "{:.3f}"), f(m.angle_rms_high_deg, "{:.3f}"),
                       f(m.equivalent_corner_noise_px, "{:.3f}"), f(m.time_median_ms, "{:.2f}"), f(m.time_p90_ms, "{:.2f}"),
                       f(m.mean_nees, "{:.2f}"), f(m.position_rms_over_predicted, "{:.2f}"));
  return s;
}

namespace {

// villum: ours (contender `a`) against contender `b` on the frames both detect correctly.
struct CommonFrames {
  int frames = 0;
  double pos_a = 0, pos_b = 0, ang_a = 0, ang_b = 0;  // RMS, % of distance and degrees
};

CommonFrames common_frames(const std::vector<FrameScore>& a, const std::vector<FrameScore>& b) {
  CommonFrames c;
  double pa = 0, pb = 0, aa = 0, ab = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    if (!a[i].found || a[i].wrong || !b[i].found || b[i].wrong) continue;
    ++c.frames;
    pa += a[i].position_error_pct * a[i].position_error_pct;
    pb += b[i].position_error_pct * b[i].position_error_pct;
    aa += a[i].angle_error_deg * a[i].angle_error_deg;
    ab += b[i].angle_error_deg * b[i].angle_error_deg;
  }
  c.pos_a = rms(pa, c.frames);
  c.pos_b = rms(pb, c.frames);
  c.ang_a = rms(aa, c.frames);
  c.ang_b = rms(ab, c.frames);
  return c;
}

}  // namespace

std::string common_frames_table(const RunResult& result) {
  const auto it = std::find(result.contenders.begin(), result.contenders.end(), "ours");
  if (it == result.contenders.end()) return {};
  const auto ours = static_cast<std::size_t>(it - result.contenders.begin());
  auto f = [](double v) { return std::isfinite(v) ? fmt::format("{:.4f}", v) : std::string("-"); };
  std::string s =
      "| poses | condition | peer | frames both detect | position RMS ours / peer (% of distance) | angle RMS ours / peer (deg) |\n"
      "|---|---|---|---:|---:|---:|\n";
  for (const auto& cell : result.cells)
    for (std::size_t ci = 0; ci < result.contenders.size(); ++ci) {
      if (ci == ours) continue;
      const CommonFrames c = common_frames(cell.scores[ours], cell.scores[ci]);
      s += fmt::format("| {} | {} | {} | {} | {} / {} | {} / {} |\n", cell.range, cell.condition, result.contenders[ci], c.frames,
                       f(c.pos_a), f(c.pos_b), f(c.ang_a), f(c.ang_b));
    }
  return s;
}

nlohmann::ordered_json result_json(const RunResult& result, const RunConfig& config, const CameraModel& camera,
                                   const HelipadGeometry& helipad) {
  nlohmann::ordered_json j;
  j["seed"] = config.seed;
  j["camera"] = {{"width_px", camera.width_px}, {"height_px", camera.height_px}, {"fx_px", camera.fx_px},
                 {"fy_px", camera.fy_px},       {"cx_px", camera.cx_px},         {"cy_px", camera.cy_px}};
  j["size_m"] = helipad.size_m;
  j["runs"] = nlohmann::ordered_json::array();
  for (const auto& [r, c] : config.cells)
    j["runs"].push_back({{"poses", r.name}, {"condition", c.name}, {"min_sizes", r.min_sizes}, {"max_sizes", r.max_sizes},
                         {"max_tilt_deg", r.max_tilt_deg}, {"centre_offset_frac", r.centre_offset_frac}, {"count", r.count}});
  j["contenders"] = result.contenders;
  j["cells"] = nlohmann::ordered_json::array();
  for (const auto& cell : result.cells) {
    nlohmann::ordered_json c;
    c["poses"] = cell.range;
    c["condition"] = cell.condition;
    c["rejected_pose_draws"] = cell.rejected_draws;
    c["summaries"] = nlohmann::ordered_json::array();
    for (const Summary& m : cell.summaries) c["summaries"].push_back(m.to_json());
    if (config.per_frame_json) {
      auto num = [](double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr); };
      c["frames"] = nlohmann::ordered_json::object();
      for (std::size_t ci = 0; ci < cell.scores.size(); ++ci) {
        nlohmann::ordered_json rows = nlohmann::ordered_json::array();
        for (const FrameScore& fs : cell.scores[ci])
          rows.push_back({{"distance_sizes", fs.distance_sizes}, {"tilt_deg", fs.tilt_deg}, {"found", fs.found}, {"wrong", fs.wrong},
                          {"position_error_pct", fs.position_error_pct}, {"angle_error_deg", fs.angle_error_deg},
                          {"corner_error_frac", fs.corner_error_frac}, {"nees", num(fs.nees)}, {"reason", fs.reason}});
        c["frames"][result.contenders[ci]] = rows;
      }
    }
    j["cells"].push_back(c);
  }
  return j;
}

std::vector<std::string> write_figures(const RunResult& result, const std::string& dir) {
  std::vector<std::string> written;
  const std::size_t n = result.contenders.size();
  // Detection rate vs distance, 1-size bins, over all clean cells.
  {
    std::vector<std::map<int, std::pair<int, int>>> bins(n);  // bin -> (correct, frames)
    for (const auto& cell : result.cells) {
      if (cell.condition != "clean") continue;
      for (std::size_t ci = 0; ci < n; ++ci)
        for (const FrameScore& s : cell.scores[ci]) {
          auto& b = bins[ci][static_cast<int>(std::floor(s.distance_sizes))];
          b.first += (s.found && !s.wrong) ? 1 : 0;
          b.second += 1;
        }
    }
    io::Panel p{"Detection rate vs distance (clean)", "distance (helipad sizes S)", "detected (%)", {}};
    for (std::size_t ci = 0; ci < n; ++ci) {
      io::Series s{result.contenders[ci], {}, {}, "linespoints"};
      for (const auto& [bin, cf] : bins[ci]) {
        s.x.push_back(bin + 0.5);
        s.y.push_back(100.0 * cf.first / std::max(1, cf.second));
      }
      p.series.push_back(s);
    }
    io::Figure fig{"Peers: detection rate vs distance", {p}};
    const std::string path = dir + "/peers_detection_vs_distance.png";
    io::save_png(fig, path);
    written.push_back(path);
  }
  // Position and angle error vs tilt, 5-degree bins, clean frames of the paper range.
  {
    io::Panel pos{"Position error vs tilt (clean, paper range)", "tilt (deg)", "position RMS (% of distance)", {}};
    io::Panel ang{"Angle error vs tilt (clean, paper range)", "tilt (deg)", "angle RMS (deg)", {}};
    for (std::size_t ci = 0; ci < n; ++ci) {
      std::map<int, std::array<double, 3>> bins;  // bin -> (pos_sq, ang_sq, count)
      for (const auto& cell : result.cells) {
        if (cell.condition != "clean" || cell.range != "paper") continue;
        for (const FrameScore& s : cell.scores[ci]) {
          if (!s.found || s.wrong) continue;
          auto& b = bins[static_cast<int>(std::floor(s.tilt_deg / 5.0))];
          b[0] += s.position_error_pct * s.position_error_pct;
          b[1] += s.angle_error_deg * s.angle_error_deg;
          b[2] += 1.0;
        }
      }
      io::Series sp{result.contenders[ci], {}, {}, "linespoints"}, sa{result.contenders[ci], {}, {}, "linespoints"};
      for (const auto& [bin, b] : bins) {
        sp.x.push_back(5.0 * bin + 2.5);
        sp.y.push_back(std::sqrt(b[0] / b[2]));
        sa.x.push_back(5.0 * bin + 2.5);
        sa.y.push_back(std::sqrt(b[1] / b[2]));
      }
      pos.series.push_back(sp);
      ang.series.push_back(sa);
    }
    io::Figure fig{"Peers: pose error vs tilt", {pos, ang}};
    const std::string path = dir + "/peers_error_vs_tilt.png";
    io::save_png(fig, path);
    written.push_back(path);
  }
  return written;
}

}  // namespace shipland::peers
