#include "shipland/render/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "shipland/core/error.hpp"
#include "shipland/render/helipad_renderer.hpp"

namespace shipland::render {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
bool neutral(const Range& r, double off) { return r.lo == off && r.hi == off; }
}  // namespace

int Range::sample_int(Rng& rng) const {
  const auto a = static_cast<std::int64_t>(std::lround(lo)), b = static_cast<std::int64_t>(std::lround(hi));
  if (b <= a) return static_cast<int>(a);
  return static_cast<int>(a + static_cast<std::int64_t>(rng.below(static_cast<std::uint64_t>(b - a + 1))));
}

void Range::check(const std::string& name, double min, double max) const {
  if (!(std::isfinite(lo) && std::isfinite(hi) && lo <= hi && lo >= min && hi <= max))
    throw InputError(fmt::format("{} = [{}, {}]: expected {} <= low <= high <= {}", name, lo, hi, min, max));
}

void ScenarioParams::check() const {
  camera.check();
  geometry.check();
  scene.check();
  distance_sizes.check("pose.distance_sizes", 0.3, 1e4);
  tilt_deg.check("pose.tilt_deg", 0.0, 80.0);
  yaw_deg.check("pose.yaw_deg", -360.0, 360.0);
  if (!(centre_offset_frac >= 0.0 && centre_offset_frac <= 1.0))
    throw InputError(fmt::format("pose.centre_offset_frac = {}: expected 0 .. 1", centre_offset_frac));
  border_cut.check("pose.border_cut", 0.0, 0.9);
  decoys.check("scene.decoys", 0, 200);
  grey_regions.check("scene.grey_regions", 0, 200);
  wear.check("scene.wear", 0, 1);
  dirt_blobs.check("scene.dirt_blobs", 0, 200);
  scratches.check("scene.scratches", 0, 200);
  shadows.check("scene.shadows", 0, 20);
  shadow_factor.check("scene.shadow_factor", 0, 1);
  illumination.check("effects.illumination", 0.05, 5.0);
  gradient.check("effects.gradient", 0, 1);
  glare_dn.check("effects.glare_dn", 0, 1000);
  motion_blur_px.check("effects.motion_blur_px", 0, 60);
  defocus_sigma_px.check("effects.defocus_sigma_px", 0, 15);
  read_noise_dn.check("effects.read_noise_dn", 0, 100);
  shot_noise_dn.check("effects.shot_noise_dn", 0, 100);
  jpeg_quality.check("effects.jpeg_quality", 0, 100);
  occlusion_fraction.check("effects.occlusion_fraction", 0, 0.9);
  rain_streaks.check("effects.rain_streaks", 0, 5000);
  rain_opacity.check("effects.rain_opacity", 0, 1);
  if (!scene.helipad && (!neutral(occlusion_fraction, 0) || !neutral(border_cut, 0)))
    throw InputError("scenario without helipad (scene.helipad: false): occlusion_fraction and border_cut need a helipad");
}

std::vector<std::string> ScenarioParams::active_groups() const {
  std::vector<std::string> g;
  if (!neutral(illumination, 1.0)) g.push_back("illumination");
  if (!neutral(gradient, 0)) g.push_back("gradient");
  if (shadows.hi > 0) g.push_back("shadows");
  if (!neutral(glare_dn, 0)) g.push_back("glare");
  if (!neutral(read_noise_dn, 0) || !neutral(shot_noise_dn, 0)) g.push_back("noise");
  if (!neutral(motion_blur_px, 0)) g.push_back("motion_blur");
  if (!neutral(defocus_sigma_px, 0)) g.push_back("defocus");
  if (!neutral(jpeg_quality, 0)) g.push_back("jpeg");
  if (!neutral(occlusion_fraction, 0)) g.push_back("occlusion");
  if (!neutral(border_cut, 0)) g.push_back("border_cut");
  if (wear.hi > 0 || dirt_blobs.hi > 0 || scratches.hi > 0) g.push_back("contamination");
  if (rain_streaks.hi > 0) g.push_back("rain");
  return g;
}

Pose aim_centre_at(const CameraModel& camera, const Pose& T_C_D, const Vec2& uv) {
  const Vec3 c = T_C_D.t.normalized();
  const Vec3 r = camera.ray_from_pixel(uv);
  const Vec3 axis = c.cross(r);
  const double s = axis.norm(), cosang = std::clamp(c.dot(r), -1.0, 1.0);
  if (s < 1e-15) return T_C_D;
  const Mat3 R_pan = so3_exp(axis / s * std::atan2(s, cosang));
  return {R_pan * T_C_D.R, R_pan * T_C_D.t};
}

