add_subdirectory(cli)
if(RVS_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
