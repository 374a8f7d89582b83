#include "shipland/render/scene_builder.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "shipland/core/error.hpp"
#include "shipland/render/coverage.hpp"
#include "shipland/render/polygon_fill.hpp"

namespace shipland::render {

namespace {

constexpr double kPi = std::numbers::pi;

struct DecoyEntry {
  DecoyKind kind;
  const char* name;
};
constexpr std::array<DecoyEntry, 7> kDecoys{{{DecoyKind::kLoneH, "lone_h"},
                                             {DecoyKind::kLoneRing, "lone_ring"},
                                             {DecoyKind::kLetterInRing, "letter_in_ring"},
                                             {DecoyKind::kOddH, "odd_h"},
                                             {DecoyKind::kGreySquare, "grey_square"},
                                             {DecoyKind::kLines, "lines"},
                                             {DecoyKind::kNumber, "number"}}};

Rgb mix(const Rgb& a, const Rgb& b, double t) {
  return {a.r + t * (b.r - a.r), a.g + t * (b.g - a.g), a.b + t * (b.b - a.b)};
}

/// Places shapes given in local units: deck point = centre + scale * Rot(yaw) * local.
/// Local coordinates (x, y) follow the deck's (x forward, y starboard).
struct Placer {
  Vec2 centre;
  double scale;
  double yaw;
  Vec2 map(double x, double y) const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    return centre + scale * Vec2(c * x - s * y, s * x + c * y);
  }
  DeckShape rect(double x0, double x1, double y0, double y1) const {
    return DeckShape::polygon({map(x0, y0), map(x1, y0), map(x1, y1), map(x0, y1)});
  }
  DeckShape quad(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) const {
    return DeckShape::polygon({map(a.x(), a.y()), map(b.x(), b.y()), map(c.x(), c.y()), map(d.x(), d.y())});
  }
  DeckShape annulus(double ri, double ro) const { return DeckShape::annulus(centre, ri * scale, ro * scale); }
};


/// Glyph rectangle in letter units: gx to the letter's right, gy up; height 1, centred. On the deck
/// the letter's "up" is +x (forward) and its right +y, so (gx, gy) -> local (gy, gx).
struct GlyphRect {
  double gx0, gx1, gy0, gy1;
};

void add_glyph_rects(DeckScene& scene, const Placer& p, const GlyphRect* rects, int n, const Rgb& colour,
                     const std::string& name) {
  DeckLayer& l = scene.add_layer(name, colour);
  for (int i = 0; i < n; ++i) l.add(p.rect(rects[i].gy0, rects[i].gy1, rects[i].gx0, rects[i].gx1));
}

void add_glyph_rects(DeckScene& scene, const Placer& p, std::initializer_list<GlyphRect> rects, const Rgb& colour,
                     const std::string& name) {
  add_glyph_rects(scene, p, rects.begin(), static_cast<int>(rects.size()), colour, name);
}

void add_letter(DeckScene& scene, const Placer& p, char letter, const Rgb& colour) {
  constexpr double w = 0.3, s = 0.14;  // half width, stroke
  switch (letter) {
    case 'T':
      add_glyph_rects(scene, p, {{-w, w, 0.5 - s, 0.5}, {-s / 2, s / 2, -0.5, 0.5 - s}}, colour, "letter T");
      break;
    case 'L':
      add_glyph_rects(scene, p, {{-w, -w + s, -0.5 + s, 0.5}, {-w, w, -0.5, -0.5 + s}}, colour, "letter L");
      break;
    case 'E':
      add_glyph_rects(scene, p,
                      {{-w, -w + s, -0.5, 0.5}, {-w + s, w, 0.5 - s, 0.5}, {-w + s, w * 0.8, -s / 2, s / 2},
                       {-w + s, w, -0.5, -0.5 + s}},
                      colour, "letter E");
      break;
    case 'F':
      add_glyph_rects(scene, p, {{-w, -w + s, -0.5, 0.5}, {-w + s, w, 0.5 - s, 0.5}, {-w + s, w * 0.8, -s / 2, s / 2}},
                      colour, "letter F");
      break;
    case 'I':
      add_glyph_rects(scene, p, {{-s / 2, s / 2, -0.5, 0.5}}, colour, "letter I");
      break;
    default: {  // 'X': two crossing bars, one layer each (they overlap)
      for (int k = 0; k < 2; ++k) {
        const double sign = k == 0 ? 1.0 : -1.0;
        // Bar from (gx, gy) = (-sign w, -0.5) to (sign w, 0.5), in local (x = gy, y = gx).
        const Vec2 a(-0.5, -sign * (w - s / 2)), b(0.5, sign * (w - s / 2));
        const Vec2 dir = (b - a).normalized(), nrm(-dir.y(), dir.x());
        const double hs = s / 2;
        scene.add_layer("letter X", colour).add(p.quad(a - hs * nrm, b - hs * nrm, b + hs * nrm, a + hs * nrm));
      }
    }
  }
}

void add_digit(DeckScene& scene, const Placer& p, int digit, const Rgb& colour) {
  // Seven segments a b c d e f g; bit i of the mask = segment 'a' + i.
  static constexpr std::array<int, 10> kMask{0x3F, 0x06, 0x5B, 0x4F, 0x66, 0x6D, 0x7D, 0x07, 0x7F, 0x6F};
  constexpr double w = 0.3, s = 0.14;
  const std::array<GlyphRect, 7> seg{{{-w, w, 0.5 - s, 0.5},
                                      {w - s, w, s / 2, 0.5 - s},
                                      {w - s, w, -0.5 + s, -s / 2},
                                      {-w, w, -0.5, -0.5 + s},
                                      {-w, -w + s, -0.5 + s, -s / 2},
                                      {-w, -w + s, s / 2, 0.5 - s},
                                      {-w, w, -s / 2, s / 2}}};
  std::array<GlyphRect, 7> rects;
  int n = 0;
  for (int i = 0; i < 7; ++i)
    if (kMask[digit] & (1 << i)) rects[n++] = seg[i];
  add_glyph_rects(scene, p, rects.data(), n, colour, fmt::format("digit {}", digit));
}

/// An H (as the canonical one, with fractions of the local unit) in one layer.
void add_h(DeckScene& scene, const Placer& p, double height, double width, double stroke, double crossbar,
           const Rgb& colour, const std::string& name) {
  const double xo = height / 2, yo = width / 2, yi = yo - stroke, xc = crossbar / 2;
  DeckLayer& l = scene.add_layer(name, colour);
  l.add(p.rect(-xo, xo, yi, yo));
  l.add(p.rect(-xo, xo, -yo, -yi));
  l.add(p.rect(-xc, xc, -yi, yi));
}

void add_square_ground(DeckScene& scene, const Placer& p, const Rgb& colour) {
  scene.add_layer("decoy square", colour).add(p.rect(-0.5, 0.5, -0.5, 0.5));
}

void add_ring(DeckScene& scene, const Placer& p, const Rgb& colour, double ri = 0.36, double ro = 0.42) {
  scene.add_layer("decoy ring", colour).add(p.annulus(ri, ro));
}

void add_decoy(DeckScene& scene, DecoyKind kind, const Placer& p, const SceneParams& prm, Rng& rng) {
  const Rgb white = prm.look.h, grey = prm.look.pad;
  switch (kind) {
    case DecoyKind::kLoneH:
      add_square_ground(scene, p, grey);
      add_h(scene, p, 0.40, 0.30, 0.075, 0.075, white, "decoy lone H");
      break;
    case DecoyKind::kLoneRing:
      add_square_ground(scene, p, grey);
      add_ring(scene, p, white);
      break;
    case DecoyKind::kLetterInRing: {
      add_square_ground(scene, p, grey);
      add_ring(scene, p, white);
      static constexpr std::array<char, 6> kLetters{'T', 'L', 'E', 'F', 'I', 'X'};
      const Placer inner{p.centre, p.scale * 0.42, p.yaw};
      add_letter(scene, inner, kLetters[rng.below(kLetters.size())], white);
      break;
    }
    case DecoyKind::kOddH: {
      add_square_ground(scene, p, grey);
      add_ring(scene, p, white);
      // Other proportions: square, wide, thin-stroked or fat-crossbar H's.
      static constexpr std::array<std::array<double, 4>, 4> kShapes{
          {{0.40, 0.40, 0.075, 0.075}, {0.30, 0.40, 0.06, 0.06}, {0.44, 0.26, 0.04, 0.04}, {0.40, 0.30, 0.11, 0.16}}};
      const auto& sh = kShapes[rng.below(kShapes.size())];
      add_h(scene, p, sh[0], sh[1], sh[2], sh[3], white, "decoy odd H");
      break;
    }
    case DecoyKind::kGreySquare:
      add_square_ground(scene, p, mix(grey, prm.look.deck, rng.uniform(0.0, 0.3)));
      break;
    case DecoyKind::kLines: {
      DeckLayer& l = scene.add_layer("decoy lines", white);
      const int n = 1 + static_cast<int>(rng.below(3));
      for (int i = 0; i < n; ++i) {
        const double off = (i - (n - 1) / 2.0) * 0.35;
        l.add(p.rect(-1.0, 1.0, off - prm.line_width_sizes, off + prm.line_width_sizes));
      }
      break;
    }
    case DecoyKind::kNumber: {
      const int value = static_cast<int>(rng.below(100));
      if (value >= 10) {
        add_digit(scene, Placer{p.map(0, -0.22), p.scale * 0.6, p.yaw}, value / 10, white);
        add_digit(scene, Placer{p.map(0, 0.22), p.scale * 0.6, p.yaw}, value % 10, white);
      } else {
        add_digit(scene, Placer{p.centre, p.scale * 0.6, p.yaw}, value, white);
      }
      break;
    }
  }
}

/// A random convex blob (irregular octagon) of mean radius r around c.
DeckShape blob(const Vec2& c, double r, Rng& rng) {
  std::array<Vec2, 8> v;
  const double phase = rng.uniform(0, 2 * kPi);
  const double elong = rng.uniform(0.5, 1.0);
  for (int i = 0; i < 8; ++i) {
    const double a = phase + 2 * kPi * i / 8;
    // An ellipse's points are in convex position whatever the axes; radial jitter is kept inside
    // the convexity limit by sampling the ellipse's own radius.
    v[static_cast<std::size_t>(i)] = c + r * Vec2(std::cos(a), elong * std::sin(a));
  }
  // Rotate the ellipse by a random angle.
  const double t = rng.uniform(0, kPi), ct = std::cos(t), st = std::sin(t);
  for (auto& p : v) {
    const Vec2 d = p - c;
    p = c + Vec2(ct * d.x() - st * d.y(), st * d.x() + ct * d.y());
  }
  return DeckShape::polygon(v.data(), 8);
}

}  // namespace

