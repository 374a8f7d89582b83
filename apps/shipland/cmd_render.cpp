// `shipland render`: synthetic camera images of the helipad with exact ground truth.
//   shipland render --scenario data/scenarios/moderate.yaml --count 100 --seed 1 --out DIR
//       -> DIR/img_00000.png ..., DIR/truth.jsonl, DIR/camera.yaml [, --contact-sheet FILE.png]
//   shipland render --sequence --fps 24 --duration 10 [--motion-csv ship_motion.csv|platform.csv] --out DIR
//       -> frames, DIR/sequence.avi (MJPG), DIR/truth.jsonl with t, T_W_D, T_W_H
// Scenario files are parsed strictly here (unknown keys and impossible values exit 2); their keys
// are documented in docs/render.md.
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numbers>
#include <sstream>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "registry.hpp"
#include "shipland/core/error.hpp"
#include "shipland/io/calibration.hpp"
#include "shipland/io/csv.hpp"
#include "shipland/io/files.hpp"
#include "shipland/io/progress.hpp"
#include "shipland/io/yaml.hpp"
#include "shipland/platform/kinematics.hpp"
#include "shipland/platform/pipeline.hpp"
#include "shipland/platform/scaling.hpp"
#include "shipland/render/scenario.hpp"
#include "shipland/render/sequence.hpp"
#include "shipland/sea/deck_motion.hpp"
#include "shipland/sea/encounter.hpp"

