#include "shipland/render/effects.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "shipland/core/error.hpp"
#include "shipland/render/simd.hpp"


namespace shipland::render {

namespace {
constexpr double kPi = std::numbers::pi;
constexpr std::size_t kNormalTableSize = std::size_t{1} << 18;  // 1 MB: stays in cache
constexpr int kGrid = 64;  // the deck grid of GroundTruth (truth.cpp)

void require_range(double v, double lo, double hi, const char* name) {
  if (!(std::isfinite(v) && v >= lo && v <= hi))
    throw InputError(fmt::format("effects.{} = {}: expected {} .. {}", name, v, lo, hi));
}

std::uint8_t sat_u8(float v) { return static_cast<std::uint8_t>(std::clamp(v + 0.5f, 0.0f, 255.0f)); }
}  // namespace



void EffectParams::check() const {
  require_range(illumination, 0.05, 5.0, "illumination");
  require_range(gradient, 0.0, 1.0, "gradient");
  require_range(gradient_angle_rad, -10.0, 10.0, "gradient_angle_rad");
  require_range(glare_dn, 0.0, 1000.0, "glare_dn");
  require_range(glare_sigma_frac, 0.005, 2.0, "glare_sigma_frac");
  require_range(glare_centre_frac.x(), -1.0, 2.0, "glare_centre_frac.u");
  require_range(glare_centre_frac.y(), -1.0, 2.0, "glare_centre_frac.v");
  require_range(motion_blur_px, 0.0, 60.0, "motion_blur_px");
  require_range(motion_blur_angle_rad, -10.0, 10.0, "motion_blur_angle_rad");
  require_range(defocus_sigma_px, 0.0, 15.0, "defocus_sigma_px");
  require_range(read_noise_dn, 0.0, 100.0, "read_noise_dn");
  require_range(shot_noise_dn, 0.0, 100.0, "shot_noise_dn");
  if (jpeg_quality < 0 || jpeg_quality > 100)
    throw InputError(fmt::format("effects.jpeg_quality = {}: expected 0 (off) .. 100", jpeg_quality));
  require_range(occlusion_fraction, 0.0, 0.9, "occlusion_fraction");
  if (rain_streaks < 0 || rain_streaks > 5000)
    throw InputError(fmt::format("effects.rain_streaks = {}: expected 0 .. 5000", rain_streaks));
  require_range(rain_opacity, 0.0, 1.0, "rain_opacity");
  require_range(rain_angle_rad, -1.5, 1.5, "rain_angle_rad");
}

nlohmann::json EffectParams::to_json() const {
  nlohmann::json j = nlohmann::json::object();
  if (illumination != 1.0) j["illumination"] = {{"gain", illumination}};
  if (gradient > 0.0) j["gradient"] = {{"relative", gradient}, {"angle_rad", gradient_angle_rad}};
  if (glare_dn > 0.0)
    j["glare"] = {{"peak_dn", glare_dn}, {"sigma_frac", glare_sigma_frac},
                  {"centre_frac", {glare_centre_frac.x(), glare_centre_frac.y()}}};
  if (motion_blur_px > 0.0) j["motion_blur"] = {{"length_px", motion_blur_px}, {"angle_rad", motion_blur_angle_rad}};
  if (defocus_sigma_px > 0.0) j["defocus"] = {{"sigma_px", defocus_sigma_px}};
  if (read_noise_dn > 0.0 || shot_noise_dn > 0.0)
    j["noise"] = {{"read_sigma_dn", read_noise_dn}, {"shot_sigma_dn_at_128", shot_noise_dn}};
  if (jpeg_quality > 0) j["jpeg"] = {{"quality", jpeg_quality}, {"method", jpeg_codec ? "codec" : "dct_model"}};
  if (occlusion_fraction > 0.0) j["occlusion"] = {{"target_fraction", occlusion_fraction}};
  if (rain_streaks > 0)
    j["rain"] = {{"streaks", rain_streaks}, {"opacity", rain_opacity}, {"angle_rad", rain_angle_rad}};
  return j;
}

double Effects::occlude(const EffectParams& p, const CameraModel& camera, const Pose& T_C_D, const HelipadGeometry& g,
                        cv::Mat& img, cv::Mat& mask, Rng& rng) {
  if (mask.empty() || mask.size() != img.size()) {
    mask.create(img.size(), CV_8UC1);
    mask.setTo(0);
  }
  if (p.occlusion_fraction <= 0.0) return 0.0;
  // The square's grid points that are in view and not hidden yet (e.g. by the hangar).
  grid_in_.clear();
  for (int i = 0; i < kGrid; ++i)
    for (int j = 0; j < kGrid; ++j) {
      const Vec3 p_D(((i + 0.5) / kGrid - 0.5) * g.size_m, ((j + 0.5) / kGrid - 0.5) * g.size_m, 0.0);
      Vec2 uv;
      if (!camera.project(T_C_D * p_D, uv) || !camera.in_image(uv)) continue;
      const int u = std::clamp(static_cast<int>(std::lround(uv.x())), 0, img.cols - 1);
      const int v = std::clamp(static_cast<int>(std::lround(uv.y())), 0, img.rows - 1);
      if (mask.at<std::uint8_t>(v, u) == 0) grid_in_.push_back(uv);
    }
  if (grid_in_.empty()) return 0.0;
  const std::size_t target =
      std::min(grid_in_.size(), static_cast<std::size_t>(std::lround(p.occlusion_fraction * kGrid * kGrid)));
  if (target == 0) return 0.0;
  const double a = rng.uniform(-kPi, kPi);
  const Vec2 dir(std::cos(a), std::sin(a)), perp(-dir.y(), dir.x());
  const double big = 4.0 * (img.cols + img.rows);
  std::vector<cv::Point>& poly = poly_;
  poly.clear();
  constexpr int kShift = 4;
  const auto add = [&](const Vec2& q) {
    poly.emplace_back(static_cast<int>(std::lround(q.x() * (1 << kShift))),
                      static_cast<int>(std::lround(q.y() * (1 << kShift))));
  };
  // Keys whose `target` smallest values are hidden; the shape's size is set by the order statistic.
  std::vector<double>& key = key_;
  key.resize(grid_in_.size());
  const int type = static_cast<int>(rng.below(3));
  // Each shape has a size s (edge offset, radius or half width, px); the order statistic of the
  // grid points' keys gives a first size, then a bisection on the drawn mask itself makes the
  // count of hidden grid points (what the truth measures) meet the target.
  Vec2 c = Vec2::Zero();
  double m = 0.0;
  if (type == 0) {  // a straight-edged body entering from one side: hidden where dir . p > -s
    for (std::size_t i = 0; i < key.size(); ++i) key[i] = -dir.dot(grid_in_[i]);
  } else if (type == 1) {  // a round blob (a head, a bucket) centred on a point of the pad
    c = grid_in_[rng.below(grid_in_.size())];
    for (std::size_t i = 0; i < key.size(); ++i) key[i] = (grid_in_[i] - c).norm();
  } else {  // a bar (a cable, a hose, a skid) across the pad
    m = dir.dot(grid_in_[rng.below(grid_in_.size())]);
    for (std::size_t i = 0; i < key.size(); ++i) key[i] = std::abs(dir.dot(grid_in_[i]) - m);
  }
  std::nth_element(key.begin(), key.begin() + static_cast<std::ptrdiff_t>(target - 1), key.end());
  const double s0 = key[target - 1];
  const auto build = [&](double size) {
    poly.clear();
    if (type == 0) {
      const Vec2 o = -size * dir;
      add(o - big * perp);
      add(o + big * perp);
      add(o + big * perp + big * dir);
      add(o - big * perp + big * dir);
    } else if (type == 1) {
      for (int k = 0; k < 48; ++k) add(c + size * Vec2(std::cos(2 * kPi * k / 48), std::sin(2 * kPi * k / 48)));
    } else {
      const Vec2 o = m * dir;
      add(o - size * dir - big * perp);
      add(o - size * dir + big * perp);
      add(o + size * dir + big * perp);
      add(o + size * dir - big * perp);
    }
  };
  // Work on the pad's bounding box only.
  double u0 = 1e30, v0 = 1e30, u1 = -1e30, v1 = -1e30;
  for (const auto& uv : grid_in_) {
    u0 = std::min(u0, uv.x());
    v0 = std::min(v0, uv.y());
    u1 = std::max(u1, uv.x());
    v1 = std::max(v1, uv.y());
  }
  const int rx0 = std::clamp(static_cast<int>(std::floor(u0)) - 1, 0, img.cols - 1);
  const int ry0 = std::clamp(static_cast<int>(std::floor(v0)) - 1, 0, img.rows - 1);
  const int rx1 = std::clamp(static_cast<int>(std::ceil(u1)) + 2, rx0 + 1, img.cols);
  const int ry1 = std::clamp(static_cast<int>(std::ceil(v1)) + 2, ry0 + 1, img.rows);
  const cv::Rect roi(rx0, ry0, rx1 - rx0, ry1 - ry0);
  const auto count = [&](const cv::Mat& mk, int ox, int oy) {
    std::size_t hidden = 0;
    for (const auto& uv : grid_in_) {
      const int u = std::clamp(static_cast<int>(std::lround(uv.x())), 0, img.cols - 1) - ox;
      const int v = std::clamp(static_cast<int>(std::lround(uv.y())), 0, img.rows - 1) - oy;
      hidden += mk.at<std::uint8_t>(v, u) != 0;
    }
    return hidden;
  };
  const auto hidden_at = [&](double size) {
    build(size);
    mask(roi).copyTo(scratch_);
    const cv::Point* ptr = poly.data();
    const int n = static_cast<int>(poly.size());
    cv::fillPoly(scratch_, &ptr, &n, 1, cv::Scalar(255), cv::LINE_8, kShift,
                 cv::Point(-roi.x * (1 << kShift), -roi.y * (1 << kShift)));
    return count(scratch_, roi.x, roi.y);
  };
  double lo = type == 0 ? s0 - 3.0 : std::max(0.0, s0 - 3.0), hi = s0 + 1.0;
  for (int it = 0; it < 10; ++it) {
    const double mid = 0.5 * (lo + hi);
    (hidden_at(mid) > target ? hi : lo) = mid;
  }
  const std::size_t h_lo = hidden_at(lo), h_hi = hidden_at(hi);
  const double size = (h_hi > target ? h_hi - target : target - h_hi) < (h_lo > target ? h_lo - target : target - h_lo)
                          ? hi
                          : lo;
  build(type == 0 ? size : std::max(size, 0.0));  // an edge offset may be negative, a radius not
  const bool dark = rng.uniform() < 0.6;
  const double base = dark ? rng.uniform(15, 70) : rng.uniform(170, 240);
  const cv::Scalar colour(base * rng.uniform(0.85, 1.15), base * rng.uniform(0.85, 1.15), base * rng.uniform(0.85, 1.15));
  const cv::Point* ptr = poly.data();
  const int n = static_cast<int>(poly.size());
  cv::fillPoly(img, &ptr, &n, 1, colour, cv::LINE_AA, kShift);
  cv::fillPoly(mask, &ptr, &n, 1, cv::Scalar(255), cv::LINE_8, kShift);
  const std::size_t hidden = count(mask, 0, 0);
  return static_cast<double>(hidden) / (kGrid * kGrid);
}

void Effects::rain(const EffectParams& p, cv::Mat& img, Rng& rng) {
  if (p.rain_streaks <= 0 || p.rain_opacity <= 0.0) return;
  const double scale = img.rows / 480.0;
  for (int i = 0; i < p.rain_streaks; ++i) {
    const double len = rng.uniform(12, 45) * scale;
    const double ang = p.rain_angle_rad + rng.uniform(-0.06, 0.06);
    const Vec2 d(std::sin(ang), std::cos(ang));
    const Vec2 c(rng.uniform(0, img.cols), rng.uniform(0, img.rows));
    const Vec2 a = c - 0.5 * len * d, b = c + 0.5 * len * d;
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min(a.x(), b.x()))) - 2);
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min(a.y(), b.y()))) - 2);
    const int x1 = std::min(img.cols, static_cast<int>(std::ceil(std::max(a.x(), b.x()))) + 3);
    const int y1 = std::min(img.rows, static_cast<int>(std::ceil(std::max(a.y(), b.y()))) + 3);
    if (x1 <= x0 || y1 <= y0 || x1 - x0 > streak_.cols || y1 - y0 > streak_.rows) continue;
    cv::Mat m = streak_(cv::Rect(0, 0, x1 - x0, y1 - y0));
    m.setTo(0);
    constexpr int kShift = 4;
    const auto pt = [&](const Vec2& q) {
      return cv::Point(static_cast<int>(std::lround((q.x() - x0) * (1 << kShift))),
                       static_cast<int>(std::lround((q.y() - y0) * (1 << kShift))));
    };
    cv::line(m, pt(a), pt(b), cv::Scalar(255), 1, cv::LINE_AA, kShift);
    const float op = static_cast<float>(p.rain_opacity * rng.uniform(0.5, 1.0)) / 255.0f;
    for (int y = y0; y < y1; ++y) {
      auto* px = img.ptr<std::uint8_t>(y) + 3 * x0;
      const auto* mv = m.ptr<std::uint8_t>(y - y0);
      for (int x = 0; x < x1 - x0; ++x, px += 3) {
        if (mv[x] == 0) continue;  // off the streak: unchanged
        const float w = op * mv[x];
        for (int k = 0; k < 3; ++k) px[k] = sat_u8(px[k] + w * (235.0f - px[k]));
      }
    }
  }
}

