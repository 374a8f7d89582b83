// Comparison of a detection with the render stage's ground truth, shared by the vision tests and the
// evaluation tools (header-only: the vision library itself does not depend on render).
#pragma once

#include <algorithm>
#include <cstddef>
#include <numbers>

#include "shipland/core/pose.hpp"
#include "shipland/render/truth.hpp"
#include "shipland/vision/detector.hpp"
#include "shipland/vision/reconstruction.hpp"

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

/// The rotation error (deg) of a detection against the truth, modulo the H's 180-degree symmetry.
inline double angle_error_deg(const Detection& d, const render::GroundTruth& t) {
  const Pose alt = rotated_180_about_deck_z(d.T_C_D);
  return std::min(pose_difference(d.T_C_D, t.T_C_D).rotation_rad, pose_difference(alt, t.T_C_D).rotation_rad) * 180.0 / std::numbers::pi;
}

}  // namespace shipland::vision::testing
