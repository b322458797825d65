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
target_link_libraries(rvs_engine PRIVATE OpenGL::OpenGL OpenGL::EGL ${CMAKE_DL_LIBS})
target_compile_definitions(rvs_engine PUBLIC RVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
rvs_target_defaults(rvs_engine)

# The episode video's H.264 encoder: OpenCV's videoio and its dependency tree in a module that
# open_video_encoder() loads on first use, so that processes without video never load them.
add_library(rvs_video_encoder MODULE sim/video_encoder_module.cpp)
target_include_directories(rvs_video_encoder PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_include_directories(rvs_video_encoder SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(rvs_video_encoder PRIVATE opencv_core opencv_videoio)
rvs_target_defaults(rvs_video_encoder)
add_dependencies(rvs_engine rvs_video_encoder)
set_source_files_properties(sim/video_encoder.cpp PROPERTIES
  COMPILE_DEFINITIONS "RVS_VIDEO_ENCODER_MODULE=\"$<TARGET_FILE:rvs_video_encoder>\"")

# Subsystems, each adding its sources with target_sources().
foreach(sub assets collision world vehicle sensors render sim scenario)
  add_subdirectory(${sub})
endforeach()
