// Time per 640 x 480 frame, detection + pose from the BGR frame, one thread, for AprilTag 3
// (tag36h11, quad_decimate 2 = the reference, and 1), OpenCV ArUco (6x6, CORNER_REFINE_SUBPIX,
// IPPE_SQUARE) on their tags, and our detector on the helipad at the same 16 seeded poses of the
// paper's range (tools/peers/comparison.hpp), in one run. BM_OursVsAprilTag times both on alternate
// frames in one loop and reports the ratio (issue 5: ours <= 1/4 of AprilTag's).
// Run: ./build/bench/bench_peers
#include <chrono>
#include <ctime>
#include <memory>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

#include "comparison.hpp"
#include "our_detector.hpp"
#include "shipland/vision/classifier.hpp"
#include "shipland/vision/detector.hpp"
#include "shipland/vision/params.hpp"

namespace {

using namespace shipland;
using namespace shipland::peers;

constexpr int kViews = 16;

/// The same 16 poses (paper range, seed 3) rendered for `target`.
const std::vector<cv::Mat>& views(Target target) {
  static std::vector<cv::Mat> cache[3];
  auto& v = cache[static_cast<int>(target)];
  if (v.empty()) {
    const CameraModel camera = CameraModel::paper_default();
    HelipadGeometry pad;
    TargetRenderer renderer(camera, pad, TagLook{});
    PoseRange range;
    range.count = kViews;
    for (const PoseSample& s : sample_poses(range, camera, pad.size_m, 3)) {
      cv::Mat img;
      renderer.render(target, s, img);
      v.push_back(img);
    }
  }
  return v;
}

void run_detector(benchmark::State& state, PeerDetector& det, Target target) {
  cv::setNumThreads(1);
  const auto& v = views(target);
  for (const auto& img : v) det.detect(img);  // warm-up
  std::size_t i = 0, found = 0, frames = 0;
  for (auto _ : state) {
    const PeerDetection d = det.detect(v[i]);
    found += d.found ? 1 : 0;
    ++frames;
    i = (i + 1) % v.size();
  }
  state.counters["found_frac"] = frames > 0 ? static_cast<double>(found) / static_cast<double>(frames) : 0.0;
}

void BM_AprilTag36h11(benchmark::State& state) {
  AprilTagParams p;
  p.quad_decimate = static_cast<double>(state.range(0));
  AprilTagDetector det(CameraModel::paper_default(), p);
  run_detector(state, det, Target::kAprilTag);
}
BENCHMARK(BM_AprilTag36h11)->Arg(2)->Arg(1)->ArgName("quad_decimate")->Unit(benchmark::kMillisecond);

void BM_Aruco6x6(benchmark::State& state) {
  ArucoDetector det(CameraModel::paper_default(), ArucoParams{});
  run_detector(state, det, Target::kAruco);
}
BENCHMARK(BM_Aruco6x6)->Unit(benchmark::kMillisecond);

void BM_OursHelipad(benchmark::State& state) {
  std::unique_ptr<PeerDetector> det = make_our_detector(CameraModel::paper_default(), HelipadGeometry{}.size_m);
  if (!det) {
    state.SkipWithError("shipland::vision is not in this build");
    for (auto _ : state) {
    }
    return;
  }
  run_detector(state, *det, Target::kHelipad);
}
BENCHMARK(BM_OursHelipad)->Unit(benchmark::kMillisecond);

/// vspeed4: where our time goes on the same 16 helipad views: shipland::vision::Detector itself
/// (default parameters, as make_our_detector), counters = mean ms per frame of each step from the
/// detector's own timers (Detection::times: step 1, 2, 3, 4, 5, the robust pass), mean attempts
/// (runs of steps 1-5) and the fraction found. The timers' own cost is in the total (time column).
void BM_OursHelipadSteps(benchmark::State& state) {
  cv::setNumThreads(1);
  vision::DetectorParams p;
  p.helipad.size_m = HelipadGeometry{}.size_m;
  vision::Detector det(p, CameraModel::paper_default(), vision::MlpClassifier::load(vision::MlpClassifier::default_path()));
  const auto& v = views(Target::kHelipad);
  for (const auto& img : v) det.detect(img);  // warm-up
  vision::StageTimes sum;
  double attempts = 0, found = 0, frames = 0;
  std::size_t i = 0;
  for (auto _ : state) {
    const vision::Detection d = det.detect(v[i]);
    sum.preprocess_ms += d.times.preprocess_ms;
    sum.zone_ms += d.times.zone_ms;
    sum.marks_ms += d.times.marks_ms;
    sum.classify_ms += d.times.classify_ms;
    sum.pose_ms += d.times.pose_ms;
    sum.fallback_ms += d.times.fallback_ms;
    attempts += d.attempts;
    found += d.detected ? 1 : 0;
    ++frames;
    i = (i + 1) % v.size();
  }
  if (frames > 0) {
    state.counters["step1_ms"] = sum.preprocess_ms / frames;
    state.counters["step2_ms"] = sum.zone_ms / frames;
    state.counters["step3_ms"] = sum.marks_ms / frames;
    state.counters["step4_ms"] = sum.classify_ms / frames;
    state.counters["step5_ms"] = sum.pose_ms / frames;
    state.counters["robust_ms"] = sum.fallback_ms / frames;
    state.counters["attempts"] = attempts / frames;
    state.counters["found_frac"] = found / frames;
  }
}
BENCHMARK(BM_OursHelipadSteps)->Unit(benchmark::kMillisecond);

/// vspeed5: one of the 16 helipad views per run (arg = its index): the time of each view, and its
/// detection's decimation, attempts (runs of steps 1-5) and whether the quick try kept it.
void BM_OursHelipadView(benchmark::State& state) {
  cv::setNumThreads(1);
  vision::DetectorParams p;
  p.helipad.size_m = HelipadGeometry{}.size_m;
  vision::Detector det(p, CameraModel::paper_default(), vision::MlpClassifier::load(vision::MlpClassifier::default_path()));
  const cv::Mat& img = views(Target::kHelipad)[static_cast<std::size_t>(state.range(0))];
  vision::Detection d = det.detect(img);  // warm-up
  vision::StageTimes sum;
  double frames = 0;
  for (auto _ : state) {
    d = det.detect(img);
    sum.preprocess_ms += d.times.preprocess_ms;
    sum.zone_ms += d.times.zone_ms;
    sum.marks_ms += d.times.marks_ms;
    sum.classify_ms += d.times.classify_ms;
    sum.pose_ms += d.times.pose_ms;
    ++frames;
  }
  if (frames > 0) {
    state.counters["step1_ms"] = sum.preprocess_ms / frames;
    state.counters["step23_ms"] = (sum.zone_ms + sum.marks_ms) / frames;
    state.counters["step4_ms"] = sum.classify_ms / frames;
    state.counters["step5_ms"] = sum.pose_ms / frames;
  }
  state.counters["decimation"] = d.decimation;
  state.counters["attempts"] = d.attempts;
  state.counters["quick"] = d.quick_try ? 1 : 0;
  state.counters["found"] = d.detected ? 1 : 0;
  state.counters["h_diag_px"] = d.h_size_px;
  // vspeed6: what step 5 measured and dropped (a view slower in step 5 than the others).
  state.counters["outliers"] = d.pose_outliers_dropped;
  state.counters["square_sides"] = d.square_edges_used;
  state.counters["ring_pts"] = d.ring_edge_points;
  state.counters["mirror_ratio"] = d.mirror_cost_ratio;
}
BENCHMARK(BM_OursHelipadView)->DenseRange(0, kViews - 1)->Unit(benchmark::kMillisecond);

/// vspeed6: AprilTag 3 (tag36h11, quad_decimate 2, one thread: AprilTagParams{} as in
/// BM_OursVsAprilTag) on one of the 16 tag views per run (arg = its index, the pose of
/// BM_OursHelipadView with the same index): which views weigh most in the ratio.
void BM_AprilTagView(benchmark::State& state) {
  cv::setNumThreads(1);
  AprilTagDetector det(CameraModel::paper_default(), AprilTagParams{});
  const cv::Mat& img = views(Target::kAprilTag)[static_cast<std::size_t>(state.range(0))];
  PeerDetection d = det.detect(img);  // warm-up
  for (auto _ : state) d = det.detect(img);
  state.counters["found"] = d.found ? 1 : 0;
}
BENCHMARK(BM_AprilTagView)->DenseRange(0, kViews - 1)->Unit(benchmark::kMillisecond);

/// This thread's CPU time, ms (the machine is shared: wall time includes other processes' turns).
double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

/// Ours on the helipad views and AprilTag (decimate 2) on the tag views, alternately in one loop;
/// counters: mean ms per frame of each and their ratio, in wall time (ours_ms, apriltag_ms, ratio)
/// and in this thread's CPU time (ours_cpu_ms, apriltag_cpu_ms, cpu_ratio: what to compare on a
/// loaded machine).
void BM_OursVsAprilTag(benchmark::State& state) {
  cv::setNumThreads(1);
  std::unique_ptr<PeerDetector> ours = make_our_detector(CameraModel::paper_default(), HelipadGeometry{}.size_m);
  if (!ours) {
    state.SkipWithError("shipland::vision is not in this build");
    for (auto _ : state) {
    }
    return;
  }
  AprilTagDetector april(CameraModel::paper_default(), AprilTagParams{});
  const auto& vh = views(Target::kHelipad);
  const auto& va = views(Target::kAprilTag);
  double t_ours = 0.0, t_april = 0.0, c_ours = 0.0, c_april = 0.0;
  std::size_t i = 0, n = 0;
  for (auto _ : state) {
    const double c0 = thread_cpu_ms();
    auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(ours->detect(vh[i]));
    auto t1 = std::chrono::steady_clock::now();
    const double c1 = thread_cpu_ms();
    benchmark::DoNotOptimize(april.detect(va[i]));
    auto t2 = std::chrono::steady_clock::now();
    const double c2 = thread_cpu_ms();
    t_ours += std::chrono::duration<double, std::milli>(t1 - t0).count();
    t_april += std::chrono::duration<double, std::milli>(t2 - t1).count();
    c_ours += c1 - c0;
    c_april += c2 - c1;
    ++n;
    i = (i + 1) % vh.size();
  }
  if (n > 0) {
    state.counters["ours_ms"] = t_ours / static_cast<double>(n);
    state.counters["apriltag_ms"] = t_april / static_cast<double>(n);
    state.counters["ratio"] = t_ours / t_april;
    state.counters["ours_cpu_ms"] = c_ours / static_cast<double>(n);
    state.counters["apriltag_cpu_ms"] = c_april / static_cast<double>(n);
    state.counters["cpu_ratio"] = c_ours / c_april;
  }
}
BENCHMARK(BM_OursVsAprilTag)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
