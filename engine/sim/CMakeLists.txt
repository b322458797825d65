target_sources(rvs_engine PRIVATE
  ballistics.cpp
  episode_video.cpp
  oracle_camera.cpp
  simulation.cpp
  telemetry.cpp
)
