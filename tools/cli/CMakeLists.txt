# The rvs command line (tools/rvs runs it, building first when needed).
find_package(CLI11 REQUIRED)
add_executable(rvs rvs_main.cpp model_sim.cpp)
target_link_libraries(rvs PRIVATE rvs_onboard CLI11::CLI11)
rvs_target_defaults(rvs)
