// `rvs model-sim`: the onboard iMPC flying the robocentric model itself (no physics, no sensors),
// so the controller can be inspected before, and independently of, the simulator. The plant is
// the continuous model stepped at 1 kHz with each command held for one MPC period.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "control/impc.hpp"

namespace rvs::tools {

enum class ModelSimCase {
  kHoverDisplacement,  ///< paper Sec. IV-E: p_h = p0 - 0.5 e1
  kHoverRoll,          ///< start rolled by `roll_deg` about body x
  kAvoidThrow,         ///< a ball thrown at the drone, avoidance controller (Sec. IV-F)
  kHoverThrow,         ///< the same throw against the hover controller alone
};

struct ModelSimSpec {
  ModelSimCase scenario = ModelSimCase::kHoverDisplacement;
  double duration = 5.0;      ///< s
  double plant_dt = 0.001;    ///< s
  double roll_deg = 30.0;     ///< kHoverRoll
  double ball_speed = 7.4;    ///< m/s relative, kAvoidThrow / kHoverThrow
  double ball_start = 3.0;    ///< m ahead of the drone at launch
  Vec3 ball_direction = Vec3(-1.0, 0.0, 0.0);  ///< body frame, direction of travel (from the front)
  int horizon = 0;            ///< 0: the paper's value for the controller
  /// The controller's settings; empty: the paper's for the case (paper_avoid or paper_hover).
  std::optional<ImpcSettings> settings;
};

struct ModelSimSample {
  double t = 0.0;
  ManifoldState<AvoidLayout> x;  ///< true robocentric state (ball parked far when absent)
  Vec4 u = Vec4::Zero();         ///< command in force
  double position_error = 0.0;   ///< ‖p - p_h‖ (m)
  double obstacle_distance = 0.0;  ///< ‖p_obs‖ (m)
  int iterations = 0;
  double cost = 0.0;
};

struct ModelSimResult {
  std::vector<ModelSimSample> samples;  ///< one per plant step
  ImpcSettings settings;                ///< what the controller ran with
  HoverGoal<HoverTwoTargetsLayout> goal;
  double min_obstacle_distance = 1e9;   ///< m
};

/// Runs the closed loop. Throws std::invalid_argument for impossible specs.
ModelSimResult run_model_sim(const ModelSimSpec& spec);

/// Parses "hover", "roll", "avoid", "hover-throw"; throws std::invalid_argument listing the choices.
ModelSimCase parse_model_sim_case(const std::string& name);

/// Writes the trajectory as CSV (header with units), every `stride`-th plant step.
void write_model_sim_csv(const ModelSimResult& result, std::ostream& out, int stride = 10);

}  // namespace rvs::tools
