# tools/plot/rvs_plot.py on synthetic runs (python3 + Debian's python3-matplotlib; no C++ needed).
add_test(NAME plot_test COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/plot_test.py)
set_tests_properties(plot_test PROPERTIES LABELS unit TIMEOUT 300)

# rvs sweep: bookkeeping units and the command end to end (a few short oracle runs).
rvs_add_test(NAME sweep_test SOURCES sweep_test.cpp LIBS rvs_sweep LABELS scenario)
target_compile_definitions(sweep_test PRIVATE RVS_BINARY="$<TARGET_FILE:rvs>" RVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(sweep_test rvs)

# rvs view's recording and replay, headless (no window).
rvs_add_test(NAME operator_session_test SOURCES operator_session_test.cpp LIBS rvs_operator rvs_test_support LABELS scenario)

# rvs view's live plots (header only: the ring, the axes, the event marks and the numbers' texts;
# rvs_engine for the event and collision records' headers).
rvs_add_test(NAME live_plot_test SOURCES live_plot_test.cpp LIBS rvs_engine rvs_test_support LABELS unit)
target_include_directories(live_plot_test PRIVATE ${PROJECT_SOURCE_DIR}/tools/view)

# rvs view's camera: the chase pose and the operator's orbit and zoom from it (header only).
rvs_add_test(NAME view_camera_test SOURCES view_camera_test.cpp LIBS rvs_engine LABELS unit)
target_include_directories(view_camera_test PRIVATE ${PROJECT_SOURCE_DIR}/tools/view)

# rvs view's window under xvfb-run (label window; the session test skips, saying why, without
# xvfb-run): a scripted session, its screenshot, and the saved scenario replayed by rvs run.
find_package(nlohmann_json REQUIRED)
rvs_add_test(NAME view_window_test SOURCES view_window_test.cpp LIBS rvs_test_support nlohmann_json::nlohmann_json
  opencv_core opencv_imgcodecs LABELS window)
target_compile_definitions(view_window_test PRIVATE RVS_BINARY="$<TARGET_FILE:rvs>")
add_dependencies(view_window_test rvs)