const char* decoy_name(DecoyKind kind) {
  for (const auto& e : kDecoys)
    if (e.kind == kind) return e.name;
  return "?";
}

DecoyKind decoy_from_name(const std::string& name) {
  for (const auto& e : kDecoys)
    if (name == e.name) return e.kind;
  throw InputError(fmt::format(
      "decoy kind '{}': expected one of lone_h, lone_ring, letter_in_ring, odd_h, grey_square, lines, number", name));
}

std::vector<DecoyKind> all_decoy_kinds() {
  std::vector<DecoyKind> v;
  for (const auto& e : kDecoys) v.push_back(e.kind);
  return v;
}

void SceneParams::check() const {
  look.check();
  sea.check("scene.sea");
  hangar_colour.check("scene.hangar_colour");
  const auto pos = [](double v, const char* name, double hi) {
    if (!(std::isfinite(v) && v > 0.0 && v <= hi))
      throw InputError(fmt::format("scene.{} = {}: expected 0 < value <= {}", name, v, hi));
  };
  pos(deck_forward_sizes, "deck_forward_sizes", 1e3);
  pos(deck_aft_sizes, "deck_aft_sizes", 1e3);
  pos(deck_half_width_sizes, "deck_half_width_sizes", 1e3);
  pos(line_width_sizes, "line_width_sizes", 0.5);
  pos(hangar_height_sizes, "hangar_height_sizes", 100);
  pos(hangar_length_sizes, "hangar_length_sizes", 100);
  pos(decoy_min_sizes, "decoy_min_sizes", 100);
  pos(decoy_max_sizes, "decoy_max_sizes", 100);
  pos(dirt_size_sizes, "dirt_size_sizes", 1.0);
  if (decoy_min_sizes > decoy_max_sizes)
    throw InputError(fmt::format("scene.decoy_min_sizes = {} > decoy_max_sizes = {}", decoy_min_sizes, decoy_max_sizes));
  if (helipad && (deck_forward_sizes < 0.5 || deck_aft_sizes < 0.5 || deck_half_width_sizes < 0.5))
    throw InputError("scene: the deck must extend at least 0.5 S around the heliport centre");
  const auto count = [](int v, const char* name) {
    if (v < 0 || v > 200) throw InputError(fmt::format("scene.{} = {}: expected 0..200", name, v));
  };
  count(grey_regions, "grey_regions");
  count(decoys, "decoys");
  count(dirt_blobs, "dirt_blobs");
  count(scratches, "scratches");
  count(shadows, "shadows");
  if (decoys > 0 && decoy_kinds.empty()) throw InputError("scene.decoy_kinds: empty list with decoys > 0");
  if (!(wear >= 0.0 && wear <= 1.0)) throw InputError(fmt::format("scene.wear = {}: expected 0..1", wear));
  if (!(shadow_factor >= 0.0 && shadow_factor <= 1.0))
    throw InputError(fmt::format("scene.shadow_factor = {}: expected 0..1", shadow_factor));
}

