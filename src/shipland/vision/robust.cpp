// Robustness beyond the paper (docs/vision.md "Robustness"): a second marks pass of step 3 by a
// bar test, run only when the paper's per-zone threshold gave no helipad in an attempt, and the
// local form of the model check 5d. Both use the redundancy of thin marks on a wider ground: a
// mark is brighter than the ground on BOTH sides of its stroke, whatever the illumination level,
// while a straight shadow edge has darker ground on one side only.
#include <algorithm>
#include <limits>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "shipland/vision/detector_impl.hpp"
#include "shipland/vision/foreign_colour.hpp"
#include "shipland/vision/ellipse_fit.hpp"
#include "shipland/vision/reconstruction.hpp"
#include "shipland/vision/square_edges.hpp"

#include <cstdio>
#ifdef SHIPLAND_VQ_DEBUG
#include <cstdlib>
#include <string>
#include <opencv2/imgcodecs.hpp>
#endif

namespace shipland::vision {

using namespace detail;

namespace {

// Half-widths of the bar test, working pixels: a geometric series (ratio ~1.45). A stroke of width
// W passes at the w with W < w < W + the ground beside it (the ring's outer gap is ~1 stroke, the
// H's notch 2 strokes), so each stroke from ~1.5 to ~17 px has a passing w.
constexpr int kBarWidths[] = {2, 3, 4, 6, 9, 13, 19};
constexpr int kNumBarWidths = 7;
// The widths are tried in bands (bit masks over kBarWidths), each its own pass of steps 3-5: a w
// much larger than the stroke also finds the pad's corners against a darker deck (thin wedges at
// that scale), which merge with the ring; within one band the scales stay within ~2x.
constexpr std::array<unsigned, 3> kBarBands = {0b0000111u, 0b0011100u, 0b1110000u};

}  // namespace

// Step 3, bar form: for each zone pixel, the bit set of the widths w of kBarWidths at which it
// exceeds both pixels at +-w along one of 4 directions (0, 45, 90, 135 deg) by
// max(bar_mark_min_contrast, bar_mark_ratio x the brighter of the two). Writes bar_bits.
void Detector::Impl::compute_bar_bits() {
  const int rows = gray_open.rows, cols = gray_open.cols;
  bar_bits = view_of(bar_bits_store, rows, cols, CV_8UC1);  // lead: no allocation when the decimation changes
  for (int y = 0; y < rows; ++y) std::fill_n(bar_bits.ptr<uchar>(y), cols, uchar{0});  // vspeed4: setTo allocates
  // v >= (1 + ratio) s + c, in 1/64 units (integers, so the inner loop vectorises).
  const int k64 = static_cast<int>(std::lround(64.0 * (1.0 + params.bar_mark_ratio)));
  const int c64 = static_cast<int>(std::lround(64.0 * params.bar_mark_min_contrast * 255.0));
  // vspeed4: in 16-bit lanes (twice the lanes of int) when both sides fit (the defaults: 80 x 255
  // + 490 = 20890); the same comparison, so the same bits.
  const bool fits16 = k64 * 255 + c64 <= 65535;
  const auto k16 = static_cast<std::uint16_t>(fits16 ? k64 : 0), c16 = static_cast<std::uint16_t>(fits16 ? c64 : 0);
  for (int wi = 0; wi < kNumBarWidths; ++wi) {
    const int w = kBarWidths[wi];
    const uchar bit = static_cast<uchar>(1u << wi);
    const int wd = std::max(1, static_cast<int>(std::lround(w / std::numbers::sqrt2)));
    // Directions 0, 90, 45 and 135 degrees: offsets (dx, dy) of the two side samples p -+ d.
    const int dxs[4] = {w, 0, wd, wd};
    const int dys[4] = {0, w, wd, -wd};
    for (int k = 0; k < 4; ++k) {
      const int dx = dxs[k], dy = dys[k];
      const int ax = std::abs(dx), ay = std::abs(dy);
      if (2 * ax + 1 > cols || 2 * ay + 1 > rows) continue;
      for (int y = ay; y < rows - ay; ++y) {
        const uchar* g = gray_open.ptr<uchar>(y);
        const uchar* ga = gray_open.ptr<uchar>(y - dy) - dx;
        const uchar* gb = gray_open.ptr<uchar>(y + dy) + dx;
        uchar* m = bar_bits.ptr<uchar>(y);
        if (fits16) {
          for (int x = ax; x < cols - ax; ++x) {
            const std::uint16_t s = std::max(ga[x], gb[x]);
            const auto lhs = static_cast<std::uint16_t>(g[x] << 6), rhs = static_cast<std::uint16_t>(s * k16 + c16);
            m[x] |= lhs >= rhs ? bit : 0;
          }
          continue;
        }
        for (int x = ax; x < cols - ax; ++x) {
          const int s = std::max<int>(ga[x], gb[x]);
          m[x] |= (64 * static_cast<int>(g[x]) >= k64 * s + c64) ? bit : 0;
        }
      }
    }
  }
  for (int y = 0; y < rows; ++y) {
    const uchar* l = zone_labels.ptr<uchar>(y);
    uchar* m = bar_bits.ptr<uchar>(y);
    for (int x = 0; x < cols; ++x) m[x] = l[x] ? m[x] : 0;
  }
}

// The marks of the current band: pixels whose bar bits meet the band's widths.
void Detector::Impl::threshold_marks_bar() {
  marks.create(bar_bits.size(), CV_8UC1);
  const uchar band = static_cast<uchar>(kBarBands[static_cast<std::size_t>(bar_band)]);
  for (int y = 0; y < bar_bits.rows; ++y) {
    const uchar* b = bar_bits.ptr<uchar>(y);
    uchar* m = marks.ptr<uchar>(y);
    for (int x = 0; x < bar_bits.cols; ++x) m[x] = (b[x] & band) ? 255 : 0;
  }
}

// The fallback of an attempt whose paper-threshold marks gave no helipad: step 3 again with the
// bar test, band by band, each followed by steps 4 and 5 as usual (same tree, same pose, same
// model check) and, if no H passes, by the ring fallback. It does not ask for finer decimations
// by itself (the paper's pass decides that).
bool Detector::Impl::robust_attempt(const cv::Mat& bgr, int n_zones, Detection& det) {
  if (!params.bar_marks_fallback || bar_pass || n_zones <= 0) return false;
  // At most once per whole-frame search (and once in the tracking region): at half the coarsest
  // decimation (320 px wide for 640 x 480: strokes of >= 2 px at 8 sizes) when the paper's pass
  // goes there, else at the coarsest when its search ends there. Frames without a helipad so
  // pay one robust pass, not one per level.
  const bool whole_frame = roi.x == 0 && roi.y == 0 && roi.width > bgr.cols - 4 && roi.height > bgr.rows - 4;
  if (whole_frame) {
    const int coarsest = coarsest_decimation(bgr.cols);
    const int second = std::max(1, coarsest / 2);
    const bool here = decimation == second || (decimation == coarsest && !finer_may_help);
    if (!here) return false;
  }
  const auto t0 = Clock::now();
  const bool finer_before = finer_may_help;
  bar_pass = true;
  bool found = false;
  compute_bar_bits();
  if (keep_debug)
    for (auto& m : debug.bar_marks) m.release();
  for (bar_band = 0; bar_band < static_cast<int>(kBarBands.size()) && !found; ++bar_band) {
    const int n_blobs = extract_marks(n_zones);
    if (keep_debug) marks.copyTo(debug.bar_marks[static_cast<std::size_t>(bar_band)]);
    if (n_blobs == 0) continue;
    classify_blobs(det);
    std::sort(h_cands.begin(), h_cands.end(), [](const HCandidate& a, const HCandidate& b) { return a.p_h > b.p_h; });
    for (const HCandidate& hc : h_cands) {
      const int ring_blob = pair_with_ring(hc, det);
      if (ring_blob < 0 && !params.allow_h_without_ring) continue;
      reach(kLevelPose);
      const int status = reconstruct(bgr, hc, ring_blob >= 0, det);
      if (status != kLevelCount) {
        reach(status);
        ++det.rejections[static_cast<std::size_t>(status)];
        continue;
      }
      save_blob_debug(hc, ring_blob);
      found = true;
      break;
    }
    if (!found && params.ring_fallback) found = ring_fallback(bgr, det);
  }
  // vsquare: no band found the helipad: the square's outline gives a start of its own.
  if (!found && params.square_outline) found = square_hypothesis(bgr, n_zones, det);
  bar_pass = false;
  finer_may_help = finer_before;
  det.bar_marks = found;
  det.times.fallback_ms += ms_since(t0);
  return found;
}

// The H's and the ring's local evidence (5d, local form, and the ring fallback's yaw search):
// samples on the bars, the crossbar and the ring, each with its ground partners one stroke from
// its centre line across the stroke (outside the bar, in the notch between the bars, fore and
// aft of the crossbar, inside and outside the ring). `sample(x, y)` gives the intensity at deck
// coordinates (metres; < 0 if not seen); a sample counts as support if it exceeds every partner
// by max(c_min, ratio x partner). Samples or partners not seen are not counted.
namespace {

struct LocalEvidence {
  int h_n = 0, h_ok = 0, h_covered = 0, r_n = 0, r_ok = 0, r_covered = 0;
  // vcont: each H sample's final verdict ('+' supports, '0' covered, '-' contradicts, ' ' not
  // seen), in the order bar +y (9, aft to fore), bar -y (9), crossbar (3).
  std::array<char, 22> h_verdicts{};
};

// What a sample saw, kept for the bare-ground test after all samples are judged (fixed size: no
// allocation; 18 bar + 3 crossbar + 32 ring samples, two partners each).
struct EvidenceScratch {
  std::array<double, 64> flat_value{};    // intensity of each flat (verdict 0) sample
  std::array<bool, 64> flat_is_h{};       // which mark it belongs to
  std::array<int, 64> flat_slot{}, contra_slot{};  // vcont: its place in LocalEvidence::h_verdicts (-1: the ring)
  int n_flat = 0;
  std::array<double, 128> ground{};       // partners of the supporting samples: the pad's ground
  int n_ground = 0;
  std::array<double, 64> contra_value{};  // vquad: intensity of each contradicting (verdict -1) sample
  std::array<bool, 64> contra_is_h{};
  int n_contra = 0;
  std::array<double, 64> mark_value{};    // vquad: intensity of each supporting sample: the marks' level
  int n_mark = 0;
  // vocc: colours (sample_chroma, DN): of the supporting samples and their partners (the marks'
  // and the pad's), and the most coloured of each flat and each contradicting sample's places.
  std::array<double, 64> mark_chroma{}, flat_chroma{}, contra_chroma{};
  std::array<double, 128> ground_chroma{};
  int n_mark_chroma = 0, n_ground_chroma = 0;
  // vcont4 (pad_colour_covered): raw luma and colour (DN) of the supporting samples by mark (H,
  // ring) and of their partners (the pad), and of each flat and contradicting sample's places
  // (the sample and up to 2 partners), for the pad's colour model (foreign_colour.hpp).
  // Not zeroed (about 10 KB per call): each entry is read only after it was written.
  std::array<double, 64> mark_y_h, mark_c_h, mark_y_r, mark_c_r;
  int n_mark_h = 0, n_mark_r = 0;
  std::array<double, 128> ground_y, ground_c;
  int n_ground_yc = 0;
  std::array<std::array<double, 3>, 64> flat_py, flat_pc, contra_py, contra_pc;
  std::array<int, 64> flat_np{}, contra_np{};  // places recorded per flat / contradicting sample (0: none)
};

// vshad6: the local 5d's rules for a helipad under a cast shadow (model_check_local only; the yaw
// searches leave them off). A shadow scales the light of every place it covers, paint and pad
// alike, and keeps their ratios; it does not make paint of pad nor pad of paint.
// - pad_ray (DetectorParams::pad_ray_not_foreign; acts where the pad's ray exists: the colour
//   model on in any light, foreign_colour_covered, pad_colour_covered, pad_colour_any_light): the
//   colour limit (foreign_chroma_limit, an absolute colour) is not light-invariant: the lit pad is
//   more coloured than the shaded pad the medians may be of. A flat or contradicting sample whose
//   own place lies on the pad's ray (pad_in_other_light) is bare pad in another light where a
//   mark should be, not something foreign over it.
struct ShadowRules {
  bool pad_ray = false;
};

// vshad5: the pad's colour model's use for local_evidence: 0 off, 1 on (pad_colour_covered), 2 on
// in any light (and pad_colour_any_light: foreign_colour.hpp).
int pad_colour_mode(const DetectorParams& p) { return p.pad_colour_covered ? (p.pad_colour_any_light ? 2 : 1) : 0; }

// vcont4: whether one of a flat or contradicting sample's places is off the pad's colour model.
bool off_pad_colour(const detail::PadColourModel& m, const std::array<double, 3>& y, const std::array<double, 3>& c, int n) {
  if (!m.valid) return false;
  for (int j = 0; j < n; ++j)
    if (m.foreign(y[static_cast<std::size_t>(j)], c[static_cast<std::size_t>(j)])) return true;
  return false;
}

// A flat sample is "covered" (dirt, an occluder) only if it does not look like the bare pad: one
// at the ground level of the supporting samples' partners shows the pad where a mark should be,
// which is evidence against the pose (measured: a decoy ring around an F passed the covered rule
// with the H's missing half counted as covered). The ground level is the median of those partners.
//
// vquad (dark_covered): a contradicting sample darker than that ground level by the contrast is
// covered too: something darker than the pad (dirt, an occluder) lies over the mark there; bare
// pad (a decoy's missing stroke) is at the ground level and still contradicts.
//
// vquad (marklike_contradicts, the partial pose's check): a flat sample within c_min of the marks'
// level (the median of the supporting samples) shows mark paint where the pose puts ground beside
// a mark (an H of other proportions: a fat stroke), and counts against the pose too.
//
// vocc (chroma_margin > 0: foreign_colour_covered): a flat or contradicting sample one of whose
// places is more coloured than the marks and the pad (the medians of the supporting samples and
// their partners) by chroma_margin has something foreign over it (an occluder as light as the
// marks reads as paint on both sides): it counts as covered.
void reclassify_bare_samples(EvidenceScratch& sc, LocalEvidence& e, double c_min, double ratio, bool bare_contradicts,
                             bool dark_covered, bool marklike_contradicts, double chroma_margin, int pad_colour, const ShadowRules& shadow) {
  if (sc.n_ground == 0) return;
  const double chroma_limit =
      chroma_margin > 0
          ? foreign_chroma_limit(sc.mark_chroma.data(), sc.n_mark_chroma, sc.ground_chroma.data(), sc.n_ground_chroma, chroma_margin)
          : std::numeric_limits<double>::infinity();
  // vcont4: the pad's colour model with each mark's own paint (a yellow ring beside a white H).
  // review12: a mark without supporting samples has no model (borrowing the other mark's made
  // white paint foreign beside a yellow ring: a contradiction read as covered).
  detail::PadColourModel model_h, model_r;
  if (pad_colour && chroma_margin > 0 && sc.n_ground_yc > 0 && sc.n_mark_h + sc.n_mark_r > 0) {
    const double gy = detail::median_of(sc.ground_y.data(), sc.n_ground_yc), gc = detail::median_of(sc.ground_c.data(), sc.n_ground_yc);
    const bool h = sc.n_mark_h > 0, r = sc.n_mark_r > 0;
    const double hy = h ? detail::median_of(sc.mark_y_h.data(), sc.n_mark_h) : 0, hc = h ? detail::median_of(sc.mark_c_h.data(), sc.n_mark_h) : 0;
    const double ry = r ? detail::median_of(sc.mark_y_r.data(), sc.n_mark_r) : 0, rc = r ? detail::median_of(sc.mark_c_r.data(), sc.n_mark_r) : 0;
    if (h) model_h = detail::pad_colour_model(gy, gc, hy, hc, chroma_margin, pad_colour > 1);
    if (r) model_r = detail::pad_colour_model(gy, gc, ry, rc, chroma_margin, pad_colour > 1);
  }
  double* g = sc.ground.data();
  std::nth_element(g, g + sc.n_ground / 2, g + sc.n_ground);
  const double level = g[sc.n_ground / 2];
  const double tol = std::max(c_min, ratio * level);
  double mark_level = -1e9;
  if (marklike_contradicts && sc.n_mark > 0) {
    double* mv = sc.mark_value.data();
    std::nth_element(mv, mv + sc.n_mark / 2, mv + sc.n_mark);
    mark_level = mv[sc.n_mark / 2];
  }
  const auto mark = [&](int slot, char c) {
    if (slot >= 0) e.h_verdicts[static_cast<std::size_t>(slot)] = c;
  };
  // vshad6 (shadow.pad_ray): the sample's own place on the pad's ray.
  const auto on_pad_ray = [&](bool is_h, int np, const std::array<double, 3>& py, const std::array<double, 3>& pc) {
    return shadow.pad_ray && np > 0 && (is_h ? model_h : model_r).pad_in_other_light(py[0], pc[0]);
  };
  for (int i = 0; i < sc.n_flat; ++i) {
    const auto fi = static_cast<std::size_t>(i);
    const bool pad_ray = on_pad_ray(sc.flat_is_h[fi], sc.flat_np[fi], sc.flat_py[fi], sc.flat_pc[fi]);
    if (sc.flat_chroma[i] > chroma_limit && !pad_ray) continue;  // vocc: foreign: stays covered
    if (off_pad_colour(sc.flat_is_h[i] ? model_h : model_r, sc.flat_py[static_cast<std::size_t>(i)], sc.flat_pc[static_cast<std::size_t>(i)],
                       sc.flat_np[static_cast<std::size_t>(i)]))
      continue;  // vcont4: neither the pad's nor the mark's colour: stays covered
    // vshad5 (pad_colour_any_light): bare pad in a shadow or more light is bare pad too.
    const bool bare = bare_contradicts && (std::abs(sc.flat_value[i] - level) < tol ||
                                           (sc.flat_np[static_cast<std::size_t>(i)] > 0 &&
                                            (sc.flat_is_h[i] ? model_h : model_r)
                                                .pad_in_other_light(sc.flat_py[static_cast<std::size_t>(i)][0], sc.flat_pc[static_cast<std::size_t>(i)][0])));
    const bool marklike = marklike_contradicts && std::abs(sc.flat_value[i] - mark_level) < c_min;
    if (bare || marklike) {
      (sc.flat_is_h[i] ? e.h_covered : e.r_covered) -= 1;
      mark(sc.flat_slot[i], '-');
    }
  }
  for (int i = 0; i < sc.n_contra; ++i)
    if ((dark_covered && sc.contra_value[i] <= level - tol &&
         !(sc.contra_np[static_cast<std::size_t>(i)] > 0 &&
           (sc.contra_is_h[i] ? model_h : model_r)
               .pad_in_other_light(sc.contra_py[static_cast<std::size_t>(i)][0], sc.contra_pc[static_cast<std::size_t>(i)][0]))) ||
        (sc.contra_chroma[i] > chroma_limit &&
         !on_pad_ray(sc.contra_is_h[i], sc.contra_np[static_cast<std::size_t>(i)], sc.contra_py[static_cast<std::size_t>(i)], sc.contra_pc[static_cast<std::size_t>(i)])) ||
        off_pad_colour(sc.contra_is_h[i] ? model_h : model_r, sc.contra_py[static_cast<std::size_t>(i)], sc.contra_pc[static_cast<std::size_t>(i)],
                       sc.contra_np[static_cast<std::size_t>(i)])) {
        (sc.contra_is_h[i] ? e.h_covered : e.r_covered) += 1;
        mark(sc.contra_slot[i], '0');
      }
}

// One sample against its partners: +1 support (brighter than each by the contrast), 0 covered
// (the sample and its partners alike: something flat such as dirt or an occluder lies over the
// place), -1 contradiction (anything else: a partner as bright as the mark, a dark mark).
template <class Beats>
int judge(double m, const double* g, int n, double c_min, double ratio, Beats&& beats) {
  bool all = true;
  double lo = m, hi = m;
  for (int i = 0; i < n; ++i) {
    all = all && beats(m, g[i]);
    lo = std::min(lo, g[i]);
    hi = std::max(hi, g[i]);
  }
  if (all) return 1;
  return hi - lo < std::max(c_min, ratio * hi) ? 0 : -1;
}

// vocc: `chroma(x, y)` the colour at a deck point (sample_chroma), used where chroma_margin > 0.
template <class Sample, class Chroma>
LocalEvidence local_evidence(const HelipadGeometry& g, double c_min, double ratio, bool with_ring, bool bare_contradicts,
                             bool dark_covered, bool marklike_contradicts, double chroma_margin, int pad_colour, bool dark,
                             const ShadowRules& shadow, Sample&& sample, Chroma&& chroma) {
  LocalEvidence e;
  EvidenceScratch sc;
  const auto raw = [dark](double v) { return dark ? 255.0 - v : v; };  // vcont4: the image's luma
  // vocc: the colours of a sample's place (x, y) and its partners' (px, py), if used.
  // vcont4: m and gs the intensities of the sample and its partners, is_h its mark.
  const auto colours = [&](int verdict, double m, const double* gs, bool is_h, double x, double y, const double* px, const double* py, int np) {
    if (!(chroma_margin > 0)) return;
    const double cm = chroma(x, y);
    double c_max = cm;
    std::array<double, 3> pl_y{raw(m), 0, 0}, pl_c{cm, 0, 0};
    for (int i = 0; i < np; ++i) {
      const double cg = chroma(px[i], py[i]);
      c_max = std::max(c_max, cg);
      if (verdict > 0 && sc.n_ground_chroma < static_cast<int>(sc.ground_chroma.size())) sc.ground_chroma[sc.n_ground_chroma++] = cg;
      pl_y[static_cast<std::size_t>(i + 1)] = raw(gs[i]);
      pl_c[static_cast<std::size_t>(i + 1)] = cg;
      if (pad_colour && verdict > 0 && sc.n_ground_yc < static_cast<int>(sc.ground_y.size())) {
        sc.ground_y[static_cast<std::size_t>(sc.n_ground_yc)] = raw(gs[i]);
        sc.ground_c[static_cast<std::size_t>(sc.n_ground_yc++)] = cg;
      }
    }
    if (pad_colour && verdict > 0) {
      auto& ny = is_h ? sc.n_mark_h : sc.n_mark_r;
      if (ny < 64) {
        (is_h ? sc.mark_y_h : sc.mark_y_r)[static_cast<std::size_t>(ny)] = raw(m);
        (is_h ? sc.mark_c_h : sc.mark_c_r)[static_cast<std::size_t>(ny++)] = cm;
      }
    }
    if (pad_colour && verdict == 0 && sc.n_flat > 0) {
      const auto k = static_cast<std::size_t>(sc.n_flat - 1);
      sc.flat_py[k] = pl_y;
      sc.flat_pc[k] = pl_c;
      sc.flat_np[k] = np + 1;
    }
    if (pad_colour && verdict < 0 && sc.n_contra > 0) {
      const auto k = static_cast<std::size_t>(sc.n_contra - 1);
      sc.contra_py[k] = pl_y;
      sc.contra_pc[k] = pl_c;
      sc.contra_np[k] = np + 1;
    }
    if (verdict > 0 && sc.n_mark_chroma < static_cast<int>(sc.mark_chroma.size())) sc.mark_chroma[sc.n_mark_chroma++] = cm;
    if (verdict == 0 && sc.n_flat > 0) sc.flat_chroma[sc.n_flat - 1] = c_max;
    if (verdict < 0 && sc.n_contra > 0) sc.contra_chroma[sc.n_contra - 1] = c_max;
  };
  // Records a judged sample for the bare-ground test; returns its verdict.
  const auto note = [&](int verdict, double m, const double* gs, int np, bool is_h, int slot = -1) {
    if (verdict == 0 && sc.n_flat < static_cast<int>(sc.flat_value.size())) {
      sc.flat_value[sc.n_flat] = m;
      sc.flat_slot[sc.n_flat] = slot;
      sc.flat_is_h[sc.n_flat++] = is_h;
    }
    if (verdict < 0 && sc.n_contra < static_cast<int>(sc.contra_value.size())) {
      sc.contra_value[sc.n_contra] = m;
      sc.contra_slot[sc.n_contra] = slot;
      sc.contra_is_h[sc.n_contra++] = is_h;
    }
    if (verdict > 0 && sc.n_mark < static_cast<int>(sc.mark_value.size())) sc.mark_value[sc.n_mark++] = m;
    if (verdict > 0)
      for (int i = 0; i < np && sc.n_ground < static_cast<int>(sc.ground.size()); ++i) sc.ground[sc.n_ground++] = gs[i];
    return verdict;
  };
  const double S = g.size_m;
  const auto beats = [&](double mark, double ground) { return mark - ground >= std::max(c_min, ratio * ground); };
  const double st = g.h_stroke_frac * S;
  const double yb = 0.5 * g.h_width_frac * S - 0.5 * st;  // bar centre lines, y = +-yb
  const double xb = 0.5 * g.h_height_frac * S;            // bar half length
  const double xc = 0.5 * g.h_crossbar_frac * S;          // crossbar half thickness
  const auto count_h = [&](int verdict) {
    ++e.h_n;
    e.h_ok += verdict > 0;
    e.h_covered += verdict == 0;
  };
  // The two bars: 9 samples each; outer partner always, inner (notch) partner off the crossbar.
  e.h_verdicts.fill(' ');
  e.h_verdicts[21] = 0;
  const auto mark_of = [](int v) { return v > 0 ? '+' : v == 0 ? '0' : '-'; };
  for (int i = 0; i < 9; ++i) {
    const double x = (-0.85 + 0.2125 * i) * xb;
    for (const double side : {1.0, -1.0}) {
      double gs[2];
      const double m = sample(x, side * yb);
      gs[0] = sample(x, side * (yb + st));
      if (m < 0 || gs[0] < 0) continue;
      int np = 1;
      if (std::abs(x) > xc + st) {
        gs[1] = sample(x, side * (yb - st));
        if (gs[1] < 0) continue;
        np = 2;
      }
      const int slot = (side > 0 ? 0 : 9) + i;
      const int v = note(judge(m, gs, np, c_min, ratio, beats), m, gs, np, true, slot);
      {
        const double px[2] = {x, x}, py[2] = {side * (yb + st), side * (yb - st)};
        colours(v, m, gs, true, x, side * yb, px, py, np);
      }
      e.h_verdicts[static_cast<std::size_t>(slot)] = mark_of(v);
      count_h(v);
    }
  }
  // The crossbar: 3 samples, partners fore and aft in the notch.
  for (int k = 0; k < 3; ++k) {
    const double y = (k - 1) * 0.5 * (yb - 0.5 * st);
    const double m = sample(0.0, y);
    const double gs[2] = {sample(xc + 0.5 * st, y), sample(-xc - 0.5 * st, y)};
    if (m < 0 || gs[0] < 0 || gs[1] < 0) continue;
    const int v = note(judge(m, gs, 2, c_min, ratio, beats), m, gs, 2, true, 18 + k);
    {
      const double px[2] = {xc + 0.5 * st, -xc - 0.5 * st}, py[2] = {y, y};
      colours(v, m, gs, true, 0.0, y, px, py, 2);
    }
    e.h_verdicts[static_cast<std::size_t>(18 + k)] = mark_of(v);
    count_h(v);
  }
  if (!with_ring) {
    reclassify_bare_samples(sc, e, c_min, ratio, bare_contradicts, dark_covered, marklike_contradicts, chroma_margin, pad_colour, shadow);
    return e;
  }
  // The ring: 32 samples on its centre circle, partners inside and outside it.
  const double r_mid = 0.5 * (g.ring_outer_frac + g.ring_inner_frac) * S;
  const double half_w = 0.5 * (g.ring_outer_frac - g.ring_inner_frac) * S;
  const double off = half_w + std::min(0.5 * st, 0.5 * (0.5 - g.ring_outer_frac) * S);
  for (int j = 0; j < 32; ++j) {
    const double phi = 2.0 * std::numbers::pi * (j + 0.25) / 32;
    const double c = std::cos(phi), s = std::sin(phi);
    const double m = sample(r_mid * c, r_mid * s);
    const double gs[2] = {sample((r_mid - off) * c, (r_mid - off) * s), sample((r_mid + off) * c, (r_mid + off) * s)};
    if (m < 0 || gs[0] < 0 || gs[1] < 0) continue;
    const int v = note(judge(m, gs, 2, c_min, ratio, beats), m, gs, 2, false);
    {
      const double px[2] = {(r_mid - off) * c, (r_mid + off) * c}, py[2] = {(r_mid - off) * s, (r_mid + off) * s};
      colours(v, m, gs, false, r_mid * c, r_mid * s, px, py, 2);
    }
    ++e.r_n;
    e.r_ok += v > 0;
    e.r_covered += v == 0;
  }
  reclassify_bare_samples(sc, e, c_min, ratio, bare_contradicts, dark_covered, marklike_contradicts, chroma_margin, pad_colour, shadow);
  return e;
}

// Bilinear value of an 8-bit single-channel image; < 0 outside.
double sample_gray(const cv::Mat& img, double x, double y) {
  if (!(x >= 0.0 && y >= 0.0 && x <= img.cols - 1.001 && y <= img.rows - 1.001)) return -1.0;
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const double ax = x - x0, ay = y - y0;
  const uchar* r0 = img.ptr<uchar>(y0);
  const uchar* r1 = img.ptr<uchar>(y0 + 1);
  return (1 - ay) * ((1 - ax) * r0[x0] + ax * r0[x0 + 1]) + ay * ((1 - ax) * r1[x0] + ax * r1[x0 + 1]);
}

// vcont: sparse H evidence (most of the H under dirt, a pose fixed by the square's 4 sides and the
// ring): enough samples support it and at most sparse_max_contradictions of those seen contradict it. The H's yaw candidates
// of the square (90 degrees apart) differ at most samples, so a visible piece of the H that
// matches one of them everywhere decides between them.
bool sparse_h_supports(const LocalEvidence& e, int min_support, int max_contradictions) {
  return e.h_ok >= min_support && e.h_n - e.h_covered - e.h_ok <= max_contradictions;
}

}  // namespace

// The local form needs the partners one stroke away to be a few pixels apart: below
// verify_local_min_stroke_px (a far helipad) the global form is used, as before.
bool Detector::Impl::local_check_applies(const Pose& T) const {
  const double st = params.helipad.h_stroke_frac * params.helipad.size_m;
  Vec2 a, b, c;
  if (!camera.project(T * Vec3(0, 0, 0), a) || !camera.project(T * Vec3(st, 0, 0), b) || !camera.project(T * Vec3(0, st, 0), c))
    return false;
  return std::min((b - a).norm(), (c - a).norm()) >= params.verify_local_min_stroke_px;
}

// 5d, local form: the pose puts the helipad in the image; the H and the ring must each be
// supported by their fractions of local samples. A shadow edge between a sample and its partner
// costs that sample only, not the whole check.
bool Detector::Impl::model_check_local(const cv::Mat& bgr, const Pose& T, bool ring_found) {
  const bool dark = params.polarity == Polarity::kDarkMarks;
  const LocalEvidence e = local_evidence(params.helipad, params.min_verify_contrast * 255.0, params.verify_local_ratio, true,
                                         params.verify_covered_not_bare, params.verify_dark_is_covered,
                                         partial_check && params.partial_marklike_contradicts,
                                         params.foreign_colour_covered ? params.foreign_chroma_margin_dn : 0.0, pad_colour_mode(params), dark,
                                         ShadowRules{params.pad_ray_not_foreign},
                                         [&](double x, double y) {
                                           Vec2 uv;
                                           if (!camera.project(T * Vec3(x, y, 0), uv)) return -1.0;
                                           return sample_intensity(bgr, uv, dark);
                                         },
                                         [&](double x, double y) {  // vocc
                                           Vec2 uv;
                                           if (!camera.project(T * Vec3(x, y, 0), uv)) return -1.0;
                                           return sample_chroma(bgr, uv);
                                         });
  VQ_LOG("  LC: h %d/%d cov %d  r %d/%d cov %d  [%.9s|%.9s|%.3s]\n", e.h_ok, e.h_n, e.h_covered, e.r_ok, e.r_n, e.r_covered,
         e.h_verdicts.data(), e.h_verdicts.data() + 9, e.h_verdicts.data() + 18);
  if (e.h_n < 10 || e.r_n < (ring_found ? 8 : 12)) return false;
  // vshad6 (verify_notch_paint_robust): the notch's paint test (partial_pose.cpp, every partial
  // pose) for the robust pass's other poses too.
  if (params.verify_notch_paint_robust && !partial_check) {
    int seen = 0, paint = 0;
    if (!notch_paint_ok(bgr, T, seen, paint)) return false;
  }
  const double need_ring = ring_found ? params.verify_local_ring_fraction : params.verify_local_ring_fraction_h_only;
  if (e.h_ok >= params.verify_local_h_fraction * e.h_n && e.r_ok >= need_ring * e.r_n) return true;
  // Partly covered (dirt, an occluder): the covered samples are set aside, but what is left must
  // be as consistent as above and still a large part of each mark, and the ring must have been
  // found as a mark of its own (a ring blob, or the ring fallback's ellipse): an H pose from a
  // few corners with its ring broken too is not trusted this far (measured: one wrong pose).
  const int h_seen = e.h_n - e.h_covered, r_seen = e.r_n - e.r_covered;
  const double min_all = square_relaxed ? params.square_covered_min_fraction : params.verify_covered_min_fraction;  // vsquare
  // vcont: a pose fixed by the square's 4 sides may rest on sparse H evidence (sparse_h_supports).
  const bool h_enough = e.h_ok >= min_all * e.h_n ||
                        (square_relaxed && params.sparse_h_evidence && sparse_h_supports(e, params.sparse_h_min_support, params.sparse_max_contradictions)) ||
                        // vocc: a pose with occluded_check (vocc5: square-outline start or 4 sides in the fit) with part of the H under an occluder: none of the H's samples seen against it.
                        (occluded_check && params.occluded_edges_covered && e.h_ok >= params.occluded_h_min_support && e.h_ok == h_seen) ||
                        // vocc: quarter mode (quarter_test.cpp decided the quarter): none of the H's samples seen against.
                        (quarter_decides && e.h_ok == h_seen) ||
                        // vocc4: the dense quarter test at the final pose confirmed the H (params verify_dense_h).
                        (occluded_check && dense_h_confirmed);
  return params.verify_allow_covered && ring_found && e.h_ok >= params.verify_local_h_fraction * h_seen &&
         e.r_ok >= need_ring * r_seen && h_enough && e.r_ok >= min_all * e.r_n;
}

namespace detail {

double line_rms_to_pose(const Mat3& K, const Pose& T, const LineObservation& L) {
  const Vec3 a = K * (T.R * L.a_D + T.t), b = K * (T.R * L.b_D + T.t);
  const Vec3 l = a.cross(b);
  const double s = l.head<2>().norm();
  if (!(s > 1e-300)) return std::numeric_limits<double>::infinity();
  const Vec3 lh = l / s;
  const double d = lh.head<2>().dot(L.centroid_px) + lh.z();
  return std::sqrt((L.count * d * d + lh.head<2>().dot(L.scatter * lh.head<2>())) / std::max(1, L.count));
}

}  // namespace detail

// The pose against the H's own measured edges (5a's lines, kept in h_edges): for each, its
// samples' RMS distance (undistorted px) to the image of its deck line under T. A pose whose
// H-corner RMS is within verify_max_rms_px passes; one above it (up to max_reprojection_rms_px)
// passes only if at most verify_max_bad_line_fraction of its measured H edges lie farther than
// verify_line_max_px from the pose's edges, and only where the H's stroke is >= 6 px. An H of other proportions (a decoy with a thin
// stroke or another height) fits some of its edges with the Huber loss and leaves others a few
// pixels off; a real H under dirt, a shadow or an occluder has one bad line at most (its covered
// edges are mostly not measured at all). Measured: docs/vision.md "Robustness".
bool Detector::Impl::edge_consistency_ok(const Pose& T, double corner_rms_px) {
  last_h_lines = last_h_lines_bad = last_h_lines_covered = last_h_lines_occluded = 0;
  if (params.pose_method != PoseMethod::kRefined) return corner_rms_px <= params.verify_max_rms_px;
  const Mat3 K = camera.K();
  int n_occluded = 0;  // vocc: off edges (counted bad below) that the occluded rule may set aside
  for (const EdgeFit& ef : h_edges) {
    if (!ef.ok) continue;
    const LineObservation& L = ef.line;
    const double rms = detail::line_rms_to_pose(K, T, L);
    if (rms == std::numeric_limits<double>::infinity()) return false;  // the edge's image is a point
    const std::size_t e = static_cast<std::size_t>(&ef - h_edges.data());
    // vcont: an edge off the pose whose pairs at the pose show dirt and nothing against it, and
    // whose samples scatter about their own line (not a clean line shifted or turned: an H of
    // other proportions), is set aside (partial_pose.cpp: part of it was fitted along a dirt
    // blob's border).
    bool dirty = false;
    if (rms > params.verify_line_max_px && h_edge_covered_valid && h_edge_covered[e]) {
      const double sxx = L.scatter(0, 0), sxy = L.scatter(0, 1), syy = L.scatter(1, 1);
      const double lmin = 0.5 * (sxx + syy - std::sqrt((sxx - syy) * (sxx - syy) + 4 * sxy * sxy));
      const double sd_own = std::sqrt(std::max(0.0, lmin) / std::max(1, L.count));
      dirty = sd_own >= params.partial_dirty_edge_scatter_frac * rms;
      // vocc: on a pose with occluded_check (a square-outline start or, vocc5, the square's 4 sides
      // in the fit), an edge with several pairs under something neither pad
      // nor mark (an occluder) may be set aside whatever its scatter, but only if the test fails
      // with it counted (params.hpp occluded_edges_covered).
      const bool occluded = !dirty && occluded_check && params.occluded_edges_covered &&
                            h_edge_pairs_covered[e] >= params.occluded_edge_min_covered;
      n_occluded += occluded;
      VQ_LOG("  EC edge %zu: rms %.2f own sd %.2f n %d pairs ok %d cov %d bad %d%s\n", e, rms, sd_own, L.count,
             h_edge_pairs_ok[e], h_edge_pairs_covered[e], h_edge_pairs_bad[e], dirty ? " covered" : (occluded ? " occluded" : ""));
    } else if (rms > params.verify_line_max_px) {
      VQ_LOG("  EC edge %zu: rms %.2f n %d pairs ok %d cov %d bad %d\n", e, rms, L.count, h_edge_pairs_ok[e],
             h_edge_pairs_covered[e], h_edge_pairs_bad[e]);
    }
    if (dirty) {
      ++last_h_lines_covered;
      continue;
    }
    ++last_h_lines;
    last_h_lines_bad += rms > params.verify_line_max_px;
  }
  VQ_LOG("  EC: rms %.2f lines %d bad %d covered %d\n", corner_rms_px, last_h_lines, last_h_lines_bad, last_h_lines_covered);
  // vquad: a small pose (stroke below verify_local_min_stroke_px: the global 5d, no local check)
  // with H edges left unmeasured passes on its corner RMS alone only if its measured edges agree
  // with it (measured: an odd-H decoy on the paper's path at < 4 px stroke, 9 of 12 edges, 1 off,
  // corner RMS 0.800 px; applied at every size it cost 1-2.5% of the occluded, contaminated and
  // shadowed frames).
  const double bad_frac = square_relaxed ? params.square_max_bad_line_fraction : params.verify_max_bad_line_fraction;  // vsquare
  const auto verdict = [&]() {
    if (params.verify_lines_when_incomplete && last_h_lines < 12 && !local_check_applies(T) &&
        last_h_lines_bad > bad_frac * last_h_lines)
      return false;
    if (corner_rms_px <= params.verify_max_rms_px) return true;
    // Only where the H's stroke is >= verify_local_min_stroke_px: a smaller decoy's thinner stroke
    // moves its edges by less than the limit (measured: a thin-stroked H at 50 px of square).
    return local_check_applies(T) && last_h_lines > 0 && last_h_lines_bad <= bad_frac * last_h_lines;
  };
  if (verdict() || n_occluded == 0) return verdict();
  // vocc: the occluded edges set aside (partial_pose then asks the H corners to agree).
  last_h_lines -= n_occluded;
  last_h_lines_bad -= n_occluded;
  last_h_lines_covered += n_occluded;
  last_h_lines_occluded = n_occluded;
  VQ_LOG("  EC: %d occluded edges set aside: lines %d bad %d\n", n_occluded, last_h_lines, last_h_lines_bad);
  return verdict();
}

// vcont: the ring where the pose puts it. A decoy H of other proportions (thin-stroked, wide,
// square) is the canonical H under another tilt and dilation as far as its 12 edges go (to first
// order its height, width, stroke and crossbar are the pose's 2 scales and the dilation's 2
// directions), so the H alone cannot refuse it; its ring is round, and the tilt that fits the H
// makes the pose's ring an ellipse of another shape. Along 32 deck radii, the radial profile
// across the ring (its width and most of the narrower gap beside it) gives the ring's centre line
// (the centroid of the profile above half its height: a dilation of the marks, isotropic or not,
// moves both edges and not the centre line). Its offset from the pose's mid circle, in deck
// metres / the mid radius, is fitted by c0 + a1 cos phi + b1 sin phi + a2 cos 2 phi + b2 sin 2 phi
// (one pass dropping outliers: dirt, an occluder); the quadrupole hypot(a2, b2) is the ring's
// ellipticity against the pose's, c0 its scale against the H's. Fewer than
// verify_ring_shape_min_probes clean probes: no verdict (the ring mostly covered or outside).
bool Detector::Impl::ring_shape_ok(const cv::Mat& bgr, const Pose& T) {
  last_ring_probes = 0;
  last_ring_ellipticity = last_ring_scale = last_ring_ellipticity_sigma = 0.0;
  if (!params.verify_ring_shape) return true;
  const auto& g = params.helipad;
  const double S = g.size_m;
  const double r_mid = 0.5 * (g.ring_outer_m() + g.ring_inner_m()), half_w = 0.5 * (g.ring_outer_m() - g.ring_inner_m());
  const double r_h = std::hypot(0.5 * g.h_height_frac, 0.5 * g.h_width_frac) * S;  // the H's outer corners
  const double gap = std::max(0.0, std::min(0.5 * S - g.ring_outer_m(), g.ring_inner_m() - r_h));
  const double reach_m = half_w + 0.75 * gap;
  const bool dark = params.polarity == Polarity::kDarkMarks;
  const double c_min = params.min_verify_contrast * 255.0;
  constexpr int kProbes = 32, kMaxSamples = 64;
  using Basis = Eigen::Matrix<double, 5, 1>;
  const auto basis = [](double f) {
    Basis x;
    x << 1.0, std::cos(f), std::sin(f), std::cos(2 * f), std::sin(2 * f);
    return x;
  };
  // vspeed6: the probes' azimuths are fixed: their basis vectors (1, cos, sin, cos 2, sin 2),
  // computed once (the same values; they were ~1100 cos / sin calls per check).
  static const std::array<Basis, kProbes> kProbeBasis = [&] {
    std::array<Basis, kProbes> b;
    for (int j = 0; j < kProbes; ++j) b[static_cast<std::size_t>(j)] = basis(2.0 * std::numbers::pi * (j + 0.5) / kProbes);
    return b;
  }();
  std::array<double, kProbes> delta{};
  std::array<int, kProbes> probe{};  // the kept probes' indices j
  std::array<double, kMaxSamples> P{};
  // vspeed10: every probe's segment first (its ends a, b and the mid circle's point m, image px),
  // then the profiles, each prefetched kAhead probes before it is sampled (prefetch_profile, as
  // 5a and 5b do): the frame's lines across the ring were read one profile at a time, each
  // sample waiting for memory. The same positions and samples as computing each probe in turn.
  struct ProbeSeg {
    Vec2 a, m, u;
    double len = 0, step = 0;
    int ns = 0;
  };
  std::array<ProbeSeg, kProbes> seg{};
  std::array<int, kProbes> seg_probe{};  // the probe index j of each segment
  int n_seg = 0;
  for (int j = 0; j < kProbes; ++j) {
    const Basis& bj = kProbeBasis[static_cast<std::size_t>(j)];
    const Vec3 dir(bj(1), bj(2), 0.0);
    Vec2 a, m, b;
    if (!camera.project(T * ((r_mid - reach_m) * dir), a) || !camera.project(T * (r_mid * dir), m) ||
        !camera.project(T * ((r_mid + reach_m) * dir), b))
      continue;
    const double len = (b - a).norm();
    if (!(len > 2.0)) continue;
    ProbeSeg& sg = seg[static_cast<std::size_t>(n_seg)];
    sg.a = a;
    sg.m = m;
    sg.len = len;
    sg.u = (b - a) / len;
    sg.ns = std::clamp(static_cast<int>(len / 0.25) + 1, 9, kMaxSamples);
    sg.step = len / (sg.ns - 1);
    seg_probe[static_cast<std::size_t>(n_seg++)] = j;
  }
  constexpr int kAhead = 3;  // profiles prefetched ahead of use
  const auto prefetch = [&](int k) {
    const ProbeSeg& sg = seg[static_cast<std::size_t>(k)];
    prefetch_profile(bgr, sg.a, sg.u * sg.step, sg.ns);
  };
  for (int k = 0; k < std::min(kAhead, n_seg); ++k) prefetch(k);
  int n = 0;
  for (int k = 0; k < n_seg; ++k) {
    if (k + kAhead < n_seg) prefetch(k + kAhead);
    const int j = seg_probe[static_cast<std::size_t>(k)];
    const ProbeSeg& sg = seg[static_cast<std::size_t>(k)];
    const Vec2& a = sg.a;
    const Vec2& m = sg.m;
    const Vec2& u = sg.u;
    const double len = sg.len, step = sg.step;
    const int ns = sg.ns;
    sample_profile(bgr, a, u * step, ns, dark, P.data());
    bool inside = true;
    double hi = 0;
    for (int i = 0; i < ns; ++i) {
      inside = inside && P[static_cast<std::size_t>(i)] >= 0;
      hi = std::max(hi, P[static_cast<std::size_t>(i)]);
    }
    if (!inside) continue;
    const double g_in = 0.5 * (P[0] + P[1]), g_out = 0.5 * (P[static_cast<std::size_t>(ns - 2)] + P[static_cast<std::size_t>(ns - 1)]);
    const double ground = 0.5 * (g_in + g_out);
    if (hi - std::max(g_in, g_out) < c_min) continue;  // no mark brighter than the ground on both sides
    // A clean probe: the same ground on both sides (no dirt, occluder or shadow edge beside the
    // ring) and one run above half the mark's height, about the ring's width (not a piece of it).
    if (std::abs(g_in - g_out) > params.verify_ring_shape_ground_ratio * (hi - ground)) continue;
    const double thr = 0.5 * (hi + ground);
    double sw = 0, swx = 0;
    int runs = 0, above = 0;
    for (int i = 0; i < ns; ++i) {
      const double w = P[static_cast<std::size_t>(i)] - thr;
      if (w > 0) {
        sw += w;
        swx += w * i;
        ++above;
        runs += i == 0 || P[static_cast<std::size_t>(i - 1)] <= thr;
      }
    }
    const double width_ratio = above * step / (2.0 * half_w * len / (2.0 * reach_m));
    if (runs != 1 || width_ratio < 0.5 || width_ratio > 2.0) continue;
    const double off_px = swx / sw * step - (m - a).dot(u);  // outward of the mid circle, px
    probe[static_cast<std::size_t>(n)] = j;
    delta[static_cast<std::size_t>(n++)] = off_px * (2.0 * reach_m / len) / r_mid;  // / the mid radius
  }
  // Least squares of delta on (1, cos, sin, cos 2, sin 2) over the probes kept (5 x 5, fixed size).
  std::array<bool, kProbes> keep{};
  keep.fill(true);
  Eigen::Matrix<double, 5, 1> c = Eigen::Matrix<double, 5, 1>::Zero();
  int n_kept = n;
  const auto basis_of = [&](int i) -> const Basis& { return kProbeBasis[static_cast<std::size_t>(probe[static_cast<std::size_t>(i)])]; };
  double r_px = 0;  // the mid circle's mean radius in the image, px
  {
    Vec2 o;
    if (!camera.project(T * Vec3::Zero(), o)) return true;
    int k = 0;
    for (int j = 0; j < 4; ++j) {
      Vec2 q;
      const double f = 0.5 * std::numbers::pi * j;
      if (camera.project(T * Vec3(r_mid * std::cos(f), r_mid * std::sin(f), 0.0), q)) {
        r_px += (q - o).norm();
        ++k;
      }
    }
    if (k == 0) return true;
    r_px /= k;
  }
  Eigen::Matrix<double, 5, 5> A_kept = Eigen::Matrix<double, 5, 5>::Identity();
  for (int pass = 0;; ++pass) {
    if (n_kept < params.verify_ring_shape_min_probes) {
      last_ring_probes = n_kept;
      return true;  // too little of the ring: no verdict
    }
    Eigen::Matrix<double, 5, 5> A = Eigen::Matrix<double, 5, 5>::Zero();
    Eigen::Matrix<double, 5, 1> y = Eigen::Matrix<double, 5, 1>::Zero();
    for (int i = 0; i < n; ++i) {
      if (!keep[static_cast<std::size_t>(i)]) continue;
      const auto x = basis_of(i);
      A += x * x.transpose();
      y += x * delta[static_cast<std::size_t>(i)];
    }
    const Eigen::LDLT<Eigen::Matrix<double, 5, 5>> ldlt(A);
    if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-9)) return true;  // probes too bunched
    c = ldlt.solve(y);
    A_kept = A;
    if (pass == 3) break;
    // Outliers: beyond max(verify_ring_shape_outlier_px, 3 x the robust spread of the kept) of
    // the fit, at most 3 rounds.
    std::array<double, kProbes> res{}, sorted{};
    int m = 0;
    for (int i = 0; i < n; ++i) {
      res[static_cast<std::size_t>(i)] = std::abs(delta[static_cast<std::size_t>(i)] - basis_of(i).dot(c));
      if (keep[static_cast<std::size_t>(i)]) sorted[static_cast<std::size_t>(m++)] = res[static_cast<std::size_t>(i)];
    }
    std::nth_element(sorted.begin(), sorted.begin() + m / 2, sorted.begin() + m);
    const double lim = std::max(params.verify_ring_shape_outlier_px / r_px, 3.0 * 1.4826 * sorted[static_cast<std::size_t>(m / 2)]);
    int n_now = 0;
    for (int i = 0; i < n; ++i) {
      keep[static_cast<std::size_t>(i)] = res[static_cast<std::size_t>(i)] <= lim;
      n_now += keep[static_cast<std::size_t>(i)];
    }
    const bool same = n_now == n_kept;
    n_kept = n_now;
    if (same) break;
  }
  last_ring_probes = n_kept;
  last_ring_ellipticity = std::hypot(c(3), c(4));
  last_ring_scale = c(0);
  {
    // The ellipticity's standard error along its own direction: the kept probes' residual
    // variance x (A^-1) (5 parameters).
    double ss = 0;
    for (int i = 0; i < n; ++i)
      if (keep[static_cast<std::size_t>(i)]) {
        const double r = delta[static_cast<std::size_t>(i)] - basis_of(i).dot(c);
        ss += r * r;
      }
    // sigma^2 = s^2 v^T A^-1 v with v = (0, 0, 0, u): one solve with A's LDLT, no inverse.
    const Eigen::Vector2d u = last_ring_ellipticity > 0 ? Eigen::Vector2d(c(3), c(4)) / last_ring_ellipticity : Eigen::Vector2d(1, 0);
    Eigen::Matrix<double, 5, 1> v = Eigen::Matrix<double, 5, 1>::Zero();
    v(3) = u(0);
    v(4) = u(1);
    const double s2 = ss / std::max(1, n_kept - 5);
    last_ring_ellipticity_sigma = std::sqrt(std::max(0.0, s2 * v.dot(Eigen::LDLT<Eigen::Matrix<double, 5, 5>>(A_kept).solve(v))));
  }
  VQ_LOG("  RS: probes %d/%d ellipticity %.4f scale %.4f dipole %.4f r %.1f px\n", n_kept, n, last_ring_ellipticity, last_ring_scale,
         std::hypot(c(1), c(2)), r_px);
  // The lower confidence bound of the ellipticity against the limit: a ring seen on few, bunched
  // probes (dirt) is refused only when its ellipticity is clearly above the limit.
  return last_ring_ellipticity - params.verify_ring_ellipticity_sigmas * last_ring_ellipticity_sigma <=
         params.verify_ring_max_ellipticity;
}

