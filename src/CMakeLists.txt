# rvs_onboard: the stack that would fly on the drone. Eigen, and OpenCV for the camera frames and
# perception.
# Never includes engine/; sees the world only through src/interface/.
add_library(rvs_onboard
  manifold/so3.cpp
  manifold/s2.cpp
  estimation/iterated_ekf.cpp
  estimation/filter_health.cpp
  control/box_qp.cpp
  control/impc.cpp
  control/impc_costs.cpp
  control/ibvs.cpp
  perception/blob_detector.cpp
  perception/target_tracker.cpp
  flight_computer/flight_computer.cpp
  flight_computer/flight_computer_settings.cpp
  flight_computer/gyro_history.cpp
  flight_computer/controller_presets.cpp
  flight_computer/imu_sanity.cpp
)
target_include_directories(rvs_onboard PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rvs_onboard PUBLIC Eigen3::Eigen opencv_core opencv_imgproc opencv_features2d)
target_include_directories(rvs_onboard SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
rvs_target_defaults(rvs_onboard)
