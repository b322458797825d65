// Mixer with prioritised saturation. Roll/pitch come first (losing them loses the attitude), then
// the collective, then yaw, which is the weakest axis and the one a pilot misses least.
#include "engine/vehicle/mixer.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace rvs::engine {
namespace {
constexpr double kTolerance = 1e-12;
}

Mixer::Mixer(const QuadrotorParams& params) : max_thrust_(params.motor.max_thrust) {
  // Thrust T_i acts along −z_B at r_i: τ = r_i × (0, 0, −T_i) = (−y_i T_i, x_i T_i, 0), plus the
  // rotor's reaction torque s_i k T_i about z_B.
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d& r = params.motor_positions[i];
    allocation_.col(i) << 1.0, -r.y(), r.x(),
        params.motor_yaw_sign[i] * params.yaw_moment_coefficient;
  }
  Eigen::FullPivLU<Eigen::Matrix4d> lu(allocation_);
  assert(lu.isInvertible() && "motor layout cannot produce independent roll, pitch, yaw, thrust");
  allocation_inverse_ = lu.inverse();
  collective_shape_ = allocation_inverse_.col(0);
  assert(collective_shape_.minCoeff() > 0.0 && "CoM outside the rotor polygon");
}

Eigen::Vector4d Mixer::wrench(const std::array<double, 4>& thrust) const {
  return allocation_ * Eigen::Vector4d(thrust[0], thrust[1], thrust[2], thrust[3]);
}

MixerOutput Mixer::mix(double collective, const Eigen::Vector3d& body_torque) const {
  MixerOutput out;
  const Eigen::Vector4d& w = collective_shape_;
  const Eigen::Vector4d d_rp = allocation_inverse_ * Eigen::Vector4d(0.0, body_torque.x(), body_torque.y(), 0.0);
  const Eigen::Vector4d d_yaw = allocation_inverse_ * Eigen::Vector4d(0.0, 0.0, 0.0, body_torque.z());

  // 1. Roll/pitch: the largest share β ≤ 1 for which some collective F fits every motor, i.e.
  //    −β d_i / w_i ≤ (T_max − β d_j) / w_j for all i, j  ⇔  β (d_j/w_j − d_i/w_i) ≤ T_max / w_j.
  double beta = 1.0;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      const double spread = d_rp[j] / w[j] - d_rp[i] / w[i];
      if (spread > kTolerance) beta = std::min(beta, (max_thrust_ / w[j]) / spread);
    }
  const Eigen::Vector4d rp = beta * d_rp;

  // 2. Collective: as asked if it fits around the roll/pitch differential, else the nearest that does.
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 4; ++i) {
    lo = std::max(lo, -rp[i] / w[i]);
    hi = std::min(hi, (max_thrust_ - rp[i]) / w[i]);
  }
  const double F = std::clamp(collective, lo, std::max(lo, hi));
  Eigen::Vector4d t = F * w + rp;

  // 3. Yaw: the largest share γ ≤ 1 that keeps every motor in [0, T_max] without touching the rest.
  double gamma = 1.0;
  for (int i = 0; i < 4; ++i) {
    if (d_yaw[i] > kTolerance) gamma = std::min(gamma, (max_thrust_ - t[i]) / d_yaw[i]);
    if (d_yaw[i] < -kTolerance) gamma = std::min(gamma, -t[i] / d_yaw[i]);
  }
  gamma = std::max(gamma, 0.0);
  t += gamma * d_yaw;

  for (int i = 0; i < 4; ++i) out.thrust[i] = std::clamp(t[i], 0.0, max_thrust_);  // rounding only
  const Eigen::Vector4d achieved = wrench(out.thrust);
  out.collective = achieved[0];
  out.torque = achieved.tail<3>();
  out.roll_pitch_scale = beta;
  out.yaw_scale = gamma;
  out.collective_clipped = std::abs(F - collective) > 1e-9 * std::max(1.0, std::abs(collective));
  const bool rp_saturated = beta < 1.0 - 1e-9;
  out.axis_saturated = {rp_saturated, rp_saturated, gamma < 1.0 - 1e-9};
  return out;
}

}  // namespace rvs::engine
