// The detector's allocation-free image operations (image_ops.cpp, contours.cpp) against the
// OpenCV functions they replace, on seeded random images: the same pixels, the same contours
// vertex for vertex, the same RETR_CCOMP / RETR_EXTERNAL structure.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <tuple>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "shipland/core/random.hpp"
#include "shipland/vision/detector_impl.hpp"

namespace shipland::vision::detail {
namespace {

// A binary image of random blobs: filled and hollow rectangles and ellipses, thin lines, specks,
// some touching the border, so that holes, nested blobs and one-pixel parts all occur.
cv::Mat random_mask(Rng& rng, int w, int h) {
  cv::Mat m = cv::Mat::zeros(h, w, CV_8UC1);
  const int n = static_cast<int>(rng.uniform(1, 12));
  for (int k = 0; k < n; ++k) {
    const cv::Point c(static_cast<int>(rng.uniform(-5, w + 5)), static_cast<int>(rng.uniform(-5, h + 5)));
    const cv::Size ax(static_cast<int>(rng.uniform(1, w / 2.0 + 2)), static_cast<int>(rng.uniform(1, h / 2.0 + 2)));
    const int kind = static_cast<int>(rng.uniform(0, 5));
    const uchar v = rng.uniform(0, 1) < 0.8 ? 255 : 0;
    const int thick = rng.uniform(0, 1) < 0.5 ? cv::FILLED : static_cast<int>(rng.uniform(1, 4));
    if (kind == 0) cv::rectangle(m, cv::Rect(c, ax), cv::Scalar(v), thick);
    else if (kind == 1) cv::ellipse(m, c, ax, rng.uniform(0, 180), 0, 360, cv::Scalar(v), thick);
    else if (kind == 2) cv::line(m, c, c + cv::Point(ax.width, ax.height), cv::Scalar(v), static_cast<int>(rng.uniform(1, 3)));
    else if (kind == 3) m.at<uchar>(std::clamp(c.y, 0, h - 1), std::clamp(c.x, 0, w - 1)) = v;
    else cv::circle(m, c, std::max(1, ax.width / 2), cv::Scalar(v), thick);
  }
  if (rng.uniform(0, 1) < 0.3) {  // salt and pepper
    for (int i = 0; i < w * h / 20; ++i)
      m.at<uchar>(static_cast<int>(rng.uniform(0, h - 1e-9)), static_cast<int>(rng.uniform(0, w - 1e-9))) ^= 255;
  }
  return m;
}

using Key = std::tuple<bool, std::vector<std::pair<int, int>>, std::vector<std::pair<int, int>>>;

std::vector<std::pair<int, int>> as_pairs(const std::vector<cv::Point>& c) {
  std::vector<std::pair<int, int>> out;
  for (const cv::Point& p : c) out.emplace_back(p.x, p.y);
  return out;
}

TEST(ContourTracer, SameContoursAsFindContoursCcompAndExternal) {
  Rng rng(11, 0);
  ContourTracer tracer;
  std::vector<std::vector<cv::Point>> mine;
  std::vector<ContourInfo> info;
  int total = 0, holes = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int w = static_cast<int>(rng.uniform(1, 90)), h = static_cast<int>(rng.uniform(1, 70));
    const cv::Mat m = random_mask(rng, w, h);
    const int n = tracer.trace(m, mine, info);
    std::vector<std::vector<cv::Point>> cv_c;
    std::vector<cv::Vec4i> cv_h;
    cv::findContours(m.clone(), cv_c, cv_h, cv::RETR_CCOMP, cv::CHAIN_APPROX_SIMPLE);
    ASSERT_EQ(n, static_cast<int>(cv_c.size())) << "trial " << trial;
    std::vector<Key> a, b;
    for (int i = 0; i < n; ++i) {
      const ContourInfo& ci = info[static_cast<std::size_t>(i)];
      a.emplace_back(ci.is_hole, as_pairs(mine[static_cast<std::size_t>(i)]),
                     ci.is_hole && ci.outer >= 0 ? as_pairs(mine[static_cast<std::size_t>(ci.outer)]) : std::vector<std::pair<int, int>>{});
      holes += ci.is_hole;
    }
    for (std::size_t i = 0; i < cv_c.size(); ++i) {
      const int par = cv_h[i][3];
      b.emplace_back(par >= 0, as_pairs(cv_c[i]), par >= 0 ? as_pairs(cv_c[static_cast<std::size_t>(par)]) : std::vector<std::pair<int, int>>{});
    }
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    ASSERT_TRUE(a == b) << "trial " << trial << " (" << w << " x " << h << ")";
    total += n;
    // RETR_EXTERNAL: the outer borders whose Suzuki parent is the frame.
    std::vector<std::vector<cv::Point>> ext;
    cv::findContours(m.clone(), ext, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    std::vector<std::vector<std::pair<int, int>>> ea, eb;
    for (int i = 0; i < n; ++i)
      if (!info[static_cast<std::size_t>(i)].is_hole && info[static_cast<std::size_t>(i)].parent < 0) ea.push_back(as_pairs(mine[static_cast<std::size_t>(i)]));
    for (const auto& c : ext) eb.push_back(as_pairs(c));
    std::sort(ea.begin(), ea.end());
    std::sort(eb.begin(), eb.end());
    ASSERT_TRUE(ea == eb) << "trial " << trial;
  }
  EXPECT_GT(total, 2000);
  EXPECT_GT(holes, 200);
}

// vspeed4: the scan skips runs 8 mask bytes at a time; a mask whose non-zero pixels have any
// values (not only 255) must give the same borders, in the same order, with the same links.
TEST(ContourTracer, AnyNonZeroValueGivesTheSameBordersInOrder) {
  Rng rng(12, 0);
  ContourTracer tracer;
  std::vector<std::vector<cv::Point>> a, b;
  std::vector<ContourInfo> ia, ib;
  int total = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int w = static_cast<int>(rng.uniform(1, 90)), h = static_cast<int>(rng.uniform(1, 70));
    const cv::Mat m = random_mask(rng, w, h);
    cv::Mat v = m.clone();
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        if (v.at<uchar>(y, x)) v.at<uchar>(y, x) = static_cast<uchar>(rng.uniform(1, 255.999));
    const int na = tracer.trace(m, a, ia);
    const int nb = tracer.trace(v, b, ib);
    ASSERT_EQ(na, nb) << "trial " << trial;
    for (int i = 0; i < na; ++i) {
      const auto k = static_cast<std::size_t>(i);
      ASSERT_EQ(as_pairs(a[k]), as_pairs(b[k])) << "trial " << trial << " border " << i;
      ASSERT_EQ(ia[k].is_hole, ib[k].is_hole);
      ASSERT_EQ(ia[k].parent, ib[k].parent);
      ASSERT_EQ(ia[k].outer, ib[k].outer);
    }
    total += na;
  }
  EXPECT_GT(total, 1000);
}

TEST(ContourTracer, FillEqualsDrawContoursFilled) {
  Rng rng(12, 0);
  ContourTracer tracer;
  std::vector<std::vector<cv::Point>> mine;
  std::vector<ContourInfo> info;
  std::vector<double> xs;
  long differing = 0, filled = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int w = static_cast<int>(rng.uniform(2, 90)), h = static_cast<int>(rng.uniform(2, 70));
    const cv::Mat m = random_mask(rng, w, h);
    const int n = tracer.trace(m, mine, info);
    for (int i = 0; i < n; ++i) {
      if (info[static_cast<std::size_t>(i)].is_hole) continue;
      cv::Mat a = cv::Mat::zeros(h, w, CV_8UC1), b = cv::Mat::zeros(h, w, CV_8UC1);
      fill_contour(mine[static_cast<std::size_t>(i)], a, 7, xs);
      cv::drawContours(b, mine, i, cv::Scalar(7), cv::FILLED);
      differing += cv::countNonZero(a != b);
      filled += cv::countNonZero(b);
      // Every pixel of the blob itself is filled.
      cv::Mat outside_blob = (a == 0) & (m != 0) & (b != 0);
      EXPECT_EQ(cv::countNonZero(outside_blob), 0);
    }
  }
  EXPECT_GT(filled, 50000);
  std::printf("fill: %ld of %ld pixels differ from drawContours\n", differing, filled);
  EXPECT_EQ(differing, 0) << differing << " of " << filled;
}

