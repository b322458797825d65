# tools/plot/rvs_plot.py on synthetic runs (python3 + Debian's python3-matplotlib; no C++ needed).
add_test(NAME plot_test COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/plot_test.py)
set_tests_properties(plot_test PROPERTIES LABELS unit TIMEOUT 300)
