// Allocations over a quiet second of the default scenario: after the goal is set and the filter has
// converged, before the throw (a throw spawns a Bullet body and registers a ball with FCL, which
// allocates once per throw).
#pragma once

#include <cstddef>

#include "engine/sim/simulation.hpp"
#include "support/allocation_counter.hpp"

namespace rvs::engine::quiet {

inline std::size_t allocations_in_a_quiet_second(PerceptionMode perception) {
  ScenarioSpec spec;
  spec.perception = perception;
  spec.throws[0].t = 5.0;
  RunOptions options;
  options.write_files = false;
  LiveRun run(spec, options);
  run.step_ticks(1500);
  const rvs::testing::AllocationScope scope;
  run.step_ticks(1000);
  return scope.allocations();
}

}  // namespace rvs::engine::quiet
