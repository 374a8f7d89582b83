#pragma once
// Photometric and optical effects on a rendered frame, each with its parameter, all seeded. They are
// applied in the physical order: objects in front of the deck (occluders, rain drops on the lens
// path), scene lighting (global illumination, gradient, specular glare), optics (motion blur,
// defocus), the sensor (signal-dependent shot noise + read noise, 8-bit quantisation) and finally
// compression (JPEG). Hard shadows and contamination/wear are deck-plane layers (scene_builder.hpp)
// so they stay exact and move with the deck.
//
// Light. The rendered 8-bit values are the camera's output at illumination 1x; lighting, optics and
// sensor noise act on the linear exposure E = T^-1(value) (camera_response.hpp: identity up to the
// knee at 128 DN, a soft shoulder above it, saturation at 800 linear DN), and the response T maps the
// result back to 8 bits. So 0.2x..2x stays visible (at 2x the grey pad reads 198 DN, the marks 255)
// while a frame at 1x without effects is unchanged.
//
// Cost: all effects on a 640 x 480 frame about 2-5 ms on one core (bench/render_bench.cpp). No
// allocation per frame after warm-up except inside OpenCV's JPEG codec.
#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "shipland/core/camera.hpp"
#include "shipland/core/helipad.hpp"
#include "shipland/core/pose.hpp"
#include "shipland/core/random.hpp"
#include "shipland/render/camera_response.hpp"

namespace shipland::render {

/// One frame's effects. Each is off at its neutral value (the defaults).
struct EffectParams {
  double illumination = 1.0;         ///< global gain on the scene radiance, 0.2 .. 2 (1 = none)
  double gradient = 0.0;             ///< gain change from the image centre to its corner, relative (0 .. 1)
  double gradient_angle_rad = 0.0;   ///< direction of increasing light in the image (0 = toward +u)
  double glare_dn = 0.0;             ///< peak of a specular highlight added to the exposure, linear DN (0 .. 1000)
  double glare_sigma_frac = 0.12;    ///< highlight's Gaussian radius / image width
  Vec2 glare_centre_frac{0.5, 0.5};  ///< highlight centre in image fractions (u / W, v / H)
  double motion_blur_px = 0.0;       ///< length of the blur path during the exposure, px (0 .. 40)
  double motion_blur_angle_rad = 0.0;  ///< its direction in the image
  double defocus_sigma_px = 0.0;     ///< Gaussian defocus PSF sigma, px (0 .. 10)
  double read_noise_dn = 0.0;        ///< read noise sigma on the exposure, linear DN (= output DN below the knee)
  double shot_noise_dn = 0.0;        ///< shot noise sigma at exposure 128 linear DN; scales as sqrt(E / 128)
  int jpeg_quality = 0;              ///< 0 = none, else JPEG quality 1 .. 100
  double occlusion_fraction = 0.0;   ///< fraction of the heliport square to hide behind an object (0 .. 0.9)
  int rain_streaks = 0;              ///< number of rain streaks
  double rain_opacity = 0.35;        ///< streak opacity (0 .. 1)
  double rain_angle_rad = 0.2;       ///< streak direction from the image's vertical

  /// Throws InputError naming the parameter and its value.
  void check() const;
  /// The effects that are on, with their parameters (for truth.jsonl).
  nlohmann::json to_json() const;
};

/// Applies EffectParams to frames; holds the reusable buffers and a fixed table of normal deviates.
class Effects {
 public:
  Effects();

  /// Step 1: hides `params.occlusion_fraction` of the heliport square (measured on the same 64 x 64
  /// deck grid as GroundTruth) behind one object drawn over `image_bgr`: a straight-edged body, a
  /// round blob or a bar, chosen by `rng`; marks it in `occluder_mask` (CV_8UC1, 255 = hidden).
  /// Returns the fraction reached (0 if off or the pad is not in view).
  double occlude(const EffectParams& params, const CameraModel& camera, const Pose& T_C_D,
                 const HelipadGeometry& geometry, cv::Mat& image_bgr, cv::Mat& occluder_mask, Rng& rng);

  /// Step 2: rain, then in linear light illumination/gradient/glare, motion blur, defocus, noise,
  /// then the camera response (saturation, tone curve, 8-bit rounding), then JPEG.
  void apply(const EffectParams& params, cv::Mat& image_bgr, Rng& rng);

 private:
  void rain(const EffectParams& p, cv::Mat& img, Rng& rng);
  void to_exposure(const cv::Mat& img);
  void to_output(cv::Mat& img) const;
  void lighting(const EffectParams& p);
  void motion_blur(const EffectParams& p);
  void noise(const EffectParams& p, Rng& rng);
  void jpeg(const EffectParams& p, cv::Mat& img);

  CameraResponse response_ = CameraResponse::standard();
  cv::Mat lin_;    ///< the frame's exposure, linear DN (CV_32FC3)
  cv::Mat tmp_f_;
  std::vector<float> normal_table_;  ///< 2^18 N(0, 1) deviates from a fixed seed; rows start at random places
  cv::Mat tmp_;
  cv::Mat kernel_;
  cv::Mat streak_;
  std::vector<float> gx_, gy_, row_gain_;
  struct Tap {
    int dx, dy;
    float w;
  };
  std::vector<Tap> taps_;
  cv::Mat padded_f_;
  std::vector<unsigned char> jpeg_buf_;
  std::vector<Vec2> grid_in_;
  std::vector<double> key_;
  std::vector<cv::Point> poly_;
  cv::Mat scratch_;
};

}  // namespace shipland::render
