#include "foreign_render.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "shipland/core/error.hpp"

namespace shipland::foreign {
namespace {

constexpr int kShift = 8;       // fillPoly's fractional bits: vertices at 1/256 of a fine pixel
constexpr int kSupersample = 4;  // the masks are filled at 4x the texture's resolution, then area-reduced

// Coverage of polygon `pts_m` (deck metres, x along the texture's columns, y along its rows) per
// texture pixel (CV_32F, 0..1): filled without anti-aliasing at kSupersample x the resolution,
// then each texture pixel the mean of its kSupersample^2 fine pixels. cv::fillPoly includes the
// pixels on both ends of a span (rounded): on average it fills one fine pixel more per row and
// column than the pixels whose centres are inside (measured: a square 2049 fine px wide for
// 2048; with LINE_AA more still, a 0.05% scale error of the painted pad), so the polygon is
// first inset by half a fine pixel.
void fill_coverage(const std::vector<Vec2>& pts_m, double px_per_m, int side, cv::Mat& mask) {
  const int fine_side = side * kSupersample;
  cv::Mat m8 = cv::Mat::zeros(fine_side, fine_side, CV_8UC1);
  // Texture pixel u spans fine pixels kSupersample u .. kSupersample u + kSupersample - 1; its
  // centre u is at fine coordinate kSupersample u + (kSupersample - 1) / 2.
  const double c = 0.5 * (side - 1), k = kSupersample;
  const std::size_t n = pts_m.size();
  std::vector<double> fx(n), fy(n);
  for (std::size_t i = 0; i < n; ++i) {
    fx[i] = k * (c + pts_m[i].x() * px_per_m) + 0.5 * (k - 1);
    fy[i] = k * (c + pts_m[i].y() * px_per_m) + 0.5 * (k - 1);
  }
  double area2 = 0;
  for (std::size_t i = 0; i < n; ++i) area2 += fx[i] * fy[(i + 1) % n] - fx[(i + 1) % n] * fy[i];
  const double inward = area2 > 0 ? 1.0 : -1.0;  // the left normal points inside a positively oriented polygon
  std::vector<cv::Point> pts;
  pts.reserve(n);
  const double scale = static_cast<double>(1 << kShift), delta = 0.5;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = (i + n - 1) % n, b = (i + 1) % n;
    double d1x = fx[i] - fx[a], d1y = fy[i] - fy[a], d2x = fx[b] - fx[i], d2y = fy[b] - fy[i];
    const double l1 = std::hypot(d1x, d1y), l2 = std::hypot(d2x, d2y);
    d1x /= l1;
    d1y /= l1;
    d2x /= l2;
    d2y /= l2;
    const double n1x = -d1y * inward, n1y = d1x * inward, n2x = -d2y * inward, n2y = d2x * inward;
    // The vertex of the two edges moved by delta along their inward normals: v + delta (n1 + n2) / (1 + n1.n2).
    const double w = delta / (1.0 + n1x * n2x + n1y * n2y);
    pts.emplace_back(static_cast<int>(std::lround((fx[i] + w * (n1x + n2x)) * scale)),
                     static_cast<int>(std::lround((fy[i] + w * (n1y + n2y)) * scale)));
  }
  const cv::Point* poly = pts.data();
  const int np = static_cast<int>(pts.size());
  cv::fillPoly(m8, &poly, &np, 1, cv::Scalar(255), cv::LINE_8, kShift);
  cv::Mat coarse;
  cv::resize(m8, coarse, cv::Size(side, side), 0, 0, cv::INTER_AREA);
  coarse.convertTo(mask, CV_32F, 1.0 / 255.0);
}

std::vector<Vec2> circle_m(double r, int n) {
  std::vector<Vec2> out;
  out.reserve(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const double a = 2 * std::numbers::pi * k / n;
    out.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  return out;
}

// Smooth random field in [0, 1] over a side x side image: uniform noise on a coarse grid, bicubic.
cv::Mat blotches(Rng& rng, int side, int grid) {
  cv::Mat coarse(grid, grid, CV_32F);
  for (int y = 0; y < grid; ++y)
    for (int x = 0; x < grid; ++x) coarse.at<float>(y, x) = static_cast<float>(rng.uniform());
  cv::Mat fine;
  cv::resize(coarse, fine, cv::Size(side, side), 0, 0, cv::INTER_CUBIC);
  cv::min(cv::max(fine, 0.0), 1.0, fine);
  return fine;
}

cv::Vec3f vec(const cv::Scalar& s) { return {static_cast<float>(s[0]), static_cast<float>(s[1]), static_cast<float>(s[2])}; }

// A star-shaped irregular outline about `centre`: radius r (1 + a2 cos(2t + p2) + a3 cos(3t + p3)
// + a5 cos(5t + p5)), stretched by `elong` along `rot`; fixed-point vertices for cv::fillPoly
// (kShift fractional bits). `shape` holds the harmonics so that the same outline can be scaled.
struct Outline {
  int vertices = 12;
  double a2 = 0, p2 = 0, a3 = 0, p3 = 0, a5 = 0, p5 = 0, elong = 1, rot = 0;
  static Outline random(Rng& rng, double max_elong) {
    Outline o;
    o.vertices = 12 + static_cast<int>(rng.below(9));
    o.a2 = rng.uniform(0, 0.3);
    o.p2 = rng.uniform(0, 2 * std::numbers::pi);
    o.a3 = rng.uniform(0, 0.2);
    o.p3 = rng.uniform(0, 2 * std::numbers::pi);
    o.a5 = rng.uniform(0, 0.1);
    o.p5 = rng.uniform(0, 2 * std::numbers::pi);
    o.elong = rng.uniform(1.0, max_elong);
    o.rot = rng.uniform(0, std::numbers::pi);
    return o;
  }
  std::vector<cv::Point> points(double cx, double cy, double r) const {
    std::vector<cv::Point> pts;
    const double scale = static_cast<double>(1 << kShift), cr = std::cos(rot), sr = std::sin(rot);
    for (int k = 0; k < vertices; ++k) {
      const double t = 2 * std::numbers::pi * k / vertices;
      const double rad = r * (1 + a2 * std::cos(2 * t + p2) + a3 * std::cos(3 * t + p3) + a5 * std::cos(5 * t + p5));
      const double u = rad * std::cos(t) * elong, v = rad * std::sin(t) / elong;
      pts.emplace_back(static_cast<int>(std::lround((cx + cr * u - sr * v) * scale)), static_cast<int>(std::lround((cy + sr * u + cr * v) * scale)));
    }
    return pts;
  }
};

// The light of a cast shadow over the image (CV_32F, 1 lit, `dark` in the shadow's core): its edge
// a straight line on the deck through a point within 0.3 S of the pad's centre at any angle, either
// a half-plane (a superstructure's shadow) or a band 0.08-0.3 S wide (a rail, a mast), with a
// penumbra 0.01-0.08 S wide (smoothstep); the shadowed light is 0.25-0.6 of the lit. Pixels whose
// ray does not meet the deck (beyond the horizon) are lit.
cv::Mat shadow_light(const Mat3& H_img_deck, double S, cv::Size size, Rng& rng) {
  const double ox = rng.uniform(-0.3, 0.3) * S, oy = rng.uniform(-0.3, 0.3) * S, ang = rng.uniform(0, 2 * std::numbers::pi);
  const bool band = rng.uniform() < 0.4;
  const double half_width = rng.uniform(0.04, 0.15) * S, penumbra = rng.uniform(0.01, 0.08) * S, dark = rng.uniform(0.25, 0.6);
  const double nx = std::cos(ang), ny = std::sin(ang);
  const Mat3 Hinv = H_img_deck.inverse();
  const auto smooth = [](double t) {  // 0 .. 1 over t in [0, 1]
    t = std::clamp(t, 0.0, 1.0);
    return t * t * (3 - 2 * t);
  };
  cv::Mat light(size, CV_32F);
  for (int y = 0; y < size.height; ++y) {
    float* l = light.ptr<float>(y);
    for (int x = 0; x < size.width; ++x) {
      const Vec3 q = Hinv * Vec3(x, y, 1.0);
      if (q.z() <= 0) {
        l[x] = 1.0f;
        continue;
      }
      const double d = (q.x() / q.z() - ox) * nx + (q.y() / q.z() - oy) * ny;  // metres from the edge line
      // Shadow weight: 1 inside, 0 outside, the penumbra centred on the edge.
      const double w = band ? smooth((half_width - std::abs(d)) / penumbra + 0.5) : smooth(d / penumbra + 0.5);
      l[x] = static_cast<float>(1.0 - (1.0 - dark) * w);
    }
  }
  return light;
}

}  // namespace

ForeignLook ForeignLook::random(Rng& rng) {
  ForeignLook l;
  const double deck = rng.uniform(70, 120);
  l.deck_bgr = {deck + rng.uniform(-4, 8), deck + rng.uniform(-4, 6), deck + rng.uniform(-6, 4)};
  const double pad = rng.uniform(105, 150);
  l.pad_bgr = {pad + rng.uniform(-6, 6), pad + rng.uniform(-6, 6), pad + rng.uniform(-6, 6)};
  const double h = rng.uniform(200, 240), yellow = rng.uniform(10, 45);
  l.h_bgr = {h - yellow, h - 0.3 * yellow, h};
  const double ring = rng.uniform(0.8, 1.0);
  l.ring_bgr = {ring * (h - yellow), ring * (h - 0.3 * yellow), ring * h};
  l.wear = rng.uniform(0, 0.35);
  l.deck_texture = rng.uniform(0, 0.15);
  return l;
}

ForeignCamera ForeignCamera::random(Rng& rng) {
  ForeignCamera c;
  c.gamma = rng.uniform(1.8, 2.4);
  c.gain = rng.uniform(0.6, 1.5);
  c.vignetting = rng.uniform(0, 0.35);
  for (double& g : c.cast) g = rng.uniform(0.9, 1.1);
  c.motion_blur_px = rng.uniform(0, 2);
  c.motion_blur_angle_rad = rng.uniform(0, std::numbers::pi);
  c.read_noise_dn = rng.uniform(1, 3);
  c.shot_noise_dn = rng.uniform(1, 4);
  c.jpeg_quality = static_cast<int>(std::lround(rng.uniform(70, 95)));
  return c;
}

ForeignRenderer::ForeignRenderer(const CameraModel& camera, const HelipadGeometry& geometry, int texture_px)
    : camera_(camera), geometry_(geometry), texture_px_(texture_px), px_per_m_(texture_px / (4.0 * geometry.size_m)) {
  if (texture_px < 256 || texture_px > 8192) throw InputError("foreign render: texture_px must be in [256, 8192]");
  const double S = geometry.size_m;
  const auto sq = geometry.square_corners_D();
  std::vector<Vec2> square;
  for (const Vec3& p : sq) square.emplace_back(p.x(), p.y());
  fill_coverage(square, px_per_m_, texture_px_, mask_square_);
  // The ring: outer disc minus inner disc (coverage difference keeps both edges anti-aliased).
  cv::Mat inner;
  const int n = 1440;
  fill_coverage(circle_m(geometry.ring_outer_frac * S, n), px_per_m_, texture_px_, mask_ring_);
  fill_coverage(circle_m(geometry.ring_inner_frac * S, n), px_per_m_, texture_px_, inner);
  mask_ring_ -= inner;
  std::vector<Vec2> h;
  for (const Vec3& p : geometry.h_corners_D()) h.emplace_back(p.x(), p.y());
  fill_coverage(h, px_per_m_, texture_px_, mask_h_);
}

void ForeignRenderer::paint(const ForeignLook& look, int stains, Rng& rng) {
  const int side = texture_px_;
  texture_.create(side, side, CV_32FC3);
  const cv::Mat wear = look.wear > 0 ? blotches(rng, side, 24) : cv::Mat();
  const cv::Mat deck_var = look.deck_texture > 0 ? blotches(rng, side, 12) : cv::Mat();
  const cv::Vec3f deck = vec(look.deck_bgr), pad = vec(look.pad_bgr), ring = vec(look.ring_bgr), hc = vec(look.h_bgr);
  for (int y = 0; y < side; ++y) {
    cv::Vec3f* t = texture_.ptr<cv::Vec3f>(y);
    const float* ms = mask_square_.ptr<float>(y);
    const float* mr = mask_ring_.ptr<float>(y);
    const float* mh = mask_h_.ptr<float>(y);
    const float* w = wear.empty() ? nullptr : wear.ptr<float>(y);
    const float* dv = deck_var.empty() ? nullptr : deck_var.ptr<float>(y);
    for (int x = 0; x < side; ++x) {
      cv::Vec3f c = deck * static_cast<float>(1.0 + (dv ? look.deck_texture * (2.0 * static_cast<double>(dv[x]) - 1.0) : 0.0));
      c += ms[x] * (pad - c);
      // Worn marks: faded toward the pad by up to `wear`, in blotches.
      const float fade = w ? static_cast<float>(look.wear * static_cast<double>(w[x]) * static_cast<double>(w[x])) : 0.0f;
      const cv::Vec3f r = ring + fade * (pad - ring), hh = hc + fade * (pad - hc);
      c += mr[x] * (r - c);
      c += mh[x] * (hh - c);
      t[x] = c;
    }
  }
  if (stains > 0) paint_stains(stains, rng);
  levels_.assign(1, texture_);
  while (levels_.back().cols > 256) {
    cv::Mat half;
    cv::resize(levels_.back(), half, cv::Size(levels_.back().cols / 2, levels_.back().rows / 2), 0, 0, cv::INTER_AREA);
    levels_.push_back(half);
  }
}

// Stains on the deck over the pad (texture space): each an irregular outline (Outline, stretched
// up to 2.5x: tyre marks and smears) 0.04-0.18 S in radius, centred anywhere on the square, and
// one of oil (dark brown, alpha 0.5-0.85), rubber (near black, 0.7-0.95) or grime (dark grey,
// 0.3-0.6), blended over whatever is there (ground or marks) with anti-aliased coverage.
void ForeignRenderer::paint_stains(int stains, Rng& rng) {
  const int side = texture_px_;
  const double S = geometry_.size_m, c0 = 0.5 * (side - 1);
  cv::Mat cov = cv::Mat::zeros(side, side, CV_8UC1);
  for (int k = 0; k < stains; ++k) {
    const double cx = c0 + rng.uniform(-0.5, 0.5) * S * px_per_m_, cy = c0 + rng.uniform(-0.5, 0.5) * S * px_per_m_;
    const double r = rng.uniform(0.04, 0.18) * S * px_per_m_;
    const Outline outline = Outline::random(rng, 2.5);
    cv::Vec3f colour;
    double alpha = 0;
    switch (rng.below(3)) {
      case 0:  // oil
        colour = {static_cast<float>(rng.uniform(25, 45)), static_cast<float>(rng.uniform(35, 55)), static_cast<float>(rng.uniform(45, 70))};
        alpha = rng.uniform(0.5, 0.85);
        break;
      case 1: {  // rubber
        const float v = static_cast<float>(rng.uniform(15, 35));
        colour = {v, v, v};
        alpha = rng.uniform(0.7, 0.95);
        break;
      }
      default: {  // grime
        const float v = static_cast<float>(rng.uniform(50, 90));
        colour = {v, v + 3, v + 5};
        alpha = rng.uniform(0.3, 0.6);
        break;
      }
    }
    const std::vector<cv::Point> pts = outline.points(cx, cy, r);
    const cv::Rect box = cv::boundingRect(pts) & cv::Rect(0, 0, side << kShift, side << kShift);
    const cv::Rect roi = cv::Rect((box.x >> kShift) - 2, (box.y >> kShift) - 2, (box.width >> kShift) + 5, (box.height >> kShift) + 5) &
                         cv::Rect(0, 0, side, side);
    if (roi.area() == 0) continue;
    cov(roi).setTo(0);
    const cv::Point* poly = pts.data();
    const int np = static_cast<int>(pts.size());
    cv::fillPoly(cov, &poly, &np, 1, cv::Scalar(255), cv::LINE_AA, kShift);
    for (int y = roi.y; y < roi.y + roi.height; ++y) {
      const uchar* m = cov.ptr<uchar>(y);
      cv::Vec3f* t = texture_.ptr<cv::Vec3f>(y);
      for (int x = roi.x; x < roi.x + roi.width; ++x)
        if (m[x]) t[x] += static_cast<float>(alpha * m[x] / 255.0) * (colour - t[x]);
    }
  }
}

// The object in front of the deck (image space): a blob (Outline, stretched up to 1.8x) centred on a
// random point of the square's image, or (35 %) a rod across the image through such a point, at
// any angle; its size (the blob's radius, the rod's width) solved by bisection so that its hard mask
// hides `fraction` of the square's image area (to 0.005). Its colour: dark, mid grey, bright or
// saturated, shaded by a linear ramp across it (0.75-1.25 of it); its edge defocused (Gaussian, sigma
// 0-1.5 px). Composited over the display values.
double ForeignRenderer::occlude(const std::array<Vec2, 4>& square_px, double fraction, Rng& rng, cv::Mat& display, cv::Mat& alpha, bool& rod) {
  const cv::Size size = display.size();
  const double scale = static_cast<double>(1 << kShift);
  cv::Mat square = cv::Mat::zeros(size, CV_8UC1);
  std::vector<cv::Point> sq;
  for (const Vec2& c : square_px) sq.emplace_back(static_cast<int>(std::lround(c.x() * scale)), static_cast<int>(std::lround(c.y() * scale)));
  const cv::Point* sp = sq.data();
  const int sn = 4;
  cv::fillPoly(square, &sp, &sn, 1, cv::Scalar(255), cv::LINE_8, kShift);
  const double square_area = cv::countNonZero(square);
  // A point of the square's image: the bilinear blend of its corners (inside the convex quad).
  const double bu = rng.uniform(0.1, 0.9), bv = rng.uniform(0.1, 0.9);
  const Vec2 centre = (1 - bv) * ((1 - bu) * square_px[0] + bu * square_px[1]) + bv * ((1 - bu) * square_px[3] + bu * square_px[2]);
  rod = rng.uniform() < 0.35;
  const Outline outline = Outline::random(rng, 1.8);
  const double ang = rng.uniform(0, std::numbers::pi), diag = std::hypot(size.width, size.height);
  const auto shape = [&](double r) {  // the object's polygon at size r (px), fixed point
    if (!rod) return outline.points(centre.x(), centre.y(), r);
    const double ux = std::cos(ang), uy = std::sin(ang), h = 0.5 * r;
    std::vector<cv::Point> pts;
    for (const auto& [a, b] : {std::pair{-1.0, -1.0}, std::pair{1.0, -1.0}, std::pair{1.0, 1.0}, std::pair{-1.0, 1.0}})
      pts.emplace_back(static_cast<int>(std::lround((centre.x() + a * diag * ux - b * h * uy) * scale)),
                       static_cast<int>(std::lround((centre.y() + a * diag * uy + b * h * ux) * scale)));
    return pts;
  };
  cv::Mat mask(size, CV_8UC1), both;
  const auto hidden = [&](double r) {
    mask.setTo(0);
    const std::vector<cv::Point> pts = shape(r);
    const cv::Point* p = pts.data();
    const int n = static_cast<int>(pts.size());
    cv::fillPoly(mask, &p, &n, 1, cv::Scalar(255), cv::LINE_8, kShift);
    cv::bitwise_and(mask, square, both);
    return cv::countNonZero(both) / std::max(1.0, square_area);
  };
  double lo = 0, hi = diag, reached = 0, r_px = 0;
  for (int it = 0; it < 40; ++it) {
    const double mid = 0.5 * (lo + hi);
    reached = hidden(mid);
    r_px = mid;
    if (std::abs(reached - fraction) < 0.005) break;
    (reached < fraction ? lo : hi) = mid;
  }
  // Colour and shading.
  cv::Vec3f colour;
  switch (rng.below(4)) {
    case 0: {
      const float v = static_cast<float>(rng.uniform(15, 60));
      colour = {v, v + static_cast<float>(rng.uniform(-5, 5)), v + static_cast<float>(rng.uniform(-5, 5))};
      break;
    }
    case 1: {
      const float v = static_cast<float>(rng.uniform(80, 160));
      colour = {v, v, v};
      break;
    }
    case 2: {
      const float v = static_cast<float>(rng.uniform(170, 240));
      colour = {v, v, v};
      break;
    }
    default: {
      colour = {static_cast<float>(rng.uniform(30, 100)), static_cast<float>(rng.uniform(30, 100)), static_cast<float>(rng.uniform(30, 100))};
      colour[static_cast<int>(rng.below(3))] = static_cast<float>(rng.uniform(150, 230));
      break;
    }
  }
  const double shade_ang = rng.uniform(0, 2 * std::numbers::pi), sigma = rng.uniform(0, 1.5);
  mask.convertTo(alpha, CV_32F, 1.0 / 255.0);
  if (sigma > 0.2) cv::GaussianBlur(alpha, alpha, cv::Size(0, 0), sigma);
  // The ramp: +-25 % at one size (the blob's radius, the rod's width) from the centre, clamped.
  const double sx = 0.25 * std::cos(shade_ang) / std::max(1.0, r_px), sy = 0.25 * std::sin(shade_ang) / std::max(1.0, r_px);
  for (int y = 0; y < size.height; ++y) {
    const float* a = alpha.ptr<float>(y);
    cv::Vec3f* d = display.ptr<cv::Vec3f>(y);
    for (int x = 0; x < size.width; ++x) {
      if (a[x] <= 0) continue;
      const float shade = static_cast<float>(1.0 + (x - centre.x()) * sx + (y - centre.y()) * sy);
      const cv::Vec3f c = colour * std::clamp(shade, 0.75f, 1.25f);
      d[x] += a[x] * (c - d[x]);
    }
  }
  return reached;
}

double ForeignRenderer::h_fraction_under(const Pose& T_C_D, const cv::Mat& hidden) const {
  const double scale = static_cast<double>(1 << kShift);
  std::vector<cv::Point> pts;
  for (const Vec3& p : geometry_.h_corners_D()) {
    Vec2 uv = Vec2::Zero();
    if (!camera_.project(T_C_D * p, uv)) return 0.0;  // a corner behind the camera: no H area to hide
    pts.emplace_back(static_cast<int>(std::lround(uv.x() * scale)), static_cast<int>(std::lround(uv.y() * scale)));
  }
  cv::Mat h = cv::Mat::zeros(hidden.size(), CV_8UC1);
  const cv::Point* p = pts.data();
  const int n = static_cast<int>(pts.size());
  cv::fillPoly(h, &p, &n, 1, cv::Scalar(255), cv::LINE_8, kShift);
  int area = 0, under = 0;
  for (int y = 0; y < h.rows; ++y) {
    const uchar* m = h.ptr<uchar>(y);
    const float* a = hidden.ptr<float>(y);
    for (int x = 0; x < h.cols; ++x) {
      if (!m[x]) continue;
      ++area;
      under += a[x] >= 0.5f;
    }
  }
  return area ? static_cast<double>(under) / area : 0.0;
}

std::array<Vec2, 4> ForeignRenderer::square_corners_px(const Pose& T_C_D) const {
  std::array<Vec2, 4> out{};
  const auto sq = geometry_.square_corners_D();
  for (std::size_t k = 0; k < 4; ++k) camera_.project(T_C_D * sq[k], out[k]);
  return out;
}

void ForeignRenderer::render(const Pose& T_C_D, const ForeignLook& look, const ForeignCamera& cam, Rng& rng, cv::Mat& bgr) {
  render(T_C_D, look, cam, ForeignEffects{}, rng, bgr);
}

ForeignEffectsReport ForeignRenderer::render(const Pose& T_C_D, const ForeignLook& look, const ForeignCamera& cam, const ForeignEffects& effects,
                                             Rng& rng, cv::Mat& bgr) {
  if (!(effects.occlusion_fraction >= 0.0 && effects.occlusion_fraction <= 0.6))
    throw InputError("foreign render: occlusion_fraction must be in [0, 0.6]");
  if (effects.stains < 0 || effects.stains > 20) throw InputError("foreign render: stains must be in [0, 20]");
  ForeignEffectsReport report;
  // A look without random parts (no wear, no deck texture, no stains) equal to the last one
  // painted: the same texture (no draw from rng either way).
  const bool deterministic = look.wear <= 0 && look.deck_texture <= 0 && effects.stains == 0;
  const bool same = deterministic && painted_deterministic_ && look.deck_bgr == last_look_.deck_bgr && look.pad_bgr == last_look_.pad_bgr &&
                    look.ring_bgr == last_look_.ring_bgr && look.h_bgr == last_look_.h_bgr;
  if (!same) paint(look, effects.stains, rng);
  painted_deterministic_ = deterministic;
  last_look_ = look;
  // Image px <- deck metres: K [r1 r2 t]; deck metres <- level-L texture px (level L pixel i is
  // the mean of level-0 pixels 2^L i .. 2^L i + 2^L - 1, centre 2^L i + (2^L - 1) / 2).
  Mat3 M;
  M.col(0) = T_C_D.R.col(0);
  M.col(1) = T_C_D.R.col(1);
  M.col(2) = T_C_D.t;
  const Mat3 H_img_deck = camera_.K() * M;
  // Scale at the pad centre: image px per level-0 texture px (from the homography's Jacobian).
  const Vec3 c = H_img_deck * Vec3(0, 0, 1);
  Eigen::Matrix2d J;
  for (int k = 0; k < 2; ++k) {
    const Vec3 d = H_img_deck.col(k);
    J.col(k) = (d.head<2>() * c.z() - c.head<2>() * d.z()) / (c.z() * c.z());
  }
  const double img_px_per_tex_px = std::sqrt(std::abs(J.determinant())) / px_per_m_;
  // The coarsest level whose texel is at most ~1 image pixel (bilinear, no exact coverage).
  int level = 0;
  while (level + 1 < static_cast<int>(levels_.size()) && img_px_per_tex_px * (1 << (level + 1)) <= 1.0) ++level;
  const double f = static_cast<double>(1 << level), c0 = 0.5 * (texture_px_ - 1);
  Mat3 A;  // deck metres <- level-L texture px
  A << f / px_per_m_, 0, ((f - 1) / 2 - c0) / px_per_m_, 0, f / px_per_m_, ((f - 1) / 2 - c0) / px_per_m_, 0, 0, 1;
  const Mat3 H = H_img_deck * A;
  cv::Mat Hcv(3, 3, CV_64F);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) Hcv.at<double>(i, j) = H(i, j);
  cv::Mat display;
  const cv::Scalar beyond = look.deck_bgr * 0.55;  // the sea beyond the texture's deck
  cv::warpPerspective(levels_[static_cast<std::size_t>(level)], display, Hcv, cv::Size(camera_.width_px, camera_.height_px),
                      cv::INTER_LINEAR, cv::BORDER_CONSTANT, beyond);
  // The light on the deck (1 = lit; a cast shadow lowers it), then the object in front of it,
  // which the shadow does not darken (light = its alpha + (1 - alpha) x the deck's light).
  cv::Mat light;
  if (effects.shadow) light = shadow_light(H_img_deck, geometry_.size_m, display.size(), rng);
  if (effects.occlusion_fraction > 0) {
    cv::Mat alpha;
    report.occlusion_reached = occlude(square_corners_px(T_C_D), effects.occlusion_fraction, rng, display, alpha, report.occluder_is_rod);
    report.h_hidden = h_fraction_under(T_C_D, alpha);
    if (!light.empty()) light = alpha + light.mul(1.0 - alpha);
  }
  // The camera: display -> linear (relative to 255), light, optics, noise, back.
  cv::Mat lin(display.size(), CV_32FC3);
  const double w = camera_.width_px, hgt = camera_.height_px, r_corner2 = 0.25 * (w * w + hgt * hgt);
  for (int y = 0; y < display.rows; ++y) {
    const cv::Vec3f* s = display.ptr<cv::Vec3f>(y);
    cv::Vec3f* o = lin.ptr<cv::Vec3f>(y);
    for (int x = 0; x < display.cols; ++x) {
      const double dx = x - 0.5 * (w - 1), dy = y - 0.5 * (hgt - 1);
      const double v = cam.gain * (1.0 - cam.vignetting * (dx * dx + dy * dy) / r_corner2) *
                       (light.empty() ? 1.0 : static_cast<double>(light.at<float>(y, x)));
      for (int ch = 0; ch < 3; ++ch)
        o[x][ch] = static_cast<float>(v * cam.cast[static_cast<std::size_t>(ch)] * std::pow(static_cast<double>(std::max(0.0f, s[x][ch])) / 255.0, cam.gamma));
    }
  }
  if (cam.motion_blur_px > 0.5) {
    const int k = static_cast<int>(std::ceil(cam.motion_blur_px)) | 1;
    cv::Mat kernel = cv::Mat::zeros(k, k, CV_32F);
    const double ca = std::cos(cam.motion_blur_angle_rad), sa = std::sin(cam.motion_blur_angle_rad);
    const int steps = 8 * k;
    for (int i = 0; i < steps; ++i) {
      const double s = (i + 0.5) / steps - 0.5;
      const double px = 0.5 * (k - 1) + s * cam.motion_blur_px * ca, py = 0.5 * (k - 1) + s * cam.motion_blur_px * sa;
      const int ix = static_cast<int>(std::floor(px)), iy = static_cast<int>(std::floor(py));
      const float fx = static_cast<float>(px - ix), fy = static_cast<float>(py - iy);
      const auto add = [&](int xx, int yy, float wgt) {
        if (xx >= 0 && yy >= 0 && xx < k && yy < k) kernel.at<float>(yy, xx) += wgt;
      };
      add(ix, iy, (1 - fx) * (1 - fy));
      add(ix + 1, iy, fx * (1 - fy));
      add(ix, iy + 1, (1 - fx) * fy);
      add(ix + 1, iy + 1, fx * fy);
    }
    kernel /= cv::sum(kernel)[0];
    cv::filter2D(lin, lin, -1, kernel, cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
  }
  // Noise in linear light, its sigmas given in output DN at mid-grey (display 128).
  const double mid = std::pow(128.0 / 255.0, cam.gamma);
  const double dlin_ddisp = cam.gamma * mid / 128.0;  // d linear / d display at mid-grey
  bgr.create(display.size(), CV_8UC3);
  for (int y = 0; y < lin.rows; ++y) {
    const cv::Vec3f* l = lin.ptr<cv::Vec3f>(y);
    cv::Vec3b* o = bgr.ptr<cv::Vec3b>(y);
    for (int x = 0; x < lin.cols; ++x)
      for (int ch = 0; ch < 3; ++ch) {
        double v = static_cast<double>(l[x][ch]);
        if (cam.read_noise_dn > 0 || cam.shot_noise_dn > 0) {
          const double shot = cam.shot_noise_dn * dlin_ddisp * std::sqrt(std::max(0.0, v) / mid);
          const double sigma = std::hypot(cam.read_noise_dn * dlin_ddisp, shot);
          v += sigma * rng.normal();
        }
        const double out = 255.0 * std::pow(std::clamp(v, 0.0, 1.0), 1.0 / cam.gamma);
        o[x][ch] = cv::saturate_cast<uchar>(out);
      }
  }
  if (cam.jpeg_quality > 0) {
    std::vector<uchar> buf;
    cv::imencode(".jpg", bgr, buf, {cv::IMWRITE_JPEG_QUALITY, std::clamp(cam.jpeg_quality, 1, 100)});
    bgr = cv::imdecode(buf, cv::IMREAD_COLOR);
  }
  return report;
}

Pose sample_pose(Rng& rng, const CameraModel& camera, const HelipadGeometry& geometry, double min_sizes, double max_sizes,
                 double max_tilt_deg, double offset_frac) {
  const double deg = std::numbers::pi / 180.0;
  for (int attempt = 0; attempt < 10000; ++attempt) {
    const double d = rng.uniform(min_sizes, max_sizes) * geometry.size_m;
    const double tilt = rng.uniform(0, max_tilt_deg) * deg, az = rng.uniform(0, 2 * std::numbers::pi),
                 roll = rng.uniform(0, 2 * std::numbers::pi);
    const double ou = rng.uniform(-1, 1) * offset_frac, ov = rng.uniform(-1, 1) * offset_frac;
    // Camera centre in D, its optical axis (z_C) through the pad centre, x_C then turned by roll.
    // z_D points down into the deck (spec/conventions.md): the camera is above it at z < 0.
    const Vec3 p(d * std::sin(tilt) * std::cos(az), d * std::sin(tilt) * std::sin(az), -d * std::cos(tilt));
    const Vec3 z = -p.normalized();
    const Vec3 helper = std::abs(z.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
    const Vec3 x0 = (helper - helper.dot(z) * z).normalized();
    const Vec3 y0 = z.cross(x0);
    const Vec3 x = std::cos(roll) * x0 + std::sin(roll) * y0;
    Mat3 R_D_C;
    R_D_C.col(0) = x;
    R_D_C.col(1) = z.cross(x);
    R_D_C.col(2) = z;
    Pose T{R_D_C.transpose(), -(R_D_C.transpose() * p)};
    // Turn the camera about its centre so the pad centre moves to normalised (xn, yn).
    const Vec3 target = Vec3(ou * 0.5 * camera.width_px / camera.fx_px, ov * 0.5 * camera.height_px / camera.fy_px, 1.0).normalized();
    const Mat3 R_off = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), target).toRotationMatrix();
    T = Pose{R_off * T.R, R_off * T.t};
    bool inside = true;
    for (const Vec3& q : geometry.square_corners_D()) {
      Vec2 uv;
      inside = inside && camera.project(T * q, uv) && camera.in_image(uv, 2.0);
    }
    if (inside) return T;
  }
  throw InputError("foreign render: no pose of the range keeps the square in the image");
}

}  // namespace shipland::foreign
