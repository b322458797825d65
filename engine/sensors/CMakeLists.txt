# engine/sensors: simulated sensors (IMU; the RGB-D camera lives with the renderer).
target_sources(rvs_engine PRIVATE imu_model.cpp)
