// Step 2's convex fill (fill_convex_hull) against OpenCV's convex hull on seeded random blobs:
// every pixel centre strictly inside cv::convexHull's polygon is set, every one strictly outside
// is not, and the blob with its holes (fill_contour) is covered.
#include <gtest/gtest.h>

#include <vector>

#include <opencv2/imgproc.hpp>

#include "shipland/core/random.hpp"
#include "shipland/vision/detector_impl.hpp"

namespace shipland::vision::detail {
namespace {

// A blob of a convex pad with bites taken out of it (occluders reaching its border), holes in it
// (marks), and now and then a spur or a second blob.
cv::Mat bitten_pad(Rng& rng, int w, int h) {
  cv::Mat m = cv::Mat::zeros(h, w, CV_8UC1);
  const cv::Point2f c(static_cast<float>(rng.uniform(0.2, 0.8) * w), static_cast<float>(rng.uniform(0.2, 0.8) * h));
  const cv::Size2f size(static_cast<float>(rng.uniform(0.1, 0.9) * w), static_cast<float>(rng.uniform(0.1, 0.9) * h));
  const cv::RotatedRect pad(c, size, static_cast<float>(rng.uniform(0, 180)));
  std::array<cv::Point2f, 4> q;
  pad.points(q.data());
  std::vector<cv::Point> poly;
  for (const auto& p : q) poly.emplace_back(cvRound(p.x), cvRound(p.y));
  if (rng.uniform(0, 1) < 0.5) cv::fillConvexPoly(m, poly, cv::Scalar(255));
  else cv::ellipse(m, pad, cv::Scalar(255), cv::FILLED);
  const int bites = static_cast<int>(rng.uniform(0, 4));
  for (int k = 0; k < bites; ++k) {
    const cv::Point b = poly[static_cast<std::size_t>(rng.uniform(0, 3.999))];
    cv::circle(m, (b + cv::Point(cvRound(c.x), cvRound(c.y))) / 2, static_cast<int>(rng.uniform(2, 0.3 * w)), cv::Scalar(0), cv::FILLED);
  }
  const int holes = static_cast<int>(rng.uniform(0, 3));
  for (int k = 0; k < holes; ++k)
    cv::rectangle(m, cv::Rect(cvRound(c.x) + static_cast<int>(rng.uniform(-8, 8)), cvRound(c.y) + static_cast<int>(rng.uniform(-8, 8)),
                              static_cast<int>(rng.uniform(1, 6)), static_cast<int>(rng.uniform(1, 6))),
                  cv::Scalar(0), cv::FILLED);
  if (rng.uniform(0, 1) < 0.3)
    cv::line(m, poly[0], poly[0] + cv::Point(static_cast<int>(rng.uniform(-20, 20)), static_cast<int>(rng.uniform(-20, 20))), cv::Scalar(255), 1);
  if (rng.uniform(0, 1) < 0.3)
    cv::circle(m, cv::Point(static_cast<int>(rng.uniform(0, w)), static_cast<int>(rng.uniform(0, h))), static_cast<int>(rng.uniform(1, 10)),
               cv::Scalar(255), cv::FILLED);
  return m;
}

TEST(HullFill, PixelsOfTheConvexHullOfEachTracedBorder) {
  Rng rng(20261218, 1);
  ContourTracer tracer;
  std::vector<std::vector<cv::Point>> contours;
  std::vector<ContourInfo> info;
  HullScratch sc;
  std::vector<double> xs;
  std::vector<cv::Point> hull;
  int borders = 0, bitten = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int w = static_cast<int>(rng.uniform(8, 160)), h = static_cast<int>(rng.uniform(8, 120));
    const cv::Mat mask = bitten_pad(rng, w, h);
    const int n = tracer.trace(mask, contours, info);
    for (int i = 0; i < n; ++i) {
      if (info[static_cast<std::size_t>(i)].is_hole) continue;
      const auto& c = contours[static_cast<std::size_t>(i)];
      cv::Mat mine = cv::Mat::zeros(h, w, CV_8UC1), blob = cv::Mat::zeros(h, w, CV_8UC1);
      fill_convex_hull(c, mine, 255, sc);
      fill_contour(c, blob, 255, xs);
      cv::convexHull(c, hull);
      ++borders;
      if (cv::countNonZero(mine) > cv::countNonZero(blob)) ++bitten;
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          const double d = cv::pointPolygonTest(hull, cv::Point2f(static_cast<float>(x), static_cast<float>(y)), true);
          const bool set = mine.at<uchar>(y, x) != 0;
          if (d > 1e-6) {
            ASSERT_TRUE(set) << "trial " << trial << ": (" << x << ", " << y << ") inside the hull by " << d;
          }
          if (d < -1e-6) {
            ASSERT_FALSE(set) << "trial " << trial << ": (" << x << ", " << y << ") outside the hull by " << -d;
          }
          if (blob.at<uchar>(y, x)) {
            ASSERT_TRUE(set) << "trial " << trial << ": blob pixel (" << x << ", " << y << ") not filled";
          }
        }
    }
  }
  // The cases exercise what the fill is for: bays that the hole fill leaves out.
  EXPECT_GT(borders, 300);
  EXPECT_GT(bitten, 100);
}

}  // namespace
}  // namespace shipland::vision::detail
