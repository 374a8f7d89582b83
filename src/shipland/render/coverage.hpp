#pragma once
// Exact area of a pixel's footprint covered by a planar shape, the anti-aliasing of the renderer.
// A footprint is the pixel square mapped onto the deck plane: a convex polygon in deck coordinates
// (metres). These functions return areas in square metres of the deck plane, signed like the
// input polygon (positive counter-clockwise); callers divide by the footprint's own signed area,
// so the orientation cancels. No allocation: polygons live in fixed-size arrays.
#include <array>

#include "shipland/core/camera.hpp"

namespace shipland::render {

/// Largest polygon the clipper handles: a quad clipped by up to 12 half-planes.
inline constexpr int kMaxClipVertices = 16;

struct ClipPolygon {
  std::array<Vec2, kMaxClipVertices> v{};
  int n = 0;
};

/// Signed area (shoelace), m^2; positive for counter-clockwise vertices (x right, y up).
double signed_area(const ClipPolygon& p);

/// Clips `p` to the half-plane {q : normal . q <= offset} (Sutherland-Hodgman, one edge) in place.
void clip_half_plane(ClipPolygon& p, const Vec2& normal, double offset);

/// Signed area of the intersection of polygon `p` with the disk of radius `radius_m` centred at
/// `centre`: exact (triangle/sector decomposition of each edge's fan from the centre).
double disk_intersection_area(const ClipPolygon& p, const Vec2& centre, double radius_m);

/// Area of the intersection of the parallelogram with corners w0, w0 + ex, w0 + ex + ey, w0 + ey
/// (counter-clockwise: cross(ex, ey) > 0) with the unit disk |w| <= 1, exact: the polygon of its
/// corners inside the disk and its edges' crossings of the circle (shoelace), plus the circular
/// segments between the chords and the arcs. Unitless (any unit in which the disk has radius 1).
/// This is an ellipse's coverage of an image pixel: an affine map takes the ellipse to the unit
/// disk and the pixel square to such a parallelogram, and scales every area by one factor.
double unit_disk_parallelogram_area(const Vec2& w0, const Vec2& ex, const Vec2& ey);
/// The same with 1 / |ex|^2 and 1 / |ey|^2 given (the same for every pixel of one ellipse).
double unit_disk_parallelogram_area(const Vec2& w0, const Vec2& ex, const Vec2& ey, double inv_ex2, double inv_ey2);

}  // namespace shipland::render