// ---- Row kernels --------------------------------------------------------------------------------
// Each per-row loop is an always-inline body compiled for the baseline and for AVX2 (simd.hpp):
// the same image bit for bit (tested: Effects.WideAndPortableKernelsAgreeBitForBit).
namespace {

using v8f = V8f;

/// dst[i] = sum over taps t (in order, from 0) of w[t] src[t][i], for i < n. Four vectors of
/// accumulators stay in registers while the taps are summed.
[[gnu::always_inline]] inline void weighted_sum_body(float* dst, const float* const* src, const float* w, int taps,
                                                     int n) {
  int i = 0;
  for (; i + 32 <= n; i += 32) {
    v8f a0{}, a1{}, a2{}, a3{};
    for (int t = 0; t < taps; ++t) {
      const float* s = src[t] + i;
      const v8f wt = v8f{} + w[t];
      a0 += wt * *reinterpret_cast<const v8f*>(s);
      a1 += wt * *reinterpret_cast<const v8f*>(s + 8);
      a2 += wt * *reinterpret_cast<const v8f*>(s + 16);
      a3 += wt * *reinterpret_cast<const v8f*>(s + 24);
    }
    *reinterpret_cast<v8f*>(dst + i) = a0;
    *reinterpret_cast<v8f*>(dst + i + 8) = a1;
    *reinterpret_cast<v8f*>(dst + i + 16) = a2;
    *reinterpret_cast<v8f*>(dst + i + 24) = a3;
  }
  for (; i + 8 <= n; i += 8) {
    v8f a{};
    for (int t = 0; t < taps; ++t) a += (v8f{} + w[t]) * *reinterpret_cast<const v8f*>(src[t] + i);
    *reinterpret_cast<v8f*>(dst + i) = a;
  }
  for (; i < n; ++i) {
    float a = 0.0f;
    for (int t = 0; t < taps; ++t) a += w[t] * src[t][i];
    dst[i] = a;
  }
}

/// A filter symmetric about its centre tap (the Gaussian), with half the multiplies: dst[i] =
/// w[0] c[0][i] + sum over k = 1 .. r of w[k] (c[-k][i] + c[k][i]), where c = src + r and src holds
/// the 2r + 1 taps' rows (already shifted by the taps' offsets).
[[gnu::always_inline]] inline void symmetric_sum_body(float* dst, const float* const* src, const float* w, int r,
                                                      int n) {
  const float* const* c = src + r;
  int i = 0;
  for (; i + 32 <= n; i += 32) {
    const v8f w0 = v8f{} + w[0];
    v8f a0 = w0 * *reinterpret_cast<const v8f*>(c[0] + i), a1 = w0 * *reinterpret_cast<const v8f*>(c[0] + i + 8),
        a2 = w0 * *reinterpret_cast<const v8f*>(c[0] + i + 16), a3 = w0 * *reinterpret_cast<const v8f*>(c[0] + i + 24);
    for (int k = 1; k <= r; ++k) {
      const float* m = c[-k] + i;
      const float* p = c[k] + i;
      const v8f wk = v8f{} + w[k];
      a0 += wk * (*reinterpret_cast<const v8f*>(m) + *reinterpret_cast<const v8f*>(p));
      a1 += wk * (*reinterpret_cast<const v8f*>(m + 8) + *reinterpret_cast<const v8f*>(p + 8));
      a2 += wk * (*reinterpret_cast<const v8f*>(m + 16) + *reinterpret_cast<const v8f*>(p + 16));
      a3 += wk * (*reinterpret_cast<const v8f*>(m + 24) + *reinterpret_cast<const v8f*>(p + 24));
    }
    *reinterpret_cast<v8f*>(dst + i) = a0;
    *reinterpret_cast<v8f*>(dst + i + 8) = a1;
    *reinterpret_cast<v8f*>(dst + i + 16) = a2;
    *reinterpret_cast<v8f*>(dst + i + 24) = a3;
  }
  for (; i < n; ++i) {
    float a = w[0] * c[0][i];
    for (int k = 1; k <= r; ++k) a += w[k] * (c[-k][i] + c[k][i]);
    dst[i] = a;
  }
}

/// Output value -> exposure (the response's inverse), times the light gain, plus the glare.
[[gnu::always_inline]] inline void expose_body(const std::uint8_t* in, float* e, int n, const float* g, float cy,
                                               const float* gx, float gyv, float knee, float inv_c) {
  for (int i = 0; i < n; ++i) {
    const float x = CameraResponse::inverse_tone(static_cast<float>(in[i]), knee, inv_c);
    e[i] = x * std::max(0.0f, g[i] + cy) + gx[i] * gyv;
  }
}

/// e += sigma(e) z with sigma^2 = r2 + k2 max(e, 0).
[[gnu::always_inline]] inline void noise_body(float* e, const float* z, int n, float r2, float k2) {
  for (int j = 0; j < n; ++j) e[j] += std::sqrt(r2 + k2 * std::max(e[j], 0.0f)) * z[j];
}

/// Tone curve with saturation, then 8-bit rounding.
[[gnu::always_inline]] inline void output_body(const float* e, std::uint8_t* out, int n, float knee, float inv_c) {
  for (int i = 0; i < n; ++i)
    out[i] = static_cast<std::uint8_t>(static_cast<int>(CameraResponse::tone(e[i], knee, inv_c) + 0.5f));
}

}  // namespace