// vspeed5: the AVX2 profile sampler (four samples at a time) gives the SSE2 path's numbers bit for
// bit: whole profiles and parts of them, both polarities, any direction and spacing, in images and
// in views into them (row step > width), up to the last row's last pixel (where it may not read
// past the image).
TEST(FastOps, ProfileSamplesEqualInBothPaths) {
  if (!simd_avx2_available()) GTEST_SKIP() << "no AVX2 on this CPU";
  Rng rng(17, 0);
  long compared = 0, differing = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const int w = static_cast<int>(rng.uniform(3, 300)), h = static_cast<int>(rng.uniform(3, 200));
    cv::Mat big(h + 4, w + 7, CV_8UC3);
    cv::randu(big, 0, 256);
    const cv::Mat bgr = trial % 2 == 0 ? big(cv::Rect(0, 0, w, h)).clone() : big(cv::Rect(5, 3, w, h));
    for (int p = 0; p < 200; ++p) {
      const int n = static_cast<int>(rng.uniform(1, 40));
      const double angle = rng.uniform(0, 6.2832), step = rng.uniform(0.1, 1.2);
      const Vec2 dp(step * std::cos(angle), step * std::sin(angle));
      Vec2 p0(rng.uniform(0, w - 1.001), rng.uniform(0, h - 1.001));
      if (p % 10 == 0) p0 = Vec2(w - 1.001 - rng.uniform(0, 0.5), h - 1.001 - rng.uniform(0, 0.5));  // the last cell
      if (p % 10 == 1) p0 = Vec2(w - 1.001 - (n - 1) * dp.x(), h - 1.001 - (n - 1) * dp.y());  // ending there
      if (!profile_inside(bgr, p0, dp, n)) continue;
      const int i0 = static_cast<int>(rng.uniform(0, n - 1e-9)), i1 = std::min(n, i0 + 1 + static_cast<int>(rng.uniform(0, n)));
      const bool dark = p % 3 == 0;
      std::array<double, 40> a{}, b{}, c{}, d{};
      set_simd_avx2_enabled(false);
      sample_profile(bgr, p0, dp, n, dark, a.data());
      sample_profile_part(bgr, p0, dp, i0, i1, dark, c.data());
      set_simd_avx2_enabled(true);
      sample_profile(bgr, p0, dp, n, dark, b.data());
      sample_profile_part(bgr, p0, dp, i0, i1, dark, d.data());
      for (int i = 0; i < 40; ++i) {
        compared += 2;
        differing += (a[static_cast<std::size_t>(i)] != b[static_cast<std::size_t>(i)]) + (c[static_cast<std::size_t>(i)] != d[static_cast<std::size_t>(i)]);
      }
      EXPECT_NEAR(a[0], sample_intensity(bgr, p0, dark), 0.01);  // and both are the bilinear luma (fixed-point weights)
    }
  }
  std::printf("profile samples: %ld of %ld differ between the paths\n", differing, compared);
  EXPECT_EQ(differing, 0);
  EXPECT_GT(compared, 100000);
}

