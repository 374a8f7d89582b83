#include "shipland/render/scene.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "shipland/core/error.hpp"

namespace shipland::render {

namespace {
double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }
}  // namespace

void Rgb::check(const std::string& what) const {
  for (double c : {r, g, b})
    if (!std::isfinite(c) || c < 0.0 || c > 255.0)
      throw InputError(fmt::format("{} = ({}, {}, {}): expected each channel in 0..255", what, r, g, b));
}

DeckShape DeckShape::polygon(const std::vector<Vec2>& vs) { return polygon(vs.data(), static_cast<int>(vs.size())); }

DeckShape DeckShape::polygon(std::initializer_list<Vec2> vs) {
  return polygon(vs.begin(), static_cast<int>(vs.size()));
}

DeckShape DeckShape::polygon(const Vec2* vs, int n) {
  if (n < 3 || n > kMaxVertices)
    throw InputError(fmt::format("deck polygon: {} vertices: expected 3..{}", n, kMaxVertices));
  DeckShape s;
  s.kind = Kind::kConvexPolygon;
  s.n = n;
  double area2 = 0.0;
  for (int i = 0; i < n; ++i) area2 += cross(vs[i], vs[(i + 1) % n]);
  if (!(std::abs(area2) > 0.0)) throw InputError("deck polygon: zero area");
  const double orient = area2 > 0.0 ? 1.0 : -1.0;  // +1 counter-clockwise
  s.bbox_min = vs[0];
  s.bbox_max = vs[0];
  for (int i = 0; i < n; ++i) {
    const Vec2 a = vs[i], b = vs[(i + 1) % n], c = vs[(i + 2) % n];
    if (orient * cross(b - a, c - b) < -1e-15 * (b - a).squaredNorm())
      throw InputError("deck polygon: not convex");
    const Vec2 e = b - a;
    if (!(e.norm() > 0.0)) throw InputError("deck polygon: repeated vertex");
    // Outward normal: the edge direction turned by -90 deg for a counter-clockwise polygon.
    const Vec2 nrm = orient * Vec2(e.y(), -e.x()) / e.norm();
    s.vertices[i] = a;
    s.normals[i] = nrm;
    s.offsets[i] = nrm.dot(a);
    s.bbox_min = s.bbox_min.cwiseMin(a);
    s.bbox_max = s.bbox_max.cwiseMax(a);
  }
  return s;
}

DeckShape DeckShape::rectangle(const Vec2& c, double hx, double hy, double yaw) {
  if (!(hx > 0.0 && hy > 0.0 && std::isfinite(hx) && std::isfinite(hy)))
    throw InputError(fmt::format("deck rectangle: half sizes ({}, {}) m: expected positive", hx, hy));
  const Vec2 ex(std::cos(yaw), std::sin(yaw)), ey(-std::sin(yaw), std::cos(yaw));
  return polygon({c + hx * ex + hy * ey, c - hx * ex + hy * ey, c - hx * ex - hy * ey, c + hx * ex - hy * ey});
}

DeckShape DeckShape::annulus(const Vec2& c, double ri, double ro) {
  if (!(ri >= 0.0 && ro > ri && std::isfinite(ro)))
    throw InputError(fmt::format("deck annulus: radii {} .. {} m: expected 0 <= inner < outer", ri, ro));
  DeckShape s;
  s.kind = Kind::kAnnulus;
  s.centre = c;
  s.radius_inner_m = ri;
  s.radius_outer_m = ro;
  s.bbox_min = c - Vec2(ro, ro);
  s.bbox_max = c + Vec2(ro, ro);
  return s;
}

double DeckShape::signed_distance(const Vec2& p) const {
  if (kind == Kind::kAnnulus) {
    const double rho = (p - centre).norm();
    const double out = rho - radius_outer_m;                              // > 0 beyond the outer circle
    const double in = radius_inner_m > 0.0 ? radius_inner_m - rho : -1e300;  // > 0 inside the hole
    return std::max(out, in);
  }
  double d = -1e300;
  for (int i = 0; i < n; ++i) d = std::max(d, normals[i].dot(p) - offsets[i]);
  return d;
}

