#pragma once
// A dataset scenario: ranges from which each image's pose, scene and effects are drawn (uniformly),
// seeded per image. The tool reads it from YAML (apps/shipland/cmd_render.cpp, keys documented in
// docs/render.md); this is the checked, parsed form.
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "shipland/core/camera.hpp"
#include "shipland/core/helipad.hpp"
#include "shipland/render/frame.hpp"

namespace shipland::render {

/// A closed interval [lo, hi]; lo == hi is a fixed value.
struct Range {
  double lo = 0.0;
  double hi = 0.0;
  double sample(Rng& rng) const { return lo == hi ? lo : rng.uniform(lo, hi); }
  /// Integer uniform in [round(lo), round(hi)].
  int sample_int(Rng& rng) const;
  /// Throws InputError naming `name` unless min <= lo <= hi <= max.
  void check(const std::string& name, double min, double max) const;
};

struct ScenarioParams {
  std::string name = "default";
  CameraModel camera = CameraModel::paper_default();
  HelipadGeometry geometry;                ///< the heliport (size_m = S)
  // Pose of the camera relative to the heliport.
  Range distance_sizes{2.0, 8.0};          ///< camera to heliport centre, in helipad sizes
  Range tilt_deg{0.0, 45.0};               ///< optical axis to deck normal
  Range yaw_deg{-180.0, 180.0};            ///< deck turned about its normal
  double centre_offset_frac = 0.6;         ///< the centre lands anywhere within this fraction of the half image
  bool require_full_view = true;           ///< resample (up to 30 times) until the whole square is in view
  Range border_cut{0.0, 0.0};              ///< fraction of the square pushed out of the image (occlusion by the border)
  // The scene.
  SceneParams scene;                       ///< fixed parts; the ranges below override its counts
  Range decoys{0, 0};
  Range grey_regions{2, 2};
  Range wear{0, 0};
  Range dirt_blobs{0, 0};
  Range scratches{0, 0};
  Range shadows{0, 0};
  Range shadow_factor{0.45, 0.45};
  // Effects (neutral by default).
  Range illumination{1, 1};
  Range gradient{0, 0};
  Range glare_dn{0, 0};
  Range motion_blur_px{0, 0};
  Range defocus_sigma_px{0, 0};
  Range read_noise_dn{0, 0};
  Range shot_noise_dn{0, 0};
  Range jpeg_quality{0, 0};
  bool jpeg_codec = false;  ///< effects.jpeg_codec: OpenCV's real JPEG instead of the DCT model
  Range occlusion_fraction{0, 0};
  Range rain_streaks{0, 0};
  Range rain_opacity{0.35, 0.35};
  /// false: every image draws every effect from its range. true ("cycle"): image i applies only the
  /// i-th (mod n) of the effect groups whose range is not neutral, the others stay off, so a sheet
  /// of n images shows each effect alone at its strength.
  bool cycle_effects = false;

  void check() const;
  /// The spec of image `index` of a dataset with seed `seed`. Deterministic.
  FrameSpec sample(std::uint64_t seed, std::uint64_t index) const;
  /// The names of the effect groups that are on (not neutral), in cycle order.
  std::vector<std::string> active_groups() const;
};

/// The scene-level effects and decoys of a frame, merged with EffectParams::to_json(): the
/// `effects` object of truth.jsonl.
nlohmann::json frame_effects_json(const FrameSpec& spec, const FrameResult& result);

/// Pans the camera (rotation about its centre) so that the heliport centre appears at pixel `uv`.
Pose aim_centre_at(const CameraModel& camera, const Pose& T_C_D, const Vec2& uv);

}  // namespace shipland::render
