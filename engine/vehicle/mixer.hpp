// The mixer: collective thrust and body torque demand → four motor thrusts for the X layout, with
// the saturation priorities of a real flight controller (roll/pitch, then collective, then yaw).
#pragma once

#include <Eigen/Core>
#include <array>

#include "engine/vehicle/quadrotor_params.hpp"

namespace rvs::engine {

/// What one mix produced, and what it had to give up.
struct MixerOutput {
  std::array<double, 4> thrust{};  ///< N per motor, in [0, max_thrust]
  double collective = 0.0;         ///< N, achieved
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();  ///< N·m (B), achieved
  double roll_pitch_scale = 1.0;   ///< share of the roll/pitch demand delivered (1: all)
  double yaw_scale = 1.0;          ///< share of the yaw demand delivered (1: all)
  bool collective_clipped = false; ///< collective moved to make room for roll/pitch
  /// Per-axis flags (roll, pitch, yaw) for the rate loop's anti-windup.
  std::array<bool, 3> axis_saturated{false, false, false};
};

class Mixer {
 public:
  explicit Mixer(const QuadrotorParams& params);

  /// Motor thrusts for a collective thrust (N, along −z_B) and a body torque (N·m, B).
  MixerOutput mix(double collective, const Eigen::Vector3d& body_torque) const;

  /// Collective and torque a set of motor thrusts produces: [F; τx; τy; τz] = A T.
  Eigen::Vector4d wrench(const std::array<double, 4>& thrust) const;

 private:
  double max_thrust_;
  Eigen::Matrix4d allocation_;          // A: thrusts → [F, τx, τy, τz]
  Eigen::Matrix4d allocation_inverse_;  // A⁻¹
  Eigen::Vector4d collective_shape_;    // A⁻¹ e1: how one newton of collective spreads (all > 0)
};

}  // namespace rvs::engine