// The ring fallback, on the blobs of the current marks pass: the ring's image (an ellipse, whole
// or in arcs cut by shadows, dirt or an occluder) is found by fitting ellipses to the largest
// blobs alone and in pairs and keeping the one most blob area lies on; it gives the deck ->
// image map up to the rotation about the deck normal (an affine approximation: the circle of
// radius r_mid -> the ellipse); that yaw is searched by the H's local evidence; the four outer H
// corners it predicts start the usual step 5 (12 sub-pixel corners, IPPE + LM, model check).
bool Detector::Impl::ring_fallback(const cv::Mat& bgr, Detection& det) {
  const auto& g = params.helipad;
  ring_order.clear();
  for (int i = 0; i < static_cast<int>(blobs.size()); ++i)
    if (blobs[static_cast<std::size_t>(i)].hole != -2) ring_order.push_back(i);
  std::sort(ring_order.begin(), ring_order.end(), [&](int a, int b) {
    return blobs[static_cast<std::size_t>(a)].area_px > blobs[static_cast<std::size_t>(b)].area_px;
  });
  if (ring_order.size() > 6) ring_order.resize(6);
  const int n = static_cast<int>(ring_order.size());
  if (n == 0) return false;
  // Normalised distance of a point to an ellipse (pixels, approximately).
  const auto ellipse_dist = [](const cv::RotatedRect& e, const cv::Point& p) {
    const double th = static_cast<double>(e.angle) * std::numbers::pi / 180.0, c = std::cos(th), s = std::sin(th);
    const double dx = p.x - static_cast<double>(e.center.x), dy = p.y - static_cast<double>(e.center.y);
    const double w = static_cast<double>(e.size.width), h = static_cast<double>(e.size.height);
    const double u = (c * dx + s * dy) / (0.5 * w), v = (-s * dx + c * dy) / (0.5 * h);
    return std::abs(std::sqrt(u * u + v * v) - 1.0) * 0.25 * (w + h);
  };
  const auto mean_axis = [](const cv::RotatedRect& e) {
    return 0.25 * (static_cast<double>(e.size.width) + static_cast<double>(e.size.height));
  };
  // Area of the blobs lying on an ellipse (>= 70% of their contour points within tol).
  const auto support = [&](const cv::RotatedRect& e, std::vector<int>* members) {
    const double tol = std::max(1.5, 0.12 * mean_axis(e));
    double area = 0;
    for (int i = 0; i < static_cast<int>(blobs.size()); ++i) {
      const Blob& b = blobs[static_cast<std::size_t>(i)];
      const auto& ct = contours[static_cast<std::size_t>(b.contour)];
      int near = 0;
      for (const cv::Point& p : ct) near += ellipse_dist(e, p) <= tol;
      if (near >= 0.7 * static_cast<double>(ct.size())) {
        area += b.area_px;
        if (members) members->push_back(i);
      }
    }
    return area;
  };
  const auto fit = [&](const std::vector<int>& members, cv::RotatedRect& e) {
    ring_pts.clear();
    for (int i : members) {
      const auto& ct = contours[static_cast<std::size_t>(blobs[static_cast<std::size_t>(i)].contour)];
      ring_pts.insert(ring_pts.end(), ct.begin(), ct.end());
    }
    if (ring_pts.size() < 6) return false;
    switch (params.ring_ellipse_fit) {  // lead: kConic and kDirect allocate nothing (ellipse_fit.hpp)
      case RingEllipseFit::kConic:
        if (!fit_ellipse_conic(ring_pts, e)) return false;
        break;
      case RingEllipseFit::kDirect:
        if (!fit_ellipse_direct(ring_pts, e)) return false;
        break;
      case RingEllipseFit::kOpenCv:
        e = cv::fitEllipse(ring_pts);
        break;
    }
    const double a = 0.5 * static_cast<double>(std::max(e.size.width, e.size.height));
    const double b = 0.5 * static_cast<double>(std::min(e.size.width, e.size.height));
    return std::isfinite(a) && std::isfinite(b) && b >= 4.0 && b >= 0.3 * a && a < 2.0 * (gray_open.cols + gray_open.rows);
  };
  cv::RotatedRect best_e;
  double best_area = 0;
  std::vector<int>& members = ring_members;
  for (int i = 0; i < n; ++i)
    for (int j = i; j < n; ++j) {
      members.clear();
      members.push_back(ring_order[static_cast<std::size_t>(i)]);
      if (j != i) members.push_back(ring_order[static_cast<std::size_t>(j)]);
      cv::RotatedRect e;
      if (!fit(members, e)) continue;
      const double area = support(e, nullptr);
      if (area > best_area) {
        best_area = area;
        best_e = e;
      }
    }
  if (best_area <= 0) { VQ_LOG("  RF: no ellipse (n=%d)\n", n); return false; }
  // Refit on every blob that lies on it, and check the area against the annulus' image.
  members.clear();
  support(best_e, &members);
  cv::RotatedRect e;
  if (!fit(members, e)) { VQ_LOG("  RF: refit failed\n"); return false; }
  members.clear();
  const double on_ring = support(e, &members);
  const double r_mid = 0.5 * (g.ring_outer_frac + g.ring_inner_frac);
  const double ea = 0.5 * static_cast<double>(e.size.width), eb = 0.5 * static_cast<double>(e.size.height);
  const double annulus = std::numbers::pi * ea * eb *
                         (g.ring_outer_frac * g.ring_outer_frac - g.ring_inner_frac * g.ring_inner_frac) / (r_mid * r_mid);
  if (on_ring < 0.35 * annulus || on_ring > 1.3 * annulus) { VQ_LOG("  RF: area %.2f of annulus, axes %.1f %.1f\n", on_ring / annulus, ea, eb); return false; }
  // The yaw: deck (metres) -> working px, x = c + R(theta) diag(a, b) R(phi) p / r_mid_m.
  const double th = static_cast<double>(e.angle) * std::numbers::pi / 180.0;
  const double r_mid_m = r_mid * g.size_m;
  Eigen::Matrix2d Rth;
  Rth << std::cos(th), -std::sin(th), std::sin(th), std::cos(th);
  const Eigen::Matrix2d D = Eigen::Vector2d(ea / r_mid_m, eb / r_mid_m).asDiagonal();
  const Vec2 c(static_cast<double>(e.center.x), static_cast<double>(e.center.y));
  int best_ok = -1, best_n = 0, best_seen = 0;
  Eigen::Matrix2d best_A = Eigen::Matrix2d::Identity();
  for (int k = 0; k < 90; ++k) {
    const double phi = std::numbers::pi * k / 90.0;
    Eigen::Matrix2d Rphi;
    Rphi << std::cos(phi), -std::sin(phi), std::sin(phi), std::cos(phi);
    const Eigen::Matrix2d A = Rth * D * Rphi;
    const LocalEvidence ev = local_evidence(g, params.min_verify_contrast * 255.0, params.verify_local_ratio, false,
                                            params.verify_covered_not_bare, params.verify_dark_is_covered, false, 0.0, false, false, ShadowRules{},
                                            [&](double x, double y) {
                                              const Vec2 q = c + A * Vec2(x, y);
                                              return sample_gray(gray_open, q.x(), q.y());
                                            },
                                            [](double, double) { return 0.0; });
    if (ev.h_n >= 10 && ev.h_ok > best_ok) {
      best_ok = ev.h_ok;
      best_n = ev.h_n;
      best_seen = ev.h_n - ev.h_covered;
      best_A = A;
    }
  }
  // Half the H's samples that are not covered (by dirt, an occluder) must support that yaw, and
  // at least a third of all; the model check after step 5 is stricter.
  if (best_ok < 0 || best_ok < 0.5 * best_seen || best_ok < 0.34 * best_n) { VQ_LOG("  RF: yaw ok %d seen %d n %d\n", best_ok, best_seen, best_n); return false; }
  // The four outer H corners it predicts start step 5.
  HCandidate hc;
  hc.blob = members.empty() ? ring_order[0] : members[0];
  hc.p_h = 0;
  hc.bars_first = true;
  const auto deck = g.h_corners_D();
  for (int k = 0; k < 4; ++k) {
    const Vec3& p = deck[static_cast<std::size_t>(HelipadGeometry::kHOuterCornerIndices[static_cast<std::size_t>(k)])];
    const Vec2 q = c + best_A * p.head<2>();
    hc.maxima[static_cast<std::size_t>(k)] = cv::Point2f(static_cast<float>(q.x()), static_cast<float>(q.y()));
    hc.minima[static_cast<std::size_t>(k)] = hc.maxima[static_cast<std::size_t>(k)];
  }
  hc.diag_px = 0.5 * (cv::norm(hc.maxima[0] - hc.maxima[2]) + cv::norm(hc.maxima[1] - hc.maxima[3]));
  reach(kLevelPose);
  int status = reconstruct(bgr, hc, true, det);
  if (status == kLevelPose) {
    // vquad: fewer than 6 H corners (or a bad corner fit): the pose from whatever is measured
    // (partial_pose.cpp), started from the same map, the ellipse and the yaw (deck metres ->
    // undistorted full-resolution px through the H's outer corners and the square's corners).
    std::array<Vec2, 8> xy, uv;
    const auto sq = g.square_corners_D();
    for (int k = 0; k < 4; ++k) {
      xy[static_cast<std::size_t>(k)] = deck[static_cast<std::size_t>(HelipadGeometry::kHOuterCornerIndices[static_cast<std::size_t>(k)])].head<2>();
      xy[static_cast<std::size_t>(4 + k)] = sq[static_cast<std::size_t>(k)].head<2>();
    }
    for (int k = 0; k < 8; ++k) {
      const Vec2 q = c + best_A * xy[static_cast<std::size_t>(k)];
      uv[static_cast<std::size_t>(k)] = undistorted_px(full_from_working(cv::Point2f(static_cast<float>(q.x()), static_cast<float>(q.y()))));
    }
    Mat3 Hu;
    if (homography_dlt(xy.data(), uv.data(), 8, Hu)) status = partial_pose(bgr, Hu, hc.diag_px * decimation, true, det);
  }
  if (status != kLevelCount) {
    VQ_LOG("  RF: pose status %d\n", status);
    reach(status);
    ++det.rejections[static_cast<std::size_t>(status)];
    return false;
  }
  det.ring_fallback = true;
  return true;
}

