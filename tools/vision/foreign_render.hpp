#pragma once
// A second image generator for the vision tests, independent of the render stage (issue 5: "it
// will be measured on images that do not come from this renderer ... build for the real world").
// Nothing of src/shipland/render is used for the image: the helipad of spec/helipad.md is painted
// once per frame into a high-resolution texture with OpenCV's anti-aliased polygons (not the
// render stage's exact coverage), the coverage masks are filled at 4x resolution and area-reduced (so the edges are where
// the geometry puts them, to 1/8 texel), the texture is area-reduced to a level near the image's scale
// and mapped into the image by cv::warpPerspective (bilinear), and the camera is another model:
// display values -> linear by a gamma, illumination gain, vignetting, a colour cast, motion blur,
// shot and read noise in linear light, back through another gamma (not the render stage's knee +
// Reinhard shoulder), 8-bit quantisation and JPEG. The look departs from the canonical colours:
// a yellowish, worn H, a darker ring, a tinted pad, a textured deck.
//
// Frames: ForeignRenderer::render(pose, look, camera effects, rng). Deck frame D as in
// spec/conventions.md (x forward, y starboard, z down into the deck; the H's bars along x); the
// truth is the pose itself.
#include <array>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "shipland/core/camera.hpp"
#include "shipland/core/helipad.hpp"
#include "shipland/core/pose.hpp"
#include "shipland/core/random.hpp"

namespace shipland::foreign {

/// Colours (display values 0..255, B, G, R) and wear of the painted helipad.
struct ForeignLook {
  cv::Scalar deck_bgr{92, 98, 96};      ///< deck paint around the pad
  cv::Scalar pad_bgr{128, 128, 128};    ///< the heliport square's ground
  cv::Scalar ring_bgr{235, 235, 235};   ///< the ring
  cv::Scalar h_bgr{235, 235, 235};      ///< the H
  double wear = 0.0;                    ///< 0..1: the marks fade toward the pad in blotches (up to this fraction)
  double deck_texture = 0.0;            ///< 0..1: relative amplitude of the deck's low-frequency brightness variation
  /// The canonical colours of spec/helipad.md (grey pad 128, white marks 235), no wear.
  static ForeignLook canonical() { return {}; }
  /// A seeded "real" look: pad 105-150 with a tint of up to 6 DN per channel, the H yellowish
  /// (blue 10-45 DN below its red), marks 200-240, the ring 0.8-1 of the H's brightness, wear 0-0.35,
  /// deck 70-120 with texture 0-0.15.
  static ForeignLook random(Rng& rng);
};

/// The camera of the foreign frames (all in display units 0..255 unless said).
struct ForeignCamera {
  double gamma = 1.0;               ///< display -> linear exponent (1 = linear camera); the output uses 1 / gamma
  double gain = 1.0;                ///< illumination gain in linear light
  double vignetting = 0.0;          ///< relative fall-off at the image corners (linear light), 0..0.6
  std::array<double, 3> cast{1, 1, 1};  ///< per-channel gains B, G, R (white balance error)
  double motion_blur_px = 0.0;      ///< length of a linear motion blur, px
  double motion_blur_angle_rad = 0.0;
  double read_noise_dn = 0.0;       ///< Gaussian read noise, sigma in output DN at mid-grey
  double shot_noise_dn = 0.0;       ///< shot noise sigma at mid-grey (scales with sqrt of the signal)
  int jpeg_quality = 0;             ///< 0 = no JPEG, else 1..100
  /// A seeded "real" camera: gamma 1.8-2.4, gain 0.6-1.5, vignetting 0-0.35, cast 0.9-1.1 per
  /// channel, blur 0-2 px, read noise 1-3 DN, shot noise 1-4 DN, JPEG quality 70-95.
  static ForeignCamera random(Rng& rng);
};

/// Hard effects of the foreign frames, made without the render stage's effects (effects.hpp) and
/// unlike them, so that the robust pass is measured on damage it was not developed on:
/// - an object in front of the deck (image space, before the camera: its gain, noise and JPEG
///   apply): an irregular blob (a star-shaped polygon with random harmonics) or a rod across the
///   pad, a flat or shaded colour from dark to bright or saturated, its edge defocused;
/// - stains painted on the deck (texture space, before the warp): oil, rubber and grime marks,
///   irregular polygons, dark and partly transparent, anywhere on the square;
/// - a cast shadow (linear light, after the warp): a straight edge or a band (a rail, a mast)
///   across the pad with a penumbra, the shadowed light 0.25-0.6 of the lit.
struct ForeignEffects {
  double occlusion_fraction = 0.0;  ///< fraction of the square's image area hidden by the object, 0 (none) .. 0.6
  int stains = 0;                   ///< number of stains on the pad, 0 .. 20
  bool shadow = false;              ///< a cast shadow across the pad
};

/// What render() did with the effects (for the tests and the campaign's diagnostics).
struct ForeignEffectsReport {
  double occlusion_reached = 0.0;   ///< fraction of the square's image area the object hides (its hard mask)
  double h_hidden = 0.0;            ///< fraction of the H's image area under the object (its coverage >= 0.5)
  bool occluder_is_rod = false;
};

class ForeignRenderer {
 public:
  /// `texture_px`: the texture's side (it spans +-2 helipad sizes around the pad centre).
  ForeignRenderer(const CameraModel& camera, const HelipadGeometry& geometry, int texture_px = 2048);
  /// Renders the pad at `T_C_D` into `bgr` (camera size, CV_8UC3); noise draws from `rng`.
  void render(const Pose& T_C_D, const ForeignLook& look, const ForeignCamera& cam, Rng& rng, cv::Mat& bgr);
  /// The same with hard effects; without any (the default ForeignEffects) it draws from `rng` and
  /// renders exactly as the overload above. Throws InputError for effects out of their domain.
  ForeignEffectsReport render(const Pose& T_C_D, const ForeignLook& look, const ForeignCamera& cam, const ForeignEffects& effects, Rng& rng,
                              cv::Mat& bgr);
  /// The square's corners in pixels (deck order of core/helipad.hpp) at T_C_D.
  std::array<Vec2, 4> square_corners_px(const Pose& T_C_D) const;

