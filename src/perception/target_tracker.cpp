// Identities across frames (see target_tracker.hpp).
#include "perception/target_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rvs::perception {
namespace {

constexpr double kReject = std::numeric_limits<double>::infinity();
// The cost of leaving a target unmatched in a frame: more than any admissible match (costs ≤ 1
// each, plus ≤ 1 for the pair), so a frame that shows both targets assigns both.
constexpr double kMissCost = 3.0;

bool left_of(const Blob& a, const Blob& b) {
  // Stacked targets (within a radius of each other horizontally): the upper one first.
  const double tie = std::max(a.radius_px, b.radius_px);
  if (std::abs(a.pixel.x() - b.pixel.x()) > tie) return a.pixel.x() < b.pixel.x();
  return a.pixel.y() < b.pixel.y();
}

}  // namespace

TargetTracker::TargetTracker(const TrackerSettings& settings) : settings_(settings) { used_.reserve(16); }

void TargetTracker::predict(const Eigen::Isometry3d& camera_now_T_camera_before, const CameraIntrinsics& K) {
  predicted_ = true;
  pair_direction_ = camera_now_T_camera_before.linear() * pair_direction_;
  for (int id = 0; id < settings_.targets; ++id) {
    Track& tr = tracks_[id];
    if (!tr.has_position) continue;
    tr.camera_p = camera_now_T_camera_before * tr.camera_p;
    if (tr.camera_p.z() > 0.05) tr.pixel = Eigen::Vector2d(K.fx * tr.camera_p.x() / tr.camera_p.z() + K.cx,
                                                           K.fy * tr.camera_p.y() / tr.camera_p.z() + K.cy);
  }
}

// Whether (a, b) cannot be targets (i, j): the vector from i to j turns only with the camera
// (which predict() follows), not with the drone's translation (which it cannot see), so after a
// dodge it still tells i from j, and the pair from a target and another ball (the thrown one, on
// the floor), when their predicted positions have drifted.
bool TargetTracker::pair_misaligned(const Blob& a, const Blob& b) const {
  if (!predicted_ || pair_direction_.isZero()) return false;
  const Eigen::Vector3d measured = (b.camera_p - a.camera_p).normalized();
  return measured.dot(pair_direction_) < std::cos(settings_.pair_direction_tolerance);
}

double TargetTracker::prediction_gate(int id, double t) const {
  return settings_.predicted_gate_m + 0.5 * std::max(0.0, t - tracks_[id].last_seen);
}

// Whether blob b is where lost target `id` is predicted to be (predict() must be in use).
bool TargetTracker::near_prediction(int id, const Blob& b, double t) const {
  const Track& tr = tracks_[id];
  if (!predicted_ || !tr.has_position || !b.has_depth) return false;
  return (b.camera_p - tr.camera_p).norm() < prediction_gate(id, t);
}

void TargetTracker::update(double t, const std::vector<Blob>& blobs, TargetMeasurements* out) {
  out->t_capture = t;
  out->count = 0;
  used_.assign(blobs.size(), false);
  assigned_.fill(-1);
  const bool all_lost = std::all_of(tracks_.begin(), tracks_.begin() + settings_.targets,
                                    [&](const Track& tr) { return t - tr.last_seen > settings_.target_lost_after; });
  // Without motion prediction, targets that were all lost are found afresh (the pair, by their
  // separation); with it, their predicted positions carry the identities.
  if (!acquired_ || (all_lost && !predicted_)) {
    acquire(t, blobs);
  } else {
    match_targets(t, blobs);
  }
  for (int id = 0; id < settings_.targets; ++id) {
    if (assigned_[id] >= 0) emit(id, blobs[assigned_[id]], t, out);
  }
  // The direction from i to j, measured whenever both are seen together (a stale track's position
  // drifts with the drone's unseen translation; the direction only turns, which predict() follows).
  if (settings_.targets == 2 && assigned_[0] >= 0 && assigned_[1] >= 0 && blobs[assigned_[0]].has_depth &&
      blobs[assigned_[1]].has_depth) {
    pair_direction_ = (blobs[assigned_[1]].camera_p - blobs[assigned_[0]].camera_p).normalized();
  }
  if (acquired_) match_obstacle(t, blobs);
  if (assigned_[kObstacleId] >= 0) emit(kObstacleId, blobs[assigned_[kObstacleId]], t, out);
}

