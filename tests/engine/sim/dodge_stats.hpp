// The paper's episode 1 (7.4 m/s from the front) flown over six seeds with oracle perception. One
// dodge hinges on a few 20 ms solves, so single seeds flip with any numerical change; the claims
// about the dodge are made over the six.
#pragma once

#include <algorithm>
#include <cstdint>

#include "engine/sim/simulation.hpp"

namespace rvs::engine::dodge {

struct DodgeStats {
  int no_contact = 0, airborne = 0;
  double worst_clearance = 1e9;
};

/// The default scenario for 6 s with oracle perception, the given task and seed, nothing written.
inline RunSummary fly_oracle(Task task, std::uint64_t seed, bool with_throw = true) {
  ScenarioSpec spec;
  spec.perception = PerceptionMode::kOracle;
  spec.onboard.task = task;
  spec.seed = seed;
  spec.duration = 6.0;
  if (!with_throw) spec.throws.clear();
  RunOptions options;
  options.write_files = false;
  return run_scenario(spec, options);
}

inline DodgeStats fly_seeds(Task task) {
  DodgeStats stats;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const RunSummary s = fly_oracle(task, seed);
    stats.no_contact += s.collisions.empty();
    for (const auto& e : s.expectations) stats.airborne += e.text.rfind("altitude", 0) == 0 && e.passed;
    stats.worst_clearance = std::min(stats.worst_clearance, s.min_clearance_m);
  }
  return stats;
}

}  // namespace rvs::engine::dodge