TEST(FastOps, FiltersEqualOpenCv) {
  Rng rng(13, 0);
  for (int trial = 0; trial < 60; ++trial) {
    const int w = static_cast<int>(rng.uniform(2, 200)), h = static_cast<int>(rng.uniform(2, 150));
    cv::Mat bgr(h, w, CV_8UC3), grey(h, w, CV_8UC1);
    cv::randu(bgr, 0, 256);
    cv::randu(grey, 0, 256);
    cv::Mat a, b, t1, t2;
    mean3x3_bgr(bgr, a);
    cv::blur(bgr, b, cv::Size(3, 3));
    EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0) << "mean " << w << " x " << h;
    const cv::Mat mask = random_mask(rng, w, h);
    for (bool avx2 : {false, true}) {  // vspeed5: the SSE2 and (where the CPU has it) the AVX2 path
      if (avx2 && !simd_avx2_available()) continue;
      set_simd_avx2_enabled(avx2);
      open3x3(grey, a, t1, t2);
      cv::morphologyEx(grey, b, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
      EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0) << "open " << w << " x " << h << " avx2 " << avx2;
      median3x3_binary(mask, a);
      cv::medianBlur(mask, b, 3);
      EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0) << "median " << w << " x " << h << " avx2 " << avx2;
      set_simd_avx2_enabled(true);
    }
    for (int d : {2, 4, 8}) {
      if (w < d || h < d) continue;
      const cv::Mat src = bgr(cv::Rect(0, 0, w - w % d, h - h % d));
      box_decimate(src, d, a);
      cv::resize(src, b, cv::Size(src.cols / d, src.rows / d), 0, 0, cv::INTER_AREA);
      EXPECT_LE(cv::norm(a, b, cv::NORM_INF), 1.0) << "decimate " << d;
    }
    // Two central rows of each block: the rounded mean of those 2 d samples, exactly.
    for (int d : {4, 8, 16}) {
      if (w < d || h < d) continue;
      const cv::Mat src = bgr(cv::Rect(0, 0, w - w % d, h - h % d));
      row_pair_decimate(src, d, a);
      ASSERT_EQ(a.rows, src.rows / d);
      ASSERT_EQ(a.cols, src.cols / d);
      int worst = 0;
      for (int y = 0; y < a.rows; ++y)
        for (int x = 0; x < a.cols; ++x)
          for (int c = 0; c < 3; ++c) {
            int sum = 0;
            for (int j = d / 2 - 1; j <= d / 2; ++j)
              for (int i = 0; i < d; ++i) sum += src.at<cv::Vec3b>(y * d + j, x * d + i)[c];
            worst = std::max(worst, std::abs((sum + d) / (2 * d) - a.at<cv::Vec3b>(y, x)[c]));
          }
      EXPECT_EQ(worst, 0) << "row pairs " << d;
    }
  }
}

