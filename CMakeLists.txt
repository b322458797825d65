# rvs — robocentric visual servoing simulator.
# src/ is the onboard stack (library rvs_onboard); engine/ is the simulator (library rvs_engine);
# they meet only at the flight-computer interface (src/interface/).
cmake_minimum_required(VERSION 3.20)
project(rvs VERSION 0.1 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(RVS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(RVS_BUILD_BENCHMARKS "Build the Google Benchmark binaries" ON)
# clang only (tools/fuzz): coverage instrumentation for libFuzzer in every target, with the
# sanitizers; the scenario loader's harness is then built.
option(RVS_FUZZ "Build for libFuzzer (clang): sanitizers and coverage in every target" OFF)
if(RVS_FUZZ)
  set(RVS_SANITIZE ON)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(GTest REQUIRED)
# Perception (src/perception/) and the camera interface use OpenCV; the engine's episode video its
# videoio (FFmpeg backend, H.264), in a module loaded only when a video is written (engine/).
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc features2d videoio)
if(RVS_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# Warnings as errors on the project's own targets only (third-party headers are SYSTEM includes).
function(rvs_target_defaults target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Werror)
  if(RVS_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      # GCC 12's -Wmaybe-uninitialized misfires inside <regex> and <functional> under the sanitizers.
      target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized)
    endif()
  endif()
  if(RVS_FUZZ)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link)
  endif()
endfunction()

enable_testing()
include(GoogleTest)

# rvs_add_test(NAME name SOURCES a.cpp ... LIBS lib ... LABELS unit|scenario|slow ...)
function(rvs_add_test)
  cmake_parse_arguments(T "" "NAME" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  rvs_target_defaults(${T_NAME})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gtest_main)
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  gtest_discover_tests(${T_NAME}
    PROPERTIES LABELS "${T_LABELS}"
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(src)
add_subdirectory(engine)
add_subdirectory(tools)
add_subdirectory(tests)
