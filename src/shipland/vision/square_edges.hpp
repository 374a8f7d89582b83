// vocc8 (issue 5, robustness): the heliport square from its sides' edge lines, for the robust
// pass's square hypothesis (robust.cpp square_hypothesis, DetectorParams::square_edge_lines).
// Private to the vision stage.
//
// The pad is a grey square on a deck of another level; its 4 sides are long straight luma steps
// with the pad's level on one side and the deck's on the other. A bar lying across the pad (light
// or dark) hides a stretch of a side, never its line: the side's pieces on both sides of the bar
// lie on one line. So the steps of the pad's polarity vote in a Hough transform over (the step's
// normal direction, its distance from the origin), pieces of one side adding up across the gap,
// and the lines with the most votes make quads: 4 lines in two pairs of facing sides (the pad on
// the inner side of each), or 3 (a base and its two facing arms) whose fourth side the caller
// completes from the square's size (complete_square_from_three_sides).
// Reference: R. O. Duda, P. E. Hart, "Use of the Hough transformation to detect lines and curves
// in pictures", Comm. ACM 15(1), 1972 (the normal parametrisation); the gradient's direction
// restricts each pixel's vote to its own normal (O'Gorman and Clowes, 1976).
#pragma once

#include <array>
#include <vector>

#include <opencv2/core.hpp>

#include "shipland/core/camera.hpp"

namespace shipland::vision::detail {

constexpr int kMaxEdgeLines = 16;  ///< DetectorParams::square_edge_max_lines at most
constexpr int kMaxEdgeQuads = 16;  ///< quads_from_edge_lines' result at most

/// The levels (DN of the working grey image, [lo, hi)) of the pad and of the deck in each zone
/// label (0..255), two readings (a step is the pad's if either reads it so); an empty range
/// (lo >= hi): that reading reads no step in that zone.
constexpr int kEdgeReadings = 2;
struct EdgeLevels {
  std::array<std::array<int, 256>, kEdgeReadings> pad_lo{}, pad_hi{}, deck_lo{}, deck_hi{};
};

/// Reused buffers of edge_lines (grown, never shrunk: no allocation once warmed up).
struct EdgeScratch {
  std::vector<int> acc;         // the Hough accumulator, theta bins x rho bins (all 0 between calls)
  std::vector<cv::Point> px;    // the step pixels
  std::vector<short> theta;     // each one's normal-direction bin
  std::vector<cv::Point2d> px_by_bin;  // the step pixels by direction bin (counting sort)
  EdgeLevels levels;
};

/// One edge line of the pad: a point c and the unit direction d of its total-least-squares fit,
/// the unit normal n towards the pad's side, the extent [t0, t1] of its step pixels along d from
/// c, and their number (all in working px).
struct EdgeLine {
  Vec2 c = Vec2::Zero(), d = Vec2::UnitX(), n = Vec2::UnitY();
  double t0 = 0, t1 = 0;
  int votes = 0;
};

/// A quad of edge lines, corners in cyclic order (corner k joins side k - 1 and side k; side k
/// runs from corner k to corner k + 1), working px; open_side -1 for 4 lines, else the side (3)
/// that closes a U of 3 lines between its arms' far ends: not a side of the square.
struct EdgeQuad {
  std::array<Vec2, 4> corners{};
  int open_side = -1;
  int votes = 0;  // the lines' step pixels
};

/// The straight steps of the pad's polarity in `gray` (CV_8UC1, working px) where `labels`
/// (CV_8UC1 zone labels, same size) is a zone with levels in `lv`: a pixel is a step pixel if its
/// 3 x 3 Sobel gradient is at least `min_gradient` DN/px and the pixels 2 px either side along it read the
/// pad's level on one side and the deck's on the other (every second row is read). Lines with at least `min_votes` step
/// pixels within 1.5 px and 6 deg of them, at most `max_lines` (<= kMaxEdgeLines), the most votes
/// first, into `out`. Returns how many.
int edge_lines(const cv::Mat& gray, const cv::Mat& labels, const EdgeLevels& lv, double min_gradient, int min_votes, int max_lines, EdgeScratch& sc,
               std::array<EdgeLine, kMaxEdgeLines>& out);

/// The quads of `n` edge lines (edge_lines' order), at most kMaxEdgeQuads, the most votes first:
/// 4 lines (a, b, c, d in cyclic order) where a faces c and b faces d (normals within 50 deg of
/// opposite, each on the other's pad side), a and b within 45 deg of perpendicular, the quad
/// convex with the pad's side of each line inside it, sides at least 8 px and opposite sides
/// within a ratio of 2.5, each line's step pixels overlapping its side by at least 0.3 of it and
/// reaching at most one side's length (+ 3 px) past its corners; then U's of 3 (a base b and its facing
/// arms a, c), if fewer than kMaxEdgeQuads quads of 4 were found, open on the side opposite b
/// between the arms' far ends.
int quads_from_edge_lines(const std::array<EdgeLine, kMaxEdgeLines>& lines, int n, std::array<EdgeQuad, kMaxEdgeQuads>& out);

}  // namespace shipland::vision::detail