struct EffectsKernels {
  void (*weighted_sum)(float*, const float* const*, const float*, int, int);
  void (*symmetric_sum)(float*, const float* const*, const float*, int, int);
  void (*expose)(const std::uint8_t*, float*, int, const float*, float, const float*, float, float, float);
  void (*noise)(float*, const float*, int, float, float);
  void (*output)(const float*, std::uint8_t*, int, float, float);
};

void weighted_sum_base(float* d, const float* const* s, const float* w, int t, int n) { weighted_sum_body(d, s, w, t, n); }
void symmetric_sum_base(float* d, const float* const* s, const float* w, int r, int n) { symmetric_sum_body(d, s, w, r, n); }
void expose_base(const std::uint8_t* in, float* e, int n, const float* g, float cy, const float* gx, float gyv,
                 float knee, float inv_c) {
  expose_body(in, e, n, g, cy, gx, gyv, knee, inv_c);
}
void noise_base(float* e, const float* z, int n, float r2, float k2) { noise_body(e, z, n, r2, k2); }
void output_base(const float* e, std::uint8_t* out, int n, float knee, float inv_c) { output_body(e, out, n, knee, inv_c); }
constexpr EffectsKernels kBaseKernels{weighted_sum_base, symmetric_sum_base, expose_base, noise_base, output_base};

