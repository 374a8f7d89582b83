#include "shipland/render/effects.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "shipland/core/error.hpp"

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
  if (jpeg_quality > 0) j["jpeg"] = {{"quality", jpeg_quality}};
  if (occlusion_fraction > 0.0) j["occlusion"] = {{"target_fraction", occlusion_fraction}};
  if (rain_streaks > 0)
    j["rain"] = {{"streaks", rain_streaks}, {"opacity", rain_opacity}, {"angle_rad", rain_angle_rad}};
  return j;
}

Effects::Effects() {
  // A fixed table: the per-frame randomness is where in it a frame starts reading.
  Rng rng(0x5D1A2D, 77);
  normal_table_.resize(kNormalTableSize);
  for (auto& v : normal_table_) v = static_cast<float>(rng.normal());
  streak_.create(256, 256, CV_8UC1);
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
        const float w = op * mv[x];
        for (int k = 0; k < 3; ++k) px[k] = sat_u8(px[k] + w * (235.0f - px[k]));
      }
    }
  }
}

void Effects::to_exposure(const cv::Mat& img) {
  // Output value -> linear exposure (camera_response.hpp), by table.
  lin_.create(img.size(), CV_32FC3);
  const auto& table = response_.exposure_of_u8();
  const int n = 3 * img.cols;
  for (int y = 0; y < img.rows; ++y) {
    const std::uint8_t* px = img.ptr<std::uint8_t>(y);
    float* e = lin_.ptr<float>(y);
    for (int i = 0; i < n; ++i) e[i] = table[px[i]];
  }
}

void Effects::to_output(cv::Mat& img) const {
  // Sensor saturation and tone curve, then 8-bit quantisation (rounding).
  const int n = 3 * img.cols;
  for (int y = 0; y < img.rows; ++y) {
    const float* e = lin_.ptr<float>(y);
    std::uint8_t* px = img.ptr<std::uint8_t>(y);
    for (int i = 0; i < n; ++i) px[i] = static_cast<std::uint8_t>(static_cast<int>(response_.to_output_f(e[i]) + 0.5f));
  }
}

void Effects::lighting(const EffectParams& p) {
  if (p.illumination == 1.0 && p.gradient == 0.0 && p.glare_dn == 0.0) return;
  cv::Mat& img = lin_;
  const int W = img.cols, H = img.rows, n = 3 * W;
  const bool glare = p.glare_dn > 0.0;
  gx_.resize(static_cast<std::size_t>(n));
  gy_.resize(static_cast<std::size_t>(H));
  row_gain_.resize(static_cast<std::size_t>(n));
  const double sigma = p.glare_sigma_frac * W;
  const double cu = p.glare_centre_frac.x() * W, cv_ = p.glare_centre_frac.y() * H;
  for (int x = 0; x < W; ++x) {
    const float gx = glare ? static_cast<float>(p.glare_dn * std::exp(-0.5 * std::pow((x - cu) / sigma, 2))) : 0.0f;
    gx_[3 * x] = gx_[3 * x + 1] = gx_[3 * x + 2] = gx;
  }
  for (int y = 0; y < H; ++y) gy_[y] = glare ? static_cast<float>(std::exp(-0.5 * std::pow((y - cv_) / sigma, 2))) : 0.0f;
  // Gain g(u, v) = illumination (1 + gradient ((u - uc) cos a + (v - vc) sin a) / R), R = half
  // diagonal: a per-column part plus a per-row constant. The glare adds exposure (linear DN).
  const double R = 0.5 * std::hypot(W, H);
  const double ca = std::cos(p.gradient_angle_rad), sa = std::sin(p.gradient_angle_rad);
  for (int x = 0; x < W; ++x) {
    const float g = static_cast<float>(p.illumination * p.gradient * (x - 0.5 * (W - 1)) * ca / R);
    row_gain_[3 * x] = row_gain_[3 * x + 1] = row_gain_[3 * x + 2] = g;
  }
  for (int y = 0; y < H; ++y) {
    const float cy = static_cast<float>(p.illumination * (1.0 + p.gradient * (y - 0.5 * (H - 1)) * sa / R));
    const float gyv = gy_[y];
    float* px = img.ptr<float>(y);
    const float* g = row_gain_.data();
    const float* gx = gx_.data();
    for (int i = 0; i < n; ++i) px[i] = px[i] * std::max(0.0f, g[i] + cy) + gx[i] * gyv;
  }
}

