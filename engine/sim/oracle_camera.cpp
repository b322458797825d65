// Oracle perception (see oracle_camera.hpp).
#include "engine/sim/oracle_camera.hpp"

#include <cmath>

namespace rvs::engine {

OracleCamera::OracleCamera(const CameraSpec& spec, const Eigen::Isometry3d& body_T_camera, Random rng)
    : spec_(spec), K_(spec.intrinsics()), body_T_camera_(body_T_camera), rng_(rng), focal_px_(K_.fx) {}

bool OracleCamera::visible(const Eigen::Vector3d& c) const {
  if (c.z() < spec_.min_range || c.z() > spec_.max_range) return false;
  // Inside the image: the centre projects within the pixel grid's outer edges.
  const double u = K_.fx * c.x() / c.z() + K_.cx, v = K_.fy * c.y() / c.z() + K_.cy;
  return u >= -0.5 && u <= K_.width - 0.5 && v >= -0.5 && v <= K_.height - 0.5;
}

void OracleCamera::capture(double t, const Eigen::Isometry3d& world_T_body, const std::vector<OracleObject>& objects) {
  TargetMeasurements frame;
  frame.t_capture = t;
  const Eigen::Isometry3d to_camera = camera_T_world(world_T_body);
  for (const auto& o : objects) {
    if (frame.count >= TargetMeasurements::kMaxObservations) break;
    const Eigen::Vector3d c = to_camera * o.world_p;
    if (!visible(c)) continue;
    const double z = c.z();
    const double sigma_z = z * z * spec_.disparity_sigma / (focal_px_ * spec_.baseline);
    const double sigma_xy = z * spec_.pixel_sigma / focal_px_;
    TargetObservation obs;
    obs.id = o.id;
    obs.camera_p = c + Eigen::Vector3d(rng_.normal(0.0, sigma_xy), rng_.normal(0.0, sigma_xy), rng_.normal(0.0, sigma_z));
    frame.observations[frame.count++] = obs;
  }
  if (size_ == kQueue) {  // cannot happen with latency < kQueue periods; drop the oldest
    head_ = (head_ + 1) % kQueue;
    --size_;
  }
  queue_[(head_ + size_) % kQueue] = frame;
  ++size_;
}

bool OracleCamera::deliver(double t, TargetMeasurements* out) {
  if (size_ == 0 || queue_[head_].t_capture + spec_.latency > t + 1e-9) return false;
  *out = queue_[head_];
  head_ = (head_ + 1) % kQueue;
  --size_;
  return true;
}

}  // namespace rvs::engine
