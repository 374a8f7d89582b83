#pragma once
// One complete rendered frame: the scene around the heliport (scene_builder.hpp), the hangar and an
// occluder drawn over it, the ground truth, then the photometric and optical effects (effects.hpp).
// This is what `shipland render` writes for every image; tests and tools can call it directly.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "shipland/core/camera.hpp"
#include "shipland/core/helipad.hpp"
#include "shipland/core/pose.hpp"
#include "shipland/render/effects.hpp"
#include "shipland/render/rasterizer.hpp"
#include "shipland/render/scene_builder.hpp"
#include "shipland/render/truth.hpp"

namespace shipland::render {

struct FrameSpec {
  Pose T_C_D;                 ///< camera from deck
  HelipadGeometry geometry;   ///< the heliport (its size S is the unit of the scene's sizes)
  SceneParams scene;          ///< what lies around it (scene.helipad = false: a negative)
  EffectParams effects;       ///< photometric and optical effects
  std::uint64_t seed = 1;     ///< placements (stream 1) and effect randomness (stream 2) of this frame
  double border_cut = 0.0;    ///< for the record: the fraction of the square the pose put out of view on purpose
  std::uint64_t scene_seed = 0;  ///< if non-zero, the scene's placements use this instead of `seed` (sequences)
};

struct FrameResult {
  GroundTruth truth;
  std::vector<std::string> decoys;   ///< kinds of the decoys placed
  double occlusion_reached = 0.0;    ///< fraction hidden by the occluder effect alone
  RasterStats raster;
};

class FrameRenderer {
 public:
  explicit FrameRenderer(const CameraModel& camera);
  const CameraModel& camera() const { return raster_.camera(); }

  /// Renders `spec` into `image_bgr` (CV_8UC3; buffers reused across calls). Same spec, same image,
  /// bit for bit. Throws InputError for invalid parameters.
  /// With `reuse_scene`, the scene built by the previous call is kept (a sequence: same deck, new
  /// pose), so nothing is allocated per frame.
  FrameResult render(const FrameSpec& spec, cv::Mat& image_bgr, bool reuse_scene = false);
  /// The same into `result`, reusing its buffers (no allocation per frame after warm-up, except
  /// inside OpenCV's fillPoly for the hangar and the occluder).
  void render(const FrameSpec& spec, cv::Mat& image_bgr, FrameResult& result, bool reuse_scene = false);
  /// Pixels hidden by the hangar or an occluder in the last frame (CV_8UC1, 255 = hidden).
  const cv::Mat& occluder_mask() const { return mask_; }

 private:
  Rasterizer raster_;
  Effects effects_;
  BuiltScene scene_;
  bool have_scene_ = false;
  cv::Mat mask_;
};

/// The truth.jsonl record of spec/conventions.md "Rendered ground truth": source, position_m and
/// quaternion_wxyz (T_C_D), corners_px, h_corners_px, size_m, distance_sizes, tilt_deg,
/// visible_fraction, occluded_fraction, positive, effects. NaN pixels are written as null.
nlohmann::ordered_json truth_record(const std::string& source, const GroundTruth& truth, const nlohmann::json& effects);

}  // namespace shipland::render