void Effects::motion_blur(const EffectParams& p) {
  if (p.motion_blur_px < 0.05) return;
  cv::Mat& img = lin_;
  // The PSF of a uniform motion of length L: a line segment, drawn anti-aliased (bilinear splats of
  // 8 samples per pixel) into a K x K kernel, then applied as a sparse sum of shifted rows (its
  // ~2L non-zero taps; OpenCV's filter2D would switch to a DFT for large kernels).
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
  if (K <= 9) {  // small kernels: OpenCV's direct filter (SIMD, CPU-dispatched) is fastest
    kernel_ /= total;
    cv::filter2D(img, tmp_f_, -1, kernel_, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
    cv::swap(img, tmp_f_);
    return;
  }
  taps_.clear();
  for (int y = 0; y < K; ++y)
    for (int x = 0; x < K; ++x)
      if (kernel_.at<float>(y, x) > 1e-6f * total) taps_.push_back({x - half, y - half, kernel_.at<float>(y, x) / total});
  cv::copyMakeBorder(img, padded_f_, half, half, half, half, cv::BORDER_REPLICATE);
  const int n = 3 * img.cols;
  for (int y = 0; y < img.rows; ++y) {
    float* acc = img.ptr<float>(y);
    std::fill_n(acc, n, 0.0f);
    for (const auto& t : taps_) {
      const float* src = padded_f_.ptr<float>(y + half + t.dy) + 3 * (half + t.dx);
      const float w = t.w;
      for (int i = 0; i < n; ++i) acc[i] += w * src[i];
    }
  }
}

void Effects::noise(const EffectParams& p, Rng& rng) {
  if (p.read_noise_dn <= 0.0 && p.shot_noise_dn <= 0.0) return;
  cv::Mat& img = lin_;
  // sigma^2(E) = read^2 + shot^2 E / 128 on the exposure E (linear DN): signal-dependent (shot)
  // plus constant (read) noise. Below the knee of the response this is the output's noise too.
  const float r2 = static_cast<float>(p.read_noise_dn * p.read_noise_dn);
  const float k2 = static_cast<float>(p.shot_noise_dn * p.shot_noise_dn / 128.0);
  for (int y = 0; y < img.rows; ++y) {
    std::size_t k = rng.below(kNormalTableSize);  // each row reads the table from a random place
    float* px = img.ptr<float>(y);
    int i = 0;
    const int n = 3 * img.cols;
    while (i < n) {  // contiguous runs of the table
      const int run = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(n - i), kNormalTableSize - k));
      const float* z = normal_table_.data() + k;
      float* q = px + i;
      for (int j = 0; j < run; ++j) q[j] += std::sqrt(r2 + k2 * std::max(q[j], 0.0f)) * z[j];
      i += run;
      k = (k + static_cast<std::size_t>(run)) & (kNormalTableSize - 1);
    }
  }
}

void Effects::jpeg(const EffectParams& p, cv::Mat& img) {
  if (p.jpeg_quality <= 0) return;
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
  if (lit || optics || noisy) {  // in linear light: exposure, optics, sensor, then the response
    to_exposure(img);
    lighting(p);
    motion_blur(p);
    if (p.defocus_sigma_px > 0.05) {
      cv::GaussianBlur(lin_, tmp_f_, cv::Size(0, 0), p.defocus_sigma_px, p.defocus_sigma_px, cv::BORDER_REPLICATE);
      cv::swap(lin_, tmp_f_);
    }
    noise(p, rng);
    to_output(img);
  }
  jpeg(p, img);
}

}  // namespace shipland::render