#if SHIPLAND_RENDER_AVX2
__attribute__((target("avx2"))) void weighted_sum_avx2(float* d, const float* const* s, const float* w, int t, int n) {
  weighted_sum_body(d, s, w, t, n);
}
__attribute__((target("avx2"))) void symmetric_sum_avx2(float* d, const float* const* s, const float* w, int r,
                                                        int n) {
  symmetric_sum_body(d, s, w, r, n);
}
__attribute__((target("avx2"))) void expose_avx2(const std::uint8_t* in, float* e, int n, const float* g, float cy,
                                                 const float* gx, float gyv, float knee, float inv_c) {
  expose_body(in, e, n, g, cy, gx, gyv, knee, inv_c);
}
__attribute__((target("avx2"))) void noise_avx2(float* e, const float* z, int n, float r2, float k2) {
  noise_body(e, z, n, r2, k2);
}
__attribute__((target("avx2"))) void output_avx2(const float* e, std::uint8_t* out, int n, float knee, float inv_c) {
  output_body(e, out, n, knee, inv_c);
}
constexpr EffectsKernels kAvx2Kernels{weighted_sum_avx2, symmetric_sum_avx2, expose_avx2, noise_avx2, output_avx2};
#endif

namespace {

const EffectsKernels& row_kernels(bool wide) {
#if SHIPLAND_RENDER_AVX2
  if (wide && cpu_has_avx2()) return kAvx2Kernels;
#else
  (void)wide;
#endif
  return kBaseKernels;
}

/// Copies the first and last pixel (3 floats) of the `W`-pixel row starting at `row` into the
/// `margin` pixels on either side (the border replicated, as OpenCV's BORDER_REPLICATE).
void replicate_border(float* row, int W, int margin) {
  for (int x = 1; x <= margin; ++x)
    for (int c = 0; c < 3; ++c) {
      row[-3 * x + c] = row[c];
      row[3 * (W - 1 + x) + c] = row[3 * (W - 1) + c];
    }
}

}  // namespace

