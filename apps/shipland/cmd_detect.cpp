// `shipland detect`: the helipad detector (issue 5) on image files, a folder of images, a video file
// or a camera index. Prints a human summary, or with --json one detection record per frame
// (spec/conventions.md "Per-frame detection record"); --overlay writes annotated frames, --debug the
// per-stage images of the paper's figures 14, 15, 17, 18, 19 and 20.
#include "cmd_detect.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>
#include <set>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "registry.hpp"
#include "shipland/core/error.hpp"
#include "shipland/io/calibration.hpp"
#include "shipland/io/files.hpp"
#include "shipland/io/plot.hpp"
#include "shipland/render/helipad_renderer.hpp"
#include "shipland/vision/detector.hpp"

namespace shipland::app {

std::filesystem::path default_helipad_file() {
  return std::filesystem::path(data_dir()) / "vision" / "helipads" / "canonical.yaml";
}

namespace {

void read_hsv(io::YamlMap m, vision::HsvRange& r) {
  m.read("hue_min_deg", r.hue_min_deg);
  m.read("hue_max_deg", r.hue_max_deg);
  m.read("sat_min", r.sat_min);
  m.read("sat_max", r.sat_max);
  m.read("val_min", r.val_min);
  m.read("val_max", r.val_max);
  m.finish();
}


}  // namespace

void load_helipad_file(const std::filesystem::path& path, vision::DetectorParams& p) {
  io::YamlMap m = io::YamlMap::load_file(path);
  std::string name;
  m.read("name", name);
  if (m.has("geometry")) {
    io::YamlMap g = m.child("geometry");
    g.read("size_m", p.helipad.size_m);
    g.read("ring_outer_frac", p.helipad.ring_outer_frac);
    g.read("ring_inner_frac", p.helipad.ring_inner_frac);
    g.read("h_height_frac", p.helipad.h_height_frac);
    g.read("h_width_frac", p.helipad.h_width_frac);
    g.read("h_stroke_frac", p.helipad.h_stroke_frac);
    g.read("h_crossbar_frac", p.helipad.h_crossbar_frac);
    g.finish();
  }
  if (m.has("zone_hsv")) read_hsv(m.child("zone_hsv"), p.zone_hsv);
  std::string polarity;
  if (m.read("polarity", polarity)) {
    if (polarity == "bright_marks") p.polarity = vision::Polarity::kBrightMarks;
    else if (polarity == "dark_marks") p.polarity = vision::Polarity::kDarkMarks;
    else throw InputError(m.where("polarity") + ": expected bright_marks or dark_marks, got '" + polarity + "'");
  }
  std::string zone_fill;  // step 2's fill of the zone blobs (DetectorParams::zone_fill_convex)
  if (m.read("zone_fill", zone_fill)) {
    if (zone_fill == "holes") p.zone_fill_convex = false;
    else if (zone_fill == "convex_hull") p.zone_fill_convex = true;
    else throw InputError(m.where("zone_fill") + ": expected holes or convex_hull, got '" + zone_fill + "'");
  }
  // The model check's ring threshold, a fraction of the H's contrast (DetectorParams::
  // verify_ring_contrast_ratio): 0.5 where the ring is the H's own paint (a printed pad, whose deck
  // lies between its sheet and its ink and must not pass for ring), the default 0.25 where the ring
  // may be another paint (a yellow ring beside a white H).
  // Validated by DetectorParams::check below, with the file named.
  m.read("ring_contrast_ratio", p.verify_ring_contrast_ratio);
  // The pad's colour model under dirt and occluders (DetectorParams::pad_colour_covered): for a
  // coloured pad (a green helideck), off by default.
  m.read("pad_colour_model", p.pad_colour_covered);
  // The square hypothesis's pad level voted by the zone's border (DetectorParams::
  // square_pad_by_border): for a pad darker than its floor in the detector's intensity (a printed
  // sheet read inverted), off by default; vshad5: guarded by square_border_max_minority.
  m.read("pad_level_by_border", p.square_pad_by_border);
  // vshad5: its guard (DetectorParams::square_border_max_minority: the losing level's largest
  // fraction of the border's votes).
  m.read("pad_level_border_max_minority", p.square_border_max_minority);
  // lead: the square's sides take the marks' blur (DetectorParams::square_edge_bias_anisotropic): for
  // a pad whose sheet stands out from its floor (a printed sheet), off by default.
  m.read("square_blur_share", p.square_edge_bias_anisotropic);
  // vshad6: the notch's paint test on every robust pose (DetectorParams::verify_notch_paint_robust),
  // on by default; off for a pad whose dark occluders and dirt look like its dark ink (printed).
  m.read("notch_paint_every_robust_pose", p.verify_notch_paint_robust);
  m.finish();
  with_source(path.string(), [&] {
    p.helipad.check();
    p.zone_hsv.check("zone_hsv");
    p.check();
  });
}

void read_detector_params(io::YamlMap& m, vision::DetectorParams& p) {
  m.read("decimation", p.decimation);
  m.read("min_working_width_px", p.min_working_width_px);
  m.read("mean_kernel_px", p.mean_kernel_px);
  m.read("opening_kernel_px", p.opening_kernel_px);
  m.read("zone_median_kernel_px", p.zone_median_kernel_px);
  m.read("min_zone_area_px", p.min_zone_area_px);
  m.read("zone_fill_convex", p.zone_fill_convex);
  m.read("min_mark_contrast", p.min_mark_contrast);
  m.read("marks_median_kernel_px", p.marks_median_kernel_px);
  m.read("min_mark_area_px", p.min_mark_area_px);
  m.read("min_hole_area_frac", p.min_hole_area_frac);
  m.read("mlp_min_probability", p.mlp_min_probability);
  m.read("signature_samples", p.signature_samples);
  m.read("signature_min_prominence", p.signature_min_prominence);
  m.read("centre_tolerance", p.centre_tolerance);
  m.read("bar_line_tolerance", p.bar_line_tolerance);
  m.read("area_ratio_tolerance", p.area_ratio_tolerance);
  m.read("allow_h_without_ring", p.allow_h_without_ring);
  std::string method;
  if (m.read("pose_method", method)) {
    if (method == "paper") p.pose_method = vision::PoseMethod::kPaper;
    else if (method == "refined") p.pose_method = vision::PoseMethod::kRefined;
    else throw InputError(m.where("pose_method") + ": expected paper or refined, got '" + method + "'");
  }
  m.read("edge_samples", p.edge_samples);
  m.read("ring_edge_samples", p.ring_edge_samples);
  m.read("edge_search_frac", p.edge_search_frac);
  m.read("min_verify_contrast", p.min_verify_contrast);
  m.read("verify_h_fraction", p.verify_h_fraction);
  m.read("verify_ground_fraction", p.verify_ground_fraction);
  m.read("verify_ring_fraction", p.verify_ring_fraction);
  m.read("verify_ring_fraction_h_only", p.verify_ring_fraction_h_only);
  m.read("verify_ring_contrast_ratio", p.verify_ring_contrast_ratio);  // the helipad file's ring_contrast_ratio
  m.read("max_reprojection_rms_px", p.max_reprojection_rms_px);
  m.read("pixel_sigma_floor_px", p.pixel_sigma_floor_px);
  m.read("square_edge_bias_anisotropic", p.square_edge_bias_anisotropic);
  m.read("square_blur_ratio_prior", p.square_blur_ratio_prior);
  m.read("pose_line_systematic_px", p.pose_line_systematic_px);
  m.read("pose_line_systematic_from_fit", p.pose_line_systematic_from_fit);
  m.read("prefer_deck_x_up", p.prefer_deck_x_up);
  m.read("tracking", p.tracking);
  m.read("track_margin_frac", p.track_margin_frac);
  // The robust pass's switches and the settings of its newer rules (review14 N8), so that a user
  // can turn each off from the config as robust_eval's --no-* flags do; each is checked by
  // DetectorParams::check with the file named.
  m.read("partial_pose", p.partial_pose);
  m.read("square_outline", p.square_outline);
  m.read("verify_notch_paint_robust", p.verify_notch_paint_robust);
  m.read("square_ramp_cut_px", p.square_ramp_cut_px);
  m.read("square_quarter_completions", p.square_quarter_completions);
  m.read("marks_level_any_light", p.marks_level_any_light);
  m.read("marks_level_min_samples", p.marks_level_min_samples);
  m.read("pad_ray_not_foreign", p.pad_ray_not_foreign);
  m.read("partial_border_tilt_deg", p.partial_border_tilt_deg);                  // vocc9
  m.read("partial_border_tilt_others_deg", p.partial_border_tilt_others_deg);    // review15 S2
  m.read("square_edge_lines", p.square_edge_lines);                              // vocc8
  m.read("square_edge_max_lines", p.square_edge_max_lines);
  m.read("square_edge_min_votes", p.square_edge_min_votes);
  m.read("verify_notch_paint_local_light", p.verify_notch_paint_local_light);    // vshad7
  m.read("pair_dirt_covered", p.pair_dirt_covered);                              // vpair1
  m.read("pair_dirt_min_dark_dn", p.pair_dirt_min_dark_dn);
  m.read("pair_dirt_min_chroma_dn", p.pair_dirt_min_chroma_dn);
  if (m.has("square_quarter")) {
    io::YamlMap q = m.child("square_quarter");
    q.read("occluder_colour", p.square_quarter.occluder_colour);
    q.read("occluder_margin_frac", p.square_quarter.occluder_margin_frac);
    q.read("occluder_min_area", p.square_quarter.occluder_min_area);
    q.finish();
  }
}

namespace {

struct DetectOptions {
  CommonOptions common;
  std::string camera_path;
  std::string helipad_path;
  std::optional<double> size_m;
  std::string overlay_dir;
  std::string debug_dir;
  bool track = false;
  bool paper = false;
  std::vector<std::string> inputs;
};

// Writes an image atomically (encoded in memory, then io::write_text_file's rename).
void write_png(const std::filesystem::path& path, const cv::Mat& img) {
  std::vector<uchar> buf;
  if (!cv::imencode(".png", img, buf)) throw InputError(path.string() + ": could not encode the PNG");
  io::write_text_file(path, std::string(buf.begin(), buf.end()));
}

bool is_image_file(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  static const std::set<std::string> kExt{".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".ppm", ".pgm", ".webp"};
  return kExt.count(ext) > 0;
}

bool is_video_file(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  static const std::set<std::string> kExt{".mp4", ".avi", ".mkv", ".mov", ".webm", ".mpg", ".mpeg", ".m4v"};
  return kExt.count(ext) > 0;
}

// A source of frames: image files (a folder expands to its images, sorted), a video, a camera.
class FrameSource {
 public:
  explicit FrameSource(const std::vector<std::string>& inputs) {
    for (const auto& in : inputs) {
      const std::filesystem::path p(in);
      const bool digits = !in.empty() && std::all_of(in.begin(), in.end(), [](unsigned char c) { return std::isdigit(c); });
      if (std::filesystem::is_directory(p)) {
        std::vector<std::filesystem::path> files;
        for (const auto& e : std::filesystem::directory_iterator(p))
          if (e.is_regular_file() && is_image_file(e.path())) files.push_back(e.path());
        std::sort(files.begin(), files.end());
        if (files.empty()) throw InputError(in + ": the folder holds no image files (png, jpg, bmp, tif, ppm, webp)");
        for (const auto& f : files) items_.push_back({f.string(), false, -1});
      } else if (std::filesystem::is_regular_file(p)) {
        items_.push_back({in, is_video_file(p), -1});
      } else if (digits && !std::filesystem::exists(p)) {
        items_.push_back({in, true, std::stoi(in)});
      } else {
        throw InputError(in + ": no such file, folder or camera index");
      }
    }
  }

  /// Next frame into `bgr`; false at the end. `source` names it (file, or file#frame).
  bool next(cv::Mat& bgr, std::string& source) {
    for (;;) {
      if (video_.isOpened()) {
        if (video_.read(bgr) && !bgr.empty()) {
          source = fmt::format("{}#{}", items_[cur_ - 1].name, video_frame_++);
          return true;
        }
        video_.release();
      }
      if (cur_ >= items_.size()) return false;
      const Item& it = items_[cur_++];
      if (!it.video) {
        if (std::filesystem::file_size(it.name) == 0) throw InputError(it.name + ": the file is empty (0 bytes)");
        bgr = cv::imread(it.name, cv::IMREAD_COLOR);
        if (bgr.empty()) throw InputError(it.name + ": not a readable image (corrupt or unsupported format)");
        source = it.name;
        return true;
      }
      const bool ok = it.camera >= 0 ? video_.open(it.camera) : video_.open(it.name);
      if (!ok) throw InputError(it.name + (it.camera >= 0 ? ": cannot open this camera index" : ": cannot open the video"));
      video_frame_ = 0;
    }
  }

 private:
  struct Item {
    std::string name;
    bool video;
    int camera;
  };
  std::vector<Item> items_;
  std::size_t cur_ = 0;
  cv::VideoCapture video_;
  int video_frame_ = 0;
};

nlohmann::ordered_json record(const std::string& source, int frame, const vision::Detection& d) {
  nlohmann::ordered_json j;
  j["source"] = source;
  j["frame"] = frame;
  j["detected"] = d.detected;
  if (d.detected) {
    const Quat q = d.T_C_D.quaternion();
    j["position_m"] = {d.T_C_D.t.x(), d.T_C_D.t.y(), d.T_C_D.t.z()};
    j["quaternion_wxyz"] = {q.w(), q.x(), q.y(), q.z()};
    nlohmann::json corners = nlohmann::json::array();
    for (const Vec2& c : d.corners_px) corners.push_back({c.x(), c.y()});
    j["corners_px"] = corners;
  } else {
    j["reason"] = d.reason;
  }
  j["time_ms"] = d.times.total_ms;
  if (d.detected) {
    const auto& C = d.covariance;
    j["sigma_position_m"] = {std::sqrt(C(0, 0)), std::sqrt(C(1, 1)), std::sqrt(C(2, 2))};
    j["sigma_rotation_rad"] = {std::sqrt(C(3, 3)), std::sqrt(C(4, 4)), std::sqrt(C(5, 5))};
    nlohmann::json h = nlohmann::json::array();
    for (const Vec2& c : d.h_corners_px) h.push_back({c.x(), c.y()});
    j["h_corners_px"] = h;
    j["yaw_ambiguous_180"] = d.yaw_ambiguous_180;
    j["mirror_cost_ratio"] = d.mirror_cost_ratio;
    j["reprojection_rms_px"] = d.reprojection_rms_px;
    j["h_corners_refined"] = d.h_corners_refined;
    j["ring_found"] = d.ring_found;
    j["h_size_px"] = d.h_size_px;
    j["tracked"] = d.tracked;
  }
  nlohmann::ordered_json rej;
  for (int l = 0; l < vision::kLevelCount; ++l) rej[vision::level_name(l)] = d.rejections[static_cast<std::size_t>(l)];
  j["rejections"] = rej;
  return j;
}

cv::Point pt(const Vec2& p) { return {static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y()))}; }

// Figure 19: the heliport in green, the H's corners in red, the signature's minima in purple.
cv::Mat overlay_image(const cv::Mat& bgr, const vision::Detection& d, const vision::DebugImages& dbg) {
  cv::Mat out = bgr.clone();
  if (!d.detected) {
    cv::putText(out, d.reason, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 255}, 1, cv::LINE_AA);
    return out;
  }
  for (int k = 0; k < 4; ++k)
    cv::line(out, pt(d.corners_px[static_cast<std::size_t>(k)]), pt(d.corners_px[static_cast<std::size_t>((k + 1) % 4)]),
             {0, 220, 0}, 2, cv::LINE_AA);
  cv::circle(out, pt(d.corners_px[0]), 5, {0, 220, 0}, -1, cv::LINE_AA);  // deck corner 0 (+S/2, +S/2)
  for (const Vec2& c : d.h_corners_px) cv::circle(out, pt(c), 3, {0, 0, 255}, -1, cv::LINE_AA);
  for (const Vec2& c : dbg.signature_minima_px) cv::circle(out, pt(c), 4, {200, 0, 200}, -1, cv::LINE_AA);
  const Vec3 t = d.T_C_D.t;
  cv::putText(out, fmt::format("x {:.3f} y {:.3f} z {:.3f} m", t.x(), t.y(), t.z()), {8, 20}, cv::FONT_HERSHEY_SIMPLEX,
              0.45, {0, 220, 0}, 1, cv::LINE_AA);
  return out;
}

