# Unit tests mirror src/ and engine/ by folder; scenario tests carry the `scenario` label.
add_library(rvs_test_support STATIC support/allocation_counter.cpp)
target_include_directories(rvs_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR})
target_link_libraries(rvs_test_support PUBLIC rvs_engine_core rvs_onboard)
rvs_target_defaults(rvs_test_support)

rvs_add_test(NAME manifold_test
  SOURCES manifold/so3_test.cpp manifold/s2_test.cpp manifold/state_test.cpp
  LIBS rvs_onboard rvs_test_support)
rvs_add_test(NAME model_test SOURCES model/robocentric_model_test.cpp LIBS rvs_onboard rvs_test_support)
rvs_add_test(NAME perception_test SOURCES perception/perception_test.cpp LIBS rvs_onboard rvs_test_support)
rvs_add_test(NAME box_qp_test SOURCES control/box_qp_test.cpp LIBS rvs_onboard rvs_test_support)
rvs_add_test(NAME ibvs_test SOURCES control/ibvs_test.cpp LIBS rvs_onboard rvs_test_support)

# Engine tests: one folder per subsystem.
foreach(sub assets collision world vehicle sensors render sim scenario)
  add_subdirectory(engine/${sub})
endforeach()
rvs_add_test(NAME estimation_test SOURCES estimation/iterated_ekf_test.cpp LIBS rvs_onboard rvs_test_support)
# Faults: divergence detection, onboard IMU sanity, the flight computer's responses.
rvs_add_test(NAME filter_health_test SOURCES estimation/filter_health_test.cpp LIBS rvs_onboard rvs_test_support)
rvs_add_test(NAME flight_computer_faults_test
  SOURCES flight_computer/imu_sanity_test.cpp flight_computer/flight_computer_faults_test.cpp
  LIBS rvs_onboard rvs_test_support)
rvs_add_test(NAME controller_handover_test SOURCES flight_computer/controller_handover_test.cpp LIBS rvs_onboard)
rvs_add_test(NAME level_hold_test SOURCES flight_computer/level_hold_test.cpp LIBS rvs_onboard)
rvs_add_test(NAME impc_test SOURCES control/impc_test.cpp control/condensing_test.cpp control/riccati_test.cpp LIBS rvs_model_sim rvs_test_support)
add_subdirectory(tools)
add_subdirectory(paper)

# Golden telemetry: the SHA-256 of telemetry.csv for six fixed (scenario, seed) pairs — camera,
# oracle, a fault, the IBVS law, a hover push, an operator-saved session. A behaviour change
# updates tests/golden/telemetry_sha256.txt in a commit that says why.
add_test(NAME golden.telemetry_hashes
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/golden/golden_telemetry.py $<TARGET_FILE:rvs>
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(golden.telemetry_hashes PROPERTIES LABELS scenario TIMEOUT 300)

# The layers (src/ never sees engine/; engine/ sees src/ only through src/interface/; files at
# most 600 lines): checked on the sources, with a self-test that each rule can fail.
add_test(NAME architecture.layers COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/architecture/check_layers.py ${PROJECT_SOURCE_DIR})
set_tests_properties(architecture.layers PROPERTIES LABELS unit TIMEOUT 60)

# Every shipped scenario (scripts/: paper experiments, faults, sweeps, the default) loads and its
# events fire without a mistake in a dry run: a sweep script is never run by the suite otherwise.
file(GLOB_RECURSE RVS_SHIPPED_SCRIPTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scripts/*.lua)
add_test(NAME scripts.check_all COMMAND $<TARGET_FILE:rvs> check ${RVS_SHIPPED_SCRIPTS})
set_tests_properties(scripts.check_all PROPERTIES LABELS unit TIMEOUT 120)

# The README's table of scenario keys is generated from the loader's key table (rvs check
# --schema-markdown) and must equal it; the message says how to refresh it. A self-test first
# shows that the comparison can fail.
add_test(NAME docs.scenario_keys
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/docs/scenario_keys_readme.py $<TARGET_FILE:rvs>
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(docs.scenario_keys PROPERTIES LABELS unit TIMEOUT 60)
