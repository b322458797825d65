// FlightComputerSettings' checks and the names of its choices (interface/onboard_settings.hpp), and
// the avoid task's recovery iMPC derived from them.
#include "interface/onboard_settings.hpp"

namespace rvs {

const char* to_string(Task task) {
  switch (task) {
    case Task::kHoverOneTarget: return "hover-one-target";
    case Task::kHoverTwoTargets: return "hover-two-targets";
    case Task::kAvoid: return "avoid";
  }
  return "?";
}

const char* to_string(ControlLaw law) { return law == ControlLaw::kIbvs ? "ibvs" : "impc"; }

std::string FlightComputerSettings::validate() const {
  if (std::string e = hover_mpc.validate(); !e.empty()) return "controller (hover): " + e;
  if (std::string e = avoid_mpc.validate(); !e.empty()) return "controller (avoid): " + e;
  if (!hover_offset.allFinite()) return "hover offset must be finite";
  if (!(goal_delay >= 0.0)) return "goal_delay must be non-negative";
  if (!body_p_camera.allFinite() || !body_R_camera.allFinite() ||
      (body_R_camera.transpose() * body_R_camera - Mat3::Identity()).norm() > 1e-6) {
    return "camera extrinsic: body_R_camera must be a rotation";
  }
  if (!(ekf.target_sigma > 0 && ekf.direction_sigma > 0 && ekf.obstacle_sigma > 0)) {
    return "filter: measurement sigmas must be positive";
  }
  const int needed = task == Task::kHoverOneTarget ? 1 : 2;
  if (targets != 0 && (targets < needed || targets > kMaxTargets || (task == Task::kHoverOneTarget && targets != 1))) {
    return std::string("targets = ") + std::to_string(targets) + ": task " + to_string(task) + " needs " +
           (task == Task::kHoverOneTarget ? "exactly 1" : "2 to " + std::to_string(kMaxTargets));
  }
  if (goal_view_count < 0 || goal_view_count > kMaxTargets || (goal_view_count > 0 && goal_view_count < needed)) {
    return "goal view: needs the task's targets (" + std::to_string(needed) + " or more, at most " +
           std::to_string(kMaxTargets) + "), got " + std::to_string(goal_view_count);
  }
  if (control_law == ControlLaw::kIbvs) {
    if (std::string e = ibvs.validate(); !e.empty()) return e;
    if (task != Task::kHoverTwoTargets) return "the IBVS baseline flies the hover task only (controller{ task = \"hover\" })";
    if (goal_view_count < ibvs.min_points || targets < ibvs.min_points) {
      return "the IBVS baseline needs " + std::to_string(ibvs.min_points) +
             " targets and a goal view of them (hover{ goal = {x, y, z} }); got " + std::to_string(targets) + " targets";
    }
  }
  if (std::string e = filter_health.validate(); !e.empty()) return e;
  if (!(imu_sanity.gyro_range > 0.0 && imu_sanity.accel_range > 0.0)) return "IMU sanity: the ranges must be positive";
  return {};
}

// The recovery iMPC: the hover task's controller (its weights, horizon, rate bounds, one iteration
// linearised at the hover point) with two changes for the state a dodge leaves behind.
//   Thrust over the avoidance range (2-22 m/s²): a dodge can leave the drone tilted 60 deg and
//     sinking at 1-2 m/s, which 12 m/s² does not catch before the ground.
//   Q_g = 160 instead of 10: with the paper's tilt weight the return from a 1-2 m error rolls the
//     drone past 90 deg (the cheapest way down at minimum thrust is upside down).
// It stays linearised at the hover point with one iteration: full Gauss-Newton steps far from
// hover chatter between the rate bounds. Measurements: README, "Why the defaults are what they are".
ImpcSettings recovery_mpc_settings(const FlightComputerSettings& s) {
  ImpcSettings r = s.hover_mpc;
  r.u_min[3] = s.avoid_mpc.u_min[3];
  r.u_max[3] = s.avoid_mpc.u_max[3];
  r.Q.g = r.P_N.g = Vec2(160.0, 160.0);
  return r;
}

}  // namespace rvs
