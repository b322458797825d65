// A stand-in point cloud of the Q250 airframe (prop discs, body, camera, skids) for the collision
// hull, for runs and tests that do not load the mesh asset. Same dimensions as the asset generator.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "engine/vehicle/quadrotor_params.hpp"

namespace rvs::engine {

/// Points (m, B, origin at the CoM) whose convex hull encloses the airframe: ~150 points, most of
/// them on the four 5" prop discs at the motor positions of `params`.
std::vector<Eigen::Vector3d> approximate_hull_points(const QuadrotorParams& params = QuadrotorParams{});

}  // namespace rvs::engine
