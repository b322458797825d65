target_sources(rvs_engine PRIVATE
  ballistics.cpp
  oracle_camera.cpp
  simulation.cpp
  telemetry.cpp
)
