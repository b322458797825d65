# Tests of engine/sensors (fixed seeds; the IMU is also fed from the real Bullet world).
rvs_add_test(NAME imu_model_test SOURCES imu_model_test.cpp LIBS rvs_engine rvs_test_support
  LABELS unit)
rvs_add_test(NAME depth_noise_test SOURCES depth_noise_test.cpp LIBS rvs_engine LABELS unit)
rvs_add_test(NAME rgbd_camera_test SOURCES rgbd_camera_test.cpp LIBS rvs_engine)
