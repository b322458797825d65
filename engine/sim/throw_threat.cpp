// The counterfactual of a throw (see throw_threat.hpp).
#include "engine/sim/throw_threat.hpp"

#include <algorithm>
#include <cmath>

#include "engine/collision/collision_checker.hpp"

namespace rvs::engine {

UndisturbedFlight undisturbed_flight(const ThrowInstant& throw_instant, const Model& drone,
                                     const std::vector<TargetLayout>& targets, double horizon,
                                     const std::function<bool(const Eigen::Vector3d&)>& in_view) {
  PhysicsWorld world{WorldSpec{}};
  for (const TargetLayout& t : targets) {
    TargetSpec spec;
    spec.world_p = t.world_p;
    spec.radius = t.radius;
    world.add_target(spec);
  }
  const int id = world.spawn_ball(throw_instant.ball);
  CollisionChecker checker(drone);
  checker.add_ball(id, throw_instant.ball.radius);
  std::vector<BallMotion> motion(1);
  motion[0].id = id;
  motion[0].world_p = throw_instant.ball.world_p;
  UndisturbedFlight flight;
  const Eigen::Vector3d drone_p = throw_instant.world_T_drone.translation();
  double distance = (throw_instant.ball.world_p - drone_p).norm();
  const auto steps = static_cast<std::int64_t>(std::ceil(std::max(horizon, 0.0) / world.dt()));
  for (std::int64_t k = 0; k < steps; ++k) {
    const double t_prev = world.time();
    world.step();
    BallState b;
    if (!world.ball_state(id, &b)) break;
    motion[0].world_p_prev = motion[0].world_p;
    motion[0].world_p = b.world_T_ball.translation();
    const double next_distance = (motion[0].world_p - drone_p).norm();
    if (next_distance < distance && in_view(motion[0].world_p)) flight.in_view_closing_s += world.dt();
    distance = next_distance;
    checker.step(t_prev, world.time(), throw_instant.world_T_drone, throw_instant.world_T_drone, motion);
    if (checker.min_clearance() <= 0.0) break;
  }
  flight.miss_m = checker.min_clearance();
  return flight;
}

}  // namespace rvs::engine
