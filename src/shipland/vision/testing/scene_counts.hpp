// Detection counts on seeded render scenes against the render stage's ground truth, shared by the
// robust-pass tests (partial_pose_test, square_outline_test). Header-only, like truth_check.hpp.
#pragma once

#include <cstdint>

#include "shipland/core/random.hpp"
#include "shipland/render/frame.hpp"
#include "shipland/vision/detector.hpp"
#include "shipland/vision/testing/campaign_stream.hpp"
#include "shipland/vision/testing/truth_check.hpp"

namespace shipland::vision::testing {

/// Frames rendered, correct detections (corners within 5% of the square's side), wrong ones, and
/// which of the correct ones the partial pose and the square-outline hypothesis found.
struct SceneCounts {
  int frames = 0, correct = 0, wrong = 0, partial = 0, square = 0;
};

/// `n` scenes of stream Rng(seed, 5) at 3-8 sizes, tilt 0-45 deg, any yaw (robust_eval's views),
/// `effect(FrameSpec&)` applied to each, detected with `params` on the paper's default camera.
template <class Effect>
SceneCounts count_scenes(const DetectorParams& params, std::uint64_t seed, int n, Effect&& effect) {
  const CameraModel camera = CameraModel::paper_default();
  render::FrameRenderer renderer(camera);
  Detector det(params, camera, MlpClassifier::load(MlpClassifier::default_path()));
  Rng rng(seed, 5);
  cv::Mat img;
  SceneCounts c;
  for (int i = 0; i < n; ++i) {
    render::FrameSpec spec = random_view_in(rng, 3.0, 8.0);
    effect(spec);
    const auto r = renderer.render(spec, img);
    const Detection d = det.detect(img);
    ++c.frames;
    if (!d.detected) continue;
    if (corner_error_px(d, r.truth) <= 0.05 * side_px(r.truth)) {
      ++c.correct;
      c.partial += d.partial_pose;
      c.square += d.square_outline;
    } else {
      ++c.wrong;
    }
  }
  return c;
}

}  // namespace shipland::vision::testing