Effects::Effects(bool wide_vectors) : kernels_(&row_kernels(wide_vectors)) {
  // A fixed table: the per-frame randomness is where in it a frame starts reading.
  Rng rng(0x5D1A2D, 77);
  normal_table_.resize(kNormalTableSize);
  for (auto& v : normal_table_) v = static_cast<float>(rng.normal());
  streak_.create(256, 256, CV_8UC1);
}

void Effects::prepare_lighting(const EffectParams& p, int W, int H) {
  // Gain g(u, v) = illumination (1 + gradient ((u - uc) cos a + (v - vc) sin a) / R), R = half
  // diagonal: a per-column part (col_gain_) plus a per-row constant (row_gain_). The glare adds
  // exposure (linear DN): a separable Gaussian glare_col_(u) glare_row_(v).
  const int n = 3 * W;
  const bool glare = p.glare_dn > 0.0;
  col_gain_.resize(static_cast<std::size_t>(n));
  glare_col_.resize(static_cast<std::size_t>(n));
  row_gain_.resize(static_cast<std::size_t>(H));
  glare_row_.resize(static_cast<std::size_t>(H));
  const double sigma = p.glare_sigma_frac * W;
  const double cu = p.glare_centre_frac.x() * W, cv_ = p.glare_centre_frac.y() * H;
  const double R = 0.5 * std::hypot(W, H);
  const double ca = std::cos(p.gradient_angle_rad), sa = std::sin(p.gradient_angle_rad);
  for (int x = 0; x < W; ++x) {
    const float gx = glare ? static_cast<float>(p.glare_dn * std::exp(-0.5 * std::pow((x - cu) / sigma, 2))) : 0.0f;
    const float g = static_cast<float>(p.illumination * p.gradient * (x - 0.5 * (W - 1)) * ca / R);
    for (int k = 0; k < 3; ++k) {
      glare_col_[static_cast<std::size_t>(3 * x + k)] = gx;
      col_gain_[static_cast<std::size_t>(3 * x + k)] = g;
    }
  }
  for (int y = 0; y < H; ++y) {
    glare_row_[static_cast<std::size_t>(y)] =
        glare ? static_cast<float>(std::exp(-0.5 * std::pow((y - cv_) / sigma, 2))) : 0.0f;
    row_gain_[static_cast<std::size_t>(y)] =
        static_cast<float>(p.illumination * (1.0 + p.gradient * (y - 0.5 * (H - 1)) * sa / R));
  }
}

