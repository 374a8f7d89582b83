#include "shipland/render/frame.hpp"

#include <cmath>
#include <cstring>

namespace shipland::render {

FrameRenderer::FrameRenderer(const CameraModel& camera) : raster_(camera) {}

FrameResult FrameRenderer::render(const FrameSpec& spec, cv::Mat& image, bool reuse_scene) {
  FrameResult r;
  render(spec, image, r, reuse_scene);
  return r;
}

void FrameRenderer::render(const FrameSpec& spec, cv::Mat& image, FrameResult& r, bool reuse_scene) {
  spec.effects.check();
  Rng scene_rng(spec.scene_seed != 0 ? spec.scene_seed : spec.seed, 1), effect_rng(spec.seed, 2);
  if (!reuse_scene || !have_scene_) build_scene(spec.scene, spec.geometry, scene_rng, scene_);
  have_scene_ = true;
  r.decoys.assign(scene_.decoys.begin(), scene_.decoys.end());
  r.occlusion_reached = 0.0;
  r.raster = raster_.render(spec.T_C_D, scene_.deck, image);
  mask_.create(image.size(), CV_8UC1);
  for (int y = 0; y < mask_.rows; ++y) std::memset(mask_.ptr<std::uint8_t>(y), 0, static_cast<std::size_t>(mask_.cols));
  draw_boxes(camera(), spec.T_C_D, scene_.boxes, image, &mask_);
  if (spec.scene.helipad)
    r.occlusion_reached = effects_.occlude(spec.effects, camera(), spec.T_C_D, spec.geometry, image, mask_, effect_rng);
  r.truth = helipad_truth(camera(), spec.T_C_D, spec.geometry, &mask_, spec.scene.helipad);
  effects_.apply(spec.effects, image, effect_rng);
}

namespace {
nlohmann::ordered_json px(const Vec2& p) {
  if (!std::isfinite(p.x()) || !std::isfinite(p.y())) return nullptr;
  return nlohmann::ordered_json::array({p.x(), p.y()});
}
}  // namespace

nlohmann::ordered_json truth_record(const std::string& source, const GroundTruth& t, const nlohmann::json& effects) {
  nlohmann::ordered_json j;
  j["source"] = source;
  j["position_m"] = {t.T_C_D.t.x(), t.T_C_D.t.y(), t.T_C_D.t.z()};
  const Quat q = t.T_C_D.quaternion();
  j["quaternion_wxyz"] = {q.w(), q.x(), q.y(), q.z()};
  j["corners_px"] = nlohmann::ordered_json::array();
  for (const auto& c : t.corners_px) j["corners_px"].push_back(px(c));
  j["h_corners_px"] = nlohmann::ordered_json::array();
  for (const auto& c : t.h_corners_px) j["h_corners_px"].push_back(px(c));
  j["size_m"] = t.size_m;
  j["distance_sizes"] = t.distance_sizes;
  j["tilt_deg"] = t.tilt_deg();
  j["visible_fraction"] = t.visible_fraction;
  j["occluded_fraction"] = t.occluded_fraction;
  j["positive"] = t.positive;
  j["effects"] = effects.is_null() ? nlohmann::ordered_json::object() : nlohmann::ordered_json(effects);
  return j;
}

}  // namespace shipland::render
