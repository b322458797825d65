# Tests of engine/world (real Bullet, fixed seeds).
rvs_add_test(NAME physics_world_test SOURCES physics_world_test.cpp LIBS rvs_engine rvs_test_support
  LABELS unit)