namespace shipland::app {
namespace {

namespace fs = std::filesystem;
using render::Range;

constexpr double kDeg = std::numbers::pi / 180.0;

/// A value that is a number (fixed) or a two-element list [low, high] (uniform).
void read_range(io::YamlMap& m, const std::string& key, Range& r) {
  if (!m.has(key)) {
    double unused = 0;
    m.read(key, unused);  // marks the key as known
    return;
  }
  if (m.node()[key].IsSequence()) {
    std::vector<double> v;
    m.read(key, v);
    if (v.size() != 2) throw InputError(m.where(key) + ": expected a number or a list [low, high]");
    if (!(v[0] <= v[1])) throw InputError(fmt::format("{}: [{}, {}]: low must not exceed high", m.where(key), v[0], v[1]));
    r = {v[0], v[1]};
  } else {
    double v = 0;
    m.read(key, v);
    r = {v, v};
  }
}


render::HelipadLook look_from_name(const io::YamlMap& m, const std::string& key, const std::string& name) {
  if (name == "paper") return render::HelipadLook::paper();
  if (name == "dark_on_light") return render::HelipadLook::dark_on_light();
  if (name == "helideck_green") return render::HelipadLook::helideck_green();
  throw InputError(m.where(key) + ": '" + name + "': expected paper, dark_on_light or helideck_green");
}

render::Rgb read_rgb(io::YamlMap& m, const std::string& key, render::Rgb c) {
  std::vector<double> v;
  if (m.read(key, v)) {
    if (v.size() != 3) throw InputError(m.where(key) + ": expected [r, g, b] in 0..255");
    c = {v[0], v[1], v[2]};
    with_source(m.where(key), [&] { c.check("colour"); });
  }
  return c;
}

struct Scenario {
  render::ScenarioParams params;
  render::SequenceParams sequence;
  render::SineDeckMotion sine;
  std::string motion_csv;  ///< resolved path, empty = built-in sine (or the sea model)
  bool sea = false;        ///< deck motion from the sea stage's model, in memory
  bool platform = false;   ///< sea model -> platform stage in memory: the platform's achieved pose
  sea::SeaScenario sea_scenario;
  double sea_length_scale = 1.0;  ///< deck translations multiplied by this (e.g. 1/90: a bench-scale deck)
  double sea_time_speedup = 1.0;  ///< sea time = t x this (Froude scaling: sqrt(1 / length scale))
  bool from_file = false;         ///< read from a scenario file (else built-in defaults)
};

/// The platform deck's side, m: the default helipad size of a platform sequence without a scenario.
constexpr double kPlatformDeckSize_m = 2.44;

/// Bench set-up for a platform.csv sequence without a scenario file: the helipad is the platform's
/// 2.44 m deck (a deck just larger than the pad, no hangar, a grey lab floor beyond), the camera
/// hovers 5 sizes above it. With a scenario file, its helipad size and scene are kept.
void bench_defaults(Scenario& sc) {
  auto& p = sc.params;
  p.geometry.size_m = kPlatformDeckSize_m;
  p.scene.hangar = false;
  p.scene.deck_forward_sizes = p.scene.deck_aft_sizes = p.scene.deck_half_width_sizes = 0.55;
  p.scene.sea = {70, 70, 72};
  sc.sequence.hover_height_m = 5.0 * p.geometry.size_m;
  sc.sequence.hover_drift_m = 0.05 * p.geometry.size_m;
}

Scenario parse_scenario(const fs::path& path) {
  Scenario sc;
  sc.from_file = true;
  auto& p = sc.params;
  const std::string src = path.string();
  io::YamlMap root = io::YamlMap::load_file(path);
  p.name = path.stem().string();
  root.read("name", p.name);

  io::YamlMap cam = root.child("camera");
  std::string preset = "paper", file;
  cam.read("preset", preset);
  if (preset != "paper") throw InputError(cam.where("preset") + ": '" + preset + "': expected paper (or give file:)");
  if (cam.read("file", file)) with_source(cam.where("file"), [&] { p.camera = io::load_calibration(path.parent_path() / file); });
  int w = p.camera.width_px, h = p.camera.height_px;
  const bool rw = cam.read("width", w), rh = cam.read("height", h);
  if (rw || rh) {
    if (w < 16 || h < 16 || w > 8192 || h > 8192)
      throw InputError(fmt::format("{}: camera.width x height = {} x {}: expected 16..8192 pixels", src, w, h));
    p.camera = p.camera.resized(w, h);
  }
  cam.finish();

  io::YamlMap pad = root.child("helipad");
  pad.read("size_m", p.geometry.size_m);
  std::string look = "paper";
  if (pad.read("look", look)) p.scene.look = look_from_name(pad, "look", look);
  p.scene.look.deck = read_rgb(pad, "deck_rgb", p.scene.look.deck);
  p.scene.look.pad = read_rgb(pad, "pad_rgb", p.scene.look.pad);
  p.scene.look.h = read_rgb(pad, "h_rgb", p.scene.look.h);
  p.scene.look.ring = read_rgb(pad, "ring_rgb", p.scene.look.ring);
  pad.finish();

  io::YamlMap pose = root.child("pose");
  read_range(pose, "distance_sizes", p.distance_sizes);
  read_range(pose, "tilt_deg", p.tilt_deg);
  read_range(pose, "yaw_deg", p.yaw_deg);
  pose.read("centre_offset_frac", p.centre_offset_frac);
  pose.read("require_full_view", p.require_full_view);
  read_range(pose, "border_cut", p.border_cut);
  pose.finish();

  io::YamlMap scene = root.child("scene");
  auto& s = p.scene;
  scene.read("helipad", s.helipad);
  s.sea = read_rgb(scene, "sea_rgb", s.sea);
  scene.read("deck_forward_sizes", s.deck_forward_sizes);
  scene.read("deck_aft_sizes", s.deck_aft_sizes);
  scene.read("deck_half_width_sizes", s.deck_half_width_sizes);
  scene.read("deck_edge_lines", s.deck_edge_lines);
  scene.read("line_width_sizes", s.line_width_sizes);
  scene.read("hangar", s.hangar);
  scene.read("hangar_height_sizes", s.hangar_height_sizes);
  scene.read("hangar_length_sizes", s.hangar_length_sizes);
  read_range(scene, "grey_regions", p.grey_regions);
  read_range(scene, "decoys", p.decoys);
  std::string kinds;
  if (scene.read("decoy_kinds", kinds)) {
    s.decoy_kinds.clear();
    std::stringstream ss(kinds);
    std::string k;
    while (std::getline(ss, k, ',')) {
      k.erase(0, k.find_first_not_of(' '));
      k.erase(k.find_last_not_of(' ') + 1);
      with_source(scene.where("decoy_kinds"), [&] { s.decoy_kinds.push_back(render::decoy_from_name(k)); });
    }
  }
  scene.read("decoy_min_sizes", s.decoy_min_sizes);
  scene.read("decoy_max_sizes", s.decoy_max_sizes);
  read_range(scene, "wear", p.wear);
  read_range(scene, "dirt_blobs", p.dirt_blobs);
  scene.read("dirt_size_sizes", s.dirt_size_sizes);
  read_range(scene, "scratches", p.scratches);
  read_range(scene, "shadows", p.shadows);
  read_range(scene, "shadow_factor", p.shadow_factor);
  scene.finish();

  io::YamlMap fx = root.child("effects");
  std::string mode = "all";
  if (fx.read("mode", mode) && mode != "all" && mode != "cycle")
    throw InputError(fx.where("mode") + ": '" + mode + "': expected all or cycle");
  p.cycle_effects = mode == "cycle";
  read_range(fx, "illumination", p.illumination);
  read_range(fx, "gradient", p.gradient);
  read_range(fx, "glare_dn", p.glare_dn);
  read_range(fx, "motion_blur_px", p.motion_blur_px);
  read_range(fx, "defocus_sigma_px", p.defocus_sigma_px);
  read_range(fx, "read_noise_dn", p.read_noise_dn);
  read_range(fx, "shot_noise_dn", p.shot_noise_dn);
  read_range(fx, "jpeg_quality", p.jpeg_quality);
  fx.read("jpeg_codec", p.jpeg_codec);
  read_range(fx, "occlusion_fraction", p.occlusion_fraction);
  read_range(fx, "rain_streaks", p.rain_streaks);
  read_range(fx, "rain_opacity", p.rain_opacity);
  fx.finish();

  io::YamlMap seq = root.child("sequence");
  seq.read("fps", sc.sequence.fps);
  seq.read("duration_s", sc.sequence.duration_s);
  seq.read("exposure_s", sc.sequence.exposure_s);
  double hover_sizes = 0;
  if (seq.read("hover_height_sizes", hover_sizes)) {
    if (!(hover_sizes > 0)) throw InputError(seq.where("hover_height_sizes") + ": expected a positive number");
  }
  sc.sequence.hover_height_m = (hover_sizes > 0 ? hover_sizes : 5.0) * p.geometry.size_m;
  double drift_sizes = 0.05;
  seq.read("hover_drift_sizes", drift_sizes);
  sc.sequence.hover_drift_m = drift_sizes * p.geometry.size_m;
  seq.read("hover_drift_period_s", sc.sequence.hover_drift_period_s);
  std::string motion = "sine";
  seq.read("motion", motion);
  if (motion != "sine" && motion != "csv" && motion != "sea" && motion != "platform")
    throw InputError(seq.where("motion") + ": '" + motion + "': expected sine, csv, sea or platform");
  sc.sea = motion == "sea";
  sc.platform = motion == "platform";
  seq.read("sea_state", sc.sea_scenario.sea_state);
  double wave_dir_deg = sc.sea_scenario.wave_dir_rad / kDeg, speed_kn = 0.0;
  seq.read("wave_dir_deg", wave_dir_deg);
  seq.read("speed_kn", speed_kn);
  sc.sea_scenario.wave_dir_rad = wave_dir_deg * kDeg;
  sc.sea_scenario.speed_m_s = speed_kn * sea::kKnot;
  seq.read("sea_seed", sc.sea_scenario.seed);
  seq.read("sea_length_scale", sc.sea_length_scale);
  seq.read("sea_time_speedup", sc.sea_time_speedup);
  if (!(sc.sea_length_scale > 0 && sc.sea_length_scale <= 1))
    throw InputError(fmt::format("{}: {}: expected 0 < scale <= 1", seq.where("sea_length_scale"), sc.sea_length_scale));
  if (!(sc.sea_time_speedup > 0 && sc.sea_time_speedup <= 100))
    throw InputError(fmt::format("{}: {}: expected 0 < speedup <= 100", seq.where("sea_time_speedup"), sc.sea_time_speedup));
  if (sc.sea || sc.platform) with_source(src, [&] { sc.sea_scenario.check(); });
  std::string csv;
  seq.read("motion_csv", csv);
  if (motion == "csv") {
    if (csv.empty()) throw InputError(seq.where("motion_csv") + ": required with motion: csv");
    sc.motion_csv = (path.parent_path() / csv).string();
  }
  // Sinusoid amplitudes in helipad sizes and degrees, for people.
  double heave_sizes = 0.25, sway_sizes = 0.15, roll_deg = 4.6, pitch_deg = 2.0;
  seq.read("heave_amplitude_sizes", heave_sizes);
  seq.read("sway_amplitude_sizes", sway_sizes);
  seq.read("roll_amplitude_deg", roll_deg);
  seq.read("pitch_amplitude_deg", pitch_deg);
  seq.read("heave_period_s", sc.sine.heave_period_s);
  seq.read("roll_period_s", sc.sine.roll_period_s);
  seq.read("pitch_period_s", sc.sine.pitch_period_s);
  seq.read("sway_period_s", sc.sine.sway_period_s);
  sc.sine.heave_amplitude_m = heave_sizes * p.geometry.size_m;
  sc.sine.sway_amplitude_m = sway_sizes * p.geometry.size_m;
  sc.sine.roll_amplitude_rad = roll_deg * kDeg;
  sc.sine.pitch_amplitude_rad = pitch_deg * kDeg;
  seq.finish();
  root.finish();

  with_source(src, [&] {
    p.check();
    sc.sequence.check();
    sc.sine.check();
  });
  return sc;
}

struct RenderOptions {
  CommonOptions common;
  std::string scenario;
  int count = 10;
  std::string contact_sheet;
  bool sequence = false;
  double fps = 0;          ///< 0 = from the scenario
  double duration_s = 0;   ///< 0 = from the scenario
  std::string motion_csv;  ///< overrides the scenario's motion
  bool no_video = false;
};

/// Writes an image atomically (temporary name, then rename) as PNG.
void write_png(const fs::path& path, const cv::Mat& img, int compression = 3) {
  const fs::path tmp = path.parent_path() / (path.stem().string() + ".tmp.png");
  if (!cv::imwrite(tmp.string(), img, {cv::IMWRITE_PNG_COMPRESSION, compression}))
    throw InputError("cannot write " + path.string());
  fs::rename(tmp, path);
}

/// A grid of thumbnails with their index and effects, for docs/figures/render/.
cv::Mat contact_sheet(const std::vector<cv::Mat>& thumbs, const std::vector<std::string>& labels) {
  if (thumbs.empty()) return {};
  const int cols = std::min<int>(6, static_cast<int>(thumbs.size()));
  const int rows = (static_cast<int>(thumbs.size()) + cols - 1) / cols;
  const int tw = thumbs[0].cols, th = thumbs[0].rows, lab = 14;
  cv::Mat sheet(rows * (th + lab), cols * tw, CV_8UC3, cv::Scalar(255, 255, 255));
  for (std::size_t i = 0; i < thumbs.size(); ++i) {
    const int r = static_cast<int>(i) / cols, c = static_cast<int>(i) % cols;
    thumbs[i].copyTo(sheet(cv::Rect(c * tw, r * (th + lab), tw, th)));
    cv::putText(sheet, labels[i], cv::Point(c * tw + 2, r * (th + lab) + th + 11), cv::FONT_HERSHEY_PLAIN, 0.75,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  return sheet;
}

std::string short_label(std::size_t i, const nlohmann::ordered_json& rec) {
  // Abbreviations: ill(umination) grad(ient) shad(ows) glare noise blur defoc(us) jpeg occl(usion)
  // cut (border) dirt (contamination) rain; "neg" = no helipad; "Nd" = N decoys.
  static const std::vector<std::pair<std::string, std::string>> kShort{
      {"illumination", "ill"}, {"gradient", "grad"}, {"shadows", "shad"}, {"glare", "glare"},
      {"noise", "noise"},      {"motion_blur", "blur"}, {"defocus", "defoc"}, {"jpeg", "jpeg"},
      {"occlusion", "occl"},   {"border_cut", "cut"},  {"contamination", "dirt"}, {"rain", "rain"}};
  std::string s = fmt::format("{}", i);
  if (!rec["positive"].get<bool>()) s += " neg";
  for (const auto& [k, v] : kShort)
    if (rec["effects"].contains(k)) s += " " + v;
  if (rec["effects"].contains("decoys")) s += fmt::format(" {}d", rec["effects"]["decoys"].size());
  return s.substr(0, 26);
}

void write_jsonl(const fs::path& path, const std::vector<nlohmann::ordered_json>& records) {
  std::string text;
  for (const auto& r : records) text += r.dump() + "\n";
  io::write_text_file(path, text);
}

/// A 160 px wide thumbnail for contact sheets (viewing only, never measured): area-averaged, then
/// its colours quantised to steps of 8 DN so that the sheet's PNG stays small.
cv::Mat thumbnail(const cv::Mat& img) {
  cv::Mat t;
  const double scale = 160.0 / img.cols;
  cv::resize(img, t, cv::Size(160, static_cast<int>(std::lround(img.rows * scale))), 0, 0, cv::INTER_AREA);
  t.forEach<cv::Vec3b>([](cv::Vec3b& p, const int*) {
    for (int c = 0; c < 3; ++c) p[c] = static_cast<std::uint8_t>(std::min(255, (p[c] & 0xF8) + 4));
  });
  return t;
}

int run_dataset(const RenderOptions& o, const Scenario& sc) {
  const auto& p = sc.params;
  const fs::path out = o.common.out_dir;
  io::ensure_directory(out);
  io::save_calibration(p.camera, out / "camera.yaml");
  render::FrameRenderer renderer(p.camera);
  cv::Mat img;
  std::vector<nlohmann::ordered_json> records;
  std::vector<cv::Mat> thumbs;
  std::vector<std::string> labels;
  io::Progress progress("render " + p.name, static_cast<std::size_t>(o.count), !(o.common.quiet || o.common.json));
  int positives = 0;
  double render_s = 0;
  for (int i = 0; i < o.count; ++i) {
    const render::FrameSpec spec = p.sample(o.common.seed, static_cast<std::uint64_t>(i));
    const auto t0 = std::chrono::steady_clock::now();
    const render::FrameResult r = renderer.render(spec, img);
    render_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::string name = fmt::format("img_{:05d}.png", i);
    write_png(out / name, img);
    records.push_back(render::truth_record(name, r.truth, render::frame_effects_json(spec, r)));
    records.back()["frame"] = i;
    positives += r.truth.positive;
    if (!o.contact_sheet.empty() && thumbs.size() < 24) {
      thumbs.push_back(thumbnail(img));
      labels.push_back(short_label(static_cast<std::size_t>(i), records.back()));
    }
    progress.update(static_cast<std::size_t>(i + 1));
  }
  progress.finish();
  write_jsonl(out / "truth.jsonl", records);
  if (!o.contact_sheet.empty()) {
    const fs::path cs = o.contact_sheet;
    if (cs.has_parent_path()) io::ensure_directory(cs.parent_path());
    write_png(cs, contact_sheet(thumbs, labels), 9);
  }
  nlohmann::json summary = {{"scenario", p.name},         {"count", o.count},
                            {"positives", positives},      {"seed", o.common.seed},
                            {"out", out.string()},         {"mean_render_ms", o.count ? 1e3 * render_s / o.count : 0.0},
                            {"camera", (out / "camera.yaml").string()}};
  if (o.common.json) std::printf("%s\n", summary.dump().c_str());
  say(o.common.quiet || o.common.json,
      fmt::format("render: {} images ({} positive) of scenario '{}' -> {} ({:.2f} ms per frame incl. effects)", o.count,
                  positives, p.name, out.string(), o.count ? 1e3 * render_s / o.count : 0.0));
  return 0;
}

nlohmann::json pose_json(const Pose& T) {
  const Quat q = T.quaternion();
  return {{"position_m", {T.t.x(), T.t.y(), T.t.z()}}, {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}}};
}

/// `motion: platform`: the sea stage's deck motion sampled at 50 Hz over the sequence (plus 1 s),
/// scaled to the platform (the platform stage's default scaling, 1/90 and 1/3) and run through the
/// platform pipeline with the built-in SS710 geometry estimate; returns its achieved pose as a
/// platform.csv-like table (t, x_ach ... yaw_ach).
Table platform_run_in_memory(const Scenario& sc) {
  constexpr double kRate_hz = 50.0;
  const auto n = static_cast<std::size_t>(std::ceil((sc.sequence.duration_s + 1.0) * kRate_hz)) + 1;
  const sea::DeckMotion deck(sc.sea_scenario);
  std::vector<double> t(n);
  std::vector<platform::Vec6> deck_W_D(n);
  for (std::size_t k = 0; k < n; ++k) {
    t[k] = static_cast<double>(k) / kRate_hz;
    const Pose T = deck.sample(t[k]).T_W_D;
    deck_W_D[k] << T.t, T.rpy();
  }
  const platform::Kinematics kin(platform::PlatformGeometry::ss710_estimate());
  const platform::PlatformRun run = platform::run_platform(kin, t, platform::scale_deck_motion(deck_W_D));
  Table table;
  table.add_column("t", run.t);
  const char* names[6] = {"x_ach", "y_ach", "z_ach", "roll_ach", "pitch_ach", "yaw_ach"};
  for (int j = 0; j < 6; ++j) {
    std::vector<double> c(n);
    for (std::size_t k = 0; k < n; ++k) c[k] = run.achieved[k][j];
    table.add_column(names[j], std::move(c));
  }
  return table;
}

int run_sequence(const RenderOptions& o, Scenario sc) {
  auto& p = sc.params;
  if (o.fps > 0) sc.sequence.fps = o.fps;
  if (o.duration_s > 0) sc.sequence.duration_s = o.duration_s;
  if (!o.motion_csv.empty()) sc.motion_csv = o.motion_csv;
  sc.sequence.check();
  render::DeckMotionFn motion;
  bool platform_csv = false;
  if (sc.platform && o.motion_csv.empty()) {
    platform_csv = true;
    motion = render::platform_deck_motion(platform_run_in_memory(sc), "sequence.motion: platform");
  } else if (sc.sea && o.motion_csv.empty()) {
    auto deck = std::make_shared<sea::DeckMotion>(sc.sea_scenario);
    motion = [deck, ls = sc.sea_length_scale, ts = sc.sea_time_speedup](double t) {
      Pose T = deck->sample(t * ts).T_W_D;
      T.t *= ls;
      return T;
    };
  } else if (sc.motion_csv.empty()) {
    motion = [s = sc.sine](double t) { return s.T_W_D(t); };
  } else {
    const Table table = io::read_csv(sc.motion_csv);
    platform_csv = render::is_platform_table(table);
    if (platform_csv) {
      // The platform stage's platform.csv: the deck is the platform top at its achieved pose.
      if (!sc.from_file) bench_defaults(sc);
      with_source(sc.motion_csv, [&] { sc.params.check(); });
      motion = render::platform_deck_motion(table, sc.motion_csv);
    } else {
      motion = render::table_deck_motion(table, sc.motion_csv);
    }
  }
  // The helicopter hovers above the deck's mean position, heading along the deck's mean heading.
  const int n = sc.sequence.frame_count();
  Vec3 mean = Vec3::Zero();
  double heading_s = 0, heading_c = 0;
  for (int i = 0; i < n; ++i) {
    const Pose T = motion(i / sc.sequence.fps);
    mean += T.t / n;
    heading_s += std::sin(T.rpy().z());
    heading_c += std::cos(T.rpy().z());
  }
  const double heading = std::atan2(heading_s, heading_c);
  Pose T_H_C;
  T_H_C.R = default_R_H_C();
  const auto T_C_D_at = [&](double t) {
    return (render::hover_T_W_H(sc.sequence, mean, heading, t) * T_H_C).inverse() * motion(t);
  };

  const fs::path out = o.common.out_dir;
  io::ensure_directory(out);
  io::save_calibration(p.camera, out / "camera.yaml");
  render::FrameRenderer renderer(p.camera);
  // One scene and one set of effects for the whole sequence; noise and blur change per frame.
  render::FrameSpec base = p.sample(o.common.seed, 0);
  base.scene_seed = splitmix64(o.common.seed + 0x5E9);
  base.effects.occlusion_fraction = 0.0;
  cv::VideoWriter video;
  const fs::path video_path = out / "sequence.avi";
  if (!o.no_video) {
    video.open(video_path.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), sc.sequence.fps,
               cv::Size(p.camera.width_px, p.camera.height_px), true);
    if (!video.isOpened()) throw InputError("cannot open a video writer (MJPG) for " + video_path.string());
  }
  cv::Mat img;
  std::vector<nlohmann::ordered_json> records;
  io::Progress progress("render sequence", static_cast<std::size_t>(n), !(o.common.quiet || o.common.json));
  for (int i = 0; i < n; ++i) {
    const double t = i / sc.sequence.fps;
    render::FrameSpec spec = base;
    spec.seed = splitmix64(o.common.seed ^ splitmix64(static_cast<std::uint64_t>(i) + 0x77));
    spec.T_C_D = T_C_D_at(t);
    const auto m = render::centre_motion(p.camera, T_C_D_at, t, sc.sequence.exposure_s);
    spec.effects.motion_blur_px = std::min(m.length_px, 60.0);
    spec.effects.motion_blur_angle_rad = m.angle_rad;
    const render::FrameResult r = renderer.render(spec, img, i > 0);
    const std::string name = fmt::format("img_{:05d}.png", i);
    write_png(out / name, img);
    if (video.isOpened()) video.write(img);
    nlohmann::ordered_json rec = render::truth_record(name, r.truth, render::frame_effects_json(spec, r));
    rec["frame"] = i;
    rec["t"] = t;
    rec["T_W_D"] = pose_json(motion(t));
    rec["T_W_H"] = pose_json(render::hover_T_W_H(sc.sequence, mean, heading, t));
    records.push_back(rec);
    progress.update(static_cast<std::size_t>(i + 1));
  }
  progress.finish();
  video.release();
  write_jsonl(out / "truth.jsonl", records);
  nlohmann::json summary = {{"frames", n},
                            {"fps", sc.sequence.fps},
                            {"motion", o.motion_csv.empty() && sc.platform ? "platform" : sc.sea && o.motion_csv.empty() ? "sea" : sc.motion_csv.empty() ? "sine" : sc.motion_csv},
                            {"deck_motion", platform_csv ? "platform achieved pose (x_ach ... yaw_ach), W = B at the neutral top"
                                            : sc.motion_csv.empty() ? "model" : "ship motion (x_W_D ... yaw_W_D)"},
                            {"helipad_size_m", p.geometry.size_m},
                            {"video", o.no_video ? "" : video_path.string()},
                            {"out", out.string()}};
  if (o.common.json) std::printf("%s\n", summary.dump().c_str());
  say(o.common.quiet || o.common.json, fmt::format("render: sequence of {} frames at {} fps -> {}", n, sc.sequence.fps, out.string()));
  return 0;
}

Scenario load(const RenderOptions& o) {
  const std::string file = !o.scenario.empty() ? o.scenario : o.common.config_path;
  if (file.empty()) {
    Scenario sc;
    sc.sequence.hover_height_m = 5.0 * sc.params.geometry.size_m;
    sc.sequence.hover_drift_m = 0.05 * sc.params.geometry.size_m;
    sc.sine.heave_amplitude_m = 0.25 * sc.params.geometry.size_m;
    sc.sine.sway_amplitude_m = 0.15 * sc.params.geometry.size_m;
    return sc;
  }
  return parse_scenario(file);
}

int run_render(const RenderOptions& o) {
  if (o.count < 0 || o.count > 1000000) throw InputError(fmt::format("--count {}: expected 0..1000000", o.count));
  const Scenario sc = load(o);
  return o.sequence ? run_sequence(o, sc) : run_dataset(o, sc);
}

const bool registered = register_command(Command{
    "render", "render synthetic camera images of the helipad (datasets and sequences) with exact ground truth", 30,
    [](CLI::App& sub) {
      auto o = std::make_shared<RenderOptions>();
      add_common_options(sub, o->common);
      sub.add_option("--scenario", o->scenario, "scenario YAML (data/scenarios/*.yaml); default: the paper's range");
      sub.add_option("--count", o->count, "number of images of a dataset")->capture_default_str();
      sub.add_option("--contact-sheet", o->contact_sheet, "also write a PNG sheet of the first 24 thumbnails");
      sub.add_flag("--sequence", o->sequence, "render a sequence: hovering camera, moving deck, video");
      sub.add_option("--fps", o->fps, "sequence frame rate (default: scenario's, 24)");
      sub.add_option("--duration", o->duration_s, "sequence length, s (default: scenario's, 5)");
      sub.add_option("--motion-csv", o->motion_csv, "deck motion table: ship_motion.csv (t, x_W_D ... yaw_W_D) or platform.csv (t, x_ach ... yaw_ach: "
                     "achieved platform pose, bench set-up); default: sinusoids");
      sub.add_flag("--no-video", o->no_video, "sequence: frames and truth only, no video file");
      return [o] { return run_render(*o); };
    }});

/// Demo step: a few frames of the default scenario (the paper's camera, 19 cm helipad) and a
/// one-second sequence.
const bool demo_registered = register_demo_step(DemoStep{30, "render", [](const DemoContext& ctx) {
  RenderOptions o;
  o.common.out_dir = (ctx.out / "render" / "images").string();
  o.common.seed = ctx.seed;
  o.common.quiet = true;
  o.count = 6;
  o.contact_sheet = (ctx.out / "render" / "contact_sheet.png").string();
  Scenario sc = load(o);
  sc.params.shadows = {0, 1};
  sc.params.dirt_blobs = {0, 2};
  sc.params.read_noise_dn = {2, 2};
  sc.params.shot_noise_dn = {3, 3};
  run_dataset(o, sc);
  RenderOptions s = o;
  s.common.out_dir = (ctx.out / "render" / "sequence").string();
  s.sequence = true;
  s.duration_s = 1.0;
  s.fps = 24;
  run_sequence(s, sc);
  if (ctx.summary) {
    (*ctx.summary)["render"] = {{"images", 6},
                                {"sequence_frames", 24},
                                {"out", (ctx.out / "render").string()},
                                {"camera", "paper 640x480 f=1307.549726 px"},
                                {"helipad_size_m", sc.params.geometry.size_m}};
  }
}});

}  // namespace
}  // namespace shipland::app
