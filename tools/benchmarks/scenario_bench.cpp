// BM_ScenarioOracle / BM_ScenarioCamera: a 10 s oracle-perception hover run through the whole game loop (Bullet,
// plant, IMU, oracle camera, FCL, onboard EKF + iMPC), without file output. Reports the
// real-time factor as a counter.
#include <benchmark/benchmark.h>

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

void BM_ScenarioOracleAvoid(benchmark::State& state) {
  rvs::engine::ScenarioSpec spec;  // the default: a 7.4 m/s throw, N = 15 avoidance iMPC
  spec.perception = rvs::engine::PerceptionMode::kOracle;
  spec.duration = 10.0;
  rvs::engine::RunOptions options;
  options.write_files = false;
  for (auto _ : state) benchmark::DoNotOptimize(rvs::engine::run_scenario(spec, options).min_clearance_m);
  state.counters["sim_s_per_s"] = benchmark::Counter(10.0 * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ScenarioOracleAvoid)->Unit(benchmark::kMillisecond)->UseRealTime();

// The issue-4 bar: a 10 s avoidance run of the default scenario on rendered D455 frames (848 × 480,
// EGL), onboard blob detection, the filter and the N = 15 iMPC; real-time factor ≥ 10.
void BM_ScenarioCamera(benchmark::State& state) {
  rvs::engine::ScenarioSpec spec;  // camera perception is the default
  spec.duration = 10.0;
  rvs::engine::RunOptions options;
  options.write_files = false;
  double rtf = 0.0, render_ms = 0.0, perception_ms = 0.0;
  for (auto _ : state) {
    const auto summary = rvs::engine::run_scenario(spec, options);
    rtf = summary.real_time_factor;
    render_ms = summary.render_ms_median;
    perception_ms = summary.perception_ms_median;
  }
  state.counters["real_time_factor"] = rtf;
  state.counters["render_ms"] = render_ms;
  state.counters["perception_ms"] = perception_ms;
  state.counters["sim_s_per_s"] = benchmark::Counter(10.0 * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ScenarioCamera)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

}  // namespace