// Figure 20: the reconstructed heliport in 3-D, the camera at (0, 0, 0) looking along +z (down).
void reconstruction_figure(const vision::Detection& d, const HelipadGeometry& g, const std::filesystem::path& path) {
  io::Series square{"heliport square", {}, {}, "lines", "#00a000", 2.0};
  io::Series square_side = square;
  io::Series h{"H outline", {}, {}, "lines", "#d00000", 1.5};
  io::Series h_side = h;
  const auto sq = g.square_corners_D();
  for (int k = 0; k <= 4; ++k) {
    const Vec3 p = d.T_C_D * sq[static_cast<std::size_t>(k % 4)];
    square.x.push_back(p.x());
    square.y.push_back(p.z());
    square_side.x.push_back(p.y());
    square_side.y.push_back(p.z());
  }
  const auto hc = g.h_corners_D();
  for (int k = 0; k <= 12; ++k) {
    const Vec3 p = d.T_C_D * hc[static_cast<std::size_t>(k % 12)];
    h.x.push_back(p.x());
    h.y.push_back(p.z());
    h_side.x.push_back(p.y());
    h_side.y.push_back(p.z());
  }
  io::Series cam{"camera (0, 0, 0)", {0.0}, {0.0}, "points", "#0000c0", 2.0};
  io::Figure fig;
  fig.title = "Figure 20: 3-D reconstruction of the heliport in the camera frame (z along the optical axis, down)";
  fig.columns = 2;
  fig.panel_height_px = 420;
  fig.panels.push_back({"seen from the side: x_C (image right) vs z_C", "x_C [m]", "z_C [m]", {square, h, cam}, true});
  fig.panels.push_back({"seen from the front: y_C (image down) vs z_C", "y_C [m]", "z_C [m]", {square_side, h_side, cam}, true});
  io::save_png(fig, path);
}