// First sight (or every target lost): exactly the targets in view, each with depth. With several
// candidates after a loss, the pair whose separation matches the one first measured.
bool TargetTracker::acquire(double, const std::vector<Blob>& blobs) {
  std::array<int, 2> pick{-1, -1};
  const int n = static_cast<int>(blobs.size());
  if (settings_.targets == 1) {
    double best = kReject;
    for (int i = 0; i < n; ++i) {
      if (!blobs[i].has_depth) continue;
      // After a loss, the blob nearest where the target was; at first sight there must be only one.
      const double c = acquired_ ? (blobs[i].pixel - tracks_[0].pixel).norm() : (n == 1 ? 0.0 : kReject);
      if (c < best) best = c, pick[0] = i;
    }
    if (pick[0] < 0) return false;
  } else {
    double best = kReject;
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) {
        if (!blobs[i].has_depth || !blobs[j].has_depth) continue;
        double c = 0.0;
        if (acquired_) {
          const double sep = (blobs[i].camera_p - blobs[j].camera_p).norm();
          c = std::abs(sep - separation_) / (settings_.separation_tolerance * separation_);
          if (c > 1.0) continue;
        } else if (n != 2) {
          continue;  // first sight: only the two targets may be in view
        }
        if (c < best) {
          best = c;
          pick = left_of(blobs[i], blobs[j]) ? std::array<int, 2>{i, j} : std::array<int, 2>{j, i};
        }
      }
    }
    if (pick[0] < 0) return false;
    if (!acquired_) separation_ = (blobs[pick[0]].camera_p - blobs[pick[1]].camera_p).norm();
  }
  for (int id = 0; id < settings_.targets; ++id) {
    assigned_[id] = pick[id];
    used_[pick[id]] = true;
  }
  acquired_ = true;
  return true;
}

// How well blob b continues target `id` (0 best … 1 worst admissible; kReject if it cannot be the
// target). A target lost for a while may be anywhere: its cost is neutral and the pair's
// separation decides.
double TargetTracker::target_cost(int id, const Blob& b, double t) const {
  const Track& tr = tracks_[id];
  if (t - tr.last_seen > settings_.target_lost_after) {
    if (near_prediction(id, b, t)) {  // back where the gyro says it is: the nearer, the better
      return 0.25 * (b.camera_p - tr.camera_p).norm() / prediction_gate(id, t);
    }
    // Anywhere else only with its partner's separation to vouch; nearer the predicted pixel is
    // better, so two lost targets that come back together keep their identities.
    return b.has_depth ? 0.5 + 0.1 * std::min(1.0, (b.pixel - tr.pixel).norm() / 500.0) : kReject;
  }
  const double ratio = b.radius_px / tr.radius_px;
  if (ratio > settings_.radius_ratio_max || ratio < 1.0 / settings_.radius_ratio_max) return kReject;
  if (b.has_depth && tr.has_position &&
      std::abs(b.camera_p.z() - tr.camera_p.z()) > settings_.depth_jump_max * tr.camera_p.z()) {
    return kReject;  // a ball in front of (or behind) the target, at its pixel
  }
  const double gate = settings_.target_gate_px + 2.0 * tr.radius_px;
  const double d = (b.pixel - tr.pixel).norm() / gate;
  return d <= 1.0 ? d : kReject;
}

