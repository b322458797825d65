// The table of the declarations' keys (see scenario_keys.hpp): each key's name, unit, meaning and
// how to read its value from a ScenarioSpec. The defaults the README shows are these values read
// from a default-constructed ScenarioSpec, so a changed default changes the README's table.
#include "engine/scenario/scenario_keys.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "engine/core/units.hpp"

namespace rvs::engine {
namespace {

using Text = std::optional<std::string>;
using Spec = const ScenarioSpec&;
using Item = std::size_t;

Text number(double v) { return lua_number(v); }

Text list(const Eigen::VectorXd& v) {
  std::string out = "{";
  for (Eigen::Index i = 0; i < v.size(); ++i) out += (i ? ", " : "") + lua_number(v[i]);
  return out + "}";
}

Text word(const std::string& w) {
  std::string out = "\"";
  for (const char c : w) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out + "\"";
}

Text task_word(Task task) {
  return word(task == Task::kAvoid ? "avoid" : task == Task::kHoverTwoTargets ? "hover" : "hover-one");
}

Text weights(const TaskWeights& w) {
  return "{ p = " + *list(w.p) + ", v = " + *list(w.v) + ", g = " + *list(w.g) + ", r = " + *list(w.r) + " }";
}

const ImpcSettings& mpc(Spec s) { return s.onboard.task_mpc(); }

// The optical axis (camera z) in the body is (cos t, 0, sin t) for a tilt t below body x. Rounded
// to a nanodegree: the angle the script gave, not the last bit of its cosine.
double camera_tilt_deg(Spec s) {
  const Eigen::Vector3d axis = s.onboard.body_R_camera.col(2);
  return std::round(std::atan2(axis.z(), axis.x()) / kRadPerDeg * 1e9) / 1e9;
}

ScenarioDeclaration declare_scenario() {
  return {"scenario", "scenario{}", {
      {"name", "", "the run's name (summary.json, the verdict)", [](Spec s, Item) { return word(s.name); }},
      {"description", "", "a sentence for whoever reads the file (checked to be text, not kept)",
       [](Spec, Item) -> Text { return std::nullopt; }, "none"},
      {"duration", "s", "simulated time of the run (at most 3600)", [](Spec s, Item) { return number(s.duration); }},
      {"seed", "", "the random seed (`--seed` wins over it): the same script and seed give byte-identical telemetry",
       [](Spec s, Item) -> Text { return std::to_string(s.seed); }},
      {"perception", "", "`\"camera\"` (rendered RGB-D frames through blob detection) or `\"oracle\"` (ground truth plus the same noise)",
       [](Spec s, Item) { return word(to_string(s.perception)); }},
      {"telemetry_rate_hz", "Hz", "rows per second of telemetry.csv", [](Spec s, Item) { return number(s.telemetry_rate_hz); }},
      {"kind", "", "`\"test\"` (a verdict of its own) or `\"sweep\"` (one run of a Monte-Carlo sweep: `rvs test` skips it)",
       [](Spec s, Item) { return word(s.kind == ScenarioKind::kSweep ? "sweep" : "test"); }},
  }};
}

ScenarioDeclaration declare_drone() {
  return {"drone", "drone{}", {
      {"position", "m", "start position {x, y, z}, world NED (z < 0 is up)", [](Spec s, Item) { return list(s.drone_world_p); }},
      {"yaw_deg", "deg", "start heading, about world z (down)", [](Spec s, Item) { return number(s.drone_yaw_deg); }},
  }};
}

ScenarioDeclaration declare_targets() {
  return {"targets", "targets{ {…}, {…} }", {
      {"position", "m", "per target: its centre {x, y, z}, world NED. 1 to 4 targets, listed in the order the camera names them "
                        "at first sight (left to right in the image, top to bottom when stacked): the first two are targets i and j",
       [](Spec s, Item i) { return list(s.targets.at(i).world_p); }, "required"},
      {"radius", "m", "per target: the ball's radius", [](Spec s, Item i) { return number(s.targets.at(i).radius); }},
  }};
}

ScenarioDeclaration declare_controller() {
  return {"controller", "controller{}", {
      {"preset", "", "`\"rvs\"` (rvs's tuned controller) or `\"paper\"` (Sec. IV-E, IV-F as published); keys given with it override it",
       [](Spec s, Item) { return word(to_string(s.onboard.preset)); }},
      {"task", "", "`\"avoid\"` (two targets, dodge thrown balls), `\"hover\"` (two targets: position and heading) or `\"hover-one\"` "
                   "(one target: position). The MPC keys below set the chosen task's controller",
       [](Spec s, Item) { return task_word(s.onboard.task); }},
      {"horizon", "", "N, the MPC's prediction steps", [](Spec s, Item) { return number(mpc(s).horizon); }, nullptr, true},
      {"iterations", "", "N_iter, Gauss-Newton iterations per solve", [](Spec s, Item) { return number(mpc(s).max_iterations); }, nullptr, true},
      {"dt", "s", "the MPC's sampling interval (whole 1 ms ticks)", [](Spec s, Item) { return number(mpc(s).dt); }, nullptr, true},
      {"tolerance", "", "a solve stops when max_k ‖δu_k‖ is below this", [](Spec s, Item) { return number(mpc(s).tolerance); }, nullptr, true},
      {"line_search", "", "halvings of a Gauss-Newton step that does not lower the cost (0: the paper's full steps)",
       [](Spec s, Item) { return number(mpc(s).line_search_halvings); }, nullptr, true},
      {"safe_distance", "m", "d of Eq. (23): the obstacle cost starts within it", [](Spec s, Item) { return number(mpc(s).safe_distance); },
       nullptr, true},
      {"lqr_horizon", "s", "the horizon of the LQR terminal cost (terminal = \"lqr\")", [](Spec s, Item) { return number(mpc(s).lqr_horizon); },
       nullptr, true},
      {"obstacle_weight", "", "Q_obs of Eq. (23)", [](Spec s, Item) { return number(mpc(s).obstacle_weight); }, nullptr, true},
      {"miss_distance", "m", "d_miss: the cost on the ball's predicted miss acts while its path passes closer (0: off, the paper)",
       [](Spec s, Item) { return number(mpc(s).miss_distance); }, nullptr, true},
      {"miss_weight", "", "the weight of (d_miss - miss)^2 at the stage `miss_at` names (0: off, the paper)",
       [](Spec s, Item) { return number(mpc(s).miss_weight); }, nullptr, true},
      {"miss_model", "", "`\"relative\"` (the ball's path relative to the drone moving on at its terminal velocity), `\"position\"` (the ball's own straight path past the drone's terminal position) or `\"ballistic\"` (its arc under gravity past that position)",
       [](Spec s, Item) { return word(to_string(mpc(s).miss_model)); }, nullptr, true},
      {"miss_at", "", "the predicted state the miss is measured from: `\"horizon-end\"`, or `\"crossing\"` (the step in which the ball passes when that is within the horizon)",
       [](Spec s, Item) { return word(to_string(mpc(s).miss_at)); }, nullptr, true},
      {"terminal", "", "`\"lqr\"` (the cost-to-go of the model linearised at hover) or `\"weights\"` (the paper's P_N)",
       [](Spec s, Item) { return word(mpc(s).terminal == ImpcSettings::Terminal::kLqr ? "lqr" : "weights"); }, nullptr, true},
      {"reference", "", "the first linearisation: `\"rollout\"` of the warm start, or the `\"hover-point\"` (the paper's hover)",
       [](Spec s, Item) { return word(mpc(s).reference == ImpcSettings::Reference::kRollout ? "rollout" : "hover-point"); }, nullptr, true},
      {"Q", "", "stage weights: the diagonal (p, v, g, r: 10 numbers, 8 without r) or by part {p = …, v = …, g = …, r = …}; "
                "g is (roll, pitch), r (heading, tilt) of the target direction, whatever the target layout",
       [](Spec s, Item) { return weights(mpc(s).Q); }, nullptr, true},
      {"P_N", "", "terminal weights (terminal = \"weights\"), written as Q", [](Spec s, Item) { return weights(mpc(s).P_N); }, nullptr, true},
      {"R", "", "input weights (ω_x, ω_y, ω_z, a_T)", [](Spec s, Item) { return list(mpc(s).R); }, nullptr, true},
      {"R_change", "", "weights on the input's change from one step to the next (ω_x, ω_y, ω_z, a_T; 0: off, the paper's cost)",
       [](Spec s, Item) { return list(mpc(s).R_change); }, nullptr, true},
      {"dive_limit", "m", "how far below the hover point a dodge's plan may drop before dive_weight counts",
       [](Spec s, Item) { return number(mpc(s).dive_limit); }, nullptr, true},
      {"dive_weight", "", "weight on a plan's drop below the hover point beyond dive_limit (0: off, the paper's cost)",
       [](Spec s, Item) { return number(mpc(s).dive_weight); }, nullptr, true},
      {"dive_brake", "m/s^2", "the floor counts the drop the drone would fall braking at this rate from its downward speed (0: positions only)",
       [](Spec s, Item) { return number(mpc(s).dive_brake); }, nullptr, true},
      {"tilt_limit", "rad", "the tilt past which tilt_weight counts (the airframe loses collective thrust at high tilt and rates, which the model does not know)",
       [](Spec s, Item) { return number(mpc(s).tilt_limit); }, nullptr, true},
      {"tilt_weight", "", "weight on a plan's tilt past tilt_limit, in its cosine (0: off, the paper's cost)",
       [](Spec s, Item) { return number(mpc(s).tilt_weight); }, nullptr, true},
      {"climb_start", "", "while a ball's predicted miss is active, also solve from a full-thrust climb and fly the cheaper plan (`false`: the warm start alone, the paper's)",
       [](Spec s, Item) { return Text(mpc(s).climb_start ? "true" : "false"); }, nullptr, true},
      {"step_damping", "", "Levenberg–Marquardt damping μ of each Gauss–Newton step, μ ‖δu‖² per input (ω_x, ω_y, ω_z, a_T; 0: full steps, the paper's)",
       [](Spec s, Item) { return list(mpc(s).step_damping); }, nullptr, true},
      {"u_min", "rad/s, m/s^2", "lower input bounds (ω_x, ω_y, ω_z, a_T)", [](Spec s, Item) { return list(mpc(s).u_min); }, nullptr, true},
      {"u_max", "rad/s, m/s^2", "upper input bounds (ω_x, ω_y, ω_z, a_T)", [](Spec s, Item) { return list(mpc(s).u_max); }, nullptr, true},
      {"goal_delay", "s", "the goal is taken this long after the filter initialised (also hover{ delay })",
       [](Spec s, Item) { return number(s.onboard.goal_delay); }},
      {"actuation_delay", "s", "the solve starts from the estimate predicted this far ahead with the command in force (0: off)",
       [](Spec s, Item) { return number(mpc(s).actuation_delay); }, nullptr, true},
      {"recovery", "", "avoid task: who flies the approach to the goal and the return after a dodge, the `\"hover\"` iMPC "
                       "(the avoidance iMPC from the hover point on) or the `\"avoid\"` iMPC throughout (the paper)",
       [](Spec s, Item) { return word(s.onboard.recovery == FlightComputerSettings::Recovery::kHover ? "hover" : "avoid"); }},
      {"law", "", "`\"impc\"` or `\"ibvs\"`: the image-moment IBVS baseline (hover task, four targets and a hover{ goal })",
       [](Spec s, Item) { return word(to_string(s.onboard.control_law)); }},
      {"ibvs", "", "the IBVS baseline's gains, a table of the keys of `controller{ ibvs = {…} }`", [](Spec, Item) -> Text { return ""; },
       "see below"},
  }};
}

ScenarioDeclaration declare_controller_ibvs() {
  return {"controller.ibvs", "controller{ ibvs = {…} }", {
      {"k_position", "1/s^2", "outer loop: a_d = k_position (s − s*) − k_velocity v", [](Spec s, Item) { return number(s.onboard.ibvs.k_position); }},
      {"k_velocity", "1/s", "outer loop velocity gain", [](Spec s, Item) { return number(s.onboard.ibvs.k_velocity); }},
      {"k_yaw", "1/s", "yaw rate per yaw error of the image moments", [](Spec s, Item) { return number(s.onboard.ibvs.k_yaw); }},
      {"k_attitude", "1/s", "the inner attitude loop's bandwidth", [](Spec s, Item) { return number(s.onboard.ibvs.k_attitude); }},
      {"max_tilt", "rad", "limit on the demanded thrust direction from the vertical", [](Spec s, Item) { return number(s.onboard.ibvs.max_tilt); }},
      {"min_points", "", "target points the moments need at least", [](Spec s, Item) { return number(s.onboard.ibvs.min_points); }},
  }};
}

ScenarioDeclaration declare_hover() {
  return {"hover", "hover{}", {
      {"offset", "m",
       "body FRD: p_h = p0 + offset, where p is target i as seen from the drone. The drone therefore moves by −offset from where "
       "it took the goal: {-0.5, 0, 0} brings it 0.5 m forward, towards the targets (+y: it moves left, +z: up)",
       [](Spec s, Item) -> Text { return s.has_world_goal ? std::nullopt : list(s.onboard.hover_offset); }},
      {"delay", "s", "the same as controller{ goal_delay }", [](Spec s, Item) { return number(s.onboard.goal_delay); }},
      {"goal", "m", "instead of an offset, a goal {x, y, z} in the world (NED): the flight computer is taught the view of the targets "
                    "from there, and the position error becomes the distance to it",
       [](Spec s, Item) -> Text { return s.has_world_goal ? list(s.goal_world_p) : std::nullopt; }, "none"},
      {"goal_yaw_deg", "deg", "the heading at the goal (with goal)", [](Spec s, Item) { return number(s.goal_yaw_deg); }},
  }};
}

ScenarioDeclaration declare_camera() {
  return {"camera", "camera{}", {
      {"width", "px", "image width", [](Spec s, Item) { return number(s.camera.width); }},
      {"height", "px", "image height", [](Spec s, Item) { return number(s.camera.height); }},
      {"hfov_deg", "deg", "horizontal field of view (the vertical follows from the aspect ratio)", [](Spec s, Item) { return number(s.camera.hfov_deg); }},
      {"rate_hz", "Hz", "frames per second", [](Spec s, Item) { return number(s.camera.rate_hz); }},
      {"latency", "s", "capture to delivery", [](Spec s, Item) { return number(s.camera.latency); }},
      {"min_range", "m", "nearest depth, along the optical axis", [](Spec s, Item) { return number(s.camera.min_range); }},
      {"max_range", "m", "farthest depth, along the optical axis", [](Spec s, Item) { return number(s.camera.max_range); }},
      {"disparity_sigma", "px", "depth noise: s in σ(z) = z² s / (f b)", [](Spec s, Item) { return number(s.camera.disparity_sigma); }},
      {"baseline", "m", "stereo baseline b", [](Spec s, Item) { return number(s.camera.baseline); }},
      {"speckle", "", "fraction of depth pixels randomly missing (0 to 1)", [](Spec s, Item) { return number(s.camera.speckle); }},
      {"pixel_sigma", "px", "centroid noise (oracle perception only)", [](Spec s, Item) { return number(s.camera.pixel_sigma); }},
      {"frame_drop", "", "probability that a frame is lost (a fault)", [](Spec s, Item) { return number(s.camera.frame_drop); }},
      {"position", "m", "the camera in the body (FRD), from the centre of mass", [](Spec s, Item) { return list(s.onboard.body_p_camera); }},
      {"tilt_deg", "deg", "optical axis below the body x axis: 0 forward, 90 straight down",
       [](Spec s, Item) { return number(camera_tilt_deg(s)); }},
  }};
}

ScenarioDeclaration declare_imu() {
  return {"imu", "imu{}", {
      {"rate_hz", "Hz", "sample rate", [](Spec s, Item) { return number(s.imu.rate_hz); }},
      {"gyro_noise_density", "rad/s/sqrt(Hz)", "Kalibr units", [](Spec s, Item) { return number(s.imu.gyro_noise_density); }},
      {"accel_noise_density", "m/s^2/sqrt(Hz)", "Kalibr units", [](Spec s, Item) { return number(s.imu.accel_noise_density); }},
      {"gyro_random_walk", "rad/s^2/sqrt(Hz)", "Kalibr units", [](Spec s, Item) { return number(s.imu.gyro_random_walk); }},
      {"accel_random_walk", "m/s^3/sqrt(Hz)", "Kalibr units", [](Spec s, Item) { return number(s.imu.accel_random_walk); }},
      {"gyro_turn_on_bias", "rad/s", "std of the bias drawn at power-up, per axis", [](Spec s, Item) { return number(s.imu.gyro_turn_on_bias); }},
      {"accel_turn_on_bias", "m/s^2", "std of the bias drawn at power-up, per axis", [](Spec s, Item) { return number(s.imu.accel_turn_on_bias); }},
      {"gyro_range", "rad/s", "full scale: readings clip there (±2000 °/s, BMI088-like)", [](Spec s, Item) { return number(s.imu.gyro_range); }},
      {"accel_range", "m/s^2", "full scale: readings clip there (±24 g)", [](Spec s, Item) { return number(s.imu.accel_range); }},
      {"spike_rate", "spikes/s", "a fault: each spike corrupts one sample", [](Spec s, Item) { return number(s.imu.spike_rate); }},
      {"spike_gyro", "rad/s", "a spike's size on the rate, in a random direction", [](Spec s, Item) { return number(s.imu.spike_gyro); }},
      {"spike_accel", "m/s^2", "a spike's size on the specific force", [](Spec s, Item) { return number(s.imu.spike_accel); }},
  }};
}

ScenarioDeclaration declare_airframe() {
  return {"airframe", "airframe{}", {
      {"motor_time_constant", "s", "first-order motor lag τ", [](Spec s, Item) { return number(s.airframe.motor.time_constant); }},
      {"motor_max_thrust", "N", "per motor", [](Spec s, Item) { return number(s.airframe.motor.max_thrust); }},
      {"yaw_moment_coefficient", "m", "reaction torque per thrust", [](Spec s, Item) { return number(s.airframe.yaw_moment_coefficient); }},
      {"linear_drag", "N per m/s", "drag {x, y, z} in the body", [](Spec s, Item) { return list(s.airframe.linear_drag); }},
      {"controller_gyro_noise", "rad/s", "noise on the gyro the flight controller's rate loop reads",
       [](Spec s, Item) { return number(s.airframe.controller_gyro_noise); }},
      {"rate_kp", "1/s", "rate loop (PID on the body rate, 1 kHz) proportional gain {roll, pitch, yaw}: angular acceleration per rad/s of rate error",
       [](Spec s, Item) { return list(s.airframe.rate.kp); }},
      {"rate_ki", "1/s^2", "rate loop integral gain {roll, pitch, yaw}", [](Spec s, Item) { return list(s.airframe.rate.ki); }},
      {"rate_kd", "", "rate loop derivative gain on the measured angular acceleration {roll, pitch, yaw}",
       [](Spec s, Item) { return list(s.airframe.rate.kd); }},
  }};
}

std::vector<ScenarioDeclaration> make_declarations() {
  return {declare_scenario(), declare_drone(),  declare_targets(), declare_controller(), declare_controller_ibvs(),
          declare_hover(),    declare_camera(), declare_imu(),     declare_airframe()};
}

}  // namespace

std::string lua_number(double v) {
  char text[32];
  for (int digits = 6; digits <= 17; ++digits) {
    std::snprintf(text, sizeof text, "%.*g", digits, v);
    if (std::strtod(text, nullptr) == v) break;
  }
  return text;
}

const std::vector<ScenarioDeclaration>& scenario_declarations() {
  static const std::vector<ScenarioDeclaration> declarations = make_declarations();
  return declarations;
}

const ScenarioDeclaration& scenario_declaration(const std::string& name) {
  for (const ScenarioDeclaration& d : scenario_declarations()) {
    if (name == d.name) return d;
  }
  throw std::logic_error("no scenario declaration '" + name + "'");
}

const std::vector<std::string>& scenario_key_names(const std::string& declaration) {
  static const auto names = [] {
    std::vector<std::pair<std::string, std::vector<std::string>>> out;
    for (const ScenarioDeclaration& d : scenario_declarations()) {
      std::vector<std::string> keys;
      for (const ScenarioKey& k : d.keys) keys.push_back(k.name);
      out.emplace_back(d.name, keys);
    }
    return out;
  }();
  for (const auto& [name, keys] : names) {
    if (name == declaration) return keys;
  }
  throw std::logic_error("no scenario declaration '" + declaration + "'");
}

const std::vector<std::string>& task_weight_parts() {
  static const std::vector<std::string> parts = {"p", "v", "g", "r"};
  return parts;
}

}  // namespace rvs::engine
