// The detector settings of each render look's helipad file (data/vision/helipads/), for the vision
// tests, which do not read YAML (header-only: the vision library does not depend on render). Kept
// equal to the files by cli_test's CliDetect.TheLooksSettingsAreThoseOfTheirHelipadFiles; the
// evaluation tools read the files themselves (robust_eval --look).
#pragma once

#include <string>

#include "shipland/render/scene.hpp"
#include "shipland/vision/params.hpp"

namespace shipland::vision::testing {

/// The helipad file of a look: canonical.yaml, printed_dark.yaml (dark marks on a light ground) or
/// helideck_green.yaml (a green pad).
inline const char* helipad_file_of(const render::HelipadLook& look) {
  if (look.h.luma() < look.pad.luma()) return "printed_dark.yaml";
  if (look.pad.g > 1.5 * look.pad.r) return "helideck_green.yaml";
  return "canonical.yaml";
}

/// The default parameters with the look's helipad file's detector settings (polarity, zone colour
/// and fill, ring contrast ratio, the pad's colour model, the pad's level by the border); the geometry stays the canonical one, as the looks render it.
inline DetectorParams params_for(const render::HelipadLook& look) {
  DetectorParams p;
  const std::string file = helipad_file_of(look);
  if (file == "printed_dark.yaml") {
    p.polarity = Polarity::kDarkMarks;
    p.verify_ring_contrast_ratio = 0.5;  // the file's ring_contrast_ratio
    p.square_pad_by_border = true;       // the file's pad_level_by_border: true
    p.square_edge_bias_anisotropic = true;  // the file's square_blur_share: true
    p.square_border_max_minority = 0.2;  // the file's pad_level_border_max_minority
    p.verify_notch_paint_robust = false;  // the file's notch_paint_every_robust_pose: false
  } else if (file == "helideck_green.yaml") {
    p.zone_hsv = {90, 190, 0.25, 1.0, 0.06, 0.9};
    p.zone_fill_convex = true;  // the file's zone_fill: convex_hull
    p.pad_colour_covered = true;  // the file's pad_colour_model: true
  }
  return p;
}

}  // namespace shipland::vision::testing
