# rvs_bench: the Google Benchmark binary that tools/bench builds and runs (arguments pass through).
add_executable(rvs_bench
  box_qp_bench.cpp
  onboard_bench.cpp
  perception_bench.cpp
  render_bench.cpp
  scenario_bench.cpp
)
# rvs_model_sim: the closed loops whose states the onboard benchmarks replay; rvs_engine: the game
# loop for BM_ScenarioOracle.
target_link_libraries(rvs_bench PRIVATE rvs_onboard rvs_model_sim rvs_engine benchmark::benchmark_main)
rvs_target_defaults(rvs_bench)