FrameSpec ScenarioParams::sample(std::uint64_t seed, std::uint64_t index) const {
  Rng rng(seed, 1000 + index);
  FrameSpec f;
  f.seed = splitmix64(seed ^ splitmix64(index + 0x51));
  f.geometry = geometry;
  f.scene = scene;
  const auto groups = active_groups();
  const std::string only = cycle_effects && !groups.empty() ? groups[index % groups.size()] : std::string();
  const auto on = [&](const char* g) { return !cycle_effects || only == g; };

  // Pose: aim at the centre from the sampled distance and tilt, turn the deck, then move the
  // centre in the image (or out of it, for border cuts).
  const double S = geometry.size_m;
  const double cut = on("border_cut") ? border_cut.sample(rng) : 0.0;
  f.border_cut = cut;
  const Vec2 pp(camera.cx_px, camera.cy_px);
  double offset = centre_offset_frac;
  for (int attempt = 0; attempt < 30; ++attempt, offset *= 0.8) {
    const Pose aimed = look_at_pad(distance_sizes.sample(rng) * S, tilt_deg.sample(rng) * kDeg,
                                   rng.uniform(-std::numbers::pi, std::numbers::pi)) *
                       Pose{rot_z(yaw_deg.sample(rng) * kDeg), Vec3::Zero()};
    if (cut > 0.0) {
      // Slide the centre toward a random direction until 1 - cut of the square is in view.
      const double a = rng.uniform(-std::numbers::pi, std::numbers::pi);
      const Vec2 dir(std::cos(a), std::sin(a));
      double lo = 0.0, hi = 1.5 * std::hypot(camera.width_px, camera.height_px);
      for (int it = 0; it < 30; ++it) {
        const double mid = 0.5 * (lo + hi);
        const double vis = helipad_truth(camera, aim_centre_at(camera, aimed, pp + mid * dir), geometry).visible_fraction;
        (vis > 1.0 - cut ? lo : hi) = mid;
      }
      f.T_C_D = aim_centre_at(camera, aimed, pp + lo * dir);
      break;
    }
    const Vec2 uv = pp + Vec2(rng.uniform(-1, 1) * offset * 0.5 * camera.width_px,
                              rng.uniform(-1, 1) * offset * 0.5 * camera.height_px);
    f.T_C_D = aim_centre_at(camera, aimed, uv);
    // Panning the camera changes the tilt a little: keep the final tilt inside its range.
    const GroundTruth t = helipad_truth(camera, f.T_C_D, geometry);
    if (attempt < 29 && (t.tilt_deg() < tilt_deg.lo - 1e-9 || t.tilt_deg() > tilt_deg.hi + 1e-9)) continue;
    if (!require_full_view || !scene.helipad || t.all_corners_in_image(camera, 1.0)) break;
  }

  // Scene counts and scene-level effects.
  f.scene.decoys = decoys.sample_int(rng);
  f.scene.grey_regions = grey_regions.sample_int(rng);
  const bool contamination = on("contamination");
  f.scene.wear = contamination ? wear.sample(rng) : 0.0;
  f.scene.dirt_blobs = contamination ? dirt_blobs.sample_int(rng) : 0;
  f.scene.scratches = contamination ? scratches.sample_int(rng) : 0;
  f.scene.shadows = on("shadows") ? shadows.sample_int(rng) : 0;
  f.scene.shadow_factor = shadow_factor.sample(rng);

  // Image effects, with random directions and positions.
  EffectParams& e = f.effects;
  if (on("illumination")) e.illumination = illumination.sample(rng);
  if (on("gradient")) {
    e.gradient = gradient.sample(rng);
    e.gradient_angle_rad = rng.uniform(-std::numbers::pi, std::numbers::pi);
  }
  if (on("glare")) {
    e.glare_dn = glare_dn.sample(rng);
    e.glare_centre_frac = Vec2(rng.uniform(0.2, 0.8), rng.uniform(0.2, 0.8));
    e.glare_sigma_frac = rng.uniform(0.06, 0.16);
  }
  if (on("noise")) {
    e.read_noise_dn = read_noise_dn.sample(rng);
    e.shot_noise_dn = shot_noise_dn.sample(rng);
  }
  if (on("motion_blur")) {
    e.motion_blur_px = motion_blur_px.sample(rng);
    e.motion_blur_angle_rad = rng.uniform(-std::numbers::pi, std::numbers::pi);
  }
  if (on("defocus")) e.defocus_sigma_px = defocus_sigma_px.sample(rng);
  if (on("jpeg")) e.jpeg_quality = jpeg_quality.sample_int(rng);
  e.jpeg_codec = jpeg_codec;
  if (on("occlusion")) e.occlusion_fraction = occlusion_fraction.sample(rng);
  if (on("rain")) {
    e.rain_streaks = rain_streaks.sample_int(rng);
    e.rain_opacity = rain_opacity.sample(rng);
    e.rain_angle_rad = rng.uniform(-0.4, 0.4);
  }
  return f;
}

nlohmann::json frame_effects_json(const FrameSpec& spec, const FrameResult& result) {
  nlohmann::json j = spec.effects.to_json();
  const auto& s = spec.scene;
  if (s.wear > 0.0 || s.dirt_blobs > 0 || s.scratches > 0)
    j["contamination"] = {{"wear", s.wear}, {"dirt_blobs", s.dirt_blobs}, {"scratches", s.scratches},
                          {"dirt_size_sizes", s.dirt_size_sizes}};
  if (s.shadows > 0) j["shadows"] = {{"count", s.shadows}, {"factor", s.shadow_factor}};
  if (spec.border_cut > 0.0) j["border_cut"] = {{"target_fraction", spec.border_cut}};
  if (spec.effects.occlusion_fraction > 0.0) j["occlusion"]["reached_fraction"] = result.occlusion_reached;
  if (!result.decoys.empty()) j["decoys"] = result.decoys;
  return j;
}

}  // namespace shipland::render
