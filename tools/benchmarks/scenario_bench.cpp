// Whole runs through the game loop (Bullet, plant, IMU, camera or oracle, FCL, onboard EKF + iMPC),
// without file output: BM_ScenarioOracle a 10 s oracle hover, BM_ScenarioOracleAvoid and
// BM_ScenarioCamera scripts/default.lua as shipped. Each reports the real-time factor.
#include <benchmark/benchmark.h>

#include <string>

#include "engine/scenario/scenario_script.hpp"
#include "engine/sim/simulation.hpp"

namespace {

void BM_ScenarioOracle(benchmark::State& state) {
  rvs::engine::ScenarioSpec spec;
  spec.name = "bench-hover";
  spec.perception = rvs::engine::PerceptionMode::kOracle;
  spec.onboard.task = rvs::Task::kHoverTwoTargets;
  spec.throws.clear();
  spec.duration = 10.0;
  rvs::engine::RunOptions options;
  options.write_files = false;
  double rtf = 0.0;
  for (auto _ : state) {
    const auto summary = rvs::engine::run_scenario(spec, options);
    benchmark::DoNotOptimize(summary.min_clearance_m);
    rtf = summary.real_time_factor;
  }
  state.counters["real_time_factor"] = rtf;
  state.counters["sim_s_per_s"] = benchmark::Counter(10.0 * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ScenarioOracle)->Unit(benchmark::kMillisecond)->UseRealTime();

// scripts/default.lua as shipped (its throw at 3 s, the default avoidance controller, 8 s), loaded
// afresh for each run as `rvs run` loads it, without file output; `--perception oracle` for the
// oracle variant. The counters are the run's own real-time factor and, for the camera, the medians
// of its render and perception times.
struct DefaultRun {
  rvs::engine::RunSummary summary;
  double duration = 0.0;
};

DefaultRun run_default_lua(bool oracle) {
  rvs::engine::ScenarioLoadOptions load;
  load.seed = 1;
  auto script = rvs::engine::ScenarioScriptLua::load_file(std::string(RVS_SOURCE_DIR) + "/scripts/default.lua", load);
  if (oracle) script->spec().perception = rvs::engine::PerceptionMode::kOracle;  // as --perception oracle
  rvs::engine::RunOptions options;
  options.write_files = false;
  options.script = script.get();
  DefaultRun run;
  run.duration = script->spec().duration;
  run.summary = rvs::engine::run_scenario(script->spec(), options);
  return run;
}

void BM_ScenarioOracleAvoid(benchmark::State& state) {
  double rtf = 0.0, simulated = 0.0;
  for (auto _ : state) {
    const DefaultRun run = run_default_lua(true);
    benchmark::DoNotOptimize(run.summary.min_clearance_m);
    rtf = run.summary.real_time_factor;
    simulated += run.duration;
  }
  state.counters["real_time_factor"] = rtf;
  state.counters["sim_s_per_s"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ScenarioOracleAvoid)->Unit(benchmark::kMillisecond)->UseRealTime();

// The camera run: rendered D455 frames (848 × 480, EGL), onboard blob detection, the filter and the
// avoidance iMPC (N = 20).
void BM_ScenarioCamera(benchmark::State& state) {
  double rtf = 0.0, render_ms = 0.0, perception_ms = 0.0, simulated = 0.0;
  for (auto _ : state) {
    const DefaultRun run = run_default_lua(false);
    rtf = run.summary.real_time_factor;
    render_ms = run.summary.render_ms_median;
    perception_ms = run.summary.perception_ms_median;
    simulated += run.duration;
  }
  state.counters["real_time_factor"] = rtf;
  state.counters["render_ms"] = render_ms;
  state.counters["perception_ms"] = perception_ms;
  state.counters["sim_s_per_s"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ScenarioCamera)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

}  // namespace
