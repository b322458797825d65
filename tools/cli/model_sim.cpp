// Closed loops of the iMPC on the robocentric model (see model_sim.hpp).
#include "model_sim.hpp"

#include <cmath>
#include <ostream>
#include <stdexcept>

#include "manifold/so3.hpp"

namespace rvs::tools {
namespace {

using Plant = RobocentricModel<AvoidLayout>;
constexpr double kGravity = 9.81;

// Hovering in front of two targets 2.5 m ahead, 0.5 m apart, level.
ManifoldState<AvoidLayout> hover_start() {
  ManifoldState<AvoidLayout> x;
  x[Part::kP] = Vec3(2.5, -0.25, 0.0);
  x[Part::kV].setZero();
  x[Part::kPObs] = Vec3(100.0, 0.0, 0.0);  // no ball
  x[Part::kVObs].setZero();
  x[Part::kG] = Vec3(0.0, 0.0, kGravity);
  x[Part::kR] = Vec3(0.0, 1.0, 0.0);
  return x;
}

template <class L>
ManifoldState<L> restrict_to(const ManifoldState<AvoidLayout>& x) {
  ManifoldState<L> out;
  for (Part p : L::kOrder) out[p] = x[p];
  return out;
}

// The ballistic launch that reaches the drone's (unmoving) position after ball_start/ball_speed s.
void launch_ball(ManifoldState<AvoidLayout>* x, const ModelSimSpec& spec) {
  const Vec3 dir = spec.ball_direction.normalized();
  const double T = spec.ball_start / spec.ball_speed;
  const Vec3 p0 = -dir * spec.ball_start;
  (*x)[Part::kPObs] = p0;
  (*x)[Part::kVObs] = -p0 / T - 0.5 * (*x)[Part::kG] * T;
}

}  // namespace

ModelSimCase parse_model_sim_case(const std::string& name) {
  if (name == "hover") return ModelSimCase::kHoverDisplacement;
  if (name == "roll") return ModelSimCase::kHoverRoll;
  if (name == "avoid") return ModelSimCase::kAvoidThrow;
  if (name == "hover-throw") return ModelSimCase::kHoverThrow;
  throw std::invalid_argument("unknown model-sim case '" + name + "': expected hover, roll, avoid or hover-throw");
}

ModelSimResult run_model_sim(const ModelSimSpec& spec) {
  if (!(spec.duration > 0.0) || !(spec.plant_dt > 0.0)) {
    throw std::invalid_argument("model-sim: duration and plant_dt must be positive");
  }
  const bool avoid = spec.scenario == ModelSimCase::kAvoidThrow;
  const bool throw_ball = avoid || spec.scenario == ModelSimCase::kHoverThrow;
  if (throw_ball && !(spec.ball_speed > 0.0 && spec.ball_start > 0.0)) {
    throw std::invalid_argument("model-sim: ball_speed and ball_start must be positive");
  }

  ManifoldState<AvoidLayout> x = hover_start();
  ModelSimResult result;
  // p_h: the paper's excitation (0.5 m closer) for the hover case; otherwise the start itself.
  const Vec3 p_h = spec.scenario == ModelSimCase::kHoverDisplacement ? Vec3(x[Part::kP] - 0.5 * Vec3::UnitX())
                                                                     : Vec3(x[Part::kP]);
  result.goal = make_hover_goal<HoverTwoTargetsLayout>(p_h, x[Part::kG], x[Part::kR], kGravity);
  if (spec.scenario == ModelSimCase::kHoverRoll) {
    // Rolled by φ: body-frame vectors rotate by -φ about x.
    const Mat3 R = so3::Exp(Vec3(-spec.roll_deg * M_PI / 180.0, 0.0, 0.0));
    for (Part p : {Part::kP, Part::kG, Part::kR}) x[p] = R * x[p];
  }
  if (throw_ball) launch_ball(&x, spec);

  ImpcSettings settings = spec.settings ? *spec.settings : avoid ? ImpcSettings::paper_avoid() : ImpcSettings::paper_hover();
  if (spec.horizon > 0) settings.horizon = spec.horizon;
  result.settings = settings;
  Impc<HoverTwoTargetsLayout> hover(settings, result.goal);
  HoverGoal<AvoidLayout> avoid_goal;
  avoid_goal.x_h[Part::kP] = result.goal.x_h[Part::kP];
  avoid_goal.x_h[Part::kG] = result.goal.x_h[Part::kG];
  avoid_goal.x_h[Part::kR] = result.goal.x_h[Part::kR];
  Impc<AvoidLayout> avoider(settings, avoid_goal);

  const int steps = static_cast<int>(std::lround(spec.duration / spec.plant_dt));
  const int per_control = std::max(1, static_cast<int>(std::lround(settings.dt / spec.plant_dt)));
  result.samples.reserve(static_cast<std::size_t>(steps) + 1);
  Vec4 u = result.goal.u_h;
  ImpcResult last;
  for (int k = 0; k <= steps; ++k) {
    if (k % per_control == 0) {
      last = avoid ? avoider.solve(x) : hover.solve(restrict_to<HoverTwoTargetsLayout>(x));
      u = last.command;
    }
    ModelSimSample s;
    s.t = k * spec.plant_dt;
    s.x = x;
    s.u = u;
    s.position_error = (x[Part::kP] - p_h).norm();
    s.obstacle_distance = throw_ball ? x[Part::kPObs].norm() : 0.0;
    s.iterations = last.iterations;
    s.cost = last.cost;
    if (throw_ball) result.min_obstacle_distance = std::min(result.min_obstacle_distance, s.obstacle_distance);
    result.samples.push_back(s);
    x = Plant::step(x, body_input_from_command(u), spec.plant_dt);
  }
  return result;
}

void write_model_sim_csv(const ModelSimResult& result, std::ostream& out, int stride) {
  out << "t_s,p_x_m,p_y_m,p_z_m,v_x_mps,v_y_mps,v_z_mps,p_obs_x_m,p_obs_y_m,p_obs_z_m,"
         "g_x_mps2,g_y_mps2,g_z_mps2,r_x,r_y,r_z,position_error_m,obstacle_distance_m,"
         "w_x_radps,w_y_radps,w_z_radps,a_T_mps2,impc_iterations,impc_cost\n";
  char line[512];
  for (std::size_t i = 0; i < result.samples.size(); i += static_cast<std::size_t>(std::max(stride, 1))) {
    const auto& s = result.samples[i];
    const auto& x = s.x;
    std::snprintf(line, sizeof line,
                  "%.3f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.4f,%.4f,%.4f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.4f,"
                  "%.4f,%.4f,%.4f,%.4f,%d,%.4g\n",
                  s.t, x[Part::kP].x(), x[Part::kP].y(), x[Part::kP].z(), x[Part::kV].x(), x[Part::kV].y(),
                  x[Part::kV].z(), x[Part::kPObs].x(), x[Part::kPObs].y(), x[Part::kPObs].z(), x[Part::kG].x(),
                  x[Part::kG].y(), x[Part::kG].z(), x[Part::kR].x(), x[Part::kR].y(), x[Part::kR].z(),
                  s.position_error, s.obstacle_distance, s.u[0], s.u[1], s.u[2], s.u[3], s.iterations, s.cost);
    out << line;
  }
}

}  // namespace rvs::tools
