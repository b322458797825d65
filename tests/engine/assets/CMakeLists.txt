# Asset loader tests: third-party fixtures, our generated assets, the generator, bad inputs.
rvs_add_test(NAME mesh_loader_test
  SOURCES mesh_loader_test.cpp asset_manifest_test.cpp
  LIBS rvs_engine
  LABELS unit)
