// Onboard perception: RGB-D frame in, target and obstacle measurements (camera frame, capture
// time) out. A BlobDetector finds the balls, a TargetTracker names them.
#pragma once

#include <vector>

#include "interface/onboard_io.hpp"
#include "interface/onboard_settings.hpp"
#include "interface/rgbd_frame.hpp"
#include "perception/blob_detector.hpp"
#include "perception/target_tracker.hpp"

namespace rvs::perception {

class Perception {
 public:
  explicit Perception(const PerceptionSettings& settings = {}) : detector_(settings.detector), tracker_(settings.tracker) {
    blobs_.reserve(16);
  }

  /// Detects and identifies the balls of one frame; out is stamped with the frame's capture time.
  /// camera_now_T_camera_before, when given, is the camera's motion since the previous frame (from
  /// the gyro), which keeps identities through fast turns and targets out of view.
  void process(const RgbdFrame& frame, TargetMeasurements* out,
               const Eigen::Isometry3d* camera_now_T_camera_before = nullptr) {
    detector_.detect(frame, &blobs_);
    if (camera_now_T_camera_before) tracker_.predict(*camera_now_T_camera_before, frame.intrinsics);
    tracker_.update(frame.t_capture, blobs_, out);
  }

  const std::vector<Blob>& blobs() const { return blobs_; }  ///< the last frame's detections
  const BlobDetector& detector() const { return detector_; }
  const TargetTracker& tracker() const { return tracker_; }

 private:
  BlobDetector detector_;
  TargetTracker tracker_;
  std::vector<Blob> blobs_;
};

}  // namespace rvs::perception
