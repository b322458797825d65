// Is a throw a real threat? The counterfactual of a throw: the ball flown alone, with the same
// physics (drag, the ground and the targets to bounce off), past a drone frozen at its pose of the
// throw instant. Its closest approach to the drone's hull says whether a drone that did not dodge
// would have been hit — a no-collision verdict against a throw that misses anyway cannot fail.
#pragma once

#include <Eigen/Geometry>
#include <functional>
#include <string>
#include <vector>

#include "engine/geometry/triangle_mesh.hpp"
#include "engine/sim/scenario_spec.hpp"
#include "engine/world/physics_world.hpp"

namespace rvs::engine {

/// A throw as it left the hand, with the drone's pose at that instant.
struct ThrowInstant {
  int event = 0;
  std::string name;
  double t = 0.0;                   ///< s
  BallSpec ball;                    ///< launch point and velocity included
  Eigen::Isometry3d world_T_drone = Eigen::Isometry3d::Identity();
  int ball_id = -1;                 ///< the ball it made in the physics world
  /// When the onboard side first saw the ball (a frame with an obstacle measurement) and when its
  /// filter first tracked it, after this throw and before the next; the centre distance from the
  /// drone's CoM then (m). -1: never.
  double first_seen_t = -1.0, first_seen_distance_m = -1.0;
  double tracked_t = -1.0, tracked_distance_m = -1.0;
  /// When the ball's centre first lay inside the onboard camera's image and depth range (the true
  /// ball, whatever perception made of it), s; -1: never.
  double in_view_t = -1.0;
};

/// The ball's undisturbed flight past the drone held at throw.world_T_drone, over `horizon` s.
struct UndisturbedFlight {
  /// m, the smallest distance between the drone's mesh and the ball's surface; <= 0: it would have
  /// hit (the flight stops there).
  double miss_m = 0.0;
  /// s, how long the ball's centre lay inside the camera's view (`in_view`) while it closed in on
  /// the drone: what a camera on a drone that did not dodge would have had to work with. A lob
  /// launched at the image's edge is in view at the launch and climbs out of it.
  double in_view_closing_s = 0.0;
};
/// Deterministic: its own physics world, no random draws. in_view(world_p): whether the camera of
/// the held drone sees a point.
UndisturbedFlight undisturbed_flight(const ThrowInstant& throw_instant, const Model& drone,
                                     const std::vector<TargetLayout>& targets, double horizon,
                                     const std::function<bool(const Eigen::Vector3d&)>& in_view);

}  // namespace rvs::engine
