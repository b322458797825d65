// The verdict: what a run recorded for its expectations, and the evaluation of every expect{}
// clause against it. A clause that had nothing to measure fails and says why — the goal was never
// set, its window lies past the end of the run, the event it names never happened, no ball was
// thrown — so a green verdict always means something was checked and held.
#pragma once

#include <Eigen/Core>
#include <utility>
#include <vector>

#include "engine/sim/run_summary.hpp"
#include "engine/sim/scenario_spec.hpp"

namespace rvs::engine {

/// What the game loop records for the expectations while it steps (reserved at the start: nothing
/// is allocated per tick).
struct ExpectationRecord {
  /// (s, m): the true position error at the telemetry rate, from the goal being set on (before it
  /// there is no goal to measure against).
  std::vector<std::pair<double, double>> position_error;
  std::vector<double> direction_error;  ///< rad, ‖r ⊟ r_h‖ at the times of position_error
  std::vector<Eigen::Vector3d> world_position;  ///< m, W, at the times of position_error
  std::vector<double> speed;                    ///< m/s, ‖v‖ in W, at the times of position_error
  /// (s, m): ‖p̂ − p‖ at each command while the filter is initialised and the goal set.
  std::vector<std::pair<double, double>> estimate_error;
  double goal_time = -1.0;        ///< s, when the flight computer set its goal (< 0: never)
  double last_event_end = -1.0;   ///< s, when the last event ended (< 0: none)
  double min_altitude = 1e9;      ///< m above the ground, the whole run
  double end_time = 0.0;          ///< s, where the run ended
};

/// Appends one ExpectationResult per expectation to summary->expectations and sets
/// summary->passed and summary->checks_nothing. Uses the summary's collisions, clearance, events,
/// throws, faults and solve times, so those are filled in first. An expect{} that refers to an
/// event that never happened also sets summary->error (a script error, not a failed run).
void evaluate_expectations(const ExpectationSpec& spec, const ExpectationRecord& record, RunSummary* summary);

}  // namespace rvs::engine
