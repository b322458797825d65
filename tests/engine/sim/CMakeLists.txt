rvs_add_test(NAME simulation_test SOURCES simulation_test.cpp LIBS rvs_engine rvs_test_support LABELS scenario)
rvs_add_test(NAME camera_loop_test SOURCES camera_loop_test.cpp LIBS rvs_engine rvs_test_support LABELS scenario)
rvs_add_test(NAME episode_video_test SOURCES episode_video_test.cpp LIBS rvs_engine LABELS scenario)
rvs_add_test(NAME fault_injection_test SOURCES fault_injection_test.cpp LIBS rvs_engine rvs_test_support LABELS scenario)