void TargetTracker::match_targets(double t, const std::vector<Blob>& blobs) {
  const int n = static_cast<int>(blobs.size());
  const bool lost0 = t - tracks_[0].last_seen > settings_.target_lost_after;
  if (settings_.targets == 1) {
    double best = kMissCost;
    for (int i = 0; i < n; ++i) {
      const double c = target_cost(0, blobs[i], t);
      if (c < best && (!lost0 || near_prediction(0, blobs[i], t))) best = c, assigned_[0] = i;
    }
  } else {
    const bool lost1 = t - tracks_[1].last_seen > settings_.target_lost_after;
    double best = 2.0 * kMissCost;
    for (int a = -1; a < n; ++a) {
      const double ca = a < 0 ? kMissCost : target_cost(0, blobs[a], t);
      if (ca == kReject) continue;
      for (int b = -1; b < n; ++b) {
        if (b == a && b >= 0) continue;
        const double cb = b < 0 ? kMissCost : target_cost(1, blobs[b], t);
        if (cb == kReject) continue;
        double pair = 0.0;
        if (a >= 0 && b >= 0 && blobs[a].has_depth && blobs[b].has_depth) {
          const double sep = (blobs[a].camera_p - blobs[b].camera_p).norm();
          pair = std::abs(sep - separation_) / (settings_.separation_tolerance * separation_);
          if (pair > 1.0) continue;
          if (pair_misaligned(blobs[a], blobs[b])) continue;
        } else if ((a >= 0 && lost0 && !near_prediction(0, blobs[a], t)) ||
                   (b >= 0 && lost1 && !near_prediction(1, blobs[b], t))) {
          continue;  // a lost target comes back with its partner to vouch for it, or where predicted
        }
        const double c = ca + cb + pair;
        if (c < best) {
          best = c;
          assigned_[0] = a;
          assigned_[1] = b;
        }
      }
    }
  }
  for (int id = 0; id < settings_.targets; ++id) {
    if (assigned_[id] >= 0) used_[assigned_[id]] = true;
  }
}

// The ball that is not a target. An obstacle already tracked continues where its velocity puts it;
// otherwise the nearest free ball with depth becomes the obstacle.
void TargetTracker::match_obstacle(double t, const std::vector<Blob>& blobs) {
  Track& ob = tracks_[kObstacleId];
  const bool tracking = ob.active && t - ob.last_seen <= settings_.obstacle_timeout;
  const Eigen::Vector3d predicted = ob.camera_p + ob.camera_v * (t - ob.last_seen);
  double best = kReject;
  for (int i = 0; i < static_cast<int>(blobs.size()); ++i) {
    if (used_[i] || !blobs[i].has_depth) continue;
    // A ball where a target is predicted is that target coming back, not a new obstacle.
    bool reserved = false;
    for (int id = 0; id < settings_.targets && !tracking; ++id) reserved = reserved || near_prediction(id, blobs[i], t);
    if (reserved) continue;
    const double c = tracking ? (blobs[i].camera_p - predicted).norm() : blobs[i].camera_p.norm();
    if (tracking && c > settings_.obstacle_gate_m) continue;
    if (c < best) best = c, assigned_[kObstacleId] = i;
  }
  if (assigned_[kObstacleId] < 0) return;
  used_[assigned_[kObstacleId]] = true;
  const Blob& b = blobs[assigned_[kObstacleId]];
  if (tracking && t > ob.last_seen) {
    const Eigen::Vector3d v = (b.camera_p - ob.camera_p) / (t - ob.last_seen);
    ob.camera_v = ob.has_position ? Eigen::Vector3d(0.5 * (ob.camera_v + v)) : v;
  } else {
    ob.camera_v.setZero();
  }
}

void TargetTracker::emit(int id, const Blob& b, double t, TargetMeasurements* out) {
  Track& tr = tracks_[id];
  tr.active = true;
  tr.last_seen = t;
  tr.pixel = b.pixel;
  tr.radius_px = b.radius_px;
  if (!b.has_depth) return;  // identity kept, but nothing to measure
  tr.has_position = true;
  tr.camera_p = b.camera_p;
  if (out->count >= TargetMeasurements::kMaxObservations) return;
  TargetObservation& o = out->observations[out->count++];
  o.id = id;
  o.camera_p = b.camera_p;
}

}  // namespace rvs::perception