void Effects::expose_row(const std::uint8_t* in, float* e, int n, int y) const {
  kernels_->expose(in, e, n, col_gain_.data(), row_gain_[static_cast<std::size_t>(y)], glare_col_.data(),
                   glare_row_[static_cast<std::size_t>(y)], response_.knee_f(), response_.inv_c_f());
}

void Effects::noise_row(float* e, int n, std::size_t k, float r2, float k2) const {
  // sigma^2(E) = read^2 + shot^2 E / 128 on the exposure E (linear DN): signal-dependent (shot)
  // plus constant (read) noise. Below the knee of the response this is the output's noise too.
  // The deviates come from the fixed table, read from place k on (wrapping).
  int i = 0;
  while (i < n) {
    const int run = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(n - i), kNormalTableSize - k));
    kernels_->noise(e + i, normal_table_.data() + k, run, r2, k2);
    i += run;
    k = (k + static_cast<std::size_t>(run)) & (kNormalTableSize - 1);
  }
}

void Effects::output_row(const float* e, std::uint8_t* out, int n) const {
  kernels_->output(e, out, n, response_.knee_f(), response_.inv_c_f());
}

void Effects::prepare_motion_blur(const EffectParams& p) {
  // The PSF of a uniform motion of length L: a line segment, drawn anti-aliased (bilinear splats of
  // 8 samples per pixel) into a K x K kernel, kept as its ~2L non-zero taps (dx, dy, weight) in
  // scan order.
  const double L = p.motion_blur_px;
  const int half = static_cast<int>(std::ceil(0.5 * L)) + 1, K = 2 * half + 1;
  kernel_.create(K, K, CV_32F);
  kernel_.setTo(0);
  const Vec2 d(std::cos(p.motion_blur_angle_rad), std::sin(p.motion_blur_angle_rad));
  const int ns = static_cast<int>(std::ceil(8 * L)) + 1;
  for (int i = 0; i < ns; ++i) {
    const Vec2 q = Vec2(half, half) + (-0.5 * L + L * i / (ns - 1)) * d;
    const int x = static_cast<int>(std::floor(q.x())), y = static_cast<int>(std::floor(q.y()));
    const float fx = static_cast<float>(q.x() - x), fy = static_cast<float>(q.y() - y);
    kernel_.at<float>(y, x) += (1 - fx) * (1 - fy);
    kernel_.at<float>(y, x + 1) += fx * (1 - fy);
    kernel_.at<float>(y + 1, x) += (1 - fx) * fy;
    kernel_.at<float>(y + 1, x + 1) += fx * fy;
  }
  const float total = static_cast<float>(cv::sum(kernel_)[0]);
  taps_.clear();
  for (int y = 0; y < K; ++y)
    for (int x = 0; x < K; ++x)
      if (kernel_.at<float>(y, x) > 1e-6f * total) taps_.push_back({x - half, y - half, kernel_.at<float>(y, x) / total});
  tap_w_.resize(taps_.size());
  for (std::size_t t = 0; t < taps_.size(); ++t) tap_w_[t] = taps_[t].w;
}

