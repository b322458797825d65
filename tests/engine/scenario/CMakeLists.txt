# Lua scenarios: the DSL, the sandbox, the broken-script corpus (bad/), runs end to end (good/).
rvs_add_test(NAME scenario_script_test SOURCES scenario_script_test.cpp LIBS rvs_engine)
# The declarations' key table: the keys and units the loader takes, rvs check --print, the README's table.
rvs_add_test(NAME scenario_keys_test SOURCES scenario_keys_test.cpp LIBS rvs_engine)

# The command line through the built binary: exit codes, rvs check, rvs test --junit.
rvs_add_test(NAME rvs_cli_test SOURCES rvs_cli_test.cpp)
target_compile_definitions(rvs_cli_test PRIVATE RVS_BINARY="$<TARGET_FILE:rvs>" RVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(rvs_cli_test rvs)
target_include_directories(rvs_cli_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)

# Hostile and absurd input (hostile/*.lua and command lines) through the built binary: refused
# with exit 2 in time, never a crash or a hang.
rvs_add_test(NAME rvs_hostile_test SOURCES rvs_hostile_test.cpp LABELS scenario)
target_compile_definitions(rvs_hostile_test PRIVATE RVS_BINARY="$<TARGET_FILE:rvs>" RVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(rvs_hostile_test rvs)
target_include_directories(rvs_hostile_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)

# Every scripts/**/*.lua is a scenario test: `rvs run FILE` must exit 0. Named by its path:
# scripts/paper/push_lateral.lua → script.paper.push_lateral.
file(GLOB_RECURSE rvs_scripts CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scripts/*.lua)
list(FILTER rvs_scripts EXCLUDE REGEX "/scripts/paper/")  # tests/paper/ registers these, with their labels
# Sweep scenarios draw their parameters per seed and are judged by success rate (rvs sweep), not by
# one run; tests/tools/ sweeps one of them.
list(FILTER rvs_scripts EXCLUDE REGEX "/scripts/sweeps/")
foreach(script ${rvs_scripts})
  file(RELATIVE_PATH relative ${PROJECT_SOURCE_DIR}/scripts ${script})
  string(REGEX REPLACE "\\.lua$" "" name ${relative})
  string(REPLACE "/" "." name ${name})
  add_test(NAME script.${name}
    COMMAND rvs run ${script} --out ${CMAKE_BINARY_DIR}/scenario_runs/${name} --no-video
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(script.${name} PROPERTIES LABELS scenario)
endforeach()

# libFuzzer harness for the loader: built with -DRVS_FUZZ=ON under clang (tools/fuzz builds and
# runs it); not part of the test run. What it finds goes to hostile/ as a regression script.
if(RVS_FUZZ)
  add_executable(scenario_loader_fuzz scenario_loader_fuzz.cpp)
  rvs_target_defaults(scenario_loader_fuzz)
  target_link_options(scenario_loader_fuzz PRIVATE -fsanitize=fuzzer)
  target_link_libraries(scenario_loader_fuzz PRIVATE rvs_engine)
endif()
