if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cli/rvs_main.cpp)  # TEMPORARY guard
  add_subdirectory(cli)
endif()
if(RVS_BUILD_BENCHMARKS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/box_qp_bench.cpp)
  add_subdirectory(bench)
endif()
