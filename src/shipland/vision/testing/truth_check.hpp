// Comparison of a detection with the render stage's ground truth, shared by the vision tests and the
// evaluation tools (header-only: the vision library itself does not depend on render).
#pragma once

#include <algorithm>
#include <cstddef>

#include "shipland/render/truth.hpp"
#include "shipland/vision/detector.hpp"

namespace shipland::vision::testing {

/// Largest error (px) of the square's four corners against the truth, allowing the 180-degree
/// relabelling of the H (corner k may be the truth's corner k + 2).
inline double corner_error_px(const Detection& d, const render::GroundTruth& t) {
  double e0 = 0, e1 = 0;
  for (std::size_t k = 0; k < 4; ++k) {
    e0 = std::max(e0, (d.corners_px[k] - t.corners_px[k]).norm());
    e1 = std::max(e1, (d.corners_px[k] - t.corners_px[(k + 2) % 4]).norm());
  }
  return std::min(e0, e1);
}

/// Mean side (px) of the true square in the image.
inline double side_px(const render::GroundTruth& t) {
  double s = 0;
  for (std::size_t k = 0; k < 4; ++k) s += 0.25 * (t.corners_px[k] - t.corners_px[(k + 1) % 4]).norm();
  return s;
}

}  // namespace shipland::vision::testing
