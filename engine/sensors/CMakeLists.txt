# engine/sensors: simulated sensors (IMU, depth noise; the RGB-D camera lives with the renderer).
target_sources(rvs_engine PRIVATE imu_model.cpp depth_noise.cpp rgbd_camera.cpp)