BuiltScene build_scene(const SceneParams& prm, const HelipadGeometry& g, Rng& rng) {
  BuiltScene out;
  build_scene(prm, g, rng, out);
  return out;
}

void build_scene(const SceneParams& prm, const HelipadGeometry& g, Rng& rng, BuiltScene& out) {
  const auto same_geometry = [](const HelipadGeometry& a, const HelipadGeometry& b) {
    return a.size_m == b.size_m && a.ring_outer_frac == b.ring_outer_frac && a.ring_inner_frac == b.ring_inner_frac &&
           a.h_height_frac == b.h_height_frac && a.h_width_frac == b.h_width_frac &&
           a.h_stroke_frac == b.h_stroke_frac && a.h_crossbar_frac == b.h_crossbar_frac;
  };
  if (!(out.checked && out.checked_params == prm && same_geometry(out.checked_geometry, g))) {
    out.checked = false;
    prm.check();
    g.check();
    prm.look.check();
    out.checked_params = prm;
    out.checked_geometry = g;
    out.checked = true;
  }
  const double S = g.size_m;
  out.deck.recycle();
  out.boxes.clear();
  out.decoys.clear();
  DeckScene& sc = out.deck;
  sc.background = prm.sea;
  const double xf = prm.deck_forward_sizes * S, xa = -prm.deck_aft_sizes * S, hw = prm.deck_half_width_sizes * S;

  sc.add_layer("deck", prm.look.deck).add(DeckShape::polygon({Vec2(xa, -hw), Vec2(xf, -hw), Vec2(xf, hw), Vec2(xa, hw)}));

  // Grey regions: rectangles on the deck away from the heliport.
  for (int i = 0; i < prm.grey_regions; ++i) {
    for (int attempt = 0; attempt < 30; ++attempt) {
      const double hx = rng.uniform(0.1, 0.35) * S, hy = rng.uniform(0.1, 0.35) * S;
      const Vec2 c(rng.uniform(xa + hx, xf - hx), rng.uniform(-hw + hy, hw - hy));
      if (prm.helipad && std::abs(c.x()) < 0.5 * S + hx + 0.05 * S && std::abs(c.y()) < 0.5 * S + hy + 0.05 * S)
        continue;
      const double shade = rng.uniform(-25, 25);
      const Rgb col{std::clamp(prm.look.deck.r + 30 + shade, 0.0, 255.0),
                    std::clamp(prm.look.deck.g + 30 + shade, 0.0, 255.0),
                    std::clamp(prm.look.deck.b + 30 + shade, 0.0, 255.0)};
      sc.add_layer("grey region", col).add(DeckShape::rectangle(c, hx, hy));
      break;
    }
  }

  if (prm.deck_edge_lines) {
    const double w = prm.line_width_sizes * S, in = w;  // inset from the edge by one width
    DeckLayer& l = sc.add_layer("deck edge lines", prm.look.h);
    l.add(DeckShape::polygon({Vec2(xa + in, hw - in - w), Vec2(xf - in, hw - in - w), Vec2(xf - in, hw - in),
                              Vec2(xa + in, hw - in)}));
    l.add(DeckShape::polygon({Vec2(xa + in, -hw + in), Vec2(xf - in, -hw + in), Vec2(xf - in, -hw + in + w),
                              Vec2(xa + in, -hw + in + w)}));
    l.add(DeckShape::polygon({Vec2(xa + in, -hw + in + w), Vec2(xa + in + w, -hw + in + w),
                              Vec2(xa + in + w, hw - in - w), Vec2(xa + in, hw - in - w)}));
  }

  // Decoys, placed without overlapping each other or the heliport.
  auto& placed = out.placed;  // centre, radius
  placed.clear();
  if (prm.helipad) placed.emplace_back(Vec2::Zero(), 0.5 * std::sqrt(2.0) * S);
  for (int i = 0; i < prm.decoys; ++i) {
    const DecoyKind kind = prm.decoy_kinds[rng.below(prm.decoy_kinds.size())];
    const double size = rng.uniform(prm.decoy_min_sizes, prm.decoy_max_sizes) * S;
    const double radius = (kind == DecoyKind::kLines ? 1.05 : 0.72) * size;
    for (int attempt = 0; attempt < 60; ++attempt) {
      // The first decoy of a negative image sits where the heliport would be.
      const Vec2 c = (!prm.helipad && i == 0 && attempt == 0)
                         ? Vec2::Zero()
                         : Vec2(rng.uniform(xa + radius, std::max(xa + radius, xf - radius)),
                                rng.uniform(-hw + radius, std::max(-hw + radius, hw - radius)));
      bool free = true;
      for (const auto& [pc, pr] : placed) free = free && (c - pc).norm() > pr + radius;
      if (!free) continue;
      placed.emplace_back(c, radius);
      add_decoy(sc, kind, Placer{c, size, rng.uniform(-kPi, kPi)}, prm, rng);
      out.decoys.push_back(decoy_name(kind));
      break;
    }
  }

  if (prm.helipad) {
    HelipadLook look = prm.look;
    look.h = mix(look.h, look.pad, prm.wear);
    look.ring = mix(look.ring, look.pad, prm.wear);
    add_helipad(sc, g, look, false);  // validated above (the faded colours lie between valid ones)
    sc.background = prm.sea;  // add_helipad sets the deck colour; the deck layer carries it here
  }

  // Contamination on the heliport (fig. 23): dirt patches and scratches over the marks.
  const double half = 0.5 * S;
  for (int i = 0; i < prm.dirt_blobs; ++i) {
    const double r = prm.dirt_size_sizes * S * rng.uniform(0.5, 1.5);
    const Vec2 c(rng.uniform(-half + r, half - r), rng.uniform(-half + r, half - r));
    const Rgb dark{rng.uniform(40, 90), rng.uniform(38, 80), rng.uniform(30, 65)};
    DeckLayer& l = sc.add_layer("dirt", mix(prm.look.pad, dark, rng.uniform(0.3, 1.0)));
    l.add(blob(c, r, rng));
  }
  for (int i = 0; i < prm.scratches; ++i) {
    const Vec2 c(rng.uniform(-0.35, 0.35) * S, rng.uniform(-0.35, 0.35) * S);
    const Rgb col = mix(prm.look.pad, Rgb{35, 35, 35}, rng.uniform(0.4, 0.9));
    // (one expression, as before: the compiler's argument order fixes which draw is which)
    sc.add_layer("scratch", col)
        .add(DeckShape::rectangle(c, rng.uniform(0.15, 0.4) * S, rng.uniform(0.004, 0.015) * S, rng.uniform(-kPi, kPi)));
  }
  // Hard shadows: the lit side of a straight edge crossing the heliport.
  for (int i = 0; i < prm.shadows; ++i) {
    const Vec2 through(rng.uniform(-0.3, 0.3) * S, rng.uniform(-0.3, 0.3) * S);
    const double a = rng.uniform(-kPi, kPi);
    const Vec2 along(std::cos(a), std::sin(a)), across(-std::sin(a), std::cos(a));
    const double L = 4.0 * S;
    // The shadow falls on the deck only: clip it to the deck's rectangle.
    ClipPolygon poly;
    poly.n = 4;
    poly.v[0] = through - L * along;
    poly.v[1] = through + L * along;
    poly.v[2] = through + L * along + L * across;
    poly.v[3] = through - L * along + L * across;
    if (signed_area(poly) < 0) std::reverse(poly.v.begin(), poly.v.begin() + 4);
    clip_half_plane(poly, Vec2(1, 0), xf);
    clip_half_plane(poly, Vec2(-1, 0), -xa);
    clip_half_plane(poly, Vec2(0, 1), hw);
    clip_half_plane(poly, Vec2(0, -1), hw);
    if (poly.n < 3) continue;
    DeckLayer& l = sc.add_layer("shadow", Rgb{});
    l.multiply = prm.shadow_factor;
    l.add(DeckShape::polygon(poly.v.data(), poly.n));
  }

  if (prm.hangar) {
    Box3 b;
    b.min_D = Vec3(xf, -hw, -prm.hangar_height_sizes * S);
    b.max_D = Vec3(xf + prm.hangar_length_sizes * S, hw, 0.0);
    b.colour = prm.hangar_colour;
    out.boxes.push_back(b);
  }
}

