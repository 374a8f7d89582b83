#include "our_detector.hpp"

#include "shipland/vision/classifier.hpp"
#include "shipland/vision/detector.hpp"
#include "shipland/vision/params.hpp"

namespace shipland::peers {
namespace {

/// shipland::vision::Detector with its default parameters (PoseMethod::kRefined, automatic
/// decimation, the trained classifier of data/vision/) for the canonical helipad of side size_m.
class OurDetector final : public PeerDetector {
 public:
  OurDetector(const CameraModel& camera, double size_m)
      : detector_(params(size_m), camera, vision::MlpClassifier::load(vision::MlpClassifier::default_path())) {}
  std::string name() const override { return "ours"; }
  PeerDetection detect(const cv::Mat& bgr) override {
    const auto start = std::chrono::steady_clock::now();
    const vision::Detection v = detector_.detect(bgr);
    PeerDetection d;
    d.time_ms = ms_since(start);
    d.found = v.detected;
    d.reason = v.detected ? "ok" : v.reason;
    if (!v.detected) return d;
    d.T_C_D = v.T_C_D;
    d.corners_px = v.corners_px;
    d.quality = v.mirror_cost_ratio;
    d.has_covariance = true;
    d.covariance = v.covariance;
    return d;
  }

 private:
  static vision::DetectorParams params(double size_m) {
    vision::DetectorParams p;
    p.helipad.size_m = size_m;
    return p;
  }
  vision::Detector detector_;
};

}  // namespace

// ---- OUR DETECTOR: shipland::vision::Detector behind the peer interface. ----
std::unique_ptr<PeerDetector> make_our_detector(const CameraModel& camera, double size_m) {
  return std::make_unique<OurDetector>(camera, size_m);
}

}  // namespace shipland::peers
