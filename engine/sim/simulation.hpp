// The game loop: a fixed-step, multi-rate, deterministic simulation of one scenario. Physics and
// the flight controller's rate loop run at 1 kHz; the IMU at 400 Hz; the oracle camera at 40 Hz
// with its latency; the onboard iMPC at 50 Hz; telemetry at 100 Hz. All rates are integer tick
// counts (the IMU keeps its own 2.5 ms clock), so the same spec and seed replay exactly.
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "engine/sim/scenario_spec.hpp"

namespace rvs::engine {

struct ExpectationResult {
  std::string text;
  bool passed = false;
  double value = 0.0;
  double limit = 0.0;
};

struct CollisionRecord {
  double t = 0.0;          ///< s
  std::string object;      ///< "ball 0", "target 1", …
  Eigen::Vector3d world_p = Eigen::Vector3d::Zero();  ///< contact point on the drone (m, W)
};

struct RunSummary {
  std::string scenario, source;
  std::uint64_t seed = 0;
  bool passed = false;
  bool complete = false;
  double sim_time_s = 0.0, wall_time_s = 0.0, real_time_factor = 0.0;
  std::vector<CollisionRecord> collisions;
  double min_clearance_m = 0.0;
  std::vector<ExpectationResult> expectations;
  double solve_us_median = 0.0, solve_us_p99 = 0.0, solve_us_max = 0.0;
  std::size_t telemetry_rows = 0;
  double max_position_error_m = 0.0, final_position_error_m = 0.0;
  std::string telemetry_path, summary_path;
  std::string error;  ///< set when the run stopped on a scenario error (e.g. an impossible throw)
};

struct RunOptions {
  std::string out_dir = "runs/latest";  ///< telemetry.csv and summary.json go here
  bool realtime = false;                ///< pace to the wall clock
  double speed = 1.0;                   ///< with realtime: sim seconds per wall second
  const std::atomic<bool>* stop = nullptr;  ///< set (e.g. by SIGINT) to end the run early
  bool write_files = true;
};

class Simulation;

/// Runs the scenario to its end (or until *stop), writing telemetry as it goes and the summary at
/// the end. Throws std::invalid_argument / AssetError / std::runtime_error for bad specs, assets
/// or output paths — before any file is written where possible.
RunSummary run_scenario(const ScenarioSpec& spec, const RunOptions& options);

/// Writes summary.json.
void write_summary_json(const RunSummary& summary, const std::string& path);

}  // namespace rvs::engine
