// vcont4: the colour a place of the pad would have at its brightness, for the evidence under dirt
// and occluders (robust.cpp's local evidence, partial_pose.cpp's H-edge pairs). Internal header.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

namespace shipland::vision::detail {

// A place of the helipad shows the pad's ground, a mark's paint, a mixture of the two (a pixel
// across their border, blur) or one of these in more or less light (a shadow, the scene's
// illumination). In the plane of (luma Y, colour C = max - min of B, G, R; both DN, Y of the raw
// image whatever the marks' polarity) those are: the segment between the pad's point (Yp, Cp) and
// the mark's (Ym, Cm) (a mixture of two colours mixes both coordinates linearly, white adding
// nothing to C), and below the darker end the ray to the origin (less light scales Y and C
// alike). A place whose colour is off that set by more than `margin_dn` at its luma is something
// else over the helipad (dirt, an occluder): e.g. brown dirt on a green helideck has the green's
// luma but a third of its colour, and counts as covered there, not as bare pad. On a grey pad with
// white marks (Cp = Cm = 0) it is the colour test alone: C > margin.
//
// vshad5 (any_light, DetectorParams::pad_colour_any_light): that set holds in the light the pad's
// and the mark's points were measured in, and the helipad is not in one light under a cast shadow
// (the model's medians may be of a shadowed pad beside a lit one). A shadow scales a place's
// light, its luma and colour alike, and keeps the ratio of the two (the reflectance's). So with
// any_light a place is also the helipad's (not foreign) where it lies within margin_dn of the
// darker end's ray from the origin, at any luma (the pad in a shadow or in more light), or of the
// brighter end's ray at or above the darker end's luma (a white H or a yellow ring in a shadow,
// still brighter than the pad in full light). Below that luma the brighter end's ray is left out:
// there a white mark in a deep shadow and grey dirt on a green pad have the same luma and colour,
// and the model's purpose is the dirt.
struct PadColourModel {
  double y_lo = 0, c_lo = 0, y_hi = 0, c_hi = 0;  // the darker and the brighter of pad and mark
  double margin_dn = std::numeric_limits<double>::infinity();
  bool valid = false;
  bool any_light = false;  // vshad5: also the two ends' rays (above)
  bool pad_lo = true;      // whether the pad is the darker end

  // The colour expected at luma y (DN).
  double expected(double y) const {
    if (y <= y_lo) return y_lo > 0 ? c_lo * y / y_lo : c_lo;
    if (y >= y_hi || !(y_hi - y_lo > 1e-9)) return c_hi;
    return c_lo + (c_hi - c_lo) * (y - y_lo) / (y_hi - y_lo);
  }
  // Whether a place of luma y and colour c (DN) is foreign; false unless the model is valid or
  // for a place not seen (c < 0).
  bool foreign(double y, double c) const {
    if (!valid || c < 0 || !(std::abs(c - expected(y)) > margin_dn)) return false;
    if (!any_light) return true;
    if (y_lo > 0 && !(std::abs(c - c_lo * y / y_lo) > margin_dn)) return false;  // the darker end in any light
    if (y >= y_lo && y_hi > 0 && !(std::abs(c - c_hi * y / y_hi) > margin_dn)) return false;  // the brighter end, shaded
    return true;
  }
  // vshad5 (any_light): whether a place of luma y and colour c (DN) is the bare pad in another
  // light: within margin_dn of the pad's ray, where that ray is more coloured than margin_dn
  // (told from a grey place: a coloured pad only). A sample where a mark should be that shows
  // this is evidence against the pose, as bare pad at the pad's level is, not something over it.
  bool pad_in_other_light(double y, double c) const {
    if (!valid || !any_light || c < 0) return false;
    const double yp = pad_lo ? y_lo : y_hi, cp = pad_lo ? c_lo : c_hi;
    if (!(yp > 0)) return false;
    const double ray = cp * y / yp;
    return ray > margin_dn && !(std::abs(c - ray) > margin_dn);
  }
};

// The model from the pad's and a mark's point (medians of the supporting samples' places).
inline PadColourModel pad_colour_model(double y_pad, double c_pad, double y_mark, double c_mark, double margin_dn, bool any_light = false) {
  PadColourModel m;
  m.any_light = any_light;
  const bool pad_darker = y_pad <= y_mark;
  m.pad_lo = pad_darker;
  m.y_lo = pad_darker ? y_pad : y_mark;
  m.c_lo = pad_darker ? c_pad : c_mark;
  m.y_hi = pad_darker ? y_mark : y_pad;
  m.c_hi = pad_darker ? c_mark : c_pad;
  m.margin_dn = margin_dn;
  m.valid = std::isfinite(margin_dn) && margin_dn > 0;
  return m;
}

// The median of v[0..n) (reorders v); 0 for n <= 0. Also quarter_test.cpp's.
inline double median_of(double* v, int n) {
  if (n <= 0) return 0.0;
  std::nth_element(v, v + n / 2, v + n);
  return v[n / 2];
}

}  // namespace shipland::vision::detail
