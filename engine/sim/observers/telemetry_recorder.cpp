// Observer: the telemetry row of a tick. The columns are declared once: one table of column
// groups, each its names (with units) and the code that writes them from the tick's view.
#include <algorithm>
#include <array>
#include <cmath>

#include "engine/sim/game_loop.hpp"
#include "engine/sim/telemetry.hpp"

namespace rvs::engine {
namespace {

using Write = void (*)(const TickView&, double*);
struct ColumnGroup {
  std::vector<const char*> names;
  Write write;
};

void write3(const Eigen::Vector3d& v, double* out) {
  out[0] = v.x();
  out[1] = v.y();
  out[2] = v.z();
}

void write_parts(const RobocentricState& x, double* out) {
  int k = 0;
  for (const Eigen::Vector3d* part : {&x.p, &x.v, &x.g, &x.r, &x.p_obs}) write3(*part, out + 3 * k++);
}

// A distance that is infinite until there is something to measure it to: no value until then.
double measured_or_none(double v) { return std::isfinite(v) ? v : no_value(); }

const Eigen::Vector3d kNoVector = Eigen::Vector3d::Constant(no_value());

RobocentricState with_p_obs(RobocentricState x, const Eigen::Vector3d& p_obs) {
  x.p_obs = p_obs;
  return x;
}

const std::vector<ColumnGroup>& column_table() {
  static const std::vector<ColumnGroup> table = {
      {{"t_s"}, [](const TickView& v, double* o) { o[0] = v.t; }},
      {{"world_x_m", "world_y_m", "world_z_m"}, [](const TickView& v, double* o) { write3(v.quadrotor.world_T_body.translation(), o); }},
      {{"world_vx_mps", "world_vy_mps", "world_vz_mps"}, [](const TickView& v, double* o) { write3(v.quadrotor.world_v, o); }},
      {{"qw", "qx", "qy", "qz"},
       [](const TickView& v, double* o) {
         const Eigen::Quaterniond q(Eigen::Matrix3d(v.quadrotor.world_T_body.linear()));
         o[0] = q.w(), o[1] = q.x(), o[2] = q.y(), o[3] = q.z();
       }},
      {{"body_rate_x_radps", "body_rate_y_radps", "body_rate_z_radps"}, [](const TickView& v, double* o) { write3(v.quadrotor.body_rate, o); }},
      {{"true_p_x_m", "true_p_y_m", "true_p_z_m", "true_v_x_mps", "true_v_y_mps", "true_v_z_mps", "true_g_x_mps2", "true_g_y_mps2",
        "true_g_z_mps2", "true_r_x", "true_r_y", "true_r_z", "true_p_obs_x_m", "true_p_obs_y_m", "true_p_obs_z_m"},
       [](const TickView& v, double* o) { write_parts(v.truth, o); }},
      {{"est_p_x_m", "est_p_y_m", "est_p_z_m", "est_v_x_mps", "est_v_y_mps", "est_v_z_mps", "est_g_x_mps2", "est_g_y_mps2",
        "est_g_z_mps2", "est_r_x", "est_r_y", "est_r_z", "est_p_obs_x_m", "est_p_obs_y_m", "est_p_obs_z_m"},
       [](const TickView& v, double* o) {
         // Without a tracked ball the filter parks p_obs far ahead (kParkedObstacle): not an estimate.
         write_parts(v.onboard->obstacle_tracked ? v.onboard->estimate : with_p_obs(v.onboard->estimate, kNoVector), o);
       }},
      {{"est_cov_trace"}, [](const TickView& v, double* o) { o[0] = v.onboard->covariance_trace; }},
      {{"cmd_rate_x_radps", "cmd_rate_y_radps", "cmd_rate_z_radps", "cmd_thrust_mps2"},
       [](const TickView& v, double* o) {
         write3(v.command.body_rate, o);
         o[3] = v.command.thrust_acc;
       }},
      {{"motor_0_N", "motor_1_N", "motor_2_N", "motor_3_N"}, [](const TickView& v, double* o) { std::copy(v.motors.begin(), v.motors.end(), o); }},
      {{"true_position_error_m", "true_direction_error_rad", "clearance_m", "min_clearance_m"},
       [](const TickView& v, double* o) {
         o[0] = v.position_error, o[1] = v.direction_error, o[2] = measured_or_none(v.clearance);
         o[3] = measured_or_none(v.min_clearance);
       }},
      {{"impc_iterations", "impc_qp_iterations", "impc_cost", "obstacle_tracked"},
       [](const TickView& v, double* o) {
         o[0] = v.onboard->solver_iterations, o[1] = v.onboard->qp_iterations, o[2] = v.onboard->solver_cost;
         o[3] = v.onboard->obstacle_tracked ? 1.0 : 0.0;
       }},
      {{"p_h_x_m", "p_h_y_m", "p_h_z_m"}, [](const TickView& v, double* o) { write3(v.onboard->p_h, o); }},
      // What the last delivered frame showed (camera or oracle): targets measured, obstacle measured.
      {{"targets_seen", "obstacle_seen"},
       [](const TickView& v, double* o) {
         int targets = 0, obstacle = 0;
         const auto& seen = v.onboard->last_observations;
         for (int i = 0; i < seen.count; ++i) {
           targets += seen.observations[i].id >= 0 && seen.observations[i].id < kMaxTargets;
           obstacle += seen.observations[i].id == kObstacleId;
         }
         o[0] = targets, o[1] = obstacle;
       }},
      // Faults: the onboard mode (OnboardMode: 0 nominal, 1 prediction-only, 2 degraded IMU, 3
      // re-initialising, 4 acquiring), filter re-initialisations and replaced IMU samples so far, the
      // windowed mean NIS / dof, and whether an IMU freeze / depth holes are in force.
      {{"onboard_mode", "filter_resets", "imu_rejected", "mean_nis", "imu_frozen", "depth_holes"},
       [](const TickView& v, double* o) {
         const OnboardView& f = *v.onboard;
         o[0] = static_cast<int>(f.mode), o[1] = f.filter_resets, o[2] = f.imu_rejected.total(), o[3] = f.mean_nis;
         o[4] = v.imu_frozen ? 1.0 : 0.0, o[5] = v.depth_holes ? 1.0 : 0.0;
       }},
      // Avoid task: 1 while the avoidance iMPC flies (hover before the first ball, every dodge), 0
      // while the hover recovery flies the return after a dodge (FlightComputerSettings::recovery).
      {{"avoidance_engaged"}, [](const TickView& v, double* o) { o[0] = v.onboard->avoidance_engaged ? 1.0 : 0.0; }},
  };
  return table;
}

}  // namespace

const std::vector<std::string>& telemetry_columns() {
  static const std::vector<std::string> columns = [] {
    std::vector<std::string> names;
    for (const ColumnGroup& g : column_table()) names.insert(names.end(), g.names.begin(), g.names.end());
    return names;
  }();
  return columns;
}

TickView GameLoop::tick_view() const {
  TickView v;
  v.t = time();
  v.quadrotor = world_.quadrotor_state();
  v.truth = true_state();
  // Before the first throw (or once its ball has left the world) there is no obstacle to see.
  BallState ball;
  if (thrown_.empty() || !world_.ball_state(thrown_.back(), &ball)) v.truth.p_obs = kNoVector;
  v.onboard = &onboard_->view();
  v.command = plant_.command();
  v.motors = plant_.motor_thrusts();
  v.position_error = true_position_error();
  v.direction_error = true_direction_error();
  v.clearance = clearance();
  v.min_clearance = collision_.min_clearance();
  v.imu_frozen = time() < imu_frozen_until_;
  v.depth_holes = depth_holes_active();
  return v;
}

void GameLoop::telemetry_row(std::vector<double>* row) const {
  row->resize(telemetry_columns().size());
  const TickView view = tick_view();
  double* out = row->data();
  for (const ColumnGroup& g : column_table()) {
    g.write(view, out);
    out += g.names.size();
  }
}

}  // namespace rvs::engine
