// The helipad detector's speed (issue 5): detection + pose per frame at 640 x 480 and 1920 x 1080,
// tracking mode, frames without a helipad, and robust_eval's decoy decks (the robust pass's cost
// on a negative, where every square hypothesis runs and fails); one thread (cv::setNumThreads(1)). Frames are
// rendered once (shipland::render) at poses over the paper's range, then cycled. The counter
// `allocs_per_frame` counts heap allocations (malloc, which operator new and OpenCV use) per detect() call after
// warm-up. Run: ./build/bench/bench_vision --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <numbers>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

#include "shipland/core/testing/allocation_counter.hpp"  // malloc_calls(): every malloc (operator new, cv::fastMalloc)
#include "shipland/render/frame.hpp"
#include "shipland/render/helipad_renderer.hpp"
#include "shipland/vision/detector.hpp"
#include "shipland/vision/testing/campaign_stream.hpp"  // robust_eval's negatives


namespace {

using namespace shipland;

struct Frames {
  CameraModel camera;
  std::vector<cv::Mat> images;
};

// Frames at the paper's range: 2.5-8 sizes, tilt 0-45 degrees, all around; or without helipad.
Frames make_frames(int width, int height, bool sequence, bool negative, bool square_pixels = false) {
  Frames f;
  f.camera = CameraModel::paper_default().resized(width, height);
  if (square_pixels) {
    // The paper camera scaled by width / 640 in both axes and cropped to the height (a 16:9 sensor
    // with square pixels), instead of the 4:3 calibration stretched to 16:9 (fx / fy = 1.33).
    const double s = static_cast<double>(width) / 640.0;
    f.camera = CameraModel::paper_default().resized(width, static_cast<int>(std::lround(480 * s)));
    f.camera.cy_px -= 0.5 * (f.camera.height_px - height);
    f.camera.height_px = height;
  }
  render::HelipadRenderer renderer(f.camera);
  HelipadGeometry pad;
  render::HelipadLook look = render::HelipadLook::paper();
  if (negative) look.h = look.ring = look.pad;  // a plain grey square: nothing to find
  const int n = sequence ? 64 : 24;
  for (int k = 0; k < n; ++k) {
    const double s = static_cast<double>(k) / n;
    const double dist = sequence ? 5.0 + 0.5 * std::sin(2 * std::numbers::pi * s) : 2.5 + 5.5 * std::fmod(k * 0.618, 1.0);
    const double tilt = sequence ? 0.3 + 0.05 * std::sin(4 * std::numbers::pi * s) : 0.785 * std::fmod(k * 0.382, 1.0);
    const double az = sequence ? 1.0 + 0.1 * s : 2 * std::numbers::pi * std::fmod(k * 0.271, 1.0);
    cv::Mat img;
    renderer.render(render::look_at_pad(dist * pad.size_m, tilt, az, sequence ? 0.2 * s : 1.3 * k), pad, look, img);
    f.images.push_back(img);
  }
  return f;
}

void run(benchmark::State& state, const Frames& f, bool tracking) {
  cv::setNumThreads(1);
  vision::DetectorParams p;
  p.tracking = tracking;
  vision::Detector det(p, f.camera, vision::MlpClassifier::load(vision::MlpClassifier::default_path()));
  std::size_t i = 0;
  for (int w = 0; w < 3 * static_cast<int>(f.images.size()); ++w) det.detect(f.images[static_cast<std::size_t>(w) % f.images.size()]);
  long found = 0, frames = 0, attempts = 0, zone_first = 0, dec_sum = 0;
  vision::StageTimes sum;
  const long allocs0 = shipland::testing::malloc_calls();
  for (auto _ : state) {
    const vision::Detection d = det.detect(f.images[i]);
    benchmark::DoNotOptimize(d.T_C_D.t);
    found += d.detected;
    attempts += d.attempts;
    zone_first += d.zone_first;
    dec_sum += d.detected ? d.decimation : 0;
    sum.preprocess_ms += d.times.preprocess_ms;
    sum.zone_ms += d.times.zone_ms;
    sum.marks_ms += d.times.marks_ms;
    sum.classify_ms += d.times.classify_ms;
    sum.pose_ms += d.times.pose_ms;
    ++frames;
    i = (i + 1) % f.images.size();
  }
  state.counters["detected_frac"] = frames ? static_cast<double>(found) / frames : 0.0;
  state.counters["attempts"] = frames ? static_cast<double>(attempts) / frames : 0.0;
  state.counters["zone_first_frac"] = frames ? static_cast<double>(zone_first) / frames : 0.0;
  state.counters["mean_dec"] = found ? static_cast<double>(dec_sum) / found : 0.0;
  const double n = std::max<long>(frames, 1);
  state.counters["step1_ms"] = sum.preprocess_ms / n;
  state.counters["step2_ms"] = sum.zone_ms / n;
  state.counters["step3_ms"] = sum.marks_ms / n;
  state.counters["step4_ms"] = sum.classify_ms / n;
  state.counters["step5_ms"] = sum.pose_ms / n;
  state.counters["allocs_per_frame"] = frames ? static_cast<double>(shipland::testing::malloc_calls() - allocs0) / frames : 0.0;
}

void BM_Detect640x480(benchmark::State& state) {
  static const Frames f = make_frames(640, 480, false, false);
  run(state, f, false);
}
BENCHMARK(BM_Detect640x480)->Unit(benchmark::kMillisecond);

void BM_Detect1920x1080(benchmark::State& state) {
  static const Frames f = make_frames(1920, 1080, false, false);
  run(state, f, false);
}
BENCHMARK(BM_Detect1920x1080)->Unit(benchmark::kMillisecond);

// The same poses seen by a square-pixel 1920 x 1080 camera (the stretched one above is what
// `CameraModel::resized` gives; its fx / fy = 1.33 shears the H beyond what level 3 accepts in 2
// of the 24 views: the 92% of BM_Detect1920x1080).
void BM_Detect1920x1080SquarePixels(benchmark::State& state) {
  static const Frames f = make_frames(1920, 1080, false, false, true);
  run(state, f, false);
}
BENCHMARK(BM_Detect1920x1080SquarePixels)->Unit(benchmark::kMillisecond);

void BM_Track640x480(benchmark::State& state) {
  static const Frames f = make_frames(640, 480, true, false);
  run(state, f, true);
}
BENCHMARK(BM_Track640x480)->Unit(benchmark::kMillisecond);

void BM_NoHelipad640x480(benchmark::State& state) {
  static const Frames f = make_frames(640, 480, false, true);
  run(state, f, false);
}
BENCHMARK(BM_NoHelipad640x480)->Unit(benchmark::kMillisecond);

// vspeed12: robust_eval's first 24 negatives at `--seed 3 [--negative-effect E]`
// (testing::next_robust_eval_negative): a deck without the helipad and 1-4 decoys, the first
// under nothing (arg effect 0), dirt (1), a 25 % occluder (2), or the scene under 2 cast shadows
// (3); the default DetectorParams, tracking off. Nothing is found, so every stage of the robust
// pass runs to its end, the square hypothesis's last ones (vocc8's edge lines) included: the cost
// per negative frame of robust_eval's "median ms CPU", here the mean over the 24 frames.
Frames make_decoy_frames(vision::testing::NegativeEffect effect) {
  Frames f;
  f.camera = CameraModel::paper_default();
  render::FrameRenderer renderer(f.camera);
  Rng rng(3, 99);  // robust_eval --seed 3's negatives stream
  for (int k = 0; k < 24; ++k) {
    const render::FrameSpec spec = vision::testing::next_robust_eval_negative(rng, effect);
    cv::Mat img;
    renderer.render(spec, img);
    f.images.push_back(img);
  }
  return f;
}

void BM_RobustPassOnDecoyDecks640x480(benchmark::State& state) {
  using vision::testing::NegativeEffect;
  static const std::array<Frames, 4> f{make_decoy_frames(NegativeEffect::kNone), make_decoy_frames(NegativeEffect::kContamination),
                                       make_decoy_frames(NegativeEffect::kOcclusion), make_decoy_frames(NegativeEffect::kShadows)};
  run(state, f[static_cast<std::size_t>(state.range(0))], false);
}
BENCHMARK(BM_RobustPassOnDecoyDecks640x480)->DenseRange(0, 3)->ArgName("effect")->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
