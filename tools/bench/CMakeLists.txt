# rvs_bench: Google Benchmark binary run by tools/bench (arguments pass through).
add_executable(rvs_bench
  box_qp_bench.cpp
)
target_link_libraries(rvs_bench PRIVATE rvs_onboard benchmark::benchmark_main)
rvs_target_defaults(rvs_bench)