double DeckShape::area_m2() const {
  if (kind == Kind::kAnnulus)
    return std::numbers::pi * (radius_outer_m * radius_outer_m - radius_inner_m * radius_inner_m);
  double a = 0.0;
  for (int i = 0; i < n; ++i) a += cross(vertices[i], vertices[(i + 1) % n]);
  return 0.5 * std::abs(a);
}

void DeckLayer::add(const DeckShape& shape) {
  pieces.push_back(shape);
  bbox_min = bbox_min.cwiseMin(shape.bbox_min);
  bbox_max = bbox_max.cwiseMax(shape.bbox_max);
}

double DeckLayer::area_m2() const {
  double a = 0.0;
  for (const auto& p : pieces) a += p.area_m2();
  return a;
}

void HelipadLook::check() const {
  deck.check("look.deck");
  pad.check("look.pad");
  h.check("look.h");
  ring.check("look.ring");
}

HelipadLook HelipadLook::dark_on_light() {
  HelipadLook l;
  l.deck = {150, 150, 146};
  l.pad = {225, 225, 225};
  l.h = {30, 30, 30};
  l.ring = {30, 30, 30};
  return l;
}

HelipadLook HelipadLook::helideck_green() {
  HelipadLook l;
  l.deck = {70, 74, 72};
  l.pad = {38, 82, 52};
  l.h = {235, 235, 235};
  l.ring = {232, 196, 36};
  return l;
}

DeckLayer& DeckScene::add_layer(const std::string& name, const Rgb& colour) {
  if (layers.capacity() == 0) layers.reserve(64);
  if (!spare_layers.empty()) {
    layers.push_back(std::move(spare_layers.back()));
    spare_layers.pop_back();
  } else {
    layers.emplace_back();
    layers.back().pieces.reserve(8);
  }
  DeckLayer& l = layers.back();
  l.name = name;
  l.colour = colour;
  l.pieces.clear();
  l.multiply = -1.0;
  l.bbox_min = Vec2::Constant(1e300);
  l.bbox_max = Vec2::Constant(-1e300);
  return l;
}

void DeckScene::recycle() {
  if (spare_layers.capacity() == 0) spare_layers.reserve(64);
  for (auto& l : layers) spare_layers.push_back(std::move(l));
  layers.clear();
  pad_layer = -1;
}

void add_helipad(DeckScene& scene, const HelipadGeometry& g, const HelipadLook& look, bool validate) {
  if (validate) {
    g.check();
    look.check();
  }
  const double S = g.size_m;
  scene.background = look.deck;
  scene.pad_layer = static_cast<int>(scene.layers.size());
  scene.add_layer("heliport square", look.pad).add(DeckShape::rectangle(Vec2::Zero(), 0.5 * S, 0.5 * S));
  scene.add_layer("ring", look.ring).add(DeckShape::annulus(Vec2::Zero(), g.ring_inner_m(), g.ring_outer_m()));

  // The H as three disjoint pieces: two bars (along x) and the crossbar between them.
  const double xo = 0.5 * g.h_height_frac * S, yo = 0.5 * g.h_width_frac * S;
  const double yi = yo - g.h_stroke_frac * S, xc = 0.5 * g.h_crossbar_frac * S;
  const double bar_half_y = 0.5 * (yo - yi), bar_y = 0.5 * (yo + yi);
  DeckLayer& h = scene.add_layer("H", look.h);
  h.add(DeckShape::rectangle(Vec2(0, bar_y), xo, bar_half_y));
  h.add(DeckShape::rectangle(Vec2(0, -bar_y), xo, bar_half_y));
  h.add(DeckShape::rectangle(Vec2::Zero(), xc, yi));
}

DeckScene helipad_scene(const HelipadGeometry& geometry, const HelipadLook& look) {
  DeckScene s;
  add_helipad(s, geometry, look);
  return s;
}

}  // namespace shipland::render
