# Tests of engine/vehicle: motors, mixer, rate loop, and the plant flying in the Bullet world.
rvs_add_test(NAME vehicle_test
  SOURCES motor_model_test.cpp mixer_test.cpp rate_controller_test.cpp quadrotor_plant_test.cpp
  LIBS rvs_engine rvs_test_support
  LABELS unit)
