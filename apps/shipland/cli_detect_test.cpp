// `shipland detect`: records, figures, exit codes and messages for bad input (runs the built binary).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cli_test_util.hpp"
#include "cmd_detect.hpp"
#include "shipland/core/error.hpp"
#include "shipland/core/helipad.hpp"
#include "shipland/core/random.hpp"
#include "shipland/io/calibration.hpp"
#include "shipland/io/files.hpp"
#include "shipland/render/scene.hpp"
#include "shipland/vision/testing/looks.hpp"

namespace shipland {
namespace {

using testing::run_shipland;
using testing::scratch_dir;

bool contains(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

// A binary PPM of the canonical helipad seen straight from above at `z_m` by the paper's camera
// (image top toward deck forward), 4 x 4 supersampled: written without any image library, so the
// test does not depend on the renderer it checks against.
void write_top_view(const std::filesystem::path& path, double z_m, bool with_helipad = true) {
  const CameraModel cam = CameraModel::paper_default();
  const HelipadGeometry g;
  std::string data = "P6\n640 480\n255\n";
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u) {
      double acc = 0;
      for (int sy = 0; sy < 4; ++sy)
        for (int sx = 0; sx < 4; ++sx) {
          const double uu = u - 0.375 + 0.25 * sx, vv = v - 0.375 + 0.25 * sy;
          const double x = -(vv - cam.cy_px) / cam.fy_px * z_m, y = (uu - cam.cx_px) / cam.fx_px * z_m;
          double c = 66;
          if (with_helipad && g.on_square(x, y)) c = (g.on_h(x, y) || g.on_ring(x, y)) ? 235 : 128;
          acc += c / 16.0;
        }
      const char b = static_cast<char>(static_cast<unsigned char>(std::lround(acc)));
      data.append(3, b);
    }
  io::write_text_file(path, data);
}

TEST(CliDetect, PrintsTheSpecRecordWithTheRightPoseAndWritesTheFigures) {
  const auto dir = scratch_dir("detect_ok");
  write_top_view(dir / "pad.ppm", 0.95);
  const auto r = run_shipland("detect --json --debug " + (dir / "dbg").string() + " --overlay " + (dir / "ov").string() + " " +
                              (dir / "pad.ppm").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::ordered_json::parse(r.out.substr(0, r.out.find('\n')));
  // The keys of spec/conventions.md, in its order.
  std::vector<std::string> keys;
  for (auto it = j.begin(); it != j.end(); ++it) keys.push_back(it.key());
  const std::vector<std::string> spec{"source", "frame", "detected", "position_m", "quaternion_wxyz", "corners_px", "time_ms"};
  ASSERT_GE(keys.size(), spec.size());
  EXPECT_EQ(std::vector<std::string>(keys.begin(), keys.begin() + 7), spec);
  EXPECT_TRUE(j["detected"].get<bool>());
  EXPECT_NEAR(j["position_m"][2].get<double>(), 0.95, 0.95 * 0.003);
  EXPECT_NEAR(j["position_m"][0].get<double>(), 0.0, 0.001);
  EXPECT_EQ(j["corners_px"].size(), 4u);
  EXPECT_GT(j["time_ms"].get<double>(), 0.0);
  // Straight above: the deck normal is the optical axis; the quaternion is a rotation about z.
  EXPECT_NEAR(std::hypot(j["quaternion_wxyz"][1].get<double>(), j["quaternion_wxyz"][2].get<double>()), 0.0, 0.01);
  for (const char* f : {"fig14_intensity_zone.png", "fig15_marks_threshold.png", "fig17_ring_blob.png", "fig18_h_blob.png",
                        "fig19_output.png", "fig20_reconstruction_3d.png"})
    EXPECT_TRUE(std::filesystem::exists(dir / "dbg" / f)) << f;
  EXPECT_TRUE(std::filesystem::exists(dir / "ov" / "pad_overlay.png"));
}

TEST(CliDetect, AFrameWithoutHelipadIsARecordWithAReasonNotAnError) {
  const auto dir = scratch_dir("detect_none");
  write_top_view(dir / "empty_deck.ppm", 1.0, false);
  const auto r = run_shipland("detect --json " + (dir / "empty_deck.ppm").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j["detected"].get<bool>());
  EXPECT_FALSE(j["reason"].get<std::string>().empty());
  EXPECT_FALSE(j.contains("position_m"));
}

TEST(CliDetect, BadInputExitsTwoWithAMessageNamingIt) {
  const auto dir = scratch_dir("detect_bad");
  // Random bytes named like an image, and an empty file.
  Rng rng(5, 0);
  std::string junk;
  for (int i = 0; i < 5000; ++i) junk.push_back(static_cast<char>(rng.below(256)));
  io::write_text_file(dir / "junk.png", junk);
  io::write_text_file(dir / "junk.jpg", std::string("\xff\xd8\xff\xe0", 4) + junk);  // a JPEG header, then garbage
  io::write_text_file(dir / "zero.png", "");
  for (const char* f : {"junk.png", "junk.jpg", "zero.png"}) {
    const auto r = run_shipland("detect " + (dir / f).string());
    EXPECT_EQ(r.exit_code, 2) << f;
    EXPECT_TRUE(contains(r.err, f)) << r.err;
  }
  // A calibration for another image size.
  write_top_view(dir / "pad.ppm", 1.0);
  io::save_calibration(CameraModel::paper_default().resized(320, 240), dir / "small.yaml");
  auto r = run_shipland("detect --camera " + (dir / "small.yaml").string() + " " + (dir / "pad.ppm").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "calibration")) << r.err;
  EXPECT_TRUE(contains(r.err, "320 x 240")) << r.err;
  // NaN and an unknown key in a helipad file; a nonsense polarity; a negative size.
  const std::string base = io::read_text_file(std::filesystem::path(data_dir()) / "vision/helipads/canonical.yaml");
  // Runs detect with the helipad file `name` holding `text`.
  const auto with_helipad = [&](const std::string& name, const std::string& text) {
    io::write_text_file(dir / name, text);
    return run_shipland("detect --helipad " + (dir / name).string() + " " + (dir / "pad.ppm").string());
  };
  std::string nan_file = base;
  nan_file.replace(nan_file.find("size_m: 0.19"), 12, "size_m: .nan");
  r = with_helipad("nan.yaml", nan_file);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "size_m")) << r.err;
  r = with_helipad("typo.yaml", base + "colour: grey\n");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "colour")) << r.err;
  std::string pol = base;
  pol.replace(pol.find("bright_marks"), 12, "sideways");
  r = with_helipad("pol.yaml", pol);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "polarity")) << r.err;
  r = with_helipad("fill.yaml", base + "zone_fill: everything\n");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "zone_fill")) << r.err;
  r = with_helipad("ratio.yaml", base + "ring_contrast_ratio: 1.5\n");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "ratio.yaml") && contains(r.err, "ring_contrast_ratio")) << r.err;  // the file and its key
  // review14 N8: the robust pass's settings from --config: read, checked, unknown keys refused.
  const auto with_config = [&](const std::string& name, const std::string& text) {
    io::write_text_file(dir / name, text);
    return run_shipland("detect --config " + (dir / name).string() + " " + (dir / "pad.ppm").string());
  };
  r = with_config("robust_ok.yaml", "detector:\n  verify_notch_paint_robust: false\n  square_ramp_cut_px: 2\n  marks_level_min_samples: 4\n"
                                    "  square_quarter:\n    occluder_colour: false\n    occluder_margin_frac: 0.05\n");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = with_config("session19_ok.yaml", "detector:\n  partial_border_tilt_deg: 10\n  partial_border_tilt_others_deg: 3\n  square_edge_lines: false\n"
                                       "  square_edge_max_lines: 8\n  square_edge_min_votes: 20\n  verify_notch_paint_local_light: false\n");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = with_config("tilt.yaml", "detector:\n  partial_border_tilt_others_deg: 0\n");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "partial_border_tilt_others_deg")) << r.err;
  r = with_config("ramp.yaml", "detector:\n  square_ramp_cut_px: 9\n");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "ramp.yaml") && contains(r.err, "square_ramp_cut_px")) << r.err;
  r = with_config("margin.yaml", "detector:\n  square_quarter:\n    occluder_margin_frac: .nan\n");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "occluder_margin_frac")) << r.err;
  r = with_config("quarter_typo.yaml", "detector:\n  square_quarter:\n    occluder_color: true\n");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "occluder_color")) << r.err;
  r = run_shipland("detect --size-m -1 " + (dir / "pad.ppm").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.err, "size_m")) << r.err;
  // Nothing to read.
  EXPECT_EQ(run_shipland("detect " + (dir / "missing.png").string()).exit_code, 2);
  EXPECT_EQ(run_shipland("detect").exit_code, 2);
}

