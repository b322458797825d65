# Collision tests: real FCL against meshes built in the test (box, icosphere, thin arm, quadrotor).
rvs_add_test(NAME collision_checker_test
  SOURCES collision_checker_test.cpp
  LIBS rvs_engine rvs_test_support
  LABELS unit)
