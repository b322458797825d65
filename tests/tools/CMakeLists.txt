# tools/plot/rvs_plot.py on synthetic runs (python3 + Debian's python3-matplotlib; no C++ needed).
add_test(NAME plot_test COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/plot_test.py)
set_tests_properties(plot_test PROPERTIES LABELS unit TIMEOUT 300)

# rvs sweep: bookkeeping units and the command end to end (a few short oracle runs).
rvs_add_test(NAME sweep_test SOURCES sweep_test.cpp LIBS rvs_sweep LABELS scenario)
target_compile_definitions(sweep_test PRIVATE RVS_BINARY="$<TARGET_FILE:rvs>" RVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(sweep_test rvs)