void Effects::prepare_defocus(const EffectParams& p) {
  // Gaussian PSF, separable, truncated at +-3 sigma and normalised.
  const int r = static_cast<int>(std::ceil(3.0 * p.defocus_sigma_px));
  gauss_.resize(static_cast<std::size_t>(2 * r + 1));
  double sum = 0.0;
  for (int k = -r; k <= r; ++k) sum += std::exp(-0.5 * k * k / (p.defocus_sigma_px * p.defocus_sigma_px));
  for (int k = -r; k <= r; ++k)
    gauss_[static_cast<std::size_t>(k + r)] =
        static_cast<float>(std::exp(-0.5 * k * k / (p.defocus_sigma_px * p.defocus_sigma_px)) / sum);
}

void Effects::optics_pass(const EffectParams& p, cv::Mat& img, Rng& rng, bool noisy) {
  // Exposure, motion blur, defocus, noise and response, streamed row by row through two small ring
  // buffers (a few rows of exposure and of blurred exposure; the frame is never held in float).
  // Output row y is written once every input row it depends on has been read, so the pass works in
  // place on `img`. Borders are replicated: rows by clamping, columns by a margin on each row.
  const bool blur = p.motion_blur_px >= 0.05, focus = p.defocus_sigma_px > 0.05;
  const int W = img.cols, H = img.rows, n = 3 * W;
  int margin = 0, dy0 = 0, dy1 = 0, r = 0;
  if (blur) {
    prepare_motion_blur(p);
    for (const auto& t : taps_) {
      margin = std::max(margin, std::abs(t.dx));
      dy0 = std::min(dy0, t.dy);
      dy1 = std::max(dy1, t.dy);
    }
  }
  if (focus) {
    prepare_defocus(p);
    r = static_cast<int>(gauss_.size() / 2);
    margin = std::max(margin, r);
  }
  const int stride = 3 * (W + 2 * margin);  // padded rows: margin | W pixels | margin
  const int n_e = blur ? dy1 - dy0 + 1 : 2 * r + 1, n_b = blur && focus ? 2 * r + 1 : 0;
  ring_e_.resize(static_cast<std::size_t>(n_e) * static_cast<std::size_t>(stride));
  ring_b_.resize(static_cast<std::size_t>(n_b) * static_cast<std::size_t>(n));
  vrow_.resize(static_cast<std::size_t>(stride));
  row_.resize(static_cast<std::size_t>(n));
  ptrs_.resize(std::max(taps_.size(), gauss_.size()));
  const float r2 = static_cast<float>(p.read_noise_dn * p.read_noise_dn);
  const float k2 = static_cast<float>(p.shot_noise_dn * p.shot_noise_dn / 128.0);

  // Row j (clamped to the image) of the exposure ring (pixel 0 of the row) and of the blur ring.
  const auto e_row = [&](int j) {
    j = std::clamp(j, 0, H - 1);
    return ring_e_.data() + static_cast<std::size_t>(j % n_e) * static_cast<std::size_t>(stride) + 3 * margin;
  };
  const auto b_row = [&](int j) {
    j = std::clamp(j, 0, H - 1);
    return ring_b_.data() + static_cast<std::size_t>(j % n_b) * static_cast<std::size_t>(n);
  };
  int e_done = -1, b_done = -1;  // the last row in each ring
  const auto need_e = [&](int j) {
    for (j = std::min(j, H - 1); e_done < j;) {
      ++e_done;
      float* e = e_row(e_done);
      expose_row(img.ptr<std::uint8_t>(e_done), e, n, e_done);
      replicate_border(e, W, margin);
    }
  };
  const auto blur_into = [&](int j, float* dst) {  // motion blur of row j: its sparse taps
    need_e(j + dy1);
    for (std::size_t t = 0; t < taps_.size(); ++t) ptrs_[t] = e_row(j + taps_[t].dy) + 3 * taps_[t].dx;
    kernels_->weighted_sum(dst, ptrs_.data(), tap_w_.data(), static_cast<int>(taps_.size()), n);
  };
  const int nk = 2 * r + 1;
  for (int y = 0; y < H; ++y) {
    float* out = row_.data();
    if (focus) {
      // Defocus, vertical then horizontal, on the blurred rows (or the exposure without blur).
      if (blur) {
        for (const int j = std::min(y + r, H - 1); b_done < j;) {
          ++b_done;
          blur_into(b_done, b_row(b_done));
        }
      } else {
        need_e(y + r);
      }
      for (int k = 0; k < nk; ++k) ptrs_[static_cast<std::size_t>(k)] = blur ? b_row(y + k - r) : e_row(y + k - r);
      float* v = vrow_.data() + 3 * margin;
      const float* w = gauss_.data() + r;  // centre weight, then the weight at distance 1 .. r
      kernels_->symmetric_sum(v, ptrs_.data(), w, r, n);
      replicate_border(v, W, margin);
      for (int k = 0; k < nk; ++k) ptrs_[static_cast<std::size_t>(k)] = v + 3 * (k - r);
      kernels_->symmetric_sum(out, ptrs_.data(), w, r, n);
    } else {
      blur_into(y, out);
    }
    if (noisy) noise_row(out, n, rng.below(kNormalTableSize), r2, k2);  // each row from a random place
    output_row(out, img.ptr<std::uint8_t>(y), n);
  }
}