TEST(CliDetect, AFolderIsReadInNameOrderAndTrackingModeRuns) {
  const auto dir = scratch_dir("detect_dir");
  write_top_view(dir / "a.ppm", 0.9);
  write_top_view(dir / "b.ppm", 1.0);
  io::write_text_file(dir / "notes.txt", "not an image");
  const auto r = run_shipland("detect --json --track " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream lines(r.out);
  std::string l1, l2;
  std::getline(lines, l1);
  std::getline(lines, l2);
  const auto j1 = nlohmann::json::parse(l1), j2 = nlohmann::json::parse(l2);
  EXPECT_TRUE(contains(j1["source"].get<std::string>(), "a.ppm"));
  EXPECT_EQ(j2["frame"].get<int>(), 1);
  EXPECT_NEAR(j1["position_m"][2].get<double>(), 0.9, 0.01);
  EXPECT_NEAR(j2["position_m"][2].get<double>(), 1.0, 0.01);
  EXPECT_TRUE(j2["tracked"].get<bool>());
}

// lead: the vision tests' settings of each render look (vision/testing/looks.hpp params_for) are
// those of its helipad file as the tool reads it. The loader rejects unknown keys, so a file can
// set only these fields (name aside): polarity, zone_hsv, zone_fill, ring_contrast_ratio and the
// geometry, whose proportions the looks share with the canonical pad (their sizes differ).
TEST(CliDetect, TheLooksSettingsAreThoseOfTheirHelipadFiles) {
  const HelipadGeometry canonical;
  for (const auto& look : {render::HelipadLook::paper(), render::HelipadLook::dark_on_light(), render::HelipadLook::helideck_green()}) {
    const std::string file = vision::testing::helipad_file_of(look);
    vision::DetectorParams from_file;
    app::load_helipad_file(std::filesystem::path(data_dir()) / "vision" / "helipads" / file, from_file);
    const vision::DetectorParams p = vision::testing::params_for(look);
    EXPECT_EQ(from_file.polarity, p.polarity) << file;
    EXPECT_EQ(from_file.zone_fill_convex, p.zone_fill_convex) << file;
    EXPECT_EQ(from_file.verify_ring_contrast_ratio, p.verify_ring_contrast_ratio) << file;
    EXPECT_EQ(from_file.pad_colour_covered, p.pad_colour_covered) << file;
    EXPECT_EQ(from_file.square_pad_by_border, p.square_pad_by_border) << file;
    EXPECT_EQ(from_file.square_border_max_minority, p.square_border_max_minority) << file;
    EXPECT_EQ(from_file.square_edge_bias_anisotropic, p.square_edge_bias_anisotropic) << file;
    EXPECT_EQ(from_file.verify_notch_paint_robust, p.verify_notch_paint_robust) << file;
    const vision::HsvRange &a = from_file.zone_hsv, &b = p.zone_hsv;
    EXPECT_TRUE(a.hue_min_deg == b.hue_min_deg && a.hue_max_deg == b.hue_max_deg && a.sat_min == b.sat_min && a.sat_max == b.sat_max &&
                a.val_min == b.val_min && a.val_max == b.val_max)
        << file;
    const HelipadGeometry& g = from_file.helipad;
    EXPECT_TRUE(g.ring_outer_frac == canonical.ring_outer_frac && g.ring_inner_frac == canonical.ring_inner_frac &&
                g.h_height_frac == canonical.h_height_frac && g.h_width_frac == canonical.h_width_frac &&
                g.h_stroke_frac == canonical.h_stroke_frac && g.h_crossbar_frac == canonical.h_crossbar_frac)
        << file;
  }
  // And the three looks are told apart.
  EXPECT_STRNE(vision::testing::helipad_file_of(render::HelipadLook::dark_on_light()), vision::testing::helipad_file_of(render::HelipadLook::helideck_green()));
  EXPECT_STREQ(vision::testing::helipad_file_of(render::HelipadLook::paper()), "canonical.yaml");
}

}  // namespace
}  // namespace shipland