// vspeed3: the one-pass step 1 against the separate steps it replaces (decimation, 3 x 3 mean,
// then the per-pixel intensity and HSV test written out here as the detector had it), bit for bit,
// on ROIs of random near-grey and coloured images, for every decimation and row count it handles,
// both polarities, and hue ranges that are full, restricted and wrapping.
TEST(FastOps, FusedPreprocessEqualsSeparateSteps) {
  Rng rng(14, 0);
  std::array<ZoneColourTest, 3> tests;
  tests[0].s_hi = 77;  // the canonical box: S <= 0.30, V >= 0.06
  tests[0].v_lo = 16;
  tests[1].any_hue = false;  // hue 60..180, S >= 0.1
  tests[1].hue_min_deg = 60;
  tests[1].hue_max_deg = 180;
  tests[1].s_lo = 26;
  tests[2].any_hue = false;  // hue 300..40 (wrapping), V <= 0.9
  tests[2].hue_wraps = true;
  tests[2].hue_min_deg = 300;
  tests[2].hue_max_deg = 40;
  tests[2].v_hi = 230;
  long zone_pixels = 0, pixels = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const int w = static_cast<int>(rng.uniform(4, 300)), h = static_cast<int>(rng.uniform(4, 200));
    cv::Mat grey(h, w, CV_8UC1), noise(h, w, CV_8UC3), bgr;
    cv::randu(grey, 0, 256);
    const int spread = static_cast<int>(rng.uniform(1, 120));
    cv::randu(noise, 0, spread);
    cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
    cv::add(bgr, noise, bgr);  // saturating: near-grey to strongly coloured pixels
    const cv::Rect roi(static_cast<int>(rng.uniform(0, 3)), static_cast<int>(rng.uniform(0, 3)), w - 3, h - 3);
    for (const auto& [d, rows] : std::vector<std::pair<int, int>>{{1, 1}, {2, 2}, {4, 4}, {4, 2}, {8, 8}, {8, 2}, {16, 2}, {4, 1}, {8, 1}, {16, 1}}) {
      const cv::Mat src = bgr(roi);
      if (src.cols / d < 2 || src.rows / d < 2) continue;
      const int ww = src.cols / d, hh = src.rows / d;
      cv::Mat small, mean;
      if (d == 1) small = src.clone();
      else if (rows == 1) {  // vspeed4: the quick try's one central row (row (d - 1) / 2) per block
        small.create(hh, ww, CV_8UC3);
        for (int y = 0; y < hh; ++y)
          for (int x = 0; x < ww; ++x)
            for (int c = 0; c < 3; ++c) {
              int sum = 0;
              for (int i = 0; i < d; ++i) sum += src.at<cv::Vec3b>(y * d + (d - 1) / 2, x * d + i)[c];
              small.at<cv::Vec3b>(y, x)[c] = static_cast<uchar>((sum + d / 2) / d);
            }
      } else if (rows == d) box_decimate(src(cv::Rect(0, 0, ww * d, hh * d)), d, small);
      else row_pair_decimate(src(cv::Rect(0, 0, ww * d, hh * d)), d, small);
      mean3x3_bgr(small, mean);
      for (const ZoneColourTest& t : tests)
        for (bool dark : {false, true})
          for (bool avx2 : {false, true}) {  // vspeed5: the SSE2 and (where the CPU has it) the AVX2 path
          if (avx2 && !simd_avx2_available()) continue;
          set_simd_avx2_enabled(avx2);
          cv::Mat gray(hh, ww, CV_8UC1), zone(hh, ww, CV_8UC1);
          const bool handled = fused_preprocess(src, d, rows, dark, t, gray, zone);
          set_simd_avx2_enabled(true);
          ASSERT_TRUE(handled);
          int bad_gray = 0, bad_zone = 0;
          for (int y = 0; y < hh; ++y)
            for (int x = 0; x < ww; ++x) {
              const cv::Vec3b p = mean.at<cv::Vec3b>(y, x);
              const int B = p[0], G = p[1], R = p[2];
              const int v = std::max({B, G, R}), mn = std::min({B, G, R});
              const int gv = (B * 1868 + G * 9617 + R * 4899 + 8192) >> 14;
              bad_gray += gray.at<uchar>(y, x) != (dark ? 255 - gv : gv);
              bool in = v >= t.v_lo && v <= t.v_hi && 255 * (v - mn) >= t.s_lo * v && 255 * (v - mn) <= t.s_hi * v;
              if (in && !t.any_hue) {
                double hue = 0;
                if (v > mn) {
                  if (v == R) hue = 60.0 * (G - B) / (v - mn);
                  else if (v == G) hue = 120.0 + 60.0 * (B - R) / (v - mn);
                  else hue = 240.0 + 60.0 * (R - G) / (v - mn);
                  if (hue < 0) hue += 360.0;
                }
                in = t.hue_wraps ? (hue >= t.hue_min_deg || hue <= t.hue_max_deg) : (hue >= t.hue_min_deg && hue <= t.hue_max_deg);
              }
              bad_zone += zone.at<uchar>(y, x) != (in ? 255 : 0);
              zone_pixels += in;
              ++pixels;
            }
          ASSERT_EQ(bad_gray, 0) << "intensity, d " << d << " rows " << rows << " " << ww << " x " << hh << " avx2 " << avx2;
          ASSERT_EQ(bad_zone, 0) << "zone, d " << d << " rows " << rows << " " << ww << " x " << hh << " avx2 " << avx2;
        }
    }
  }
  // Both outcomes of the zone test occur often.
  EXPECT_GT(zone_pixels, pixels / 10);
  EXPECT_LT(zone_pixels, pixels - pixels / 10);
  // Cases it leaves to the separate steps.
  cv::Mat bgr(64, 64, CV_8UC3, cv::Scalar(90, 90, 90)), gray(8, 8, CV_8UC1), zone(8, 8, CV_8UC1);
  EXPECT_FALSE(fused_preprocess(bgr, 16, 16, false, tests[0], gray, zone));
  EXPECT_FALSE(fused_preprocess(bgr, 3, 3, false, tests[0], gray, zone));
  EXPECT_FALSE(fused_preprocess(bgr(cv::Rect(0, 0, 12, 64)), 8, 2, false, tests[0], gray, zone));  // 1 px wide
}

}  // namespace
}  // namespace shipland::vision::detail
