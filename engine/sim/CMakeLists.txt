target_sources(rvs_engine PRIVATE
  ballistics.cpp
  episode_video.cpp
  oracle_camera.cpp
  expectations.cpp
  simulation.cpp
  summary_json.cpp
  telemetry.cpp
  throw_threat.cpp
)
