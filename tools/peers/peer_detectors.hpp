#pragma once
// Wrappers of the peer detectors with one interface: BGR frame in, the target's pose T_C_D (camera
// from deck, deck frame of peer_targets.hpp) and its outer corners out, with the time spent.
//
// - AprilTag 3 (libapriltag 3.3): tag36h11, quad_decimate 2 (the library default; the speed
//   comparison of issue 5) or 1 (full-resolution quads, for accuracy), nthreads 1, the other
//   parameters at the library defaults (quad_sigma 0, refine_edges 1, decode_sharpening 0.25). Pose by
//   estimate_tag_pose (homography, orthogonal iteration, both Schweighofer-Pinz minima, the better one).
// - OpenCV ArUco (4.6 contrib): detectMarkers with CORNER_REFINE_SUBPIX (window 5, 30 iterations,
//   0.1 px), other parameters at their defaults; pose by solvePnPGeneric with SOLVEPNP_IPPE_SQUARE
//   (both solutions; the one of lower reprojection error).
// The time includes the BGR -> grey conversion (our detector takes the BGR frame) and the pose.
// The camera must have no distortion (both peers' pose functions use K only): checked.
#include <array>
#include <chrono>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "shipland/core/camera.hpp"
#include "shipland/core/pose.hpp"

struct apriltag_detector;
struct apriltag_family;

namespace shipland::peers {

/// One detection (or none).
struct PeerDetection {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  bool found = false;
  Pose T_C_D;                        ///< camera from deck
  std::array<Vec2, 4> corners_px{};  ///< outer corners of the black square in deck order (core/helipad.hpp)
  int id = -1;                       ///< decoded id (tags), -1 for the helipad
  double quality = kNaN;             ///< AprilTag decision_margin; ArUco: ratio of the two IPPE errors
  double time_ms = 0.0;              ///< detection + pose, from the BGR frame, wall clock on this thread
  std::string reason;                ///< why nothing was found, or "ok"
  /// villum: the detector's own 6x6 pose covariance (t_C_D [m], then the rotation vector of the
  /// error R_est R_true^T in C [rad]), when it reports one (ours; the tags do not).
  bool has_covariance = false;
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
};

/// A peer detector: one per thread, buffers reused across frames.
class PeerDetector {
 public:
  virtual ~PeerDetector() = default;
  virtual std::string name() const = 0;
  virtual PeerDetection detect(const cv::Mat& bgr) = 0;
};

struct AprilTagParams {
  double size_m = 0.19;        ///< side of the black border square, metres (the helipad side S)
  int id = 0;                  ///< expected tag36h11 id; a detection of another id is "wrong id"
  double quad_decimate = 2.0;  ///< AprilTag quad_decimate (2 = library default, 1 = full resolution)
  int nthreads = 1;
  void check() const;
};

class AprilTagDetector final : public PeerDetector {
 public:
  AprilTagDetector(const CameraModel& camera, const AprilTagParams& params);
  ~AprilTagDetector() override;
  AprilTagDetector(const AprilTagDetector&) = delete;
  AprilTagDetector& operator=(const AprilTagDetector&) = delete;
  std::string name() const override;
  PeerDetection detect(const cv::Mat& bgr) override;

 private:
  CameraModel camera_;
  AprilTagParams params_;
  apriltag_family* family_ = nullptr;
  apriltag_detector* detector_ = nullptr;
  cv::Mat grey_;
};

struct ArucoParams {
  double size_m = 0.19;  ///< side of the black border square, metres
  int dictionary = 10;   ///< cv::aruco::DICT_6X6_250
  int id = 0;
  void check() const;
};

class ArucoDetector final : public PeerDetector {
 public:
  ArucoDetector(const CameraModel& camera, const ArucoParams& params);
  ~ArucoDetector() override;
  std::string name() const override;
  PeerDetection detect(const cv::Mat& bgr) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Milliseconds since `start` on the steady clock.
inline double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace shipland::peers
