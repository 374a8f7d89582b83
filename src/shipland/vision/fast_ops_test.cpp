// The detector's allocation-free image operations (image_ops.cpp, contours.cpp) against the
// OpenCV functions they replace, on seeded random images: the same pixels, the same contours
// vertex for vertex, the same RETR_CCOMP / RETR_EXTERNAL structure.
#include <gtest/gtest.h>

#include <algorithm>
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
    open3x3(grey, a, t1, t2);
    cv::morphologyEx(grey, b, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
    EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0) << "open " << w << " x " << h;
    const cv::Mat mask = random_mask(rng, w, h);
    median3x3_binary(mask, a);
    cv::medianBlur(mask, b, 3);
    EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0) << "median " << w << " x " << h;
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

}  // namespace
}  // namespace shipland::vision::detail