void fill_polygon_C(const CameraModel& camera, const std::vector<Vec3>& poly, const Rgb& colour, cv::Mat* image,
                    cv::Mat* mask) {
  constexpr double kNear = 0.01;
  // Clip at z = kNear (Sutherland-Hodgman on one plane).
  thread_local std::vector<Vec3> clipped;  // scratch, reused (no allocation after the first frames)
  thread_local std::vector<Vec2> pts;
  thread_local PolygonFiller filler;       // its buffer grows once to the image's size
  clipped.clear();
  pts.clear();
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vec3& a = poly[i];
    const Vec3& b = poly[(i + 1) % poly.size()];
    const bool ina = a.z() >= kNear, inb = b.z() >= kNear;
    if (ina) clipped.push_back(a);
    if (ina != inb) clipped.push_back(a + (kNear - a.z()) / (b.z() - a.z()) * (b - a));
  }
  if (clipped.size() < 3) return;
  constexpr int kSub = 8;  // points per edge, so that distortion bends the edges
  const double lim = 1e5;
  for (std::size_t i = 0; i < clipped.size(); ++i) {
    const Vec3& a = clipped[i];
    const Vec3& b = clipped[(i + 1) % clipped.size()];
    for (int k = 0; k < kSub; ++k) {
      Vec2 uv;
      if (!camera.project(a + (b - a) * (static_cast<double>(k) / kSub), uv)) continue;
      pts.emplace_back(std::clamp(uv.x(), -lim, lim), std::clamp(uv.y(), -lim, lim));
    }
  }
  if (pts.size() < 3) return;
  // Exact area coverage (polygon_fill.hpp); the mask where at least half of a pixel is covered.
  filler.fill(pts.data(), static_cast<int>(pts.size()), colour, image, mask, 255);
}

