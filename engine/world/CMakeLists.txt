# engine/world: the Bullet rigid-body world (ground, quadrotor body, balls, targets, disturbances).
target_sources(rvs_engine PRIVATE physics_world.cpp)