cv::Mat upscale_mask(const cv::Mat& m, const cv::Size& full, int dec) {
  if (m.empty()) return cv::Mat::zeros(full, CV_8UC1);
  cv::Mat out;
  cv::resize(m, out, cv::Size(m.cols * dec, m.rows * dec), 0, 0, cv::INTER_NEAREST);
  cv::Mat canvas = cv::Mat::zeros(full, out.type());
  out(cv::Rect(0, 0, std::min(out.cols, full.width), std::min(out.rows, full.height)))
      .copyTo(canvas(cv::Rect(0, 0, std::min(out.cols, full.width), std::min(out.rows, full.height))));
  return canvas;
}

void write_debug(const std::filesystem::path& dir, const cv::Mat& bgr, const vision::Detection& d,
                 const vision::Detector& det) {
  io::ensure_directory(dir);
  const auto& dbg = det.debug();
  const cv::Size full = bgr.size();
  write_png(dir / "fig14_intensity_zone.png", upscale_mask(dbg.intensity_zone, full, dbg.decimation));
  write_png(dir / "fig15_marks_threshold.png", upscale_mask(dbg.marks, full, dbg.decimation));
  write_png(dir / "fig17_ring_blob.png", upscale_mask(d.detected ? dbg.ring_blob : cv::Mat(), full, dbg.decimation));
  write_png(dir / "fig18_h_blob.png", upscale_mask(d.detected ? dbg.h_blob : cv::Mat(), full, dbg.decimation));
  write_png(dir / "fig19_output.png", overlay_image(bgr, d, dbg));
  if (d.detected) reconstruction_figure(d, det.params().helipad, dir / "fig20_reconstruction_3d.png");
}

