// Identities across frames (see target_tracker.hpp).
#include "perception/target_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace rvs::perception {
namespace {

constexpr double kReject = std::numeric_limits<double>::infinity();

// The cost of leaving a target unmatched in a frame: more than any admissible match of it (its own
// cost ≤ 1, plus ≤ 1 for each pair it forms with the others), so a frame that shows every target
// assigns every one. Two targets: 3.
double miss_cost(int targets) { return 1.0 + targets; }

bool left_of(const Blob& a, const Blob& b) {
  // Stacked targets (within a radius of each other horizontally): the upper one first.
  const double tie = std::max(a.radius_px, b.radius_px);
  if (std::abs(a.pixel.x() - b.pixel.x()) > tie) return a.pixel.x() < b.pixel.x();
  return a.pixel.y() < b.pixel.y();
}

}  // namespace

// The best assignment of blobs to the target ids, found by depth-first search over every
// choice (a blob or none per target) with the cost so far as the bound: at most (n + 1)^targets
// leaves, ≤ 9⁴ for four targets among eight balls, and far fewer once a good one is known.
struct TargetTracker::Search {
  const std::vector<Blob>& blobs;
  double t;
  std::array<int, kMaxTargets> current{};
  std::array<int, kMaxTargets> best{};
  double best_cost;
};

TargetTracker::TargetTracker(const TrackerSettings& settings) : settings_(settings) {
  used_.reserve(16);
  assigned_.fill(-1);
}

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
  bool all_lost = true;
  for (int id = 0; id < settings_.targets; ++id) all_lost = all_lost && lost(id, t);
  // Without motion prediction, targets that were all lost are found afresh (by their
  // separations); with it, their predicted positions carry the identities.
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
  if (settings_.targets >= 2 && assigned_[0] >= 0 && assigned_[1] >= 0 && blobs[assigned_[0]].has_depth &&
      blobs[assigned_[1]].has_depth) {
    pair_direction_ = (blobs[assigned_[1]].camera_p - blobs[assigned_[0]].camera_p).normalized();
  }
  if (acquired_) match_obstacle(t, blobs);
  if (assigned_[kObstacleId] >= 0) emit(kObstacleId, blobs[assigned_[kObstacleId]], t, out);
}

// First sight (or every target lost without prediction).
bool TargetTracker::acquire(double, const std::vector<Blob>& blobs) {
  if (!(settings_.targets == 1 ? acquire_one(blobs) : acquire_all_in_view(blobs))) return false;
  for (int id = 0; id < settings_.targets; ++id) used_[assigned_[id]] = true;
  acquired_ = true;
  return true;
}

// One target: at first sight it must be the only ball with depth; after a loss, the ball nearest
// where it was.
bool TargetTracker::acquire_one(const std::vector<Blob>& blobs) {
  const int n = static_cast<int>(blobs.size());
  double best = kReject;
  for (int i = 0; i < n; ++i) {
    if (!blobs[i].has_depth) continue;
    const double c = acquired_ ? (blobs[i].pixel - tracks_[0].pixel).norm() : (n == 1 ? 0.0 : kReject);
    if (c < best) best = c, assigned_[0] = i;
  }
  return assigned_[0] >= 0;
}

// Several targets. At first sight exactly the targets may be in view, each with depth; they are
// named left to right (top to bottom when stacked) and their separations recorded. After a loss,
// two targets are the pair whose separation matches best among all balls; more targets must again
// be exactly the balls in view, with every separation as recorded.
bool TargetTracker::acquire_all_in_view(const std::vector<Blob>& blobs) {
  const int n = static_cast<int>(blobs.size());
  const int k = settings_.targets;
  if (k == 2 && acquired_) {
    double best = kReject;
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) {
        if (!blobs[i].has_depth || !blobs[j].has_depth) continue;
        const double c = pair_cost(0, blobs[i], 1, blobs[j]);
        if (c >= best) continue;
        best = c;
        const bool ordered = left_of(blobs[i], blobs[j]);
        assigned_[0] = ordered ? i : j;
        assigned_[1] = ordered ? j : i;
      }
    }
    return assigned_[0] >= 0;
  }
  if (n != k) return false;
  for (const Blob& b : blobs) {
    if (!b.has_depth) return false;
  }
  std::array<int, kMaxTargets> order{};
  for (int i = 0; i < k; ++i) order[i] = i;
  // Insertion sort: left_of is a tie-tolerant order, so use the simplest stable sort.
  for (int i = 1; i < k; ++i) {
    for (int j = i; j > 0 && left_of(blobs[order[j]], blobs[order[j - 1]]); --j) std::swap(order[j], order[j - 1]);
  }
  if (acquired_) {
    for (int a = 0; a < k; ++a) {
      for (int b = a + 1; b < k; ++b) {
        if (pair_cost(a, blobs[order[a]], b, blobs[order[b]]) == kReject) return false;
      }
    }
  } else {
    for (int a = 0; a < k; ++a) {
      for (int b = 0; b < k; ++b) separation_[a][b] = (blobs[order[a]].camera_p - blobs[order[b]].camera_p).norm();
    }
  }
  for (int id = 0; id < k; ++id) assigned_[id] = order[id];
  return true;
}

