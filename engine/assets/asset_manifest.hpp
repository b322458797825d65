// Asset manifests: the small JSON file beside a mesh that says how to scale, rotate and colour it
// and what it weighs. Keys are documented in assets/README.md.
#pragma once

#include <Eigen/Core>
#include <string>

#include "engine/assets/mesh_loader.hpp"
#include "engine/geometry/triangle_mesh.hpp"

namespace rvs::engine {

/// Rigid-body mass properties about the centre of mass, in the model frame (FRD for the drone).
struct MassProperties {
  double mass_kg = 0.0;                                     ///< kg, > 0
  Eigen::Matrix3d inertia_kg_m2 = Eigen::Matrix3d::Zero();  ///< kg·m², symmetric positive definite
};

/// A validated manifest. Paths are resolved; nothing has been read from the mesh yet.
struct AssetManifest {
  std::string manifest_path;  ///< the JSON file itself, as given
  std::string name;           ///< "name" key, else the mesh file's stem
  std::string mesh_path;      ///< "file" resolved against the manifest's folder
  MeshImportOptions import;   ///< scale, rotation, translation, colours
  MassProperties mass;
};

/// A loaded asset: geometry in the model frame plus its mass properties.
struct Asset {
  std::string name;
  Model model;
  MassProperties mass;
};

/// Reads and validates a manifest (unknown or misspelt keys, wrong types, non-positive mass or
/// scale, an inertia that is not symmetric positive definite, a missing mesh file).
/// Throws AssetError naming the file, the JSON path of the offending key and the reason.
AssetManifest load_manifest(const std::string& path);

/// Loads the mesh a manifest points at. Throws AssetError for mesh problems and for `colours`
/// keys that match no part (usually a misspelt part name).
Asset load_asset(const AssetManifest& manifest);

/// load_asset(load_manifest(manifest_path)).
Asset load_asset(const std::string& manifest_path);

}  // namespace rvs::engine
