// summary.json: one JSON object per run, written from the RunSummary (see run_summary.hpp).
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "engine/sim/run_explanation.hpp"
#include "engine/sim/run_summary.hpp"

namespace rvs::engine {
namespace {

nlohmann::ordered_json vec4_json(const Vec4& v) { return nlohmann::ordered_json{v[0], v[1], v[2], v[3]}; }

nlohmann::ordered_json mpc_json(const ImpcSettings& m) {
  auto weights = [](const TaskWeights& w) {
    return nlohmann::ordered_json{{"p", {w.p.x(), w.p.y(), w.p.z()}}, {"v", {w.v.x(), w.v.y(), w.v.z()}},
                                  {"g", {w.g.x(), w.g.y()}}, {"r_heading_tilt", {w.r.x(), w.r.y()}}};
  };
  nlohmann::ordered_json j = {{"N", m.horizon}, {"N_iter", m.max_iterations}, {"dt_s", m.dt}};
  j["terminal"] = m.terminal == ImpcSettings::Terminal::kLqr ? "lqr" : "weights";
  if (m.terminal == ImpcSettings::Terminal::kLqr) j["lqr_horizon_s"] = m.lqr_horizon;
  j["Q"] = weights(m.Q);
  if (m.terminal == ImpcSettings::Terminal::kWeights) j["P_N"] = weights(m.P_N);
  j["R"] = vec4_json(m.R);
  j["u_min"] = vec4_json(m.u_min);
  j["u_max"] = vec4_json(m.u_max);
  j["safe_distance_m"] = m.safe_distance;
  j["obstacle_weight"] = m.obstacle_weight;
  j["reference"] = m.reference == ImpcSettings::Reference::kRollout ? "rollout" : "hover-point";
  j["R_change"] = vec4_json(m.R_change);
  j["step_damping"] = vec4_json(m.step_damping);
  j["climb_start"] = m.climb_start;
  j["dive_limit_m"] = m.dive_limit;
  j["dive_weight"] = m.dive_weight;
  j["dive_brake_mps2"] = m.dive_brake;
  j["tilt_limit_rad"] = m.tilt_limit;
  j["tilt_weight"] = m.tilt_weight;
  j["miss_distance_m"] = m.miss_distance;
  j["miss_weight"] = m.miss_weight;
  j["miss_model"] = to_string(m.miss_model);
  j["miss_at"] = to_string(m.miss_at);
  j["actuation_delay_s"] = m.actuation_delay;
  return j;
}

nlohmann::ordered_json controller_settings_json(const RunSummary& s) {
  nlohmann::ordered_json j = {{"preset", s.controller_preset}, {"task_mpc", mpc_json(s.task_mpc)}};
  if (!s.recovery.empty()) {
    j["recovery"] = s.recovery;
    if (s.recovery == "hover") j["recovery_mpc"] = mpc_json(s.recovery_mpc);
  }
  return j;
}

// summary.json "faults": what was injected, then how the onboard stack responded.
nlohmann::ordered_json faults_json(const FaultReport& f) {
  nlohmann::ordered_json j;
  j["frames_dropped"] = f.frames_dropped;
  j["frames_processed"] = f.frames_processed;
  j["measurements_rejected"] = f.measurements_rejected;
  j["injected"] = {{"imu_spikes", f.imu_spikes}, {"imu_saturated_samples", f.imu_saturated},
                   {"imu_frozen_samples", f.imu_frozen}, {"depth_hole_frames", f.depth_hole_frames}};
  const ImuSanityCounts& r = f.imu_rejected;
  j["imu_rejected"] = {{"total", r.total()}, {"non_finite", r.non_finite}, {"saturated", r.saturated},
                       {"spikes", r.spikes}, {"frozen", r.frozen}, {"replaced_by_command", r.replaced_by_command}};
  j["filter_resets"] = f.filter_reset_count;
  j["filter_reset_events"] = nlohmann::json::array();
  for (const auto& e : f.filter_resets) {
    nlohmann::ordered_json x = {{"t", e.t}, {"reason", e.reason}};
    if (e.recovered_after >= 0.0) x["recovered_after_s"] = e.recovered_after;
    else x["recovered_after_s"] = nullptr;
    j["filter_reset_events"].push_back(x);
  }
  j["time_in_mode_s"] = {{"prediction_only", f.prediction_only_s}, {"degraded_imu", f.degraded_imu_s},
                         {"reinitialising", f.reinitialising_s}};
  j["max_mean_nis"] = f.max_mean_nis;
  j["max_estimate_error_m"] = f.max_estimate_error_m;
  const Vec4& m = f.max_abs_command;
  j["commands"] = {{"count", f.commands}, {"non_finite", f.commands_non_finite}, {"out_of_bounds", f.commands_out_of_bounds},
                   {"repaired_onboard", f.commands_repaired}, {"max_abs", {m[0], m[1], m[2], m[3]}}};
  return j;
}

nlohmann::ordered_json stats_json(const RunSummary::SolveStats& st) {
  return nlohmann::ordered_json{{"solves", st.solves}, {"median", st.median}, {"p99", st.p99}, {"max", st.max}};
}

}  // namespace

std::string verdict_word(const RunSummary& s) {
  if (!s.error.empty()) return "ERROR";
  if (!s.complete) return "INTERRUPTED";
  if (s.checks_nothing) return "CHECKS NOTHING";
  return s.passed ? "PASSED" : "FAILED";
}

void write_summary_json(const RunSummary& s, const std::string& path) {
  nlohmann::ordered_json j;
  j["scenario"] = s.scenario;
  j["source"] = s.source;
  j["seed"] = s.seed;
  j["passed"] = s.passed;
  j["verdict"] = verdict_word(s);
  j["complete"] = s.complete;
  if (s.checks_nothing) j["checks_nothing"] = true;
  j["sim_time_s"] = s.sim_time_s;
  j["wall_time_s"] = s.wall_time_s;
  j["real_time_factor"] = s.real_time_factor;
  j["collisions"] = nlohmann::json::array();
  for (const auto& c : s.collisions) {
    j["collisions"].push_back({{"t", c.t}, {"object", c.object}, {"world_p_m", {c.world_p.x(), c.world_p.y(), c.world_p.z()}}});
  }
  j["min_clearance_m"] = s.min_clearance_m;
  j["max_position_error_m"] = s.max_position_error_m;
  j["final_position_error_m"] = s.final_position_error_m;
  j["expectations"] = nlohmann::json::array();
  for (const auto& e : s.expectations) {
    nlohmann::ordered_json x = {{"text", e.text}, {"passed", e.passed}, {"value", e.value}, {"limit", e.limit}};
    if (!e.where.empty()) x["where"] = e.where;
    j["expectations"].push_back(x);
  }
  j["events"] = nlohmann::json::array();
  for (const auto& e : s.events) {
    j["events"].push_back({{"index", e.index}, {"kind", e.kind}, {"name", e.name}, {"t", e.t}, {"t_end", e.t_end}});
  }
  j["throws"] = nlohmann::json::array();
  for (const auto& t : s.throws) {
    j["throws"].push_back({{"event", t.event}, {"name", t.name}, {"time_s", t.t}, {"speed_mps", t.speed_mps},
                           {"undisturbed_miss_m", t.undisturbed_miss_m},
                           {"seen", t.first_seen_t < 0.0 ? nlohmann::json(nullptr)
                                                        : nlohmann::json{{"t", t.first_seen_t}, {"distance_m", t.first_seen_distance_m}}},
                           {"tracked", t.tracked_t < 0.0 ? nlohmann::json(nullptr)
                                                        : nlohmann::json{{"t", t.tracked_t}, {"distance_m", t.tracked_distance_m}}},
                           {"in_view_t", t.in_view_t < 0.0 ? nlohmann::json(nullptr) : nlohmann::json(t.in_view_t)},
                           {"in_view_closing_s", t.in_view_closing_s},
                           {"launch_deg", {{"azimuth", t.launch_azimuth_deg}, {"elevation", t.launch_elevation_deg}}},
                           {"dodge", {{"peak_m", t.dodge_world_m.norm()}, {"direction", t.dodge_direction},
                                      {"world_m", {t.dodge_world_m.x(), t.dodge_world_m.y(), t.dodge_world_m.z()}},
                                      {"body_m", {t.dodge_body_m.x(), t.dodge_body_m.y(), t.dodge_body_m.z()}},
                                      {"window_s", ThrowRecord::kDodgeWindow}}}});
  }
  j["explanation"] = explain_run(s);
  j["impc_solve_us"] = stats_json(s.solve_us);
  if (s.solve_us_avoidance.solves + s.solve_us_recovery.solves > 0) {
    j["impc_solve_us"]["by_controller"] = {{"avoidance", stats_json(s.solve_us_avoidance)}, {"recovery", stats_json(s.solve_us_recovery)}};
  }
  if (s.ibvs_us.solves > 0) j["ibvs_command_us"] = stats_json(s.ibvs_us);
  j["control_period_ms"] = s.control_period_ms;
  j["deadline_misses"] = s.deadline_misses;
  j["task"] = s.task;
  j["controller"] = s.controller;
  j["controller_settings"] = controller_settings_json(s);
  j["parameters"] = nlohmann::ordered_json::object();
  for (const auto& [name, value] : s.parameters) j["parameters"][name] = value;
  j["targets"] = nlohmann::json::array();
  for (const auto& p : s.targets) j["targets"].push_back({p.x(), p.y(), p.z()});
  j["limits"] = {{"u_min", vec4_json(s.u_min)}, {"u_max", vec4_json(s.u_max)}};
  if (s.safe_distance_m > 0.0) j["limits"]["safe_distance_m"] = s.safe_distance_m;
  j["perception"] = s.perception;
  j["faults"] = faults_json(s.faults);
  if (!s.video_path.empty()) j["video"] = {{"path", s.video_path}, {"frames", s.video_frames}};
  if (s.perception == "camera") {
    j["camera"] = {{"platform", s.camera_platform}, {"render_ms_median", s.render_ms_median},
                   {"perception_ms_median", s.perception_ms_median}};
  }
  j["telemetry_rows"] = s.telemetry_rows;
  if (!s.error.empty()) j["error"] = s.error;
  if (s.internal_error) j["internal_error"] = true;
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write '" + path + "'");
  // Names and paths come from the user: bytes that are not UTF-8 become U+FFFD instead of an
  // exception from the writer.
  out << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
}

}  // namespace rvs::engine
