// What a run is made of: a plain description with sane defaults (Box2D style), filled in by code,
// by the command line or (later) by a Lua scenario. The default is the paper's avoidance
// experiment, episode 1: two targets 2.5 m ahead, a ball thrown from the front at 7.4 m/s.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/sensors/imu_model.hpp"
#include "engine/vehicle/quadrotor_params.hpp"
#include "engine/world/physics_world.hpp"
#include "flight_computer/flight_computer.hpp"

namespace rvs::engine {

/// A static target ball on its bracket.
struct TargetLayout {
  Eigen::Vector3d world_p = Eigen::Vector3d::Zero();  ///< centre (m, W)
  double radius = 0.0335;                             ///< m
};

/// A ball thrown at time t: at the drone (the low ballistic arc that reaches where the drone is at
/// launch, drag compensated) with a speed, or with an explicit velocity.
struct ThrowSpec {
  double t = 3.0;                                               ///< s
  Eigen::Vector3d world_from = Eigen::Vector3d(5.0, 0.0, -1.6); ///< launch point (m, W)
  bool at_drone = true;
  double speed = 7.4;                                           ///< m/s, when at_drone
  Eigen::Vector3d world_velocity = Eigen::Vector3d::Zero();     ///< m/s, when !at_drone
  BallSpec ball;                                                ///< radius, mass, drag, …
};

/// A force on the drone from time t (a push with a pole).
struct PushSpec {
  double t = 0.0;  ///< s
  ForceDisturbance force;
};

/// A sudden rotation at time t: Δω added to the body rate (the paper's stabbed landing gear).
struct SpinSpec {
  double t = 0.0;                                           ///< s
  Eigen::Vector3d body_delta_omega = Eigen::Vector3d::Zero();  ///< rad/s, B
};

/// Oracle perception: targets and obstacle from ground truth plus stereo-like noise, inside the
/// D455's field of view and range, delivered with a capture-to-delivery latency.
struct OracleSpec {
  double rate_hz = 40.0;         ///< the paper's detection rate
  double latency = 0.025;        ///< s, capture to delivery
  double hfov_deg = 87.0, vfov_deg = 58.0;
  double min_range = 0.33, max_range = 6.0;  ///< m, along the optical axis
  double width_px = 640.0;       ///< for the focal length of the noise model
  double pixel_sigma = 0.5;      ///< px, centroid noise
  double disparity_sigma = 0.08; ///< px (s in σ(z) = z² s / (f b))
  double baseline = 0.095;       ///< m (D455)
};

/// Pass/fail expectations of a run.
struct ExpectationSpec {
  bool no_collision = true;
  /// The drone must stay this high above the ground all run (m; < 0: not checked). A dodge that
  /// ends on the ground is not a dodge.
  double min_altitude = 0.3;
  double min_clearance = -1.0;   ///< m; < 0: not checked
  /// After the last event (throw/push/spin) the true position error must fall below
  /// recovered_error within recovered_within seconds (< 0: not checked).
  double recovered_error = -1.0;   ///< m
  double recovered_within = -1.0;  ///< s
};

struct ScenarioSpec {
  std::string name = "avoid-backward";
  std::string source = "built-in default";  ///< where the spec came from (file name)
  double duration = 8.0;                    ///< s
  std::uint64_t seed = 7;
  Eigen::Vector3d drone_world_p = Eigen::Vector3d(0.0, 0.0, -1.5);  ///< m, W
  double drone_yaw_deg = 0.0;
  std::vector<TargetLayout> targets{{Eigen::Vector3d(2.5, -0.25, -1.5)}, {Eigen::Vector3d(2.5, 0.25, -1.5)}};
  FlightComputerSettings onboard;
  std::vector<ThrowSpec> throws{ThrowSpec{}};
  std::vector<PushSpec> pushes;
  std::vector<SpinSpec> spins;
  OracleSpec oracle;
  ImuSpec imu;
  QuadrotorParams airframe;
  std::string quadrotor_manifest = "assets/quadrotor/manifest.json";  ///< relative to the source tree
  double telemetry_rate_hz = 100.0;
  ExpectationSpec expect;
};

}  // namespace rvs::engine