void draw_boxes(const CameraModel& camera, const Pose& T_C_D, const std::vector<Box3>& boxes, cv::Mat& image,
                cv::Mat* mask) {
  const Vec3 cam_D = -(T_C_D.R.transpose() * T_C_D.t);
  const Vec3 sun_D = Vec3(0.3, 0.5, 1.0).normalized();  // direction the light travels
  thread_local std::vector<const Box3*> order;  // scratch, reused
  thread_local std::vector<Vec3> face;
  order.clear();
  for (const auto& b : boxes) order.push_back(&b);
  std::sort(order.begin(), order.end(), [&](const Box3* a, const Box3* b) {
    return (0.5 * (a->min_D + a->max_D) - cam_D).norm() > (0.5 * (b->min_D + b->max_D) - cam_D).norm();
  });
  for (const Box3* b : order) {
    const Vec3 lo = b->min_D, hi = b->max_D;
    for (int axis = 0; axis < 3; ++axis) {
      for (int side = 0; side < 2; ++side) {
        Vec3 n = Vec3::Zero();
        n[axis] = side == 0 ? -1.0 : 1.0;
        const double plane = side == 0 ? lo[axis] : hi[axis];
        if (n.dot(cam_D) - n[axis] * plane <= 0.0) continue;  // facing away
        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
        face.clear();
        for (const auto& [cu, cv_] : {std::pair{0, 0}, {1, 0}, {1, 1}, {0, 1}}) {
          Vec3 p;
          p[axis] = plane;
          p[u] = cu ? hi[u] : lo[u];
          p[v] = cv_ ? hi[v] : lo[v];
          face.push_back(T_C_D * p);
        }
        const double shade = 0.55 + 0.45 * std::max(0.0, -n.dot(sun_D));
        fill_polygon_C(camera, face, Rgb{b->colour.r * shade, b->colour.g * shade, b->colour.b * shade}, &image, mask);
      }
    }
  }
}

}  // namespace shipland::render
