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
// Cost: see docs/render.md "Speed" (bench/render_bench.cpp). The linear-light part streams the
// frame row by row through a few rows of float exposure. No allocation per frame after warm-up
// except with jpeg_codec (OpenCV's codec).
#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "shipland/core/camera.hpp"
#include "shipland/core/helipad.hpp"
#include "shipland/core/pose.hpp"
#include "shipland/core/random.hpp"
#include "shipland/render/camera_response.hpp"
#include "shipland/render/jpeg_model.hpp"
#include "shipland/render/simd.hpp"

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
  bool jpeg_codec = false;           ///< true: OpenCV's real encoder + decoder; false: the DCT model (jpeg_model.hpp)
  double occlusion_fraction = 0.0;   ///< fraction of the heliport square to hide behind an object (0 .. 0.9)
  int rain_streaks = 0;              ///< number of rain streaks
  double rain_opacity = 0.35;        ///< streak opacity (0 .. 1)
  double rain_angle_rad = 0.2;       ///< streak direction from the image's vertical

  /// Throws InputError naming the parameter and its value.
  void check() const;
  /// The effects that are on, with their parameters (for truth.jsonl).
  nlohmann::json to_json() const;
};

struct EffectsKernels;  // the per-row kernels (effects.cpp)

/// Applies EffectParams to frames; holds the reusable buffers and a fixed table of normal deviates.
class Effects {
 public:
  /// `wide_vectors`: run the AVX2 builds of the per-row kernels when the CPU has AVX2 (the same
  /// image bit for bit, about twice as fast); false: the x86-64 baseline builds (for tests).
  explicit Effects(bool wide_vectors = true);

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
  void prepare_lighting(const EffectParams& p, int W, int H);
  void expose_row(const std::uint8_t* in, float* e, int n, int y) const;
  void noise_row(float* e, int n, std::size_t k, float r2, float k2) const;
  void output_row(const float* e, std::uint8_t* out, int n) const;
  void prepare_motion_blur(const EffectParams& p);
  void prepare_defocus(const EffectParams& p);
  void optics_pass(const EffectParams& p, cv::Mat& img, Rng& rng, bool noisy);
  void jpeg(const EffectParams& p, cv::Mat& img);

  const EffectsKernels* kernels_;
  CameraResponse response_ = CameraResponse::standard();
  std::vector<float> normal_table_;  ///< 2^18 N(0, 1) deviates from a fixed seed; rows start at random places
  cv::Mat tmp_;
  cv::Mat kernel_;  ///< motion-blur PSF
  cv::Mat streak_;
  std::vector<float> col_gain_, glare_col_, row_gain_, glare_row_;  ///< lighting: per column (x 3 channels), per row
  std::vector<float> row_;  ///< one row of exposure, ready for the noise and the response
  std::vector<float> ring_e_;  ///< the last rows of exposure (linear DN), each with a replicated margin
  std::vector<float> ring_b_;  ///< the last rows of motion-blurred exposure (when defocus follows)
  std::vector<float> vrow_;    ///< one row after the vertical defocus pass, with a margin
  std::vector<const float*> ptrs_;  ///< per tap: its source row, shifted by the tap's column offset
  std::vector<float> gauss_;  ///< defocus kernel
  struct Tap {
    int dx, dy;
    float w;
  };
  std::vector<Tap> taps_;
  std::vector<float> tap_w_;  ///< the taps' weights
  std::vector<unsigned char> jpeg_buf_;
  JpegModel jpeg_model_;
  std::vector<Vec2> grid_in_;
  std::vector<double> key_;
  std::vector<cv::Point> poly_;
  cv::Mat scratch_;
};

}  // namespace shipland::render