void Effects::jpeg(const EffectParams& p, cv::Mat& img) {
  if (p.jpeg_quality <= 0) return;
  if (!p.jpeg_codec) {
    jpeg_model_.apply(img, p.jpeg_quality);
    return;
  }
  cv::imencode(".jpg", img, jpeg_buf_, {cv::IMWRITE_JPEG_QUALITY, p.jpeg_quality});
  cv::imdecode(jpeg_buf_, cv::IMREAD_COLOR, &tmp_);
  cv::swap(img, tmp_);
}

void Effects::apply(const EffectParams& p, cv::Mat& img, Rng& rng) {
  p.check();
  rain(p, img, rng);  // drops in front of the lens: part of the scene's radiance
  const bool lit = p.illumination != 1.0 || p.gradient != 0.0 || p.glare_dn != 0.0;
  const bool optics = p.motion_blur_px >= 0.05 || p.defocus_sigma_px > 0.05;
  const bool noisy = p.read_noise_dn > 0.0 || p.shot_noise_dn > 0.0;
  if (lit || optics || noisy) {
    // In linear light: exposure (lighting), optics, sensor noise, then the response.
    const int W = img.cols, H = img.rows, n = 3 * W;
    prepare_lighting(p, W, H);
    if (optics) {
      optics_pass(p, img, rng, noisy);
    } else {  // one pass over each row
      const float r2 = static_cast<float>(p.read_noise_dn * p.read_noise_dn);
      const float k2 = static_cast<float>(p.shot_noise_dn * p.shot_noise_dn / 128.0);
      row_.resize(static_cast<std::size_t>(n));
      for (int y = 0; y < H; ++y) {
        expose_row(img.ptr<std::uint8_t>(y), row_.data(), n, y);
        if (noisy) noise_row(row_.data(), n, rng.below(kNormalTableSize), r2, k2);  // each row from a random place
        output_row(row_.data(), img.ptr<std::uint8_t>(y), n);
      }
    }
  }
  jpeg(p, img);
}

}  // namespace shipland::render
