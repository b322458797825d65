// The quadrotor plant: flight controller (rate PID → mixer) and motors acting on the Bullet body,
// once per 1 kHz physics step. Input: the onboard stack's latest RateThrustCommand.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <vector>

#include "engine/core/random.hpp"
#include "engine/vehicle/mixer.hpp"
#include "engine/vehicle/motor_model.hpp"
#include "engine/vehicle/quadrotor_params.hpp"
#include "engine/vehicle/rate_controller.hpp"
#include "engine/world/physics_world.hpp"
#include "interface/onboard_io.hpp"

namespace rvs::engine {

/// The world's body description for this airframe: its mass and inertia with the given hull.
QuadrotorBodySpec quadrotor_body_spec(const QuadrotorParams& params,
                                      std::vector<Eigen::Vector3d> hull_points,
                                      const Eigen::Isometry3d& world_T_body = Eigen::Isometry3d::Identity());

class QuadrotorPlant {
 public:
  /// rng: the plant's own stream (fork it from the run's generator); used only for the
  /// controller's gyro noise.
  QuadrotorPlant(const QuadrotorParams& params, Random rng);

  /// Clears the controller and settles the motors at a collective thrust acceleration (m/s²), so a
  /// run can start in hover without the motors' spin-up transient. Holds that command.
  void reset(double thrust_acc = 0.0);

  /// The command the flight controller tracks from now on (held until the next one).
  void set_command(const RateThrustCommand& command) { command_ = command; }

  /// One step: reads the body's true rate, runs PID → mixer → motors and adds this step's motor
  /// forces, rotor reaction torque and linear drag to the world's quadrotor. Call before
  /// world->step(). Allocates nothing.
  void step(PhysicsWorld* world);

  const QuadrotorParams& params() const { return params_; }
  const RateThrustCommand& command() const { return command_; }
  /// Thrust of each motor applied in the last step (N), PX4 quad-X order.
  std::array<double, 4> motor_thrusts() const;
  /// The mixer's last output (the thrusts it asked the motors for).
  const MixerOutput& last_mix() const { return last_mix_; }
  /// The rate loop's last torque demand (N·m, B), before the mixer's saturation.
  const Eigen::Vector3d& torque_demand() const { return torque_demand_; }
  const RateController& rate_controller() const { return rate_controller_; }

 private:
  QuadrotorParams params_;
  Random rng_;
  Mixer mixer_;
  RateController rate_controller_;
  std::array<MotorModel, 4> motors_;
  RateThrustCommand command_;
  MixerOutput last_mix_;
  Eigen::Vector3d torque_demand_ = Eigen::Vector3d::Zero();
};

}  // namespace rvs::engine
