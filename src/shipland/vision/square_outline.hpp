// vsquare (issue 5, robustness): the heliport square's outline as a quadrilateral, for the robust
// pass's square-outline hypothesis (robust.cpp square_hypothesis). Private to the vision stage.
//
// The outline of the pad's blob (the grey square with its marks, against the darker deck) is a
// closed pixel chain. Dirt lies inside it and leaves it whole; an occluder may cut a corner (a 5 or
// 6 sided outline) or a strip, and the image border may cut the pad. The chain is simplified by
// Douglas-Peucker, a total-least-squares line is fitted to the inner part of each run between two
// vertices, and the 4 runs (in the chain's cyclic order, none on the image border) whose lines
// make a convex quadrilateral that the runs lie on, with the most chain length on its sides, give
// the quad; a missing corner is the intersection of its two sides' lines.
#pragma once

#include <array>
#include <vector>

#include <opencv2/core.hpp>

#include "shipland/core/camera.hpp"
#include "shipland/vision/square_edges.hpp"

namespace shipland::vision::detail {

constexpr int kMergePieces = 4;    ///< vocc: outlines per reading whose pairs' hulls are tried (robust.cpp square_hypothesis)
constexpr int kMergeReadings = 3;  ///< vocc: the pad's mask and its two bands
/// vocc: hulls of two pieces formed per frame at most (6 pairs of 4 pieces x 3 readings).
constexpr int kMaxMergedHulls = kMergePieces * (kMergePieces - 1) / 2 * kMergeReadings;

/// Reused buffers of quad_from_outline (grown, never shrunk: no allocation once warmed up).
struct OutlineScratch {
  std::vector<cv::Point> chain;     // the outline, one point per pixel step
  std::vector<unsigned char> keep;  // Douglas-Peucker vertex flags, per chain point
  std::vector<Vec2> run;            // one run's points for its line fit
  std::vector<cv::Point> pts;       // vocc: convex_hull_of_two's points, sorted
  std::vector<cv::Point> hull;      // vocc: its result
  /// vocc3: each reading's kMergePieces largest outlines' own hulls (convex_hull_of_one), kept
  /// from its trace for the merge stage, with the outlines' areas (px^2) and the hulls' areas.
  std::array<std::vector<cv::Point>, kMergePieces * kMergeReadings> piece_hull;
  std::array<double, kMergePieces * kMergeReadings> piece_area{}, piece_hull_area{};
  std::array<int, kMergeReadings> n_pieces{};
  EdgeScratch edges;  ///< vocc8: edge_lines' buffers (square_edges.hpp)
};

/// Limits of the quad fit (all lengths in the outline's pixels).
struct OutlineLimits {
  double dp_epsilon_frac = 0.01;    ///< Douglas-Peucker tolerance, fraction of the perimeter (>= dp_epsilon_min_px)
  double dp_epsilon_min_px = 1.5;
  double min_side_frac = 0.15;      ///< a run shorter than this fraction of the longest run is no side
  double min_support_frac = 0.45;   ///< the 4 runs must cover this fraction of the quad's perimeter
  double run_off_side_frac = 0.12;  ///< a run may reach this fraction of its side beyond the side's corners
  double border_margin_px = 1.5;    ///< a run within this of the image border lies on the border
  bool open_quads = false;            ///< vocc: with no 4-run quad, U quads (3 runs; see OutlineQuad::open_side)
  double open_min_depth_frac = 0.15;  ///< vocc: a U's arms at least this fraction of its base
};

/// One quad of an outline: its corners (in the chain's cyclic order; corner q joins side q and
/// side q + 1) and the fraction of its perimeter covered by its 4 runs.
struct OutlineQuad {
  std::array<Vec2, 4> corners{};
  double support = 0;
  /// vocc: -1 for a quad of 4 runs; for a U of 3 runs (only with OutlineLimits::open_quads, and
  /// only when the outline has no quad of 4), the side (corner k -> k + 1) that closes the U
  /// between its arms' far ends: not a side of the square, to be completed from the other three.
  int open_side = -1;
};
constexpr int kMaxOutlineQuads = 4;

/// The quads of a closed outline (`poly`: a traced border, e.g. CHAIN_APPROX_SIMPLE vertices, in
/// pixels of an image of size `image`), at most kMaxOutlineQuads, the most chain length on their
/// sides first. An outline cut by an occluder's straight edge has more than one reading (which run
/// is the cut?), so the caller lets the marks decide. Returns how many were found (0: none within
/// the limits).
int quads_from_outline(const std::vector<cv::Point>& poly, cv::Size image, const OutlineLimits& lim, OutlineScratch& scratch,
                       std::array<OutlineQuad, kMaxOutlineQuads>& quads);

/// vocc: the square from three of its sides (robust.cpp square_hypothesis). An occluder's straight
/// edge (a half-plane or a bar along a side) or a bar that cuts the pad in two leaves an outline
/// whose fourth side is the occluder's edge. With the camera matrix K (K_inv its inverse) and the
/// square's side `side_m` known, three sides fix the square: the images of the two neighbours of
/// the doubtful side j meet at a vanishing point v, and K^-1 v is their direction in the camera
/// frame; the opposite side's direction is orthogonal to it and lies in the plane through the
/// camera centre and its image line (normal K^T l); the depths of its two corners follow from its
/// length. `cr`: the quad's corners in undistorted px, corner k joining sides k - 1 and k (side k
/// runs from corner k to corner k + 1). `out`: `cr` with side j's corners (j, j + 1) replaced by
/// the completed square's. False if the geometry degenerates (parallel rays, a corner behind the
/// camera).
bool complete_square_from_three_sides(const Mat3& K, const Mat3& K_inv, double side_m, const std::array<Vec2, 4>& cr, int j,
                                      std::array<Vec2, 4>& out);

/// vocc: the convex hull of the vertices of two traced borders (`a`, `b`), for the pieces of a
/// pad cut in two by a bar (robust.cpp square_hypothesis): the hull of a square's two pieces is
/// the square, less the corners the bar covers; a side the bar crosses is one straight hull edge
/// across the gap. Andrew's monotone chain; the result (counter-clockwise in x-right, y-up
/// terms, no repeated or collinear vertices) is in `scratch.hull`, which is returned.
const std::vector<cv::Point>& convex_hull_of_two(const std::vector<cv::Point>& a, const std::vector<cv::Point>& b, OutlineScratch& scratch);

/// vocc3: the convex hull of one border's vertices into `out` (as convex_hull_of_two; `out` may
/// not be scratch.pts or scratch.hull). The hull of two pieces is the hull of their hulls, with the
/// same vertices in the same order (both keep only strict turns and start at the lowest x, then
/// y), so the merge stage sorts each outline once and its pairs' few hull vertices.
void convex_hull_of_one(const std::vector<cv::Point>& a, OutlineScratch& scratch, std::vector<cv::Point>& out);

}  // namespace shipland::vision::detail
