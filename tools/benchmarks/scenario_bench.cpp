// BM_ScenarioOracle: a 10 s oracle-perception hover run through the whole game loop (Bullet,
// plant, IMU, oracle camera, FCL, onboard EKF + iMPC), without file output. Reports the
// real-time factor as a counter.
#include <benchmark/benchmark.h>

#include "engine/sim/simulation.hpp"

namespace {

void BM_ScenarioOracle(benchmark::State& state) {
  rvs::engine::ScenarioSpec spec;
  spec.name = "bench-hover";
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

void BM_ScenarioOracleAvoid(benchmark::State& state) {
  rvs::engine::ScenarioSpec spec;  // the default: a 7.4 m/s throw, N = 15 avoidance iMPC
  spec.duration = 10.0;
  rvs::engine::RunOptions options;
  options.write_files = false;
  for (auto _ : state) benchmark::DoNotOptimize(rvs::engine::run_scenario(spec, options).min_clearance_m);
  state.counters["sim_s_per_s"] = benchmark::Counter(10.0 * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ScenarioOracleAvoid)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
