# Asset loading: assimp mesh import and the JSON manifests beside the meshes.
target_sources(rvs_engine PRIVATE
  mesh_loader.cpp
  asset_manifest.cpp
)
