# The rvs command line (tools/rvs runs it, building first when needed).
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)

# Closed loops of the controller on the model alone; also used by the controller tests.
add_library(rvs_model_sim STATIC model_sim.cpp)
target_include_directories(rvs_model_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rvs_model_sim PUBLIC rvs_onboard)
rvs_target_defaults(rvs_model_sim)

# Monte-Carlo sweep bookkeeping (seeds, shards, JSON lines, Wilson interval).
add_library(rvs_sweep STATIC sweep.cpp)
target_include_directories(rvs_sweep PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rvs_sweep PUBLIC rvs_engine_core nlohmann_json::nlohmann_json)
rvs_target_defaults(rvs_sweep)

add_executable(rvs rvs_main.cpp child_pool.cpp huge_page_malloc.cpp scenario_tests.cpp)
target_link_libraries(rvs PRIVATE rvs_model_sim rvs_sweep rvs_engine rvs_view CLI11::CLI11)
rvs_target_defaults(rvs)
