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
    if (layers[l].multiply >= 0.0) {
      const double m = 1.0 - cov * (1.0 - layers[l].multiply);  // the light reaching the footprint
      const CameraResponse& resp = CameraResponse::standard();
      b = resp.shade(b, m);
      g = resp.shade(g, m);
      r = resp.shade(r, m);
      continue;
    }
    const Rgb& col = layers[l].colour;
    b += cov * (col.b - b);
    g += cov * (col.g - g);
    r += cov * (col.r - r);
    if (static_cast<int>(l) == scene_->pad_layer) pad = cov;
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
  for (int y = 0; y < H; y += kRootTile)
    for (int x = 0; x < W; x += kRootTile) {
      const int x1 = std::min(x + kRootTile, W), y1 = std::min(y + kRootTile, H);
      tile(x, y, x1, y1, 0, {corner(x, y), corner(x1, y), corner(x1, y1), corner(x, y1)});
    }
  return stats_;
}

}  // namespace shipland::render
