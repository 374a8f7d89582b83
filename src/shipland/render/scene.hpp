#pragma once
// What lies on the deck plane, for the renderer: flat painted shapes (convex polygons and annuli)
// grouped in layers of one colour, painted in order over a background. The canonical helipad
// (spec/helipad.md) is three layers: the grey square, the ring, the H. Decoys, deck markings and
// other regions are more layers. Deck frame D (spec/conventions.md): origin at the heliport
// centre, x forward, y starboard, z down into the deck; shapes lie in z = 0; lengths in metres.
//
// Colours are sRGB 8-bit values in [0, 255] written (r, g, b); the renderer mixes them linearly
// by area coverage (a camera with a linear response to the 8-bit value) and writes BGR images.
#include <array>
#include <string>
#include <vector>

#include "shipland/core/camera.hpp"
#include "shipland/core/helipad.hpp"

namespace shipland::render {

/// An sRGB colour, 8-bit units in [0, 255], red first (the renderer's output is BGR).
struct Rgb {
  double r = 0.0;
  double g = 0.0;
  double b = 0.0;
  /// Throws InputError naming `what` unless every channel is finite and in [0, 255].
  void check(const std::string& what) const;
  /// Grey level of the same colour (Rec. 601 luma weights), [0, 255].
  double luma() const { return 0.299 * r + 0.587 * g + 0.114 * b; }
};

/// One flat shape on the deck plane: a convex polygon (up to kMaxVertices vertices, either
/// orientation) or an annulus (inner radius 0 = disk). Build with the factories.
struct DeckShape {
  static constexpr int kMaxVertices = 8;
  enum class Kind { kConvexPolygon, kAnnulus };

  Kind kind = Kind::kConvexPolygon;
  int n = 0;                                   ///< polygon vertex count
  std::array<Vec2, kMaxVertices> vertices{};   ///< polygon vertices, deck metres
  std::array<Vec2, kMaxVertices> normals{};    ///< outward unit normal of edge i (vertex i -> i+1)
  std::array<double, kMaxVertices> offsets{};  ///< inside the polygon <=> normals[i] . p <= offsets[i] for all i
  Vec2 centre = Vec2::Zero();                  ///< annulus centre, deck metres
  double radius_inner_m = 0.0;                 ///< annulus inner radius (0 = disk)
  double radius_outer_m = 0.0;                 ///< annulus outer radius
  Vec2 bbox_min = Vec2::Zero();                ///< axis-aligned bounds in deck coordinates
  Vec2 bbox_max = Vec2::Zero();

  /// Convex polygon; throws InputError if it has fewer than 3 or more than kMaxVertices vertices,
  /// zero area, or is not convex.
  static DeckShape polygon(const std::vector<Vec2>& vertices_m);
  /// Rectangle of half-sizes (half_x_m along the rotated x, half_y_m) centred at `centre_m`, turned
  /// by `yaw_rad` about the deck's z axis (from x toward y).
  static DeckShape rectangle(const Vec2& centre_m, double half_x_m, double half_y_m, double yaw_rad = 0.0);
  /// Annulus inner <= |p - centre| <= outer; inner 0 gives a disk.
  static DeckShape annulus(const Vec2& centre_m, double radius_inner_m, double radius_outer_m);

  /// Signed distance bound from deck point p to the shape's boundary, metres: negative inside
  /// (exact distance to the boundary), positive outside (a lower bound on the distance). So a disk
  /// of radius r around p is wholly inside if the value is < -r and wholly outside if > r.
  double signed_distance(const Vec2& p) const;
  bool contains(const Vec2& p) const { return signed_distance(p) <= 0.0; }
  /// Exact area of the shape, m^2.
  double area_m2() const;
};

/// Shapes of one colour that do not overlap each other (they may share edges: their coverages add
/// up exactly, so the H's bars and crossbar leave no seam).
struct DeckLayer {
  std::string name;
  Rgb colour;
  std::vector<DeckShape> pieces;
  /// >= 0: a shadow (or lighting) layer: instead of painting `colour` it multiplies the LIGHT from
  /// what lies below by this factor where it covers (0 = black, 1 = no change), i.e. the exposure
  /// of camera_response.hpp: v -> T(factor T^-1(v)). < 0 (default): paints `colour`.
  double multiply = -1.0;
  Vec2 bbox_min = Vec2::Constant(1e300);
  Vec2 bbox_max = Vec2::Constant(-1e300);

  void add(const DeckShape& shape);
  double area_m2() const;
};

/// Everything on the deck plane. Layers are painted in order over `background` (the deck's own
/// surface); pixels whose ray misses the deck plane (above the horizon) get `sky`. Painting a layer
/// mixes by its coverage, which is exact when each layer either lies inside a region of one colour
/// of the layers below or does not touch them within a pixel (true of all scenes built here).
struct DeckScene {
  Rgb background{62, 66, 70};
  Rgb sky{170, 185, 200};
  std::vector<DeckLayer> layers;
  int pad_layer = -1;  ///< index of the heliport square layer (its coverage is the visible pad), -1 none
};

/// Colours of the helipad and the deck around it (sRGB 8-bit). Defaults: the paper's set-up
/// (spec/helipad.md): grey square (128), white marks (235), a darker deck around it.
struct HelipadLook {
  Rgb deck{62, 66, 70};        ///< deck surface around the heliport
  Rgb pad{128, 128, 128};      ///< the heliport square
  Rgb h{235, 235, 235};        ///< the H
  Rgb ring{235, 235, 235};     ///< the ring
  void check() const;

  static HelipadLook paper() { return {}; }
  /// Dark marks on a light ground (a printed pad, inverted contrast).
  static HelipadLook dark_on_light();
  /// A real helideck: dark green deck, yellow ring, white H (CAP 437 style).
  static HelipadLook helideck_green();
};

/// Appends the canonical helipad's three layers (square, ring, H) to `scene`, centred at the deck
/// origin; sets scene.pad_layer and scene.background = look.deck. Validates both arguments.
void add_helipad(DeckScene& scene, const HelipadGeometry& geometry, const HelipadLook& look);
/// A scene with only the helipad.
DeckScene helipad_scene(const HelipadGeometry& geometry, const HelipadLook& look);

}  // namespace shipland::render
