// Identities for the balls a BlobDetector finds: the static targets keep theirs across frames (by
// pixel location, size and depth, and for several targets by their fixed separations in space); a further
// ball that appears is the obstacle (paper Sec. II-B: one obstacle). A target that is hidden, cut
// by the image border, without valid depth, or whose match is doubtful yields no measurement: the
// filter predicts through a gap, but it cannot undo a wrong measurement.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <vector>

#include "interface/onboard_io.hpp"
#include "interface/onboard_settings.hpp"
#include "perception/blob_detector.hpp"

namespace rvs::perception {

class TargetTracker {
 public:
  static constexpr int kObstacleId = rvs::kObstacleId;

  struct Track {
    bool active = false;   ///< has been seen at least once
    double last_seen = -1.0;  ///< s
    Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
    double radius_px = 0.0;
    bool has_position = false;
    Eigen::Vector3d camera_p = Eigen::Vector3d::Zero();  ///< last measured centre (C)
    Eigen::Vector3d camera_v = Eigen::Vector3d::Zero();  ///< obstacle only: C-frame velocity (m/s)
  };

  explicit TargetTracker(const TrackerSettings& settings = {});

  /// Moves every track by the camera's motion since the last frame, camera_now_T_camera_before
  /// (from the gyro: static targets then stay where they are predicted while the drone turns, even
  /// out of view), and reprojects their pixels with K.
  void predict(const Eigen::Isometry3d& camera_now_T_camera_before, const CameraIntrinsics& K);

  /// Assigns identities to one frame's blobs (captured at t) and writes the measurements: targets
  /// with a trustworthy position, and the obstacle. out->t_capture = t.
  void update(double t, const std::vector<Blob>& blobs, TargetMeasurements* out);

  const Track& track(int id) const { return tracks_[id]; }
  bool targets_acquired() const { return acquired_; }
  /// Distance between targets a and b (default i and j) at first sight (m); 0 until measured.
  double separation(int a = 0, int b = 1) const { return separation_[a][b]; }

 private:
  bool acquire(double t, const std::vector<Blob>& blobs);
  bool acquire_one(const std::vector<Blob>& blobs);
  bool acquire_all_in_view(const std::vector<Blob>& blobs);
  double pair_cost(int id_a, const Blob& a, int id_b, const Blob& b) const;
  double continuity_gate_px(int id) const;
  bool needs_partner(int id, const Blob& b, double t) const;
  bool lost(int id, double t) const { return t - tracks_[id].last_seen > settings_.target_lost_after; }
  struct Search;
  void search_targets(Search& s, int id, double cost);
  bool near_prediction(int id, const Blob& b, double t) const;
  double prediction_gate(int id, double t) const;
  bool pair_misaligned(const Blob& a, const Blob& b) const;
  void match_targets(double t, const std::vector<Blob>& blobs);
  double target_cost(int id, const Blob& b, double t) const;
  void match_obstacle(double t, const std::vector<Blob>& blobs);
  void emit(int id, const Blob& b, double t, TargetMeasurements* out);

  TrackerSettings settings_;
  static constexpr int kTracks = kMaxTargets + 1;  // the targets, then the obstacle
  std::array<Track, kTracks> tracks_{};
  bool acquired_ = false;
  bool predicted_ = false;  // predict() has been called: lost targets' positions are meaningful
  Eigen::Vector3d pair_direction_ = Eigen::Vector3d::Zero();  // i → j in C, last seen together, turned since
  std::array<std::array<double, kMaxTargets>, kMaxTargets> separation_{};  // m, between targets at first sight
  std::array<int, kTracks> assigned_{};  ///< blob index per id in the current frame (-1: none)
  std::vector<bool> used_;
};

}  // namespace rvs::perception
