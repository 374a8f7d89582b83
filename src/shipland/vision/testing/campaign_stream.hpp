// The random views of the vision campaigns (tools/vision/detect_eval, robust_eval), shared with the
// tests that replay a campaign's stream to reach one of its frames: the same draws, in the same
// order, from the same Rng. Header-only, like truth_check.hpp.
#pragma once

#include <cstdint>
#include <numbers>

#include "shipland/core/random.hpp"
#include "shipland/render/frame.hpp"
#include "shipland/render/helipad_renderer.hpp"  // look_at_pad

namespace shipland::vision::testing {

/// A view of the pad at `dist_sizes` helipad sizes, tilt 0-45 deg, any azimuth and roll about the
/// optical axis, and the frame's seed (detect_eval's views).
inline render::FrameSpec random_view(Rng& rng, double dist_sizes) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  render::FrameSpec spec;
  spec.T_C_D = render::look_at_pad(dist_sizes * spec.geometry.size_m, rng.uniform(0, 45) * kDeg, rng.uniform(0, 2 * std::numbers::pi),
                                   rng.uniform(0, 2 * std::numbers::pi));
  spec.seed = rng.next_u64();
  return spec;
}

/// The same with the distance drawn in [lo_sizes, hi_sizes] within the same expression as the
/// angles (robust_eval's negatives): a stream of its own, not random_view(rng, uniform(lo, hi)).
inline render::FrameSpec random_view_in(Rng& rng, double lo_sizes, double hi_sizes) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  render::FrameSpec spec;
  spec.T_C_D = render::look_at_pad(rng.uniform(lo_sizes, hi_sizes) * spec.geometry.size_m, rng.uniform(0, 45) * kDeg,
                                   rng.uniform(0, 2 * std::numbers::pi), rng.uniform(0, 2 * std::numbers::pi));
  spec.seed = rng.next_u64();
  return spec;
}

/// A view at a distance drawn in [lo_sizes, hi_sizes] helipad sizes, then tilt 0-45 deg, azimuth and
/// roll, each drawn in that order (the illumination sweep's and its test's views: a stream of its
/// own, different from random_view_in's, whose draws are one call's arguments).
inline render::FrameSpec random_view_between(Rng& rng, double lo_sizes, double hi_sizes) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  render::FrameSpec spec;
  const double dist = rng.uniform(lo_sizes, hi_sizes);
  const double tilt = rng.uniform(0, 45) * kDeg;
  const double az = rng.uniform(0, 2 * std::numbers::pi);
  const double roll = rng.uniform(0, 2 * std::numbers::pi);
  spec.T_C_D = render::look_at_pad(dist * spec.geometry.size_m, tilt, az, roll);
  spec.seed = rng.next_u64();
  return spec;
}

/// What robust_eval's negatives put on their first decoy (where the heliport would be), as the
/// helipad has in its contamination and occlusion cases (`--negative-effect`).
enum class NegativeEffect { kNone, kContamination, kOcclusion, kShadows };  // lead: kShadows, 2 cast shadows (review12)

/// The next frame of robust_eval's negatives stream (Rng(seed, 99) for `--seed seed`): a view at
/// 2-10 sizes without the helipad, 1-4 decoys, the first under 6 dirt blobs or a 25% occluder, or
/// the scene under 2 cast shadows.
inline render::FrameSpec next_robust_eval_negative(Rng& rng, NegativeEffect effect) {
  render::FrameSpec spec = random_view_in(rng, 2.0, 10.0);
  spec.scene.helipad = false;
  spec.scene.decoys = 1 + static_cast<int>(rng.below(4));
  if (effect == NegativeEffect::kContamination) spec.scene.dirt_blobs = 6;
  if (effect == NegativeEffect::kOcclusion) spec.effects.occlusion_fraction = 0.25;
  if (effect == NegativeEffect::kShadows) spec.scene.shadows = 2;  // as robust_eval's shadows case
  return spec;
}

/// robust_eval's negative number `index` (from 0, as `--verbose` prints it) at `--seed seed`.
inline render::FrameSpec robust_eval_negative(std::uint64_t seed, int index, NegativeEffect effect) {
  Rng rng(seed, 99);
  render::FrameSpec spec;
  for (int n = 0; n <= index; ++n) spec = next_robust_eval_negative(rng, effect);
  return spec;
}

}  // namespace shipland::vision::testing