// vsquare: the square-outline hypothesis. The heliport's grey square is the helipad's largest
// and least damaged part: dirt lies inside it and an occluder cuts a corner or a strip at most,
// while the ring may be broken into many pieces and the H lose its signature. The pad's outline
// (zone pixels above Otsu's split between the deck and the pad) gives a quadrilateral
// (square_outline.cpp), its four sides are measured on the full-resolution image, and the square's
// homography starts the partial pose in the yaw the H's local evidence supports; the square is
// 90-degree symmetric and the H 180-degree, so two yaws are distinct. The pose then passes the
// partial pose's tests (H edges against the pose, the H-edge pair test, the local 5d).
namespace {

// Otsu's split of the histogram's bins [0, hi): the threshold t (class 0 below t) and the two
// class means; false when fewer than 2 populated bins.
bool otsu_below(const int* hist, int hi, int& t, double& m0, double& m1) {
  double n = 0, s = 0;
  for (int i = 0; i < hi; ++i) {
    n += hist[i];
    s += static_cast<double>(i) * hist[i];
  }
  if (n <= 0) return false;
  double n0 = 0, s0 = 0, best = -1;
  for (int i = 0; i + 1 < hi; ++i) {
    n0 += hist[i];
    s0 += static_cast<double>(i) * hist[i];
    const double n1 = n - n0;
    if (n0 <= 0 || n1 <= 0) continue;
    const double a = s0 / n0, b = (s - s0) / n1;
    const double v = n0 * n1 * (a - b) * (a - b);
    if (v > best) {
      best = v;
      t = i + 1;
      m0 = a;
      m1 = b;
    }
  }
  return best >= 0;
}

// vocc: Otsu's split of the histogram's 256 bins into three classes (the deck, the pad, and the
// marks with anything as light): the thresholds t1 < t2 (class 0 below t1, class 2 from t2) and
// the class means; false when a class is empty.
bool otsu3(const int* hist, int& t1, int& t2, std::array<double, 3>& mean) {
  std::array<double, 257> P{}, S{};
  for (int i = 0; i < 256; ++i) {
    P[static_cast<std::size_t>(i + 1)] = P[static_cast<std::size_t>(i)] + hist[i];
    S[static_cast<std::size_t>(i + 1)] = S[static_cast<std::size_t>(i)] + static_cast<double>(i) * hist[i];
  }
  const double n = P[256], s = S[256];
  double best = -1;
  for (int a = 1; a < 255; ++a) {
    const double w0 = P[static_cast<std::size_t>(a)], s0 = S[static_cast<std::size_t>(a)];
    if (w0 <= 0) continue;
    for (int b = a + 1; b < 256; ++b) {
      const double w1 = P[static_cast<std::size_t>(b)] - w0, s1 = S[static_cast<std::size_t>(b)] - s0;
      const double w2 = n - w0 - w1, s2 = s - s0 - s1;
      if (w1 <= 0 || w2 <= 0) continue;
      const double v = s0 * s0 / w0 + s1 * s1 / w1 + s2 * s2 / w2;  // the between-class variance up to constants
      if (v > best) {
        best = v;
        t1 = a;
        t2 = b;
        mean = {s0 / w0, s1 / w1, s2 / w2};
      }
    }
  }
  return best >= 0;
}

}  // namespace

