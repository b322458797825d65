# engine/vehicle: the flight controller and motors (what the Pixhawk does), acting on the world.
target_sources(rvs_engine PRIVATE
  airframe_hull.cpp
  motor_model.cpp
  mixer.cpp
  rate_controller.cpp
  quadrotor_plant.cpp
)