struct RunSummary {
  int frames = 0;
  int detected = 0;
  std::vector<double> times_ms;
  std::map<std::string, int> reasons;
};

vision::DetectorParams params_from(const DetectOptions& o) {
  vision::DetectorParams p;
  load_helipad_file(o.helipad_path.empty() ? default_helipad_file() : std::filesystem::path(o.helipad_path), p);
  if (!o.common.config_path.empty()) {
    io::YamlMap m = io::YamlMap::load_file(o.common.config_path);
    if (m.has("detector")) {
      io::YamlMap dm = m.child("detector");
      read_detector_params(dm, p);
      dm.finish();
    }
    m.finish();
  }
  if (o.size_m) p.helipad.size_m = *o.size_m;
  if (o.track) p.tracking = true;
  if (o.paper) p.pose_method = vision::PoseMethod::kPaper;
  with_source(o.common.config_path.empty() ? std::string("detect") : o.common.config_path, [&] { p.check(); });
  return p;
}

int run_detect(const DetectOptions& o) {
  if (o.inputs.empty()) throw InputError("no INPUT given: image files, a folder, a video file or a camera index");
  const vision::DetectorParams params = params_from(o);
  const bool have_camera = !o.camera_path.empty();
  CameraModel camera = have_camera ? io::load_calibration(o.camera_path) : CameraModel::paper_default();
  const vision::MlpClassifier classifier = vision::MlpClassifier::load(vision::MlpClassifier::default_path());
  FrameSource frames(o.inputs);
  std::unique_ptr<vision::Detector> detector;
  if (!o.overlay_dir.empty()) io::ensure_directory(o.overlay_dir);
  const bool many = o.inputs.size() > 1 || std::filesystem::is_directory(o.inputs[0]) ||
                    is_video_file(o.inputs[0]) || !std::filesystem::exists(o.inputs[0]);
  RunSummary sum;
  cv::Mat bgr;
  std::string source;
  while (frames.next(bgr, source)) {
    if (bgr.cols <= 0 || bgr.rows <= 0) throw InputError(source + ": zero-size image");
    if (!detector) {
      if (!have_camera && (bgr.cols != camera.width_px || bgr.rows != camera.height_px)) {
        camera = camera.resized(bgr.cols, bgr.rows);
        say(o.common.quiet || o.common.json,
            fmt::format("detect: no --camera: the paper's calibration scaled to {} x {} (same field of view)", bgr.cols, bgr.rows));
      }
      detector = std::make_unique<vision::Detector>(params, camera, classifier);
      detector->set_keep_debug(!o.debug_dir.empty());
    }
    if (bgr.cols != camera.width_px || bgr.rows != camera.height_px)
      throw InputError(fmt::format("{}: the image is {} x {} pixels but the calibration{} is for {} x {}", source, bgr.cols,
                                   bgr.rows, have_camera ? " " + o.camera_path : "", camera.width_px, camera.height_px));
    const vision::Detection d = detector->detect(bgr);
    const std::string stem = std::filesystem::path(source).stem().string() +
                             (source.find('#') != std::string::npos ? "_" + source.substr(source.rfind('#') + 1) : "");
    if (o.common.json) std::printf("%s\n", record(source, sum.frames, d).dump().c_str());
    if (!o.overlay_dir.empty()) write_png(std::filesystem::path(o.overlay_dir) / (stem + "_overlay.png"), overlay_image(bgr, d, detector->debug()));
    if (!o.debug_dir.empty()) write_debug(many ? std::filesystem::path(o.debug_dir) / stem : std::filesystem::path(o.debug_dir), bgr, d, *detector);
    ++sum.frames;
    sum.detected += d.detected;
    sum.times_ms.push_back(d.times.total_ms);
    if (!d.detected) ++sum.reasons[d.reason];
  }
  if (sum.frames == 0) throw InputError("no frames could be read from the input");
  std::sort(sum.times_ms.begin(), sum.times_ms.end());
  say(o.common.quiet || o.common.json,
      fmt::format("detect: {} of {} frames detected; median detection + pose time {:.3f} ms", sum.detected, sum.frames,
                  sum.times_ms[sum.times_ms.size() / 2]));
  for (const auto& [reason, n] : sum.reasons) say(o.common.quiet || o.common.json, fmt::format("detect:   {} x {}", n, reason));
  return 0;
}