bool Detector::Impl::square_hypothesis(const cv::Mat& bgr, int n_zones, Detection& det) {
  if (!params.partial_pose || params.pose_method != PoseMethod::kRefined || n_zones <= 0) return false;
  const auto& g = params.helipad;
  const int rows = gray_open.rows, cols = gray_open.cols;
  // The pad's level split from the deck's in each zone, below the zone's marks threshold; a zone
  // with one level there (the deck not of the zone's colour) is the pad as it is.
  std::array<int, 256> t_pad{}, t_hi{};
  std::array<std::array<int, 256>, 2> band_lo{}, band_hi{};  // vocc: [lo, hi) per zone, two readings
  const double contrast = params.min_mark_contrast * 255.0;
  bool any_band = false;
  for (int z = 1; z <= n_zones; ++z) {
    const int hi = std::clamp(zone_threshold[static_cast<std::size_t>(z)], 2, 256);
    int t = 0;
    double m0 = 0, m1 = 0;
    const bool split = otsu_below(zone_hist[static_cast<std::size_t>(z)].data(), hi, t, m0, m1) && m1 - m0 >= contrast;
    t_pad[static_cast<std::size_t>(z)] = split ? t : 0;
    t_hi[static_cast<std::size_t>(z)] = hi;
    // vocc: the pad's band, two readings: (0) Otsu's three classes over all levels (deck, pad,
    // marks and anything as light: a large light occluder moves the marks threshold itself); (1)
    // the split above, up to the pad's mean + square_band_above_pad x (pad - deck).
    const std::size_t zi = static_cast<std::size_t>(z);
    band_lo[0][zi] = band_lo[1][zi] = 256;
    band_hi[0][zi] = band_hi[1][zi] = 256;
    int a = 0, b = 0;
    std::array<double, 3> mean{};
    if (otsu3(zone_hist[zi].data(), a, b, mean) && mean[1] - mean[0] >= contrast && mean[2] - mean[1] >= contrast) {
      band_lo[0][zi] = a;
      band_hi[0][zi] = b;
      any_band = true;
    }
    if (split) {
      band_lo[1][zi] = t;
      band_hi[1][zi] = std::clamp(static_cast<int>(std::lround(m1 + std::max(contrast, params.square_band_above_pad * (m1 - m0)))), t + 1, 256);
      any_band = any_band || band_hi[1][zi] < hi;
    }
    VQ_LOG("  SQ: zone %d: marks threshold %d, pad from %d (deck %.0f, pad %.0f); bands [%d, %d) [%d, %d)\n", z, hi, t, m0, m1, band_lo[0][zi],
           band_hi[0][zi], band_lo[1][zi], band_hi[1][zi]);
  }
  // vcont4 (square_pad_by_border): which of the two levels below the marks is the pad's. The
  // deck surrounds the pad, so the zone's own border (its pixels next to one outside the zone or
  // on the image's edge) is mostly deck: those below the marks' threshold vote for their level,
  // and the pad is the other. It is the upper level on a grey pad on a darker deck (the paper's)
  // and the lower one on a printed sheet (its white paper, inverted, is darker than the deck it
  // lies on). Only where the upper level wins by twice the votes is the pad's mask the zone's
  // pixels below the split and the marks (which lie on the pad) instead of those above it.
  // vshad5: guarded. The deck round the pad is one level; where a cast shadow's edge crosses the
  // border, the border is split between the deck's lit and shadowed levels (a shadow scales the
  // light) and the vote says nothing of the pad: it counts only when the lower level holds at most
  // square_border_max_minority of the votes. The image's edge still votes (review12 item 6 would
  // drop it: measured, that lost the printed pad's frames whose floor shows only at the image's
  // edge, robust_eval --look dark_on_light --seed 7 contamination 190 -> 133, occlusion 163 -> 154).
  std::array<bool, 256> pad_below{};
  if (params.square_pad_by_border) {
    std::array<int, 256> vote_lo{}, vote_hi{};
    for (int y = 0; y < rows; ++y) {
      const uchar* gr = gray_open.ptr<uchar>(y);
      const uchar* l = zone_labels.ptr<uchar>(y);
      const uchar* lu = zone_labels.ptr<uchar>(std::max(0, y - 1));
      const uchar* ld = zone_labels.ptr<uchar>(std::min(rows - 1, y + 1));
      const bool edge_row = y == 0 || y == rows - 1;
      for (int x = 0; x < cols; ++x) {
        const int z = l[x];
        if (z == 0) continue;
        const auto zi = static_cast<std::size_t>(z);
        if (t_pad[zi] == 0 || gr[x] >= t_hi[zi]) continue;
        const bool border = edge_row || x == 0 || x == cols - 1 || l[x - 1] != z || l[x + 1] != z || lu[x] != z || ld[x] != z;
        if (border) ++(gr[x] < t_pad[zi] ? vote_lo : vote_hi)[zi];
      }
    }
    for (int z = 1; z <= n_zones; ++z) {
      const auto zi = static_cast<std::size_t>(z);
      const int votes = vote_lo[zi] + vote_hi[zi];
      pad_below[zi] = t_pad[zi] > 0 && votes > 0 && vote_lo[zi] <= params.square_border_max_minority * votes && vote_hi[zi] > 2 * vote_lo[zi];
      VQ_LOG("  SQ: zone %d: its border %d below the split, %d above: pad %s\n", z, vote_lo[zi], vote_hi[zi], pad_below[zi] ? "below" : "above");
    }
  }
  constexpr int kMaxOutlines = 16;
  std::array<std::pair<double, int>, kMaxOutlines> outl{};
  const int max_out = std::min(params.square_max_outlines, kMaxOutlines);
  const double min_area = params.min_zone_area_px / (decimation * decimation);
  // The pad's mask (zone pixels at or above t_pad; with `band` >= 0, that reading of the pad's
  // band instead), cleaned by a 3 x 3 median and traced; its largest outer borders in outl.
  // Returns how many.
  // vocc6 (square_ramp_cut_px): the mixed pixels of a light occluder's border. A light bar (above
  // the pad's band) on the deck (below it) is blurred into a ramp whose middle pixels fall in the
  // pad's band: in the band readings they draw thin lines along the bar's borders (and along the
  // zone's white edge line) that join the pad's pieces to each other and to the hangar, so no
  // piece and no hull of two has the square's outline. A band pixel with a level at or above the
  // band on one side and one below it (the deck) on the other, at the same distance of at most
  // square_ramp_cut_px working px along one of 4 directions (0, 45, 90, 135 deg), lies on such a
  // ramp and is not the pad. The pad's own pixels keep the pad's level on one side: beside the
  // deck (its sides), beside the marks or the occluder (their borders); only where the occluder,
  // the pad and the deck meet within that distance is a pixel of the pad cut.
  const auto cut_ramps = [&](int band, int reach) {
    const auto& lo = band_lo[static_cast<std::size_t>(band)];
    const auto& up = band_hi[static_cast<std::size_t>(band)];
    constexpr std::array<std::array<int, 2>, 4> kDirs{{{1, 0}, {0, 1}, {1, 1}, {1, -1}}};
    for (int y = 0; y < rows; ++y) {
      const uchar* l = zone_labels.ptr<uchar>(y);
      uchar* m = sq_mask.ptr<uchar>(y);
      for (int x = 0; x < cols; ++x) {
        if (m[x] == 0) continue;
        const int lo_z = lo[l[x]], up_z = up[l[x]];
        bool ramp = false;
        for (int w = 1; w <= reach && !ramp; ++w)
          for (const auto& d : kDirs) {
            const int xa = x + d[0] * w, ya = y + d[1] * w, xb = x - d[0] * w, yb = y - d[1] * w;
            if (xa < 0 || xa >= cols || xb < 0 || xb >= cols || ya < 0 || ya >= rows || yb < 0 || yb >= rows) continue;
            const int ga = gray_open.ptr<uchar>(ya)[xa], gb = gray_open.ptr<uchar>(yb)[xb];
            if ((ga >= up_z && gb < lo_z) || (gb >= up_z && ga < lo_z)) {
              ramp = true;
              break;
            }
          }
        if (ramp) m[x] = 0;
      }
    }
  };
  const auto trace_outlines = [&](int band, int cap, int ramp_reach = 0) {
    // lead: views of grown-only stores: the working size changes with the decimation, and a
    // create() at each change allocated (BM_NoHelipad640x480: 0.5 allocations per frame).
    sq_mask = view_of(sq_mask_store, rows, cols, CV_8UC1);
    sq_mask_clean = view_of(sq_mask_clean_store, rows, cols, CV_8UC1);
    for (int y = 0; y < rows; ++y) {
      const uchar* gr = gray_open.ptr<uchar>(y);
      const uchar* l = zone_labels.ptr<uchar>(y);
      uchar* m = sq_mask.ptr<uchar>(y);
      if (band >= 0) {
        const auto& lo = band_lo[static_cast<std::size_t>(band)];
        const auto& up = band_hi[static_cast<std::size_t>(band)];
        for (int x = 0; x < cols; ++x) m[x] = l[x] && gr[x] >= lo[l[x]] && gr[x] < up[l[x]] ? 255 : 0;
      } else {
        for (int x = 0; x < cols; ++x)
          m[x] = l[x] && (pad_below[l[x]] ? (gr[x] < t_pad[l[x]] || gr[x] >= t_hi[l[x]]) : gr[x] >= t_pad[l[x]]) ? 255 : 0;
      }
    }
    if (band >= 0 && ramp_reach > 0) cut_ramps(band, ramp_reach);
    median3x3_binary(sq_mask, sq_mask_clean);
#ifdef SHIPLAND_VQ_DEBUG  // the development trace also writes the masks to $VQ_MASK_DIR if set
    if (const char* dir = std::getenv("VQ_MASK_DIR")) {
      static int k = 0;
      cv::imwrite(std::string(dir) + "/mask_" + std::to_string(k++) + (band >= 0 ? "_band" + std::to_string(band) : std::string()) + ".png", sq_mask_clean);
    }
#endif
    const int n = tracer.trace(sq_mask_clean, sq_contours, sq_info);
    int n_out = 0;
    for (int i = 0; i < n && cap > 0; ++i) {
      if (sq_info[static_cast<std::size_t>(i)].is_hole) continue;
      const double a = cv::contourArea(sq_contours[static_cast<std::size_t>(i)]);
      if (a < min_area) continue;
      if (n_out < cap) {
        outl[static_cast<std::size_t>(n_out++)] = {a, i};
      } else {
        auto* smallest = std::min_element(outl.begin(), outl.begin() + n_out);
        if (a > smallest->first) *smallest = {a, i};
      }
    }
    std::sort(outl.begin(), outl.begin() + n_out, [](const auto& a, const auto& b) { return a.first > b.first; });
    return n_out;
  };
  // vocc: a bar across the pad cuts its outline in two (a dark bar in the pad's mask, a light one
  // in its bands): the convex hull of two pieces of one reading is the square, less the corners
  // the bar covers (quads_from_outline takes those from their sides' lines), and a side the bar
  // crosses is one hull edge across the gap. The hulls of the pairs among each reading's
  // square_merge_outlines largest outlines that are at most square_merge_max_growth times their
  // areas' sum (a bar covering up to half the pad: a square's two pieces fill their hull but for
  // the bar's strip) are tried (square_merge_pieces) only when everything else but the quarter
  // test failed. So a pose found before is found the same way, except in the quarter test, which
  // gets the hull quads too: one may rank first or make it reach square_max_poses sooner (not
  // excluded by construction; no frame lost on robust_eval's seeds).
  // vocc3: each trace keeps only its pieces' own hulls (sq_scratch.piece_hull: one sort per
  // outline); the pairs' hulls, from those few vertices, are formed at the merge stage itself, so
  // a frame found earlier does not pay for them. Outlines per reading: check() allows 2..4
  // (detail::kMergePieces, the hulls' room).
  // square_max_outlines 0 turns all outline work off, the hulls too.
  const int merge_outlines = params.square_merge_pieces && max_out > 0 ? std::min(params.square_merge_outlines, detail::kMergePieces) : 0;
  const int trace_cap = std::max(max_out, merge_outlines);
  sq_scratch.n_pieces.fill(0);
  const auto collect_pieces = [&](int reading, int n_o) {
    n_o = std::min(n_o, merge_outlines);
    for (int i = 0; i < n_o; ++i) {
      const std::size_t k = static_cast<std::size_t>(reading * detail::kMergePieces + i);
      detail::convex_hull_of_one(sq_contours[static_cast<std::size_t>(outl[static_cast<std::size_t>(i)].second)], sq_scratch,
                                 sq_scratch.piece_hull[k]);
      sq_scratch.piece_area[k] = outl[static_cast<std::size_t>(i)].first;
      sq_scratch.piece_hull_area[k] = sq_scratch.piece_hull[k].size() >= 3 ? cv::contourArea(sq_scratch.piece_hull[k]) : 0.0;
    }
    sq_scratch.n_pieces[static_cast<std::size_t>(reading)] = n_o;
  };
  detail::OutlineLimits lim;
  lim.min_support_frac = params.square_min_support;
  lim.open_quads = params.square_open_quads && params.square_complete_sides;  // vocc: U quads, completed only
  lim.open_min_depth_frac = params.square_open_min_depth_frac;
  const auto sq = g.square_corners_D();
  const auto deck = g.h_corners_D();
  const bool dark = params.polarity == Polarity::kDarkMarks;
  // A quad of the outline (working px) -> its corners on the full-resolution image: undistorted
  // px, in the deck square's orientation (the deck's x, y seen from the camera keep their
  // handedness in the image's u, v), the four sides measured (the outline is at working
  // resolution), each within the outline's uncertainty; a side not measured keeps the outline's
  // line. `measured`: bit k set if side k (corner k -> k + 1) was measured.
  // vocc: `open_side` (>= 0 for a U quad: its provisional side, in qw's numbering) is renumbered
  // with the corners and its measured bit cleared (an occluder's edge, not the square's).
  const auto refine_quad = [&](const std::array<Vec2, 4>& qw, std::array<Vec2, 4>& cr, unsigned& measured, int& open_side) {
    std::array<Vec2, 4> c;
    for (int k = 0; k < 4; ++k)
      c[static_cast<std::size_t>(k)] = undistorted_px(full_from_working(
          cv::Point2f(static_cast<float>(qw[static_cast<std::size_t>(k)].x()), static_cast<float>(qw[static_cast<std::size_t>(k)].y()))));
    double a_deck = 0, a_img = 0;
    for (int k = 0; k < 4; ++k) {
      const Vec3 &p = sq[static_cast<std::size_t>(k)], &p1 = sq[static_cast<std::size_t>((k + 1) % 4)];
      const Vec2 &u = c[static_cast<std::size_t>(k)], &u1 = c[static_cast<std::size_t>((k + 1) % 4)];
      a_deck += p.x() * p1.y() - p1.x() * p.y();
      a_img += u.x() * u1.y() - u1.x() * u.y();
    }
    if (a_deck * a_img < 0) {
      std::swap(c[1], c[3]);  // side k (corner k -> k + 1) becomes side 3 - k
      if (open_side >= 0) open_side = 3 - open_side;
    }
    Vec2 centre = Vec2::Zero();
    for (const Vec2& p : c) centre += 0.25 * p;
    double side_px = 0;
    for (int k = 0; k < 4; ++k) side_px += 0.25 * (c[static_cast<std::size_t>((k + 1) % 4)] - c[static_cast<std::size_t>(k)]).norm();
    const double gap_px = (0.5 - g.ring_outer_frac) * side_px;
    const double window = std::clamp(0.35 * gap_px, 1.5, 4.0);
    const double half = std::clamp(1.5 * decimation + 1.0, 2.0, 8.0);
    std::array<Vec2, 4> lc, ld;
    measured = 0;
    for (int k = 0; k < 4; ++k) {
      const Vec2 a = c[static_cast<std::size_t>(k)], b = c[static_cast<std::size_t>((k + 1) % 4)];
      const double len = (b - a).norm();
      const Vec2 t = (b - a) / std::max(1e-9, len);
      Vec2 nout(t.y(), -t.x());
      if (nout.dot(0.5 * (a + b) - centre) < 0) nout = -nout;
      lc[static_cast<std::size_t>(k)] = 0.5 * (a + b);
      ld[static_cast<std::size_t>(k)] = t;
      EdgeFit& ef = square_edges[static_cast<std::size_t>(k)];
      const double margin = std::min(0.45 * len, 0.1 * len + half);
      if (len >= 8.0 && measure_edge(bgr, a, b, nout, half, window, margin, params.max_square_edge_samples, false, ef)) {
        const int n_expected = std::clamp(static_cast<int>((len - 2 * margin) / params.edge_sample_spacing_px) + 1, 3,
                                          params.max_square_edge_samples);
        if (2 * ef.line.count >= n_expected) {
          lc[static_cast<std::size_t>(k)] = ef.c;
          ld[static_cast<std::size_t>(k)] = ef.d;
          measured |= 1u << k;
        }
      }
    }
    if (open_side >= 0) measured &= ~(1u << open_side);
    bool ok = true;
    for (int k = 0; k < 4 && ok; ++k)  // corner k joins side k - 1 and side k
      ok = intersect_lines(lc[static_cast<std::size_t>((k + 3) % 4)], ld[static_cast<std::size_t>((k + 3) % 4)], lc[static_cast<std::size_t>(k)],
                           ld[static_cast<std::size_t>(k)], cr[static_cast<std::size_t>(k)]);
    for (int k = 0; k < 4 && ok; ++k) ok = (cr[static_cast<std::size_t>(k)] - c[static_cast<std::size_t>(k)]).norm() <= 0.1 * side_px + 2.0 * decimation;
    return ok;
  };
  // Every (quad, yaw) whose H samples support it, the best supported tried first.
  struct Hypothesis {
    Mat3 Hu;
    int h_ok = 0;
  };
  constexpr int kMaxHyp = 256;
  std::array<Hypothesis, kMaxHyp> hyp;
  int n_hyp = 0;
  // The two yaws of a square's image (deck corner k at image corner k + r), each kept if the H's
  // local evidence supports it. `variant`: -1 the quad itself, j its completion from the three
  // sides other than j (for the trace).
  const auto add_yaws = [&](const std::array<Vec2, 4>& cq, [[maybe_unused]] int o, [[maybe_unused]] int qi, [[maybe_unused]] int variant,
                            unsigned measured) {
    for (int r = 0; r < 2 && n_hyp < kMaxHyp; ++r) {
      std::array<Vec2, 4> xy, uv;
      for (int k = 0; k < 4; ++k) {
        xy[static_cast<std::size_t>(k)] = sq[static_cast<std::size_t>(k)].head<2>();
        uv[static_cast<std::size_t>(k)] = cq[static_cast<std::size_t>((k + r) % 4)];
      }
      Hypothesis& h = hyp[static_cast<std::size_t>(n_hyp)];
      if (!homography_dlt(xy.data(), uv.data(), 4, h.Hu)) continue;
      const Mat3& Hu = h.Hu;
      const LocalEvidence ev = local_evidence(g, params.min_verify_contrast * 255.0, params.verify_local_ratio, false,
                                              params.verify_covered_not_bare, params.verify_dark_is_covered, false,
                                              params.foreign_colour_covered ? params.foreign_chroma_margin_dn : 0.0, pad_colour_mode(params), dark,  // vocc
                                              ShadowRules{}, [&](double x, double y) { return sample_intensity(bgr, image_px(apply_homography(Hu, Vec2(x, y))), dark); },
                                              [&](double x, double y) { return sample_chroma(bgr, image_px(apply_homography(Hu, Vec2(x, y)))); });
      VQ_LOG("  SQ: outline %d quad %d/%d sides %x yaw %d: h %d/%d cov %d\n", o, qi, variant, measured, r, ev.h_ok, ev.h_n, ev.h_covered);
      // vcont: with the 4 sides measured, sparse H evidence may decide the yaw (sparse_h_supports).
      const bool sparse_ok = (measured & 0xFu) == 0xFu && params.sparse_h_evidence &&
                             sparse_h_supports(ev, params.sparse_h_min_support, params.sparse_max_contradictions);
      if (ev.h_n < 10 || ev.h_ok < params.square_min_h_fraction_seen * (ev.h_n - ev.h_covered) ||
          (ev.h_ok < params.square_min_h_fraction_all * ev.h_n && !sparse_ok))
        continue;
      h.h_ok = ev.h_ok;
      ++n_hyp;
    }
  };
  // vocc: the quad's completions, each side in turn taken for an occluder's edge (the other
  // three measured on the full-resolution image), kept where that side moves out by more than
  // square_complete_min_frac of the side (else the quad is the square already) and less than
  // square_complete_max_frac.
  const Mat3 K = camera.K(), K_inv = K.inverse();
  // vocc7: the completions kept for the quarter test (square_quarter_completions); fixed storage.
  constexpr int kMaxCompleted = 64;
  std::array<std::array<Vec2, 4>, kMaxCompleted> completed;
  int n_completed = 0;
  const auto add_completions = [&](const std::array<Vec2, 4>& cr, int o, int qi, unsigned measured, int only_side) {
    double side_px = 0;
    for (int k = 0; k < 4; ++k) side_px += 0.25 * (cr[static_cast<std::size_t>((k + 1) % 4)] - cr[static_cast<std::size_t>(k)]).norm();
    for (int j = 0; j < 4; ++j) {
      if (only_side >= 0 && j != only_side) continue;  // vocc: a U quad: its open side only
      const unsigned others = 0xFu & ~(1u << j);
      if ((measured & others) != others) continue;
      std::array<Vec2, 4> v;
      if (!detail::complete_square_from_three_sides(K, K_inv, g.size_m, cr, j, v)) continue;
      // How far side j's corners moved out along their neighbours.
      const std::size_t j0 = static_cast<std::size_t>(j), j1 = static_cast<std::size_t>((j + 1) % 4);
      const std::size_t j2 = static_cast<std::size_t>((j + 2) % 4), j3 = static_cast<std::size_t>((j + 3) % 4);
      const double out1 = (v[j1] - cr[j1]).dot((cr[j1] - cr[j2]).normalized());
      const double out0 = (v[j0] - cr[j0]).dot((cr[j0] - cr[j3]).normalized());
      const double lo = std::min(out0, out1), hi = std::max(out0, out1);
      VQ_LOG("  SQ: outline %d quad %d side %d completed: moved out %.1f %.1f px of %.1f\n", o, qi, j, out0, out1, side_px);
      if (hi < std::max(2.0, params.square_complete_min_frac * side_px) || lo < -std::max(2.0, params.square_complete_min_frac * side_px) ||
          hi > params.square_complete_max_frac * side_px)
        continue;
      if (params.square_quarter_completions && n_completed < kMaxCompleted) completed[static_cast<std::size_t>(n_completed++)] = v;
      add_yaws(v, o, qi, j, measured);
    }
  };
  // The best square_max_poses hypotheses start the partial pose.
  const auto try_poses = [&]() {
    std::sort(hyp.begin(), hyp.begin() + n_hyp, [](const Hypothesis& a, const Hypothesis& b) { return a.h_ok > b.h_ok; });
    for (int i = 0; i < std::min(n_hyp, params.square_max_poses); ++i) {
      const Mat3& Hu = hyp[static_cast<std::size_t>(i)].Hu;
      std::array<Vec2, 4> hq;
      for (int k = 0; k < 4; ++k)
        hq[static_cast<std::size_t>(k)] =
            apply_homography(Hu, deck[static_cast<std::size_t>(HelipadGeometry::kHOuterCornerIndices[static_cast<std::size_t>(k)])].head<2>());
      const double diag_full = 0.5 * ((hq[0] - hq[2]).norm() + (hq[1] - hq[3]).norm());
      reach(kLevelPose);
      square_check = true;
      const int status = partial_pose(bgr, Hu, diag_full, true, det);
      square_check = square_relaxed = quarter_decides = occluded_check = false;
      if (status == kLevelCount) {
        det.square_outline = true;
        return true;
      }
      VQ_LOG("  SQ: hypothesis %d (h %d): pose status %d\n", i, hyp[static_cast<std::size_t>(i)].h_ok, status);
      reach(status);
      ++det.rejections[static_cast<std::size_t>(status)];
    }
    return false;
  };
  // First the quads of the pad's outline as they are (vsquare); the refined ones are kept for the
  // completions.
  constexpr int kMaxQuads = kMaxOutlines * detail::kMaxOutlineQuads;
  struct RefinedQuad {
    std::array<Vec2, 4> cr;
    unsigned measured = 0;
    int o = 0, qi = 0;
    int open_side = -1;  // vocc: >= 0 for a U quad (completed on that side only)
  };
  std::array<RefinedQuad, kMaxQuads> done;
  int n_done = 0;
  std::array<detail::OutlineQuad, detail::kMaxOutlineQuads> quads;
  int n_out = trace_outlines(-1, trace_cap);
  collect_pieces(0, n_out);
  n_out = std::min(n_out, max_out);
  for (int o = 0; o < n_out; ++o) {
    const int nq = detail::quads_from_outline(sq_contours[static_cast<std::size_t>(outl[static_cast<std::size_t>(o)].second)], cv::Size(cols, rows),
                                              lim, sq_scratch, quads);
    if (nq == 0) VQ_LOG("  SQ: outline %d area %.0f: no quad\n", o, outl[static_cast<std::size_t>(o)].first);
    for (int qi = 0; qi < nq; ++qi) {
      RefinedQuad& rq = done[static_cast<std::size_t>(n_done)];
      rq.open_side = quads[static_cast<std::size_t>(qi)].open_side;
      if (!refine_quad(quads[static_cast<std::size_t>(qi)].corners, rq.cr, rq.measured, rq.open_side)) {
        VQ_LOG("  SQ: outline %d quad %d: refined corners moved too far\n", o, qi);
        continue;
      }
      rq.o = o;
      rq.qi = qi;
      ++n_done;
      if (rq.open_side < 0) add_yaws(rq.cr, o, qi, -1, rq.measured);
      else VQ_LOG("  SQ: outline %d quad %d: a U, open side %d, sides %x\n", o, qi, rq.open_side, rq.measured);
    }
  }
  if (try_poses()) return true;
  // vocc: then, on the same frame only if those failed (so every pose found before is found the
  // same way), the completions of those quads and the quads of the pad's band (light occluders
  // left out of the mask) with theirs.
  n_hyp = 0;
  if (params.square_complete_sides)
    for (int i = 0; i < n_done; ++i) add_completions(done[static_cast<std::size_t>(i)].cr, done[static_cast<std::size_t>(i)].o, done[static_cast<std::size_t>(i)].qi,
                                                     done[static_cast<std::size_t>(i)].measured, done[static_cast<std::size_t>(i)].open_side);
  for (int band = 0; band < 2 && params.square_pad_band && any_band; ++band) {
    n_out = trace_outlines(band, trace_cap);
    collect_pieces(band + 1, n_out);
    n_out = std::min(n_out, max_out);
    for (int o = 0; o < n_out; ++o) {
      const int nq = detail::quads_from_outline(sq_contours[static_cast<std::size_t>(outl[static_cast<std::size_t>(o)].second)], cv::Size(cols, rows),
                                                lim, sq_scratch, quads);
      if (nq == 0) VQ_LOG("  SQ: band outline %d area %.0f: no quad\n", o, outl[static_cast<std::size_t>(o)].first);
      for (int qi = 0; qi < nq; ++qi) {
        std::array<Vec2, 4> cr;
        unsigned measured = 0;
        int open_side = quads[static_cast<std::size_t>(qi)].open_side;
        if (!refine_quad(quads[static_cast<std::size_t>(qi)].corners, cr, measured, open_side)) continue;
        if (open_side < 0) add_yaws(cr, 100 * (band + 1) + o, qi, -1, measured);
        if (params.square_complete_sides) add_completions(cr, 100 * (band + 1) + o, qi, measured, open_side);
      }
    }
  }
  if (n_hyp > 0 && try_poses()) return true;
  // vocc: then the hulls of two pieces of each reading (collect_pieces). vocc3: a pair whose
  // larger piece's own hull already exceeds the growth limit (a lower bound of their hull's area)
  // is not hulled; the hull outlines' quads are 4-run quads only (U quads are not tried here).
  n_hyp = 0;
  detail::OutlineLimits lim_hull = lim;
  lim_hull.open_quads = false;
  const auto add_hulls = [&](int first_reading) {
    for (int reading = first_reading; reading < detail::kMergeReadings; ++reading) {
      const int n_p = sq_scratch.n_pieces[static_cast<std::size_t>(reading)];
      for (int i = 0; i < n_p; ++i)
        for (int j = i + 1; j < n_p; ++j) {
          const std::size_t ki = static_cast<std::size_t>(reading * detail::kMergePieces + i);
          const std::size_t kj = static_cast<std::size_t>(reading * detail::kMergePieces + j);
          const double limit = params.square_merge_max_growth * (sq_scratch.piece_area[ki] + sq_scratch.piece_area[kj]);
          if (std::max(sq_scratch.piece_hull_area[ki], sq_scratch.piece_hull_area[kj]) > limit) continue;
          const std::vector<cv::Point>& hull = detail::convex_hull_of_two(sq_scratch.piece_hull[ki], sq_scratch.piece_hull[kj], sq_scratch);
          if (hull.size() < 4) continue;
          const double a_hull = cv::contourArea(hull);
          VQ_LOG("  SQ: reading %d pieces %d+%d: areas %.0f + %.0f, hull %.0f\n", reading - 1, i, j, sq_scratch.piece_area[ki], sq_scratch.piece_area[kj],
                 a_hull);
          if (a_hull > limit) continue;
          const int h = reading * 100 + i * 10 + j;  // for the trace
          const int nq = detail::quads_from_outline(hull, cv::Size(cols, rows), lim_hull, sq_scratch, quads);
          for (int qi = 0; qi < nq; ++qi) {
            RefinedQuad rq;
            rq.open_side = quads[static_cast<std::size_t>(qi)].open_side;
            if (rq.open_side >= 0 || !refine_quad(quads[static_cast<std::size_t>(qi)].corners, rq.cr, rq.measured, rq.open_side)) continue;
            rq.o = 1000 + h;  // for the trace
            rq.qi = qi;
            add_yaws(rq.cr, rq.o, qi, -1, rq.measured);
            if ((rq.measured & 0xFu) == 0xFu && n_done < kMaxQuads) done[static_cast<std::size_t>(n_done++)] = rq;  // for the quarter test
          }
        }
    }
  };
  add_hulls(0);
  if (n_hyp > 0 && try_poses()) return true;
  // vocc: last, the H mostly hidden (quarter_test.hpp): each quad of the pad's outline with its 4
  // sides measured, at the quarter the dense quarter test picks (tried once per quad: both yaws
  // are read from one grid at the first).
  // vocc7: then the completions (square_quarter_completions), each fixed by three measured sides
  // and the square's size as a 4-side quad is by its 4. From the first_done-th quad and the
  // first_completed-th completion on (vocc6: the ramp cut's stage tries only its new ones).
  const auto quarter_stage = [&](int first_done, int first_completed) {
    if (!params.square_quarter_test) return false;
    n_hyp = 0;
    const int n_quads = n_done - first_done;
    for (int i = 0; i < n_quads + n_completed - first_completed && n_hyp < kMaxHyp; ++i) {
      RefinedQuad rqc;
      if (i >= n_quads) {
        rqc.cr = completed[static_cast<std::size_t>(first_completed + i - n_quads)];
        rqc.measured = 0xFu;
        rqc.o = 2000 + first_completed + i - n_quads;  // for the trace
      }
      const RefinedQuad& rq = i < n_quads ? done[static_cast<std::size_t>(first_done + i)] : rqc;
      if (rq.open_side >= 0 || (rq.measured & 0xFu) != 0xFu) continue;
      std::array<Vec2, 4> xy, uv;
      Mat3 H0;
      for (int k = 0; k < 4; ++k) {
        xy[static_cast<std::size_t>(k)] = sq[static_cast<std::size_t>(k)].head<2>();
        uv[static_cast<std::size_t>(k)] = rq.cr[static_cast<std::size_t>(k)];
      }
      if (!homography_dlt(xy.data(), uv.data(), 4, H0)) continue;
      detail::QuarterCounts qc;
      if (!quarter_test(bgr, H0, true, qc)) continue;
      for (int q = 0; q < 2 && n_hyp < kMaxHyp; ++q) {
        if (!detail::quarter_accepts(qc, params.square_quarter, q)) continue;
        for (int k = 0; k < 4; ++k) uv[static_cast<std::size_t>(k)] = rq.cr[static_cast<std::size_t>((k + q) % 4)];
        Hypothesis& h = hyp[static_cast<std::size_t>(n_hyp)];
        if (!homography_dlt(xy.data(), uv.data(), 4, h.Hu)) continue;
        h.h_ok = qc.paint_in[q];
        VQ_LOG("  SQ: outline %d quad %d: quarter %d accepted (paint in %d, other against %d)\n", rq.o, rq.qi, q, qc.paint_in[q],
               qc.contradictions(1 - q));
        ++n_hyp;
      }
    }
    quarter_check = true;
    const bool found = n_hyp > 0 && try_poses();
    quarter_check = false;
    return found;
  };
  if (quarter_stage(0, 0)) return true;
  // vocc8 (square_edge_lines): then the square from its sides' edge lines (square_edges.hpp), for
  // a bar lying across the pad whose pieces and hulls gave no quad of it. The pad's level is the
  // zone's split (t_pad) up to its marks threshold, the deck's from the split down to its mean
  // less half the pad's contrast (a dark bar, darker still, is not the deck); below on a pad
  // darker than its deck (pad_below). Its quads of 4 lines go through refine, the yaws and the
  // completions, its U's through refine and their completion, as the outline's quads and U's do;
  // then the quarter test on the new quads with 4 measured sides (not their completions). A step
  // is read where the luma changes by at least min_mark_contrast over the 4 px of its two
  // samples (a gradient of 0.25 x min_mark_contrast DN/px).
  if (params.square_edge_lines) {
    detail::EdgeLevels& lv = sq_scratch.edges.levels;
    for (int k = 0; k < detail::kEdgeReadings; ++k) {
      const std::size_t ki = static_cast<std::size_t>(k);
      lv.pad_lo[ki].fill(0);
      lv.pad_hi[ki].fill(0);
      lv.deck_lo[ki].fill(0);
      lv.deck_hi[ki].fill(0);
    }
    bool any_level = false;
    for (int z = 1; z <= n_zones; ++z) {
      const std::size_t zi = static_cast<std::size_t>(z);
      int t = 0;
      double m0 = 0, m1 = 0;
      if (t_pad[zi] == 0 || !otsu_below(zone_hist[zi].data(), t_hi[zi], t, m0, m1)) continue;
      const int low = std::max(0, static_cast<int>(std::lround(m0 - 0.5 * (m1 - m0))));
      if (pad_below[zi]) {
        lv.pad_lo[0][zi] = low, lv.pad_hi[0][zi] = t_pad[zi];
        lv.deck_lo[0][zi] = t_pad[zi], lv.deck_hi[0][zi] = t_hi[zi];
      } else {
        lv.pad_lo[0][zi] = t_pad[zi], lv.pad_hi[0][zi] = t_hi[zi];
        lv.deck_lo[0][zi] = low, lv.deck_hi[0][zi] = t_pad[zi];
      }
      any_level = true;
      // (2) A dark bar: the split above is the bar's level against the deck's, and the pad may
      // lie above the marks threshold. The deck is the zone's most frequent level (the zone is
      // the deck round the pad), so where that mode lies at or above the split, the second
      // reading is the deck's mode +- half the pad's contrast and the pad's level the most
      // frequent one at least min_mark_contrast above it (+- half their difference); each level's
      // count is summed over +- 3 DN.
      if (pad_below[zi]) continue;
      const auto& hz = zone_hist[zi];
      const auto count_near = [&](int v) {
        int c = 0;
        for (int u = std::max(0, v - 3); u <= std::min(255, v + 3); ++u) c += hz[static_cast<std::size_t>(u)];
        return c;
      };
      int deck_mode = 0, best = -1;
      for (int v = 0; v < 256; ++v)
        if (const int c = count_near(v); c > best) best = c, deck_mode = v;
      if (deck_mode < t_pad[zi]) continue;
      const int first_pad = deck_mode + static_cast<int>(std::ceil(contrast));
      int pad_mode = -1;
      best = 0;
      for (int v = first_pad; v < 256; ++v)
        if (const int c = count_near(v); c > best) best = c, pad_mode = v;
      if (pad_mode < 0) continue;
      const int half = (pad_mode - deck_mode) / 2;
      lv.deck_lo[1][zi] = deck_mode - half, lv.deck_hi[1][zi] = deck_mode + half;
      lv.pad_lo[1][zi] = pad_mode - half, lv.pad_hi[1][zi] = std::min(256, pad_mode + half);
    }
    std::array<detail::EdgeLine, detail::kMaxEdgeLines> lines;
    const int n_lines = any_level ? detail::edge_lines(gray_open, zone_labels, lv, 0.25 * contrast, params.square_edge_min_votes, params.square_edge_max_lines,
                                                       sq_scratch.edges, lines)
                                  : 0;
    std::array<detail::EdgeQuad, detail::kMaxEdgeQuads> equads;
    const int n_eq = n_lines >= 3 ? detail::quads_from_edge_lines(lines, n_lines, equads) : 0;
    VQ_LOG("  SQ: edge lines %d, their quads %d\n", n_lines, n_eq);
    if (n_eq > 0) {
      n_hyp = 0;
      n_done = n_completed = 0;  // the quads and completions above had their quarter test
      for (int q = 0; q < n_eq; ++q) {
        RefinedQuad rq;
        rq.open_side = equads[static_cast<std::size_t>(q)].open_side;
        if (!refine_quad(equads[static_cast<std::size_t>(q)].corners, rq.cr, rq.measured, rq.open_side)) {
          VQ_LOG("  SQ: edge quad %d (open %d, votes %d): refined corners moved too far\n", q, equads[static_cast<std::size_t>(q)].open_side,
                 equads[static_cast<std::size_t>(q)].votes);
          continue;
        }
        rq.o = 500;  // for the trace
        rq.qi = q;
        if (rq.open_side < 0) add_yaws(rq.cr, rq.o, q, -1, rq.measured);
        if (params.square_complete_sides) add_completions(rq.cr, rq.o, q, rq.measured, rq.open_side);
        if (rq.open_side < 0 && (rq.measured & 0xFu) == 0xFu && n_done < kMaxQuads) done[static_cast<std::size_t>(n_done++)] = rq;
      }
      if (n_hyp > 0 && try_poses()) return true;
      n_completed = 0;  // the quarter test on the new 4-side quads only (their completions cost 0.3 ms per negative, for no frame)
      if (quarter_stage(0, 0)) return true;
    }
  }
  // vocc6: last, when every hypothesis above failed (so a pose found before is found the same
  // way), the pad's two band readings again without the ramps of a light occluder's border
  // (cut_ramps above): their quads with their completions, then their pieces' hulls, then the
  // quarter test on the new quads with 4 measured sides.
  if (params.square_ramp_cut_px <= 0 || !params.square_pad_band || !any_band) return false;
  n_hyp = 0;
  const int first_new = n_done, first_new_completed = n_completed;
  for (int band = 0; band < 2; ++band) {
    n_out = trace_outlines(band, trace_cap, params.square_ramp_cut_px);
    collect_pieces(band + 1, n_out);
    n_out = std::min(n_out, max_out);
    for (int o = 0; o < n_out; ++o) {
      const int nq = detail::quads_from_outline(sq_contours[static_cast<std::size_t>(outl[static_cast<std::size_t>(o)].second)], cv::Size(cols, rows),
                                                lim, sq_scratch, quads);
      if (nq == 0) VQ_LOG("  SQ: cut band outline %d area %.0f: no quad\n", o, outl[static_cast<std::size_t>(o)].first);
      for (int qi = 0; qi < nq; ++qi) {
        RefinedQuad rq;
        rq.open_side = quads[static_cast<std::size_t>(qi)].open_side;
        if (!refine_quad(quads[static_cast<std::size_t>(qi)].corners, rq.cr, rq.measured, rq.open_side)) continue;
        rq.o = 300 + 100 * band + o;  // for the trace
        rq.qi = qi;
        if (rq.open_side < 0) add_yaws(rq.cr, rq.o, qi, -1, rq.measured);
        if (params.square_complete_sides) add_completions(rq.cr, rq.o, qi, rq.measured, rq.open_side);
        if (rq.open_side < 0 && (rq.measured & 0xFu) == 0xFu && n_done < kMaxQuads) done[static_cast<std::size_t>(n_done++)] = rq;
      }
    }
  }
  if (params.square_merge_pieces) add_hulls(1);
  if (n_hyp > 0 && try_poses()) return true;
  return quarter_stage(first_new, first_new_completed);
}

}  // namespace shipland::vision
