// The plant's 1 kHz step: what the Pixhawk and the ESCs do between two physics steps.
#include "engine/vehicle/quadrotor_plant.hpp"

#include <algorithm>
#include <utility>

namespace rvs::engine {

QuadrotorBodySpec quadrotor_body_spec(const QuadrotorParams& params,
                                      std::vector<Eigen::Vector3d> hull_points,
                                      const Eigen::Isometry3d& world_T_body) {
  QuadrotorBodySpec spec;
  spec.mass = params.mass;
  spec.inertia = params.inertia;
  spec.hull_points = std::move(hull_points);  // the overall hull (also the fallback shape)
  spec.world_T_body = world_T_body;
  return spec;
}

QuadrotorPlant::QuadrotorPlant(const QuadrotorParams& params, Random rng)
    : params_(params),
      rng_(rng),
      mixer_(params),
      rate_controller_(params.rate, params.inertia),
      motors_{MotorModel(params.motor), MotorModel(params.motor), MotorModel(params.motor),
              MotorModel(params.motor)} {}

void QuadrotorPlant::reset(double thrust_acc) {
  rate_controller_.reset();
  command_ = RateThrustCommand{};
  command_.thrust_acc = thrust_acc;
  last_mix_ = mixer_.mix(params_.mass * std::max(0.0, thrust_acc), Eigen::Vector3d::Zero());
  for (int i = 0; i < 4; ++i) motors_[i].reset(last_mix_.thrust[i]);
  last_mix_.axis_saturated = {false, false, false};
  torque_demand_.setZero();
}

std::array<double, 4> QuadrotorPlant::motor_thrusts() const {
  return {motors_[0].thrust(), motors_[1].thrust(), motors_[2].thrust(), motors_[3].thrust()};
}

void QuadrotorPlant::step(PhysicsWorld* world) {
  const double dt = world->dt();
  const QuadrotorState state = world->quadrotor_state();

  // The Pixhawk uses its own gyro; the true rate plus optional white noise stands in for it.
  Eigen::Vector3d measured_rate = state.body_rate;
  if (params_.controller_gyro_noise > 0.0)
    for (int a = 0; a < 3; ++a) measured_rate[a] += params_.controller_gyro_noise * rng_.normal();

  torque_demand_ = rate_controller_.update(command_.body_rate, measured_rate, dt,
                                           last_mix_.axis_saturated);
  const double collective = params_.mass * std::max(0.0, command_.thrust_acc);
  last_mix_ = mixer_.mix(collective, torque_demand_);

  double yaw_torque = 0.0;
  for (int i = 0; i < 4; ++i) {
    const double thrust = motors_[i].step(last_mix_.thrust[i], dt);
    world->add_quadrotor_force(Eigen::Vector3d(0.0, 0.0, -thrust), params_.motor_positions[i]);
    yaw_torque += params_.motor_yaw_sign[i] * params_.yaw_moment_coefficient * thrust;
  }
  world->add_quadrotor_torque(Eigen::Vector3d(0.0, 0.0, yaw_torque));

  const Eigen::Vector3d body_v = state.world_T_body.linear().transpose() * state.world_v;
  world->add_quadrotor_force(-params_.linear_drag.cwiseProduct(body_v), Eigen::Vector3d::Zero());
}

}  // namespace rvs::engine
