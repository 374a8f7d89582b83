// The camera response's figures for docs/render.md:
//   docs/figures/render/illumination_strip.png : the helipad at 0.2x .. 2x global illumination with
//     sensor noise (read 3, shot 4 DN), top row the former saturating 8-bit gain, bottom row the
//     linear-light pipeline with the camera response (camera_response.hpp);
//   docs/figures/render/camera_response.png : the response curve T(E) and the levels of the pad and
//     the marks against the illumination.
// Run: ./build/tools/render/render_response_figure [OUT_DIR]   (default docs/figures/render)
#include <cmath>
#include <filesystem>
#include <iostream>
#include <numbers>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "shipland/io/plot.hpp"
#include "shipland/render/camera_response.hpp"
#include "shipland/render/effects.hpp"
#include "shipland/render/helipad_renderer.hpp"

using namespace shipland;
using namespace shipland::render;

namespace {

/// The former model: an 8-bit saturating gain, then noise on the output values.
void old_model(cv::Mat& img, double gain, Rng& rng) {
  img.convertTo(img, -1, gain, 0.0);
  cv::Mat n(img.size(), CV_32FC3);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < 3 * img.cols; ++x) {
      const double v = img.ptr<std::uint8_t>(y)[x];
      n.ptr<float>(y)[x] = static_cast<float>(v + std::sqrt(9.0 + 16.0 * v / 128.0) * rng.normal());
    }
  n.convertTo(img, CV_8U);
}

}  // namespace

int main(int argc, char** argv) {
  const std::filesystem::path out = argc > 1 ? argv[1] : "docs/figures/render";
  std::filesystem::create_directories(out);
  HelipadRenderer renderer(CameraModel::paper_default());
  HelipadGeometry pad;
  cv::Mat clean;
  renderer.render(look_at_pad(2.6 * pad.size_m, 0.35, 0.4, 0.3), pad, {}, clean);
  const cv::Rect crop(120, 40, 400, 400);
  const std::vector<double> gains{0.2, 0.35, 0.5, 0.7, 1.0, 1.4, 2.0};
  const int tile = 150, label_h = 20;
  cv::Mat sheet(2 * (tile + label_h), static_cast<int>(gains.size()) * tile, CV_8UC3, cv::Scalar(255, 255, 255));
  Effects fx;
  for (std::size_t i = 0; i < gains.size(); ++i) {
    for (int row = 0; row < 2; ++row) {
      cv::Mat img = clean(crop).clone();
      Rng rng(7, i);
      if (row == 0) {
        old_model(img, gains[i], rng);
      } else {
        EffectParams p;
        p.illumination = gains[i];
        p.read_noise_dn = 3;
        p.shot_noise_dn = 4;
        fx.apply(p, img, rng);
      }
      cv::Mat small;
      cv::resize(img, small, cv::Size(tile, tile), 0, 0, cv::INTER_AREA);
      const int y0 = row * (tile + label_h);
      small.copyTo(sheet(cv::Rect(static_cast<int>(i) * tile, y0 + label_h, tile, tile)));
      const std::string label = fmt::format("{}{:.2g}x", row == 0 ? "old 8-bit gain " : "response ", gains[i]);
      cv::putText(sheet, label, cv::Point(static_cast<int>(i) * tile + 6, y0 + 16), cv::FONT_HERSHEY_SIMPLEX, 0.36,
                  cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    }
  }
  cv::imwrite((out / "illumination_strip.png").string(), sheet);

  const CameraResponse& r = CameraResponse::standard();
  io::Series curve{"T(E), standard response", {}, {}, "lines", "#1f77b4", 2.0};
  io::Series ident{"identity (the former 8-bit clip)", {}, {}, "lines", "#999999", 1.0};
  for (double E = 0; E <= 1000; E += 2) {
    curve.x.push_back(E);
    curve.y.push_back(r.to_output(E));
    ident.x.push_back(E);
    ident.y.push_back(std::min(E, 255.0));
  }
  io::Series pad_lv{"grey pad (128 at 1x)", {}, {}, "linespoints", "#444444", 1.5};
  io::Series mark_lv{"white marks (235 at 1x)", {}, {}, "linespoints", "#d62728", 1.5};
  io::Series pad_old{"pad, former model", {}, {}, "lines", "#aaaaaa", 1.0};
  io::Series mark_old{"marks, former model", {}, {}, "lines", "#f0a0a0", 1.0};
  for (double g = 0.2; g <= 2.0001; g += 0.05) {
    pad_lv.x.push_back(g);
    pad_lv.y.push_back(r.to_output(g * r.to_exposure(128)));
    mark_lv.x.push_back(g);
    mark_lv.y.push_back(r.to_output(g * r.to_exposure(235)));
    pad_old.x.push_back(g);
    pad_old.y.push_back(std::min(255.0, g * 128));
    mark_old.x.push_back(g);
    mark_old.y.push_back(std::min(255.0, g * 235));
  }
  io::Figure fig;
  fig.title = fmt::format("Camera response (estimate): knee {} DN, saturation {} linear DN", r.params().knee_dn,
                          r.params().saturation_dn);
  fig.columns = 1;
  fig.width_px = 900;
  fig.panels.push_back({"output vs exposure", "exposure E, linear DN", "output, DN", {curve, ident}, false});
  fig.panels.push_back({"levels vs global illumination", "illumination gain", "output, DN",
                        {pad_lv, mark_lv, pad_old, mark_old}, false});
  io::save_png(fig, out / "camera_response.png");
  std::cout << "wrote " << (out / "illumination_strip.png").string() << " and " << (out / "camera_response.png").string()
            << "\n";
  for (double g : gains)
    std::cout << fmt::format("gain {:4.2f}: pad {:6.1f} DN, marks {:6.1f} DN, contrast {:6.1f} DN\n", g,
                             r.to_output(g * r.to_exposure(128)), r.to_output(g * r.to_exposure(235)),
                             r.to_output(g * r.to_exposure(235)) - r.to_output(g * r.to_exposure(128)));
  return 0;
}
