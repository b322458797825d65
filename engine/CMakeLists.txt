# rvs_engine: the simulator. Each subsystem folder adds its sources with target_sources().
# It talks to the onboard stack only through src/interface/.
# Debian's BulletConfig.cmake has relative include paths; pkg-config gets them right.
find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet)
find_package(assimp REQUIRED)
find_package(fcl REQUIRED)
find_package(nlohmann_json REQUIRED)
# The renderer: EGL without a window system, desktop GL through GLVND's libOpenGL.
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)

# Engine foundations with no third-party dependency (the run's random generator); the tests'
# sample generators use it too.
add_library(rvs_engine_core STATIC core/random.cpp)
target_include_directories(rvs_engine_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
rvs_target_defaults(rvs_engine_core)

add_library(rvs_engine STATIC)
target_include_directories(rvs_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(rvs_engine PUBLIC rvs_engine_core rvs_onboard PkgConfig::BULLET assimp::assimp fcl
  nlohmann_json::nlohmann_json)
target_link_libraries(rvs_engine PRIVATE OpenGL::OpenGL OpenGL::EGL opencv_videoio)
target_compile_definitions(rvs_engine PUBLIC RVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
rvs_target_defaults(rvs_engine)

# Subsystems, each adding its sources with target_sources().
foreach(sub assets collision world vehicle sensors render sim scenario)
  add_subdirectory(${sub})
endforeach()