const bool registered = register_command(Command{
    "detect", "detect the helipad and measure its pose in images, a folder, a video or a camera", 40,
    [](CLI::App& sub) {
      auto o = std::make_shared<DetectOptions>();
      add_common_options(sub, o->common);
      sub.add_option("--camera", o->camera_path, "camera calibration YAML (OpenCV or ROS layout); default: the paper's, scaled to the image");
      sub.add_option("--helipad", o->helipad_path, "helipad YAML (geometry, zone colour, polarity); default data/vision/helipads/canonical.yaml");
      sub.add_option("--size-m", o->size_m, "side of the heliport square, metres (overrides the helipad file)");
      sub.add_option("--overlay", o->overlay_dir, "write annotated frames (<name>_overlay.png) into DIR");
      sub.add_option("--debug", o->debug_dir, "write the per-stage images of the paper's figures 14, 15, 17-20 into DIR");
      sub.add_flag("--track", o->track, "tracking mode: search around the previous detection first");
      sub.add_flag("--paper", o->paper, "the paper's reconstruction (4 H corners -> homography -> square -> equations 2-5)");
      sub.add_option("INPUT", o->inputs, "image files, a folder of images, a video file or a camera index");
      return [o] { return run_detect(*o); };
    }});

// Demo step: detect on the frames the render step wrote into out/render/ (with their truth.jsonl
// when present), else on frames rendered here along a short approach; writes out/detect/.
void demo_detect(const DemoContext& ctx) {
  const auto dir = ctx.out / "detect";
  io::ensure_directory(dir);
  std::vector<std::filesystem::path> files;
  const auto render_dir = ctx.out / "render";
  if (std::filesystem::is_directory(render_dir))
    for (const auto& e : std::filesystem::recursive_directory_iterator(render_dir))
      if (e.is_regular_file() && e.path().extension() == ".png" && e.path().string().find("fig") == std::string::npos)
        files.push_back(e.path());
  std::sort(files.begin(), files.end());
  if (files.size() > 200) files.resize(200);
  vision::DetectorParams params;
  load_helipad_file(default_helipad_file(), params);
  params.tracking = true;
  const CameraModel camera = CameraModel::paper_default();
  vision::Detector detector(params, camera, vision::MlpClassifier::load(vision::MlpClassifier::default_path()));
  detector.set_keep_debug(true);
  std::string lines;
  int n = 0, found = 0;
  std::vector<double> times;
  bool figures_done = false;
  const auto handle = [&](const cv::Mat& bgr, const std::string& source) {
    if (bgr.cols != camera.width_px || bgr.rows != camera.height_px) return;
    const vision::Detection d = detector.detect(bgr);
    lines += record(source, n, d).dump() + "\n";
    ++n;
    found += d.detected;
    times.push_back(d.times.total_ms);
    if (d.detected && !figures_done) {
      write_debug(dir, bgr, d, detector);
      figures_done = true;
    }
  };
  if (!files.empty()) {
    for (const auto& f : files) {
      const cv::Mat bgr = cv::imread(f.string(), cv::IMREAD_COLOR);
      if (!bgr.empty()) handle(bgr, f.string());
    }
  }
  if (n == 0) {
    // No rendered frames: an approach from 8 to 2.5 helipad sizes, tilting and turning.
    render::HelipadRenderer renderer(camera);
    cv::Mat img;
    for (int k = 0; k < 60; ++k) {
      const double s = k / 59.0;
      const Pose T = render::look_at_pad((8.0 - 5.5 * s) * params.helipad.size_m, (5.0 + 25.0 * s) * std::numbers::pi / 180,
                                         0.3 + 1.5 * s, 0.2 * s);
      renderer.render(T, params.helipad, render::HelipadLook::paper(), img);
      handle(img, fmt::format("approach_{:03d}", k));
    }
  }
  io::write_text_file(dir / "detections.jsonl", lines);
  std::sort(times.begin(), times.end());
  if (ctx.summary)
    (*ctx.summary)["detect"] = {{"frames", n},
                                {"detected", found},
                                {"median_time_ms", times.empty() ? 0.0 : times[times.size() / 2]},
                                {"source", files.empty() ? "rendered approach (8 -> 2.5 sizes)" : render_dir.string()}};
  say(ctx.quiet, fmt::format("detect: {} of {} frames detected", found, n));
}

const bool registered_demo = register_demo_step(DemoStep{40, "detect", demo_detect});

}  // namespace
}  // namespace shipland::app
