// lead (issue 5, allocations): a least-squares ellipse fit without heap allocation, for the robust
// pass's ring fallback (robust.cpp), which fitted up to 22 ellipses per bar band with cv::fitEllipse
// (each call allocates in OpenCV's SVD: ~110 allocations per frame without a helipad). Private to
// the vision stage.
//
// The method is Fitzgibbon, Pilu and Fisher's direct least-squares fit (PAMI 21(5), 1999) in Halir
// and Flusser's numerically stable form (WSCG 1998): the conic a x^2 + b xy + c y^2 + d x + e y + f
// = 0 minimising the algebraic distance under 4ac - b^2 = 1, which is an ellipse for any input of
// at least 6 points not on one conic of another kind. The points are centred and scaled to unit RMS
// radius first. Unlike cv::fitEllipse (a general conic fit), it never returns a hyperbola; on short
// arcs it is biased toward smaller ellipses, as every algebraic fit is.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

namespace shipland::vision::detail {

/// Fits an ellipse to `pts` (pixels). On success `e` has OpenCV's RotatedRect convention as used by
/// the ring fallback: centre (px), size.width the full axis along `angle` (degrees, from +x toward
/// +y), size.height the other full axis. Returns false for fewer than 6 points, collinear or
/// degenerate input, or a non-finite result. No heap allocation.
bool fit_ellipse_direct(const std::vector<cv::Point>& pts, cv::RotatedRect& e);

/// The general-conic least-squares fit, the method cv::fitEllipse uses, without heap allocation:
/// (1) on centred points scaled to unit RMS radius, the conic a x^2 + b xy + c y^2 + d x + e y = 1
/// minimising the algebraic residual (5 linear unknowns, no ellipse constraint); (2) its centre,
/// where the conic's gradient vanishes; (3) with that centre fixed, a (x-x0)^2 + b (x-x0)(y-y0) +
/// c (y-y0)^2 = 1 fitted again. Unlike the direct fit it has no built-in shrinking on arcs (it is
/// free to follow an arc's curvature), but it may return a hyperbola or a parabola on poorly spread
/// points: then it returns false. Same output convention and refusals as fit_ellipse_direct.
bool fit_ellipse_conic(const std::vector<cv::Point>& pts, cv::RotatedRect& e);

}  // namespace shipland::vision::detail
