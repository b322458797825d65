# Collision subsystem: FCL BVH of the drone against the balls, every physics step.
target_sources(rvs_engine PRIVATE collision_checker.cpp)
