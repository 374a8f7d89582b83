// vocc (issue 5, occlusion and dirt): the square's quarter turn from a dense test of the H's area.
//
// A square-outline pose whose square sides are all 4 measured and whose ring is found is fixed by
// them up to a quarter turn about the deck normal (square and ring are 90-degree symmetric). When
// an occluder or dirt hides most of the H, the H's 21 local samples and its 12 edges are too
// coarse to pick the quarter (a bar's end: 2 of 21 samples). This test samples a grid over the
// ring's inner disc, an eighth of a stroke apart (QuarterLimits::step_frac), and reads each point
// as paint (the ring's level and colour), bare pad (the ground's level and colour) or nothing (dirt, a shadow, an occluder).
// Against the canonical H at the pose's quarter (q = 0) and at the other one (q = 1, the H turned
// by 90 degrees; the H is 180-degree symmetric, so these are the only two), a point deeper than a
// band inside the H is supported by paint and contradicted by bare pad, a point farther than the
// band outside it the reverse. The quarter is accepted only if nothing seen contradicts it, enough
// paint supports it where the canonical H is, and the other quarter is clearly contradicted. A
// decoy (an H of other proportions, another letter) under the same dirt shows paint outside the
// canonical H or bare pad inside it wherever its shape differs and is seen.
#pragma once

#include "shipland/vision/params.hpp"

namespace shipland::vision::detail {

/// What the quarter test counted, for quarter q = 0 (the pose's) and q = 1 (turned by 90 degrees).
struct QuarterCounts {
  int points = 0;            ///< grid points sampled inside the ring's inner disc (with a verdict or not)
  int paint = 0, bare = 0;   ///< of them, read as paint / as bare pad
  int paint_in[2] = {0, 0};  ///< paint deeper than the band inside H_q (supports q)
  int bare_out[2] = {0, 0};  ///< bare pad farther than the band outside H_q (supports q)
  int paint_out[2] = {0, 0}; ///< paint farther than the band outside H_q (contradicts q)
  int bare_in[2] = {0, 0};   ///< bare pad deeper than the band inside H_q (contradicts q)
  bool levels = false;       ///< the ring gave the paint's and the ground's levels and colour
  int occluder_points = 0;   ///< vocc7: paint-read points between the H's circumscribed circle and the ring (an occluder's)
  bool occluder_model = false;  ///< vocc7: their colour is a model distinct from the ring's paint (QuarterLimits::occluder_colour)
  int occluded = 0;          ///< vocc7: points read as paint but nearer the occluder's colour, given no verdict
  int contradictions(int q) const { return paint_out[q] + bare_in[q]; }
};

/// True if the counts accept quarter q (0: the pose's, 1: turned by 90 degrees) under the test's
/// limits (DetectorParams::square_quarter): nothing seen against q, enough paint inside H_q, and
/// enough against the other quarter.
bool quarter_accepts(const QuarterCounts& qc, const QuarterLimits& lim, int q = 0);

}  // namespace shipland::vision::detail
