// Regression against stored images: clean helipads and complete frames at illumination 1x without
// effects, rendered by the renderer as it was at main 683d335 (before the camera response and the
// faster rasteriser), must stay the same to within 1 DN. The vision stage's tests and measurements
// were made on such images.
//
// The stored PNGs are data/render/reference/*.png. To write them again (only from a renderer known to
// be right): SHIPLAND_WRITE_RENDER_REFERENCE=1 ./build/src/shipland/render/render_test
//   --gtest_filter='Reference.*'
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "shipland/core/error.hpp"
#include "shipland/render/frame.hpp"
#include "shipland/render/helipad_renderer.hpp"

namespace shipland::render {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

/// Compares `img` with the stored reference `name` (or writes it). Returns the largest difference, DN.
void check_against_reference(const std::string& name, const cv::Mat& img) {
  const std::string path = data_dir() + "/render/reference/" + name + ".png";
  if (std::getenv("SHIPLAND_WRITE_RENDER_REFERENCE") != nullptr) {
    std::filesystem::create_directories(std::filesystem::path(path).parent_path());
    ASSERT_TRUE(cv::imwrite(path, img)) << path;
    return;
  }
  const cv::Mat ref = cv::imread(path, cv::IMREAD_COLOR);
  ASSERT_FALSE(ref.empty()) << "missing reference image " << path;
  ASSERT_EQ(ref.size(), img.size()) << name;
  cv::Mat diff;
  cv::absdiff(ref, img, diff);
  double max_diff = 0.0;
  cv::minMaxLoc(diff.reshape(1), nullptr, &max_diff);
  EXPECT_LE(max_diff, 1.0) << name << ": largest difference from the stored image, DN";
  // Differences of 1 DN may only come from rounding at exact half-levels of edge pixels: few.
  const double changed = cv::countNonZero(diff.reshape(1)) / static_cast<double>(diff.total() * 3);
  EXPECT_LT(changed, 0.002) << name << ": share of channels that changed";
  cv::Mat d64;
  diff.reshape(1).convertTo(d64, CV_64F);
  std::printf("%s vs stored: max %.0f DN, RMS %.4f DN, %.3f %% of channels changed\n", name.c_str(), max_diff,
              std::sqrt(d64.dot(d64) / static_cast<double>(d64.total())), 100.0 * changed);
}

TEST(Reference, CleanHelipadsAtOneXAreUnchanged) {
  struct Case {
    const char* name;
    double sizes, tilt_deg, azimuth, roll;
    bool distorted;
    HelipadLook look;
  };
  const Case cases[] = {
      {"clean_2sizes", 2.0, 30.0, 0.4, 0.3, false, HelipadLook::paper()},
      {"clean_4sizes", 4.0, 40.0, -1.2, 2.1, false, HelipadLook::paper()},
      {"clean_8sizes", 8.0, 10.0, 2.5, -0.7, false, HelipadLook::paper()},
      {"clean_3sizes_distorted", 3.0, 25.0, 0.9, 1.0, true, HelipadLook::paper()},
      {"clean_5sizes_green", 5.0, 35.0, -2.0, 0.2, false, HelipadLook::helideck_green()},
      {"clean_4sizes_dark_on_light", 4.0, 15.0, 1.7, -2.4, false, HelipadLook::dark_on_light()},
  };
  HelipadGeometry pad;
  for (const auto& c : cases) {
    CameraModel cam = CameraModel::paper_default();
    if (c.distorted) cam.distortion = {-0.2, 0.05, 0.001, -0.001, 0.0};
    HelipadRenderer renderer(cam);
    cv::Mat img;
    renderer.render(look_at_pad(c.sizes * pad.size_m, c.tilt_deg * kDeg, c.azimuth, c.roll), pad, c.look, img);
    check_against_reference(c.name, img);
  }
}

TEST(Reference, CompleteFramesAtOneXWithoutEffectsAreUnchanged) {
  // Scene with hangar, deck lines, grey regions, decoys, dirt, scratches and wear; no shadows (they
  // act in linear light now) and no photometric effects.
  FrameRenderer fr(CameraModel::paper_default());
  for (int i = 0; i < 2; ++i) {
    FrameSpec spec;
    spec.T_C_D = look_at_pad((3.0 + 2.0 * i) * spec.geometry.size_m, (20.0 + 15.0 * i) * kDeg, 0.3 + i, 0.8 - i);
    spec.scene.decoys = 3;
    spec.scene.dirt_blobs = 3;
    spec.scene.scratches = 2;
    spec.scene.wear = 0.2;
    spec.seed = 17 + static_cast<std::uint64_t>(i);
    cv::Mat img;
    fr.render(spec, img);
    check_against_reference("frame_" + std::to_string(i), img);
  }
}

}  // namespace
}  // namespace shipland::render
