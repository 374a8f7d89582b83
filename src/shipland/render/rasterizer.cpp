#include "shipland/render/rasterizer.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "shipland/render/camera_response.hpp"
#include "shipland/render/coverage.hpp"

namespace shipland::render {

namespace {
constexpr int kRootTile = 16;  ///< side of the top-level tiles, pixels
constexpr int kMaxDepth = 8;   ///< quadtree levels from 16 px down to 1 px, with room to spare
constexpr int kLeaf = 4;       ///< blocks this small are done pixel by pixel from one grid of corners

enum : std::uint8_t { kOut = 0, kIn = 1, kMixed = 2 };

std::uint8_t to_u8(double v) { return static_cast<std::uint8_t>(std::clamp(v + 0.5, 0.0, 255.0)); }

/// A shadow acts on the light: the colour's exposure times the factor, through the camera response.
Rgb shade(const Rgb& c, double factor) {
  const CameraResponse& resp = CameraResponse::standard();
  return {resp.shade(c.r, factor), resp.shade(c.g, factor), resp.shade(c.b, factor)};
}
}  // namespace

struct Rasterizer::Footprint {
  std::array<Vec2, 4> q;  ///< deck points of the tile's corners: (x0,y0), (x1,y0), (x1,y1), (x0,y1)
  Vec2 c;                 ///< centre (mean of the corners)
  double r = 0.0;         ///< radius of a disk around c containing the whole footprint, metres
};

Rasterizer::Rasterizer(const CameraModel& camera) : camera_(camera) {
  camera_.check();
  distorted_ = camera_.has_distortion();
  if (!distorted_) return;
  const int W = camera_.width_px, H = camera_.height_px;
  corner_delta_.resize(2 * static_cast<std::size_t>(W + 1) * static_cast<std::size_t>(H + 1));
  for (int iy = 0; iy <= H; ++iy) {
    for (int ix = 0; ix <= W; ++ix) {
      const Vec2 lin((ix - 0.5 - camera_.cx_px) / camera_.fx_px, (iy - 0.5 - camera_.cy_px) / camera_.fy_px);
      const Vec2 und = camera_.undistort(lin);
      const std::size_t k = 2 * (static_cast<std::size_t>(iy) * (W + 1) + ix);
      corner_delta_[k] = static_cast<float>(und.x() - lin.x());
      corner_delta_[k + 1] = static_cast<float>(und.y() - lin.y());
    }
  }
}

void Rasterizer::set_pose(const Pose& T_C_D) {
  // A pixel ray p_C = s m, m = (x, y, 1), meets the deck where (R_D_C (p_C - t_C_D))_z = 0.
  // With a = R_D_C t_C_D and r_k the k-th row of R_D_C: s = a_z / (r_3 . m) and
  // p_D = (a_z r_1 - a_x r_3, a_z r_2 - a_y r_3) . m / (r_3 . m). Valid where s > 0.
  const Mat3 R_D_C = T_C_D.R.transpose();
  const Vec3 a = R_D_C * T_C_D.t;
  G_.row(0) = a.z() * R_D_C.row(0) - a.x() * R_D_C.row(2);
  G_.row(1) = a.z() * R_D_C.row(1) - a.y() * R_D_C.row(2);
  G_.row(2) = R_D_C.row(2);
}

Vec2 Rasterizer::normalized_corner(int ix, int iy) const {
  Vec2 xn((ix - 0.5 - camera_.cx_px) / camera_.fx_px, (iy - 0.5 - camera_.cy_px) / camera_.fy_px);
  if (distorted_) {
    const std::size_t k = 2 * (static_cast<std::size_t>(iy) * (camera_.width_px + 1) + ix);
    xn.x() += static_cast<double>(corner_delta_[k]);
    xn.y() += static_cast<double>(corner_delta_[k + 1]);
  }
  return xn;
}

bool Rasterizer::deck_point(const Vec2& xn, Vec2& p_D) const {
  const double X = G_(0, 0) * xn.x() + G_(0, 1) * xn.y() + G_(0, 2);
  const double Y = G_(1, 0) * xn.x() + G_(1, 1) * xn.y() + G_(1, 2);
  const double Wh = G_(2, 0) * xn.x() + G_(2, 1) * xn.y() + G_(2, 2);
  if (!(Wh > 1e-9)) return false;  // ray parallel to the deck or hitting it behind the camera
  p_D = Vec2(X / Wh, Y / Wh);
  return true;
}

bool Rasterizer::footprint(const Corners& c, Footprint& f) const {
  Vec2 sum = Vec2::Zero();
  for (int k = 0; k < 4; ++k) {
    if (!c[k].ok) return false;
    f.q[k] = c[k].p;
    sum += f.q[k];
  }
  f.c = 0.25 * sum;
  double r2 = 0.0;
  for (const auto& q : f.q) r2 = std::max(r2, (q - f.c).squaredNorm());
  // With distortion the footprint's edges bow slightly; 5% covers that with a wide margin.
  f.r = std::sqrt(r2) * (distorted_ ? 1.05 : 1.0 + 1e-9);
  return true;
}

namespace {
std::uint8_t classify(const DeckLayer& layer, const Vec2& c, double r) {
  if (c.x() + r < layer.bbox_min.x() || c.x() - r > layer.bbox_max.x() || c.y() + r < layer.bbox_min.y() ||
      c.y() - r > layer.bbox_max.y())
    return kOut;
  std::uint8_t s = kOut;
  for (const auto& piece : layer.pieces) {
    if (c.x() + r < piece.bbox_min.x() || c.x() - r > piece.bbox_max.x() || c.y() + r < piece.bbox_min.y() ||
        c.y() - r > piece.bbox_max.y())
      continue;
    const double sd = piece.signed_distance(c);
    if (sd < -r) return kIn;
    if (sd <= r) s = kMixed;
  }
  return s;
}

/// Area of the footprint `quad` (signed area `quad_area`) covered by one shape, as a fraction.
double piece_coverage(const DeckShape& piece, const ClipPolygon& quad, double quad_area, const Vec2& c, double r) {
  const double sd = piece.signed_distance(c);
  if (sd < -r) return 1.0;
  if (sd > r) return 0.0;
  if (piece.kind == DeckShape::Kind::kConvexPolygon) {
    ClipPolygon p = quad;
    for (int i = 0; i < piece.n; ++i)
      if (piece.normals[i].dot(c) - piece.offsets[i] > -r) clip_half_plane(p, piece.normals[i], piece.offsets[i]);
    return signed_area(p) / quad_area;
  }
  const double rho = (c - piece.centre).norm();
  const auto disk = [&](double R) {
    if (rho + r <= R) return quad_area;
    if (rho - r >= R) return 0.0;
    return disk_intersection_area(quad, piece.centre, R);
  };
  const double inner = piece.radius_inner_m > 0.0 ? disk(piece.radius_inner_m) : 0.0;
  return (disk(piece.radius_outer_m) - inner) / quad_area;
}

/// Composites one layer over a pixel's colour (b, g, r) given the layer's coverage `cov` of the
/// pixel (0..1]: a multiplying layer (a shadow) scales the light reaching the footprint through the
/// camera response; a colour layer blends by coverage. Returns true for a colour layer.
bool composite_layer(const DeckLayer& layer, double cov, double& b, double& g, double& r) {
  if (layer.multiply >= 0.0) {
    const double m = 1.0 - cov * (1.0 - layer.multiply);
    const CameraResponse& resp = CameraResponse::standard();
    b = resp.shade(b, m);
    g = resp.shade(g, m);
    r = resp.shade(r, m);
    return false;
  }
  b += cov * (layer.colour.b - b);
  g += cov * (layer.colour.g - g);
  r += cov * (layer.colour.r - r);
  return true;
}
}  // namespace

void Rasterizer::write_pixel(int x, int y, double b, double g, double r, double pad_cov) {
  auto* px = image_->ptr<std::uint8_t>(y) + 3 * x;
  px[0] = to_u8(b);
  px[1] = to_u8(g);
  px[2] = to_u8(r);
  if (cov_) cov_[static_cast<std::size_t>(y) * cov_stride_ + x] = static_cast<float>(pad_cov);
}

void Rasterizer::fill(int x0, int y0, int x1, int y1, const std::uint8_t* st) {
  const std::size_t L = scene_->layers.size();
  const bool pad_in = scene_->pad_layer >= 0 && st[scene_->pad_layer] == kIn;
  std::array<std::uint8_t, 3> mixed_colour{};
  const std::array<std::uint8_t, 3>* colour = &mixed_colour;
  if (has_multiply_) {  // shadows: compose in order
    Rgb c = scene_->background;
    for (std::size_t l = 0; l < L; ++l) {
      if (st[l] != kIn) continue;
      const auto& layer = scene_->layers[l];
      if (layer.multiply >= 0.0) {
        c = shade(c, layer.multiply);
      } else {
        c = layer.colour;
      }
    }
    mixed_colour = {to_u8(c.b), to_u8(c.g), to_u8(c.r)};
  } else {
    std::size_t top = L;  // the background unless a layer covers the tile
    for (std::size_t l = 0; l < L; ++l)
      if (st[l] == kIn) top = l;
    colour = &layer_bgr_[top];
  }
  const auto& c = *colour;
  const int w = x1 - x0;
  if (w == 1 && y1 - y0 == 1) {  // one pixel (from leaf())
    std::memcpy(image_->ptr<std::uint8_t>(y0) + 3 * x0, c.data(), 3);
    if (cov_) cov_[static_cast<std::size_t>(y0) * cov_stride_ + x0] = pad_in ? 1.0f : 0.0f;
    if (pad_in) stats_.pad_area_px += 1.0;
    return;
  }
  std::array<std::uint8_t, 3 * kRootTile> row{};
  for (int i = 0; i < w; ++i) {
    row[3 * i] = c[0];
    row[3 * i + 1] = c[1];
    row[3 * i + 2] = c[2];
  }
  for (int y = y0; y < y1; ++y) {
    std::memcpy(image_->ptr<std::uint8_t>(y) + 3 * x0, row.data(), 3 * static_cast<std::size_t>(w));
    if (cov_) std::fill_n(cov_ + static_cast<std::size_t>(y) * cov_stride_ + x0, w, pad_in ? 1.0f : 0.0f);
  }
  if (pad_in) stats_.pad_area_px += static_cast<double>(w) * (y1 - y0);
  ++stats_.uniform_tiles;
}

void Rasterizer::pixel_point_sample(int x, int y) {
  // Used only where a pixel's corner ray misses the deck (the horizon): sample its centre.
  const Vec2 xn = 0.25 * (normalized_corner(x, y) + normalized_corner(x + 1, y) + normalized_corner(x, y + 1) +
                          normalized_corner(x + 1, y + 1));
  Vec2 p;
  if (!deck_point(xn, p)) {
    write_pixel(x, y, scene_->sky.b, scene_->sky.g, scene_->sky.r, 0.0);
    return;
  }
  Rgb c = scene_->background;
  double pad = 0.0;
  for (std::size_t l = 0; l < scene_->layers.size(); ++l) {
    const auto& layer = scene_->layers[l];
    for (const auto& piece : layer.pieces)
      if (piece.contains(p)) {
        c = layer.multiply >= 0.0 ? shade(c, layer.multiply) : layer.colour;
        if (static_cast<int>(l) == scene_->pad_layer) pad = 1.0;
        break;
      }
  }
  write_pixel(x, y, c.b, c.g, c.r, pad);
}

void Rasterizer::pixel_exact(int x, int y, const Footprint& f, const std::uint8_t* st) {
  ClipPolygon quad;
  quad.n = 4;
  for (int k = 0; k < 4; ++k) quad.v[k] = f.q[k];
  const double area = signed_area(quad);
  if (!(std::abs(area) > 0.0)) {
    pixel_point_sample(x, y);
    return;
  }
  double b = scene_->background.b, g = scene_->background.g, r = scene_->background.r, pad = 0.0;
  const auto& layers = scene_->layers;
  for (std::size_t l = 0; l < layers.size(); ++l) {
    double cov = 0.0;
    if (st[l] == kIn) {
      cov = 1.0;
    } else if (st[l] == kMixed) {
      for (const auto& piece : layers[l].pieces) cov += piece_coverage(piece, quad, area, f.c, f.r);
      cov = std::clamp(cov, 0.0, 1.0);
    }
    if (cov <= 0.0) continue;
    if (composite_layer(layers[l], cov, b, g, r) && static_cast<int>(l) == scene_->pad_layer) pad = cov;
  }
  stats_.pad_area_px += pad;
  ++stats_.exact_pixels;
  write_pixel(x, y, b, g, r, pad);
}

void Rasterizer::tile(int x0, int y0, int x1, int y1, int depth, const Corners& c) {
  const std::size_t L = scene_->layers.size();
  const bool single = (x1 - x0 == 1) && (y1 - y0 == 1);  // only where a corner ray misses the deck
  const auto subdivide = [&] {
    // The children's corners: the parent's four plus at most five new ray casts.
    const int xm = x0 + (x1 - x0 + 1) / 2, ym = y0 + (y1 - y0 + 1) / 2;
    const Corner top = corner(xm, y0), right = corner(x1, ym), bottom = corner(xm, y1), left = corner(x0, ym);
    const Corner mid = corner(xm, ym);
    tile(x0, y0, xm, ym, depth + 1, {c[0], top, mid, left});
    if (xm < x1) tile(xm, y0, x1, ym, depth + 1, {top, c[1], right, mid});
    if (ym < y1) tile(x0, ym, xm, y1, depth + 1, {left, mid, bottom, c[3]});
    if (xm < x1 && ym < y1) tile(xm, ym, x1, y1, depth + 1, {mid, right, c[2], bottom});
  };
  Footprint f;
  if (!footprint(c, f)) {
    if (single) {
      pixel_point_sample(x0, y0);
    } else {
      // Children must classify every layer afresh: mark this level all mixed.
      std::fill_n(states_.begin() + static_cast<std::ptrdiff_t>(depth * L), L, kMixed);
      subdivide();
    }
    return;
  }
  const std::uint8_t* parent = depth == 0 ? nullptr : states_.data() + (depth - 1) * L;
  std::uint8_t* st = states_.data() + depth * L;
  bool mixed = false;
  for (std::size_t l = 0; l < L; ++l) {
    st[l] = (parent && parent[l] != kMixed) ? parent[l] : classify(scene_->layers[l], f.c, f.r);
    mixed = mixed || st[l] == kMixed;
  }
  if (!mixed) {
    fill(x0, y0, x1, y1, st);
  } else if (x1 - x0 <= kLeaf && y1 - y0 <= kLeaf) {
    leaf(x0, y0, x1, y1, depth + 1);
  } else {
    subdivide();
  }
}

Rasterizer::Corner Rasterizer::corner(int ix, int iy) const {
  Corner k;
  k.ok = deck_point(normalized_corner(ix, iy), k.p);
  return k;
}

void Rasterizer::leaf(int x0, int y0, int x1, int y1, int depth) {
  // The block's pixel corners, each ray-cast once (instead of four times, once per pixel).
  constexpr int kN = kLeaf + 1;
  std::array<Vec2, kN * kN> q;
  std::array<bool, kN * kN> ok;
  for (int j = 0; j <= y1 - y0; ++j)
    for (int i = 0; i <= x1 - x0; ++i) ok[j * kN + i] = deck_point(normalized_corner(x0 + i, y0 + j), q[j * kN + i]);
  const std::size_t L = scene_->layers.size();
  const std::uint8_t* parent = states_.data() + (depth - 1) * L;
  std::uint8_t* st = states_.data() + depth * L;
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      const int k = (y - y0) * kN + (x - x0);
      if (!(ok[k] && ok[k + 1] && ok[k + kN] && ok[k + kN + 1])) {
        pixel_point_sample(x, y);
        continue;
      }
      Footprint f;
      f.q = {q[k], q[k + 1], q[k + kN + 1], q[k + kN]};
      f.c = 0.25 * (f.q[0] + f.q[1] + f.q[2] + f.q[3]);
      double r2 = 0.0;
      for (const auto& v : f.q) r2 = std::max(r2, (v - f.c).squaredNorm());
      f.r = std::sqrt(r2) * (distorted_ ? 1.05 : 1.0 + 1e-9);
      bool mixed = false;
      for (std::size_t l = 0; l < L; ++l) {
        st[l] = parent[l] != kMixed ? parent[l] : classify(scene_->layers[l], f.c, f.r);
        mixed = mixed || st[l] == kMixed;
      }
      if (mixed) {
        pixel_exact(x, y, f, st);
      } else {
        fill(x, y, x + 1, y + 1, st);
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Span path. Without distortion the deck-to-image map is a homography: the scene's convex polygons
// are convex polygons in the image and its circles are ellipses. Each image row is then cut into
// runs at the pixel columns where some piece starts or stops touching or wholly covering the row's
// pixels; a run where no layer is partial is one colour (filled at once); pixels in the other runs
// get exact coverage: the area of the pixel square inside a polygon (closed form for one edge,
// clipping at corners) in the image, and for circles the deck-area coverage of the reference path.

namespace {
/// Area of the unit pixel square (centred) on the side a dx + b dy + s <= 0 of a line, (a, b) unit.
double half_plane_pixel_area(double a, double b, double s) {
  double A = std::abs(a), B = std::abs(b);
  if (A < B) std::swap(A, B);
  const double h1 = 0.5 * (A - B), h2 = 0.5 * (A + B), t = -s;
  if (t <= -h2) return 0.0;
  if (t >= h2) return 1.0;
  if (B < 1e-9) return std::clamp(0.5 + t / A, 0.0, 1.0);
  if (t < -h1) return (t + h2) * (t + h2) / (2.0 * A * B);
  if (t <= h1) return 0.5 + t / A;
  return 1.0 - (h2 - t) * (h2 - t) / (2.0 * A * B);
}

int clamp_index(double v, int W) { return static_cast<int>(std::clamp(v, -1.0, static_cast<double>(W) + 1.0)); }

/// Pixel ranges of a convex region in the row band [y0, y1]: xl(Y) is its convex left boundary, xr
/// its concave right boundary, on its rows [ry0, ry1]; lm / rm its leftmost / rightmost points.
template <class XL, class XR>
void region_spans(double y0, double y1, double ry0, double ry1, const Vec2& lm, const Vec2& rm, XL xl, XR xr, int W,
                  int& mix_lo, int& in_lo, int& in_hi, int& mix_hi) {
  constexpr double kEps = 1e-7;
  mix_lo = in_lo = in_hi = mix_hi = 0;
  const double ya = std::max(y0, ry0), yb = std::min(y1, ry1);
  if (!(ya < yb)) return;
  double lmin = std::min(xl(ya), xl(yb)), rmax = std::max(xr(ya), xr(yb));
  if (lm.y() > ya && lm.y() < yb) lmin = std::min(lmin, lm.x());
  if (rm.y() > ya && rm.y() < yb) rmax = std::max(rmax, rm.x());
  mix_lo = std::clamp(clamp_index(std::floor(lmin - 0.5 - kEps), W) + 1, 0, W);
  mix_hi = std::clamp(clamp_index(std::ceil(rmax + 0.5 + kEps), W), 0, W);
  if (ry0 <= y0 && ry1 >= y1) {  // the band lies within the region's rows: an interior may exist
    const double lmax = std::max(xl(y0), xl(y1)), rmin = std::min(xr(y0), xr(y1));
    in_lo = std::clamp(clamp_index(std::ceil(lmax + 0.5 + kEps), W), mix_lo, mix_hi);
    in_hi = std::clamp(clamp_index(std::floor(rmin - 0.5 - kEps), W) + 1, in_lo, mix_hi);
  }
  if (mix_lo >= mix_hi) mix_lo = mix_hi = in_lo = in_hi = 0;
}

std::uint8_t span_state(const int s[4], int x) {
  if (x < s[0] || x >= s[3]) return kOut;
  return (x >= s[1] && x < s[2]) ? kIn : kMixed;
}
}  // namespace

Rasterizer::Spans Rasterizer::polygon_spans(const ImagePiece& p, double y0, double y1) const {
  const auto xl = [&](double Y) {
    double v = -1e300;
    for (int i = 0; i < p.nl; ++i) v = std::max(v, p.left[i].x() * Y + p.left[i].y());
    return v;
  };
  const auto xr = [&](double Y) {
    double v = 1e300;
    for (int i = 0; i < p.nr; ++i) v = std::min(v, p.right[i].x() * Y + p.right[i].y());
    return v;
  };
  Spans s;
  region_spans(y0, y1, p.y_min, p.y_max, p.leftmost, p.rightmost, xl, xr, camera_.width_px, s.mix_lo, s.in_lo,
               s.in_hi, s.mix_hi);
  return s;
}

Rasterizer::Spans Rasterizer::ellipse_spans(const Ellipse& e, double y0, double y1) const {
  // Row Y: A u^2 + (B Y + D) u + (C Y^2 + E Y + F) = 0.
  const auto root = [&](double Y, double sign) {
    const double b = e.B * Y + e.D, c = (e.C * Y + e.E) * Y + e.F;
    const double disc = std::max(0.0, b * b - 4.0 * e.A * c);
    return (-b + sign * std::sqrt(disc)) / (2.0 * e.A);
  };
  Spans s;
  region_spans(y0, y1, e.y_min, e.y_max, e.leftmost, e.rightmost, [&](double Y) { return root(Y, -1.0); },
               [&](double Y) { return root(Y, 1.0); }, camera_.width_px, s.mix_lo, s.in_lo, s.in_hi, s.mix_hi);
  return s;
}

bool Rasterizer::setup_spans(const Pose& T_C_D) {
  const int W = camera_.width_px, H = camera_.height_px;
  // Every pixel must see the deck: the image's four corners do (the set of those that do is convex).
  double z_min = 1e300;
  const Mat3& R = T_C_D.R;
  const Vec3& t = T_C_D.t;
  for (const auto& [ix, iy] : {std::pair{0, 0}, std::pair{W, 0}, std::pair{W, H}, std::pair{0, H}}) {
    Vec2 p;
    if (!deck_point(normalized_corner(ix, iy), p)) return false;
    z_min = std::min(z_min, R(2, 0) * p.x() + R(2, 1) * p.y() + t.z());
  }
  if (!(z_min > 0.0)) return false;
  z_min *= 0.5;  // deck points nearer than this are out of view: clip there
  const auto to_cam = [&](const Vec2& p) { return Vec3(R(0, 0) * p.x() + R(0, 1) * p.y() + t.x(),
                                                       R(1, 0) * p.x() + R(1, 1) * p.y() + t.y(),
                                                       R(2, 0) * p.x() + R(2, 1) * p.y() + t.z()); };
  const auto to_img = [&](const Vec3& c) {
    return Vec2(camera_.fx_px * c.x() / c.z() + camera_.cx_px, camera_.fy_px * c.y() / c.z() + camera_.cy_px);
  };
  // Deck -> image homography (homogeneous), for the circles' conics.
  Mat3 Hm;
  Hm.col(0) = R.col(0);
  Hm.col(1) = R.col(1);
  Hm.col(2) = t;
  Hm = camera_.K() * Hm;
  const Mat3 Hinv = Hm.inverse();
  const auto ellipse = [&](const Vec2& c, double radius, Ellipse& e) {
    Mat3 M;
    M << 1, 0, -c.x(), 0, 1, -c.y(), -c.x(), -c.y(), c.squaredNorm() - radius * radius;
    Mat3 Q = Hinv.transpose() * M * Hinv;
    Q /= Q.norm();
    e.A = Q(0, 0), e.B = 2 * Q(0, 1), e.C = Q(1, 1), e.D = 2 * Q(0, 2), e.E = 2 * Q(1, 2), e.F = Q(2, 2);
    const double det = 4 * e.A * e.C - e.B * e.B;
    if (!(e.A > 0.0 && e.C > 0.0 && det > 0.0)) return false;
    const auto roots = [](double a, double b, double cc, double& r0, double& r1) {
      const double disc = b * b - 4 * a * cc;
      if (!(disc > 0.0)) return false;
      const double sq = std::sqrt(disc);
      r0 = (-b - sq) / (2 * a);
      r1 = (-b + sq) / (2 * a);
      return true;
    };
    if (!roots(det, 4 * e.A * e.E - 2 * e.B * e.D, 4 * e.A * e.F - e.D * e.D, e.y_min, e.y_max)) return false;
    double u0, u1;
    if (!roots(det, 4 * e.C * e.D - 2 * e.B * e.E, 4 * e.C * e.F - e.E * e.E, u0, u1)) return false;
    e.leftmost = Vec2(u0, -(e.B * u0 + e.E) / (2 * e.C));
    e.rightmost = Vec2(u1, -(e.B * u1 + e.E) / (2 * e.C));
    // Centre (the conic's gradient vanishes) and the map to the unit disk: inside <=>
    // (p - c)^T S (p - c) <= k, S = [[A, B/2], [B/2, C]], k = -conic(c) > 0; S / k = L^T L.
    e.centre = Vec2((e.B * e.E - 2 * e.C * e.D) / det, (e.B * e.D - 2 * e.A * e.E) / det);
    const double cu = e.centre.x(), cv = e.centre.y();
    const double k = -((e.A * cu + e.B * cv + e.D) * cu + (e.C * cv + e.E) * cv + e.F);
    if (!(k > 0.0)) return false;
    e.l11 = std::sqrt(e.A / k);
    e.l12 = 0.5 * e.B / k / e.l11;
    const double l22_sq = e.C / k - e.l12 * e.l12;
    if (!(l22_sq > 0.0)) return false;
    e.l22 = std::sqrt(l22_sq);
    e.inv_ex2 = 1.0 / (e.l11 * e.l11);
    e.inv_ey2 = 1.0 / (e.l12 * e.l12 + e.l22 * e.l22);
    e.half_diag = 0.5 * std::max(std::hypot(e.l11 + e.l12, e.l22), std::hypot(e.l11 - e.l12, e.l22));
    return true;
  };
  pieces_.clear();
  const auto& layers = scene_->layers;
  std::size_t total = 0;  // capacity for every piece, so that later poses do not allocate
  for (const auto& layer : layers) total += layer.pieces.size();
  pieces_.reserve(total);
  active_.reserve(total);
  breaks_.reserve(8 * total + 2);
  for (std::size_t l = 0; l < layers.size(); ++l) {
    for (const auto& shape : layers[l].pieces) {
      ImagePiece ip;
      ip.layer = static_cast<int>(l);
      ip.shape = &shape;
      if (shape.kind == DeckShape::Kind::kAnnulus) {
        ip.annulus = true;
        // The whole circle must be in front of the camera (its bounding square is).
        const double Ro = shape.radius_outer_m;
        for (const Vec2& d : {Vec2(-Ro, -Ro), Vec2(Ro, -Ro), Vec2(Ro, Ro), Vec2(-Ro, Ro)})
          if (!(to_cam(shape.centre + d).z() > z_min)) return false;
        if (!ellipse(shape.centre, Ro, ip.outer)) return false;
        ip.has_inner = shape.radius_inner_m > 0.0;
        if (ip.has_inner && !ellipse(shape.centre, shape.radius_inner_m, ip.inner)) return false;
        ip.y_min = ip.outer.y_min;
        ip.y_max = ip.outer.y_max;
        if (ip.y_max < -1.0 || ip.y_min > H + 1.0 || ip.outer.rightmost.x() < -1.0 || ip.outer.leftmost.x() > W + 1.0)
          continue;
        pieces_.push_back(ip);
        continue;
      }
      // Polygon: clipped to the near deck half-plane z_C >= z_min, then projected.
      ClipPolygon poly;
      poly.n = shape.n;
      for (int i = 0; i < shape.n; ++i) poly.v[i] = shape.vertices[i];
      clip_half_plane(poly, Vec2(-R(2, 0), -R(2, 1)), t.z() - z_min);
      if (poly.n < 3) continue;
      std::array<Vec2, kMaxClipVertices> v;
      Vec2 centroid = Vec2::Zero();
      for (int i = 0; i < poly.n; ++i) {
        v[i] = to_img(to_cam(poly.v[i]));
        centroid += v[i];
      }
      centroid /= poly.n;
      ip.y_min = 1e300, ip.y_max = -1e300;
      ip.leftmost = Vec2(1e300, 0), ip.rightmost = Vec2(-1e300, 0);
      for (int i = 0; i < poly.n; ++i) {
        ip.y_min = std::min(ip.y_min, v[i].y());
        ip.y_max = std::max(ip.y_max, v[i].y());
        if (v[i].x() < ip.leftmost.x()) ip.leftmost = v[i];
        if (v[i].x() > ip.rightmost.x()) ip.rightmost = v[i];
      }
      if (ip.y_max < -1.0 || ip.y_min > H + 1.0 || ip.rightmost.x() < -1.0 || ip.leftmost.x() > W + 1.0) continue;
      for (int i = 0; i < poly.n; ++i) {
        const Vec2 d = v[(i + 1) % poly.n] - v[i];
        const double len = d.norm();
        if (!(len > 1e-9)) continue;
        double a = d.y() / len, b = -d.x() / len, c = -(a * v[i].x() + b * v[i].y());
        if (a * centroid.x() + b * centroid.y() + c > 0.0) a = -a, b = -b, c = -c;
        ip.line[ip.n++] = {a, b, c, 0.5 * (std::abs(a) + std::abs(b))};
        if (a > 1e-9) ip.right[ip.nr++] = Vec2(-b / a, -c / a);  // u <= m v + k
        else if (a < -1e-9) ip.left[ip.nl++] = Vec2(-b / a, -c / a);  // u >= m v + k
      }
      if (ip.n < 3 || ip.nl == 0 || ip.nr == 0) continue;
      pieces_.push_back(ip);
    }
  }
  return true;
}

double Rasterizer::polygon_pixel_coverage(const ImagePiece& p, int x, int y) const {
  std::array<int, 16> crossing;
  int nc = 0;
  for (int i = 0; i < p.n; ++i) {
    const auto& L = p.line[i];
    const double s = L[0] * x + L[1] * y + L[2];
    if (s >= L[3]) return 0.0;
    if (s > -L[3]) crossing[nc++] = i;
  }
  if (nc == 0) return 1.0;
  if (nc == 1) {
    const auto& L = p.line[crossing[0]];
    return half_plane_pixel_area(L[0], L[1], L[0] * x + L[1] * y + L[2]);
  }
  ClipPolygon q;  // a corner: clip the pixel square (local coordinates) by each crossing edge
  q.n = 4;
  q.v[0] = Vec2(-0.5, -0.5), q.v[1] = Vec2(0.5, -0.5), q.v[2] = Vec2(0.5, 0.5), q.v[3] = Vec2(-0.5, 0.5);
  for (int k = 0; k < nc; ++k) {
    const auto& L = p.line[crossing[k]];
    clip_half_plane(q, Vec2(L[0], L[1]), -(L[0] * x + L[1] * y + L[2]));
  }
  return std::clamp(signed_area(q), 0.0, 1.0);
}

double Rasterizer::ellipse_pixel_coverage(const Ellipse& e, int x, int y) {
  // The pixel's centre in the disk's coordinates; wholly in or out when its circumscribed circle is.
  const double du = x - e.centre.x(), dv = y - e.centre.y();
  const Vec2 wc(e.l11 * du + e.l12 * dv, e.l22 * dv);
  const double r2 = wc.squaredNorm(), h = e.half_diag;
  if (h < 1.0 && r2 <= (1.0 - h) * (1.0 - h)) return 1.0;
  if (r2 >= (1.0 + h) * (1.0 + h)) return 0.0;
  const Vec2 ex(e.l11, 0.0), ey(e.l12, e.l22);
  const double area = unit_disk_parallelogram_area(wc - 0.5 * (ex + ey), ex, ey, e.inv_ex2, e.inv_ey2);
  return std::clamp(area / (e.l11 * e.l22), 0.0, 1.0);
}

// A run of pixels in one row where every active piece keeps one state. `top` is the highest colour
// layer that wholly covers the run (-1: none, the background shows), `first_above` the first active
// piece of a higher layer: only those (shadows wholly in, pieces partly in) change the colour.

void Rasterizer::span_fill(int y, int xa, int xb, int top, std::size_t first_above, bool pad_in) {
  std::array<std::uint8_t, 3> c = layer_bgr_[top >= 0 ? static_cast<std::size_t>(top) : scene_->layers.size()];
  if (has_multiply_) {  // shadows wholly over the run, each layer once
    Rgb col = top >= 0 ? scene_->layers[static_cast<std::size_t>(top)].colour : scene_->background;
    bool shaded = false;
    int last = -1;
    for (std::size_t j = first_above; j < active_.size(); ++j) {
      const Active& a = active_[j];
      if (a.state != kIn || a.layer == last) continue;  // (a colour layer above top is never in)
      last = a.layer;
      col = shade(col, scene_->layers[static_cast<std::size_t>(a.layer)].multiply);
      shaded = true;
    }
    if (shaded) c = {to_u8(col.b), to_u8(col.g), to_u8(col.r)};
  }
  std::uint8_t* row = image_->ptr<std::uint8_t>(y) + 3 * xa;
  const int n = xb - xa;
  if (c[0] == c[1] && c[1] == c[2]) {
    std::memset(row, c[0], 3 * static_cast<std::size_t>(n));
  } else {
    std::uint8_t* pattern = run_row_.data();
    if (pattern[0] != c[0] || pattern[1] != c[1] || pattern[2] != c[2])
      for (int i = 0; i < camera_.width_px; ++i) std::memcpy(pattern + 3 * i, c.data(), 3);
    std::memcpy(row, pattern, 3 * static_cast<std::size_t>(n));
  }
  if (cov_) std::fill_n(cov_ + static_cast<std::size_t>(y) * cov_stride_ + xa, n, pad_in ? 1.0f : 0.0f);
  if (pad_in) stats_.pad_area_px += n;
  ++stats_.uniform_tiles;
}

namespace {
inline double clamp01(double v) { return v < 0.0 ? 0.0 : (v > 1.0 ? 1.0 : v); }
}  // namespace

void Rasterizer::span_pixel_exact(int x, int y, int top, std::size_t first_above, std::uint8_t pad_state) {
  const auto& layers = scene_->layers;
  const Rgb& base = top >= 0 ? layers[static_cast<std::size_t>(top)].colour : scene_->background;
  double b = base.b, g = base.g, r = base.r;
  const auto coverage = [&](const Active& a) {
    const ImagePiece& p = pieces_[static_cast<std::size_t>(a.piece)];
    if (!a.annulus) return polygon_pixel_coverage(p, x, y);
    // The outer ellipse's image-area coverage minus the hole's.
    const double outer = ellipse_pixel_coverage(p.outer, x, y);
    return outer > 0.0 && p.has_inner ? std::max(0.0, outer - ellipse_pixel_coverage(p.inner, x, y)) : outer;
  };
  // The pad layer's own coverage (the visible-area statistic), even where a higher layer hides it.
  double pad = pad_state == kIn ? 1.0 : 0.0;
  const int pad_layer = scene_->pad_layer;
  if (pad_state == kMixed && pad_layer <= top) {
    for (std::size_t j = 0; j < first_above; ++j)
      if (active_[j].layer == pad_layer && active_[j].state == kMixed) pad += coverage(active_[j]);
    pad = clamp01(pad);
  }
  // The layers above `top`, in order: shadows wholly in, and pieces partly in (by their coverage).
  std::size_t j = first_above;
  while (j < active_.size()) {
    const int l = active_[j].layer;
    double cov = 0.0;
    bool in = false;
    for (; j < active_.size() && active_[j].layer == l; ++j) {
      const Active& a = active_[j];
      if (a.state == kIn) in = true;
      else if (a.state == kMixed && !in) cov += coverage(a);
    }
    cov = in ? 1.0 : clamp01(cov);
    if (cov <= 0.0) continue;
    if (composite_layer(layers[static_cast<std::size_t>(l)], cov, b, g, r) && l == pad_layer) pad = cov;
  }
  stats_.pad_area_px += pad;
  ++stats_.exact_pixels;
  write_pixel(x, y, b, g, r, pad);
}

void Rasterizer::render_spans() {
  const int W = camera_.width_px, H = camera_.height_px;
  run_row_.resize(3 * static_cast<std::size_t>(W));
  std::memset(run_row_.data(), 0, run_row_.size());
  const int pad_layer = scene_->pad_layer;
  constexpr int kShift = 20;  // breaks_: column << kShift | active index (columns are in [0, W])
  const auto state_at = [](const Active& a, int x) {
    const int o[4] = {a.outer.mix_lo, a.outer.in_lo, a.outer.in_hi, a.outer.mix_hi};
    std::uint8_t s = span_state(o, x);
    if (s != kOut && a.annulus) {
      const int in[4] = {a.inner.mix_lo, a.inner.in_lo, a.inner.in_hi, a.inner.mix_hi};
      const std::uint8_t h = span_state(in, x);  // the hole
      if (h == kIn) s = kOut;
      else if (h == kMixed) s = kMixed;
    }
    return s;
  };
  for (int y = 0; y < H; ++y) {
    const double y0 = y - 0.5, y1 = y + 0.5;
    active_.clear();
    breaks_.clear();
    for (std::size_t i = 0; i < pieces_.size(); ++i) {
      const ImagePiece& p = pieces_[i];
      if (p.y_max <= y0 || p.y_min >= y1) continue;
      Active a;
      a.outer = p.annulus ? ellipse_spans(p.outer, y0, y1) : polygon_spans(p, y0, y1);
      if (a.outer.mix_lo >= a.outer.mix_hi) continue;
      if (p.annulus && p.has_inner) a.inner = ellipse_spans(p.inner, y0, y1);
      a.piece = static_cast<int>(i);
      a.layer = p.layer;
      a.annulus = p.annulus;
      a.multiply = scene_->layers[static_cast<std::size_t>(p.layer)].multiply >= 0.0;
      const std::int64_t id = static_cast<std::int64_t>(active_.size());
      for (int v : {a.outer.mix_lo, a.outer.in_lo, a.outer.in_hi, a.outer.mix_hi})
        breaks_.push_back((static_cast<std::int64_t>(v) << kShift) | id);
      if (a.inner.mix_lo < a.inner.mix_hi)
        for (int v : {a.inner.mix_lo, a.inner.in_lo, a.inner.in_hi, a.inner.mix_hi})
          breaks_.push_back((static_cast<std::int64_t>(v) << kShift) | id);
      a.state = kOut;  // left of every break
      active_.push_back(a);
    }
    // Insertion sort: a few dozen values, in order within each piece.
    for (std::size_t i = 1; i < breaks_.size(); ++i) {
      const std::int64_t v = breaks_[i];
      std::size_t k = i;
      for (; k > 0 && breaks_[k - 1] > v; --k) breaks_[k] = breaks_[k - 1];
      breaks_[k] = v;
    }
    // Sweep the row: at each break only the pieces breaking there change state; between breaks the
    // run's colour is set by the highest colour layer wholly covering it and what lies above.
    int pad_in = 0, pad_mixed = 0;  // pad-layer pieces wholly in / partly in on the current run
    std::size_t bi = 0;
    int xa = 0;
    const std::size_t nb = breaks_.size();
    while (xa < W) {
      for (; bi < nb && static_cast<int>(breaks_[bi] >> kShift) <= xa; ++bi) {
        Active& a = active_[static_cast<std::size_t>(breaks_[bi] & ((1 << kShift) - 1))];
        const std::uint8_t s = state_at(a, xa);
        if (s == a.state) continue;
        if (a.layer == pad_layer) {
          pad_in += (s == kIn) - (a.state == kIn);
          pad_mixed += (s == kMixed) - (a.state == kMixed);
        }
        a.state = s;
      }
      const int xb = bi < nb ? std::min(W, static_cast<int>(breaks_[bi] >> kShift)) : W;
      // From the highest piece down to the first colour piece wholly in (`top`).
      int top = -1, mixed_max = -1;
      std::size_t first_above = 0;
      for (std::size_t j = active_.size(); j-- > 0;) {
        const Active& a = active_[j];
        if (a.state == kIn && !a.multiply) {
          top = a.layer;
          first_above = j + 1;
          while (first_above < active_.size() && active_[first_above].layer == top) ++first_above;
          break;
        }
        if (a.state == kMixed) mixed_max = std::max(mixed_max, a.layer);
      }
      const std::uint8_t pad_state = pad_in > 0 ? kIn : (pad_mixed > 0 ? kMixed : kOut);
      // The pad's coverage is wanted even where it is hidden (the visible-area statistic).
      if (mixed_max <= top && pad_state != kMixed) {
        span_fill(y, xa, xb, top, first_above, pad_state == kIn);
      } else {
        for (int x = xa; x < xb; ++x) span_pixel_exact(x, y, top, first_above, pad_state);
      }
      xa = xb;
    }
  }
}

RasterStats Rasterizer::render(const Pose& T_C_D, const DeckScene& scene, cv::Mat& image_bgr, cv::Mat* pad_coverage) {
  const int W = camera_.width_px, H = camera_.height_px;
  image_bgr.create(H, W, CV_8UC3);
  image_ = &image_bgr;
  cov_ = nullptr;
  if (pad_coverage) {
    pad_coverage->create(H, W, CV_32FC1);
    cov_ = pad_coverage->ptr<float>(0);
    cov_stride_ = pad_coverage->step1();
  }
  scene_ = &scene;
  stats_ = RasterStats{};
  const std::size_t need = static_cast<std::size_t>(kMaxDepth) * std::max<std::size_t>(scene.layers.size(), 1);
  if (states_.size() < need) states_.resize(need);
  has_multiply_ = false;
  for (const auto& layer : scene.layers) has_multiply_ = has_multiply_ || layer.multiply >= 0.0;
  layer_bgr_.resize(scene.layers.size() + 1);
  for (std::size_t l = 0; l <= scene.layers.size(); ++l) {
    const Rgb& c = l < scene.layers.size() ? scene.layers[l].colour : scene.background;
    layer_bgr_[l] = {to_u8(c.b), to_u8(c.g), to_u8(c.r)};
  }
  set_pose(T_C_D);
  // The camera must be above the deck plane (a_z > 0 in set_pose's notation) to see it.
  const double height_above_deck = (T_C_D.R.transpose() * T_C_D.t).z();
  if (!(height_above_deck > 0.0)) {
    image_bgr.setTo(cv::Scalar(scene.sky.b, scene.sky.g, scene.sky.r));
    if (pad_coverage) pad_coverage->setTo(0.0);
    stats_.deck_visible = false;
    return stats_;
  }
  used_spans_ = !distorted_ && !reference_only_ && setup_spans(T_C_D);
  if (used_spans_) {
    render_spans();
    return stats_;
  }
  for (int y = 0; y < H; y += kRootTile)
    for (int x = 0; x < W; x += kRootTile) {
      const int x1 = std::min(x + kRootTile, W), y1 = std::min(y + kRootTile, H);
      tile(x, y, x1, y1, 0, {corner(x, y), corner(x1, y), corner(x1, y1), corner(x, y1)});
    }
  return stats_;
}

}  // namespace shipland::render
