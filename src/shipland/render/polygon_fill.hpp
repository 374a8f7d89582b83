#pragma once
// Exact anti-aliased filling of polygons given in image pixels, for what is drawn over the deck in
// image space (the hangar's faces; any occluding object). Each pixel's coverage is the exact area of
// its square [u - 1/2, u + 1/2] x [v - 1/2, v + 1/2] (OpenCV convention) inside the polygon: every
// edge adds, to the cells it crosses in each row, its signed height there times the share of the
// cell to its right (and the rest to the next cell); a running sum along the row then gives the
// covered area (the winding number integrated over the pixel). Exact for any simple polygon of
// either orientation, convex or not, wherever it lies (vertices far outside the image are fine);
// overlapping parts of a self-intersecting polygon count once (coverage is clamped to 1).
//
// The colour is mixed by coverage: v <- v + c (colour - v), rounded to 8 bits. No allocation per
// call once the buffer has grown to the image's size (one row of doubles per image row).
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "shipland/core/camera.hpp"
#include "shipland/render/scene.hpp"

namespace shipland::render {

class PolygonFiller {
 public:
  /// Fills the polygon of `n` vertices `pts_px` (image pixels, closed implicitly) into `image_bgr`
  /// (CV_8UC3, if not null) with `colour` mixed by coverage, and writes `mask_value` into `mask`
  /// (CV_8UC1, if not null) where the coverage is at least 1/2 (for a straight edge: where the
  /// pixel's centre is inside). Both must have the same size. Returns the polygon's area inside
  /// the image, px^2 (the sum of the coverages).
  double fill(const Vec2* pts_px, int n, const Rgb& colour, cv::Mat* image_bgr, cv::Mat* mask,
              std::uint8_t mask_value = 255);

 private:
  void add_edge(Vec2 a, Vec2 b);
  int W_ = 0, H_ = 0;
  std::vector<double> acc_;  ///< (W + 2) per row; all zero between calls
};

}  // namespace shipland::render
