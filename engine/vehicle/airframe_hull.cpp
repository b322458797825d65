// The Q250 stand-in hull points (see airframe_hull.hpp); dimensions follow
// tools/generate_quadrotor_mesh.py.
#include "engine/vehicle/airframe_hull.hpp"

#include <cmath>

namespace rvs::engine {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kPropRadius = 0.064;  // m, 5" propeller disc
constexpr int kPropSegments = 16;

void add_box(std::vector<Eigen::Vector3d>* points, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  for (int i = 0; i < 8; ++i)
    points->emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z());
}

}  // namespace

std::vector<Eigen::Vector3d> approximate_hull_points(const QuadrotorParams& params) {
  std::vector<Eigen::Vector3d> points;
  for (const Eigen::Vector3d& hub : params.motor_positions) {
    for (int k = 0; k < kPropSegments; ++k) {
      const double a = 2.0 * kPi * k / kPropSegments;
      const Eigen::Vector3d rim(kPropRadius * std::cos(a), kPropRadius * std::sin(a), 0.0);
      points.push_back(hub + rim + Eigen::Vector3d(0, 0, -0.001));
      points.push_back(hub + rim + Eigen::Vector3d(0, 0, +0.001));
    }
  }
  add_box(&points, {-0.055, -0.030, -0.030}, {0.055, 0.030, 0.010});    // stack and battery
  add_box(&points, {0.087, -0.062, -0.0095}, {0.113, 0.062, 0.0195});   // D455 camera
  add_box(&points, {-0.075, -0.046, 0.075}, {0.075, -0.038, 0.081});    // left skid
  add_box(&points, {-0.075, 0.038, 0.075}, {0.075, 0.046, 0.081});      // right skid
  return points;
}

}  // namespace rvs::engine