// How well two balls fit targets id_a and id_b by their distance in space (0 best … 1 worst
// admissible, kReject otherwise), and for (i, j) by their direction.
double TargetTracker::pair_cost(int id_a, const Blob& a, int id_b, const Blob& b) const {
  const double expected = separation_[id_a][id_b];
  const double c = std::abs((a.camera_p - b.camera_p).norm() - expected) / (settings_.separation_tolerance * expected);
  if (!(c <= 1.0)) return kReject;
  if (id_a == 0 && id_b == 1 && pair_misaligned(a, b)) return kReject;
  return c;
}

// How well blob b continues target `id` (0 best … 1 worst admissible; kReject if it cannot be the
// target). A target lost for a while may be anywhere: its cost is neutral and the pairs'
// separations decide.
double TargetTracker::target_cost(int id, const Blob& b, double t) const {
  const Track& tr = tracks_[id];
  if (lost(id, t)) {
    if (near_prediction(id, b, t)) {  // back where the gyro says it is: the nearer, the better
      return 0.25 * (b.camera_p - tr.camera_p).norm() / prediction_gate(id, t);
    }
    // Anywhere else only with a partner's separation to vouch; nearer the predicted pixel is
    // better, so lost targets that come back together keep their identities.
    return b.has_depth ? 0.5 + 0.1 * std::min(1.0, (b.pixel - tr.pixel).norm() / 500.0) : kReject;
  }
  const double ratio = b.radius_px / tr.radius_px;
  if (ratio > settings_.radius_ratio_max || ratio < 1.0 / settings_.radius_ratio_max) return kReject;
  if (b.has_depth && tr.has_position &&
      std::abs(b.camera_p.z() - tr.camera_p.z()) > settings_.depth_jump_max * tr.camera_p.z()) {
    return kReject;  // a ball in front of (or behind) the target, at its pixel
  }
  const double d = (b.pixel - tr.pixel).norm() / continuity_gate_px(id);
  if (d <= 1.0) return d;
  // Beyond the pixel gate: only as a re-identification that its partners vouch for (see
  // needs_partner), at the price of the worst continuation. It undoes an earlier mistake: while
  // one target alone was in view it may have been named after the other; when the other shows
  // up, the pair's separation and direction say which is which.
  return b.has_depth ? 1.0 : kReject;
}

double TargetTracker::continuity_gate_px(int id) const {
  return settings_.target_gate_px + 2.0 * tracks_[id].radius_px;
}

// Whether blob b can be target `id` only with another target's separation to vouch for it: a
// target lost and not back where predicted, or one re-identified beyond its pixel gate.
bool TargetTracker::needs_partner(int id, const Blob& b, double t) const {
  if (lost(id, t)) return !near_prediction(id, b, t);
  return (b.pixel - tracks_[id].pixel).norm() > continuity_gate_px(id);
}

// Chooses a blob (or none) for target `id`, given the choices for the targets before it. A target
// that needs_partner() must have one once all are chosen: another chosen target, with depth, whose
// separation from it (and for i and j, direction) checks out (pair_cost).
void TargetTracker::search_targets(Search& s, int id, double cost) {
  if (cost >= s.best_cost) return;
  const int k = settings_.targets;
  if (id == k) {
    for (int a = 0; a < k; ++a) {
      const int ba = s.current[a];
      if (ba < 0 || !needs_partner(a, s.blobs[ba], s.t)) continue;
      bool vouched = false;
      for (int b = 0; b < k && !vouched; ++b) vouched = b != a && s.current[b] >= 0 && s.blobs[s.current[b]].has_depth;
      if (!vouched) return;
    }
    s.best_cost = cost;
    s.best = s.current;
    return;
  }
  const int n = static_cast<int>(s.blobs.size());
  for (int i = -1; i < n; ++i) {
    double c = cost + miss_cost(k);
    if (i >= 0) {
      if (used_[i]) continue;
      const Blob& b = s.blobs[i];
      const double own = target_cost(id, b, s.t);
      if (own == kReject) continue;
      c = cost + own;
      for (int other = 0; other < id && c < kReject; ++other) {
        const int j = s.current[other];
        if (j >= 0 && b.has_depth && s.blobs[j].has_depth) c += pair_cost(other, s.blobs[j], id, b);
      }
      if (c == kReject) continue;
      used_[i] = true;
    }
    s.current[id] = i;
    search_targets(s, id + 1, c);
    if (i >= 0) used_[i] = false;
  }
}

void TargetTracker::match_targets(double t, const std::vector<Blob>& blobs) {
  Search s{blobs, t, {}, {}, miss_cost(settings_.targets) * settings_.targets};
  s.current.fill(-1);
  s.best.fill(-1);
  search_targets(s, 0, 0.0);
  for (int id = 0; id < settings_.targets; ++id) {
    assigned_[id] = s.best[id];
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
