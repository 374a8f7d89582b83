// Steps 1-3 of the paper's pipeline: preprocessing, the heliport zone, the marks' blobs.
#include "shipland/vision/detector_impl.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "shipland/vision/shape.hpp"

namespace shipland::vision {

using namespace detail;

// Step 1. Acquisition and preprocessing: the (decimated) image and its mean filter; from it, in
// one pass, the intensity and the HSV test of step 2 (the HSV image itself is never stored: each
// pixel's V = max(R, G, B), S = (V - min) / V and, if the hue range is restricted, H are computed
// and compared on the spot, as cv::cvtColor(COLOR_BGR2HSV) + cv::inRange would); the intensity is
// then opened. (The paper also opens the HSV image; here the opening is applied to the zone mask
// in step 2, which removes the same small specks at a fraction of the cost.)
void Detector::Impl::preprocess(const cv::Mat& bgr) {
  const cv::Mat src = bgr(roi);
  // Every working image is a view of a store that keeps its largest size (no reallocation when
  // the ROI or the decimation changes from one attempt to the next).
  const int work_h = roi.height / decimation, work_w = roi.width / decimation;
  cv::Mat* const images[12] = {&small_bgr, &blurred, &gray, &gray_open, &zone, &zone_tmp,
                               &zone_labels, &marks_in, &marks, &marks_tmp, &morph_tmp, &morph_tmp2};
  for (std::size_t i = 0; i < 12; ++i)
    *images[i] = view_of(store[i], work_h, work_w, i < 2 ? CV_8UC3 : CV_8UC1);
  const HsvRange& c = params.zone_hsv;
  ZoneColourTest test;
  test.s_lo = static_cast<int>(std::lround(c.sat_min * 255));
  test.s_hi = static_cast<int>(std::lround(c.sat_max * 255));
  test.v_lo = static_cast<int>(std::ceil(c.val_min * 255 - 1e-9));
  test.v_hi = static_cast<int>(std::floor(c.val_max * 255 + 1e-9));
  test.any_hue = c.hue_min_deg <= 0.0 && c.hue_max_deg >= 360.0;
  test.hue_wraps = c.hue_min_deg > c.hue_max_deg;
  test.hue_min_deg = c.hue_min_deg;
  test.hue_max_deg = c.hue_max_deg;
  const bool dark = params.polarity == Polarity::kDarkMarks;
  // vspeed3: decimation, mean, intensity and zone test in one pass (the same numbers); the
  // separate steps below remain for the cases it does not handle (other mean kernels, widths).
  const bool row_pair = decimation >= params.row_pair_min_decimation && (decimation == 4 || decimation == 8 || decimation == 16);
  const int rows = quick_pass ? 1 : 2;  // vspeed4: the quick first try reads one row per block
  if (params.mean_kernel_px == 3 &&
      fused_preprocess(src, decimation, row_pair ? rows : decimation, dark, test, gray, zone)) {
    if (!zone_pass) open_mask(gray, gray_open);  // the zone-first pass needs no intensity
    return;
  }
  if (decimation >= params.row_pair_min_decimation)
    row_pair_decimate(src, decimation, small_bgr);  // two rows per block: 16+ samples per pixel
  else if (decimation > 1)
    box_decimate(src, decimation, small_bgr);
  else
    src.copyTo(small_bgr);
  if (params.mean_kernel_px == 3)
    mean3x3_bgr(small_bgr, blurred);  // the default, without cv::blur's per-call allocations
  else if (params.mean_kernel_px > 1)
    cv::blur(small_bgr, blurred, cv::Size(params.mean_kernel_px, params.mean_kernel_px));
  else
    small_bgr.copyTo(blurred);
  gray.create(blurred.size(), CV_8UC1);
  zone.create(blurred.size(), CV_8UC1);
  const int s_lo = test.s_lo, s_hi = test.s_hi, v_lo = test.v_lo, v_hi = test.v_hi;
  const bool any_hue = test.any_hue, wrap = test.hue_wraps;
  for (int y = 0; y < blurred.rows; ++y) {
    const uchar* p = blurred.ptr<uchar>(y);
    uchar* g = gray.ptr<uchar>(y);
    uchar* z = zone.ptr<uchar>(y);
    for (int x = 0; x < blurred.cols; ++x, p += 3) {
      const int B = p[0], G = p[1], R = p[2];
      const int v = std::max(B, std::max(G, R)), mn = std::min(B, std::min(G, R));
      const int gv = (B * 1868 + G * 9617 + R * 4899 + 8192) >> 14;  // Rec. 601 luma, as COLOR_BGR2GRAY
      g[x] = static_cast<uchar>(dark ? 255 - gv : gv);
      // S in 0..255 is 255 (v - mn) / v; compare without dividing.
      const int sn = 255 * (v - mn);
      bool in = v >= v_lo && v <= v_hi && sn >= s_lo * v && sn <= s_hi * v;
      if (in && !any_hue) {
        double h = 0;
        const int d = v - mn;
        if (d > 0) {
          if (v == R) h = 60.0 * (G - B) / d;
          else if (v == G) h = 120.0 + 60.0 * (B - R) / d;
          else h = 240.0 + 60.0 * (R - G) / d;
          if (h < 0) h += 360.0;
        }
        in = wrap ? (h >= c.hue_min_deg || h <= c.hue_max_deg) : (h >= c.hue_min_deg && h <= c.hue_max_deg);
      }
      z[x] = in ? 255 : 0;
    }
  }
  if (!zone_pass) open_mask(gray, gray_open);  // the zone-first pass needs no intensity

}

// Step 2. Heliport zone: the HSV threshold of step 1 for the pad's colour, median + opening,
// blobs with the small ones removed, filled (the paper: their holes; zone_fill_convex: their
// convex hulls); their union (labelled 1..n) is the candidate mask, the marks included.
int Detector::Impl::extract_zone() {
  if (params.zone_median_kernel_px == 3) {
    median3x3_binary(zone, zone_tmp);
    std::swap(zone, zone_tmp);
  } else if (params.zone_median_kernel_px > 1) {
    cv::medianBlur(zone, zone_tmp, params.zone_median_kernel_px);
    std::swap(zone, zone_tmp);
  }
  open_mask(zone, zone_tmp);
  std::swap(zone, zone_tmp);
  // The external blobs (outer borders not inside another blob's hole), filled.
  const int n = tracer.trace(zone, zone_contours, zone_info);
  zone_labels.create(zone.size(), CV_8UC1);
  for (int y = 0; y < zone_labels.rows; ++y) std::fill_n(zone_labels.ptr<uchar>(y), zone_labels.cols, uchar{0});  // setTo allocates
  const double min_area = params.min_zone_area_px / (decimation * decimation);
  int label = 0;
  zone_boxes.clear();
  for (int i = 0; i < n && label < 255; ++i) {
    const ContourInfo& ci = zone_info[static_cast<std::size_t>(i)];
    if (ci.is_hole || ci.parent >= 0) continue;
    const auto& c = zone_contours[static_cast<std::size_t>(i)];
    const double area = cv::contourArea(c);
    if (area < min_area) continue;
    ++label;
    if (zone_pass) {
      zone_boxes.push_back({cv::boundingRect(c), area});
      continue;  // the zone-first pass needs the boxes only
    }
    if (params.zone_fill_convex) detail::fill_convex_hull(c, zone_labels, static_cast<uchar>(label), hull_scratch);
    else fill_contour(c, zone_labels, static_cast<uchar>(label), fill_xs);
  }
  return label;
}

// The opening of steps 1-3 (opening_kernel_px), src -> dst (distinct images).
void Detector::Impl::open_mask(const cv::Mat& src, cv::Mat& dst) {
  if (params.opening_kernel_px == 3) open3x3(src, dst, morph_tmp, morph_tmp2);
  else if (params.opening_kernel_px > 1) cv::morphologyEx(src, dst, cv::MORPH_OPEN, kernel_mean_open);
  else src.copyTo(dst);
}

// Step 3. Marks: the intensity times the zone mask, thresholded for the marks (Otsu per zone
// blob, never below the blob's median + min_mark_contrast), median + opening, blobs with the
// small ones removed (the blob list feeds step 4).
int Detector::Impl::extract_marks(int n_zones) {
  // The intensity times the binary zone mask (figure 14), and each zone's histogram.
  marks_in.create(gray_open.size(), CV_8UC1);
  // (villum: the split pass reuses the first pass's image and histograms; vspeed4: so does the
  // robust pass's bar form, which reads neither: it follows the paper's pass of the same attempt.)
  // (vspeed11: so does the quick try's pass without the median: the same thresholds.)
  const bool reuse = split_pass || bar_pass || unfiltered_pass;
  for (int z = 0; z <= n_zones && !reuse; ++z) zone_hist[static_cast<std::size_t>(z)].fill(0);
  // vspeed4: the sizes in locals (the stores could alias the members: they were reloaded per
  // pixel), and marks_in (figure 14) only for the debug images, its only reader.
  const int work_rows = gray_open.rows, work_cols = gray_open.cols;
  // vspeed5: with up to kSplitZones zones, four sub-histograms per zone (pixels x mod 4), summed
  // after: neighbouring pixels mostly fall in the same bin, and one histogram's increments then
  // wait on each other (store to load). The same counts.
  constexpr int kSplitZones = 7;
  const bool split_hist = n_zones <= kSplitZones;
  std::array<std::array<int, 256>, 4 * (kSplitZones + 1)> sub;
  if (split_hist && !reuse)
    for (int k = 0; k < 4 * (n_zones + 1); ++k) sub[static_cast<std::size_t>(k)].fill(0);
  for (int y = 0; y < work_rows && !reuse; ++y) {
    const uchar* g = gray_open.ptr<uchar>(y);
    const uchar* l = zone_labels.ptr<uchar>(y);
    if (keep_debug) {
      uchar* mi = marks_in.ptr<uchar>(y);
      for (int x = 0; x < work_cols; ++x) mi[x] = l[x] ? g[x] : 0;
    }
    if (split_hist) {
      std::array<int, 256>* h = sub.data();
      int x = 0;
      for (; x + 8 <= work_cols; x += 8) {
        // vspeed6: pixels outside every zone (label 0) only ever counted into zone_hist[0], which
        // nothing reads (now left at zero): eight such pixels at a time are skipped.
        std::uint64_t eight;
        std::memcpy(&eight, l + x, sizeof eight);
        if (eight == 0) continue;
        for (int k = 0; k < 8; k += 4) {
          ++h[4 * l[x + k]][g[x + k]];
          ++h[4 * l[x + k + 1] + 1][g[x + k + 1]];
          ++h[4 * l[x + k + 2] + 2][g[x + k + 2]];
          ++h[4 * l[x + k + 3] + 3][g[x + k + 3]];
        }
      }
      for (; x < work_cols; ++x) ++h[4 * l[x]][g[x]];
      continue;
    }
    std::array<int, 256>* hist = zone_hist.data();
    for (int x = 0; x < work_cols; ++x) ++hist[l[x]][g[x]];
  }
  if (split_hist && !reuse)
    for (int z = 1; z <= n_zones; ++z) {  // (zone 0, outside every zone, is never read)
      const std::size_t k = 4 * static_cast<std::size_t>(z);
      for (int v = 0; v < 256; ++v) {
        const std::size_t i = static_cast<std::size_t>(v);
        zone_hist[static_cast<std::size_t>(z)][i] = sub[k][i] + sub[k + 1][i] + sub[k + 2][i] + sub[k + 3][i];
      }
    }
  if (bar_pass) {
    threshold_marks_bar();  // the robust pass (robust.cpp): a bar test instead of a threshold
  } else {
    const int min_step = static_cast<int>(std::lround(params.min_mark_contrast * 255.0));
    zone_threshold[0] = 256;  // outside every zone: never a mark
    zone_split_threshold[0] = 256;
    if (!split_pass) any_split = false;
    for (int z = 1; z <= n_zones && !split_pass; ++z) {
      const int* hist = zone_hist[static_cast<std::size_t>(z)].data();
      const int t = marks_threshold(hist, min_step);
      zone_threshold[static_cast<std::size_t>(z)] = t;
      // villum: the second threshold, used by the split pass only (detector.cpp attempt()).
      const int s = params.marks_upper_split ? marks_upper_split(hist, t, min_step) : -1;
      zone_split_threshold[static_cast<std::size_t>(z)] = s >= 0 ? s : 256;
      any_split |= s >= 0;
    }
    const std::array<int, 256>& thr = split_pass ? zone_split_threshold : zone_threshold;
    marks.create(gray_open.size(), CV_8UC1);
    const std::array<int, 256> t = thr;  // vspeed4: a local copy, which the uchar stores cannot alias
    if (n_zones <= 3) {
      // vspeed5: the zone's threshold by selects instead of a table look-up (vectorised); a
      // threshold >= 255 (or 256: no marks) as 255, which no intensity exceeds: the same marks.
      const auto th8 = [&](int z) { return static_cast<uchar>(std::clamp(t[static_cast<std::size_t>(z)], 0, 255)); };
      const uchar t0 = th8(0), t1 = th8(1), t2 = n_zones >= 2 ? th8(2) : 255, t3 = n_zones >= 3 ? th8(3) : 255;
      for (int y = 0; y < work_rows; ++y) {
        const uchar* g = gray_open.ptr<uchar>(y);
        const uchar* l = zone_labels.ptr<uchar>(y);
        uchar* m = marks.ptr<uchar>(y);
        for (int x = 0; x < work_cols; ++x) {
          const uchar z = l[x];
          const uchar tz = z == 0 ? t0 : z == 1 ? t1 : z == 2 ? t2 : t3;
          m[x] = g[x] > tz ? 255 : 0;
        }
      }
    } else {
      for (int y = 0; y < work_rows; ++y) {
        const uchar* g = gray_open.ptr<uchar>(y);
        const uchar* l = zone_labels.ptr<uchar>(y);
        uchar* m = marks.ptr<uchar>(y);
        for (int x = 0; x < work_cols; ++x) m[x] = g[x] > t[l[x]] ? 255 : 0;
      }
    }
  }
  const int raw_mark_pixels = cv::countNonZero(marks);
  if (unfiltered_pass) {
    // vspeed11: no median (params.quick_unfiltered_marks): thin strokes keep their pixels
  } else if (params.marks_median_kernel_px == 3) {
    median3x3_binary(marks, marks_tmp);
    std::swap(marks, marks_tmp);
  } else if (params.marks_median_kernel_px > 1) {
    cv::medianBlur(marks, marks_tmp, params.marks_median_kernel_px);
    std::swap(marks, marks_tmp);
  }
  open_mask(marks, marks_tmp);
  std::swap(marks, marks_tmp);
  if (keep_debug) marks.copyTo(debug.marks);
  // Every border (findContours RETR_CCOMP): outer borders, and each hole linked to its blob's.
  n_contours = tracer.trace(marks, contours, contour_info);
  first_hole.assign(static_cast<std::size_t>(n_contours), -1);
  next_hole.assign(static_cast<std::size_t>(n_contours), -1);
  for (int i = n_contours - 1; i >= 0; --i) {
    const ContourInfo& ci = contour_info[static_cast<std::size_t>(i)];
    if (!ci.is_hole || ci.outer < 0) continue;
    next_hole[static_cast<std::size_t>(i)] = first_hole[static_cast<std::size_t>(ci.outer)];
    first_hole[static_cast<std::size_t>(ci.outer)] = i;
  }
  blobs.clear();
  const double min_area = params.min_mark_area_px / (decimation * decimation);
  for (int i = 0; i < n_contours; ++i) {
    if (contour_info[static_cast<std::size_t>(i)].is_hole) continue;  // visited with its outer contour
    const double outer_area = cv::contourArea(contours[static_cast<std::size_t>(i)]);
    if (outer_area < min_area) {
      finer_may_help |= outer_area >= 0.2 * min_area;
      continue;
    }
    Blob b;
    b.contour = i;
    b.moments = cv::moments(contours[static_cast<std::size_t>(i)]);
    b.area_px = outer_area;
    double largest_hole = 0;
    int significant_holes = 0;
    for (int h = first_hole[static_cast<std::size_t>(i)]; h >= 0; h = next_hole[static_cast<std::size_t>(h)]) {
      const double a = cv::contourArea(contours[static_cast<std::size_t>(h)]);
      b.area_px -= a;
      b.moments = subtract_moments(b.moments, cv::moments(contours[static_cast<std::size_t>(h)]));
      if (a >= params.min_hole_area_frac * outer_area) ++significant_holes;
      if (a > largest_hole) {
        largest_hole = a;
        b.hole = h;
      }
    }
    if (significant_holes > 1 || b.moments.m00 <= 0) b.hole = -2;  // Euler number < 0
    else if (significant_holes == 0) b.hole = -1;                 // Euler number 1
    b.centroid = cv::Point2f(static_cast<float>(b.moments.m10 / b.moments.m00),
                             static_cast<float>(b.moments.m01 / b.moments.m00));
    blobs.push_back(b);
  }
  // Marks that the cleaning erased entirely may be thin marks, resolved at a finer decimation.
  if (blobs.empty() && raw_mark_pixels >= 0.5 * min_area) finer_may_help = true;
  return static_cast<int>(blobs.size());
}

}  // namespace shipland::vision