 private:
  void paint(const ForeignLook& look, int stains, Rng& rng);
  void paint_stains(int stains, Rng& rng);  // onto texture_, before its levels
  // The object in front: composited into `display` (CV_32FC3), its coverage in `alpha` (CV_32F);
  // returns the fraction of the square's image area its hard mask hides.
  double occlude(const std::array<Vec2, 4>& square_px, double fraction, Rng& rng, cv::Mat& display, cv::Mat& alpha, bool& rod);
  // The fraction of the H's image area (the polygon of its 12 corners at T_C_D) under `hidden`.
  double h_fraction_under(const Pose& T_C_D, const cv::Mat& hidden) const;
  CameraModel camera_;
  HelipadGeometry geometry_;
  int texture_px_;
  double px_per_m_;
  cv::Mat mask_square_, mask_ring_, mask_h_;  // CV_32F coverage 0..1 at texture resolution (fixed)
  cv::Mat texture_;                          // CV_32FC3 display values of the current look
  std::vector<cv::Mat> levels_;              // texture_ and its area reductions by 2, 4, 8, ...
  ForeignLook last_look_;
  bool painted_deterministic_ = false;       // levels_ hold last_look_, which has no random parts
};

/// A pose of the paper's range: distance uniform in [min_sizes, max_sizes] helipad sizes, tilt
/// 0-max_tilt_deg, any azimuth and roll, the pad centre off the principal point by up to
/// `offset_frac` of the half-image; redrawn until the square's corners are 2 px inside the image.
Pose sample_pose(Rng& rng, const CameraModel& camera, const HelipadGeometry& geometry, double min_sizes, double max_sizes,
                 double max_tilt_deg, double offset_frac);

}  // namespace shipland::foreign
