rvs_add_test(NAME simulation_test SOURCES simulation_test.cpp LIBS rvs_engine LABELS scenario)
