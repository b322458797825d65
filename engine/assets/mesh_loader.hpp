// Reads a mesh file of any format assimp understands into an rvs Model (one TriangleMesh per mesh
// instance, node transforms applied, then scaled and rotated into the model frame).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/geometry/triangle_mesh.hpp"

namespace rvs::engine {

/// A user-caused asset problem (missing, corrupt or empty file, bad manifest). The message names
/// the file, the reason and, where it helps, what would be right.
class AssetError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// How to bring a file's geometry into the model frame, and how to colour it.
/// A vertex v of the file (after its node transforms) lands at rotation * (scale ⊙ v) +
/// translation.
struct MeshImportOptions {
  Eigen::Vector3d scale{1.0, 1.0, 1.0};  ///< per file axis, unitless (file unit → m)
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< model_R_file, proper rotation
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();   ///< metres, in the model frame
  /// Colours by part name (or by the file's mesh name); they win over the file's materials.
  std::map<std::string, Eigen::Vector3f> part_colours;
  /// For parts with neither a part colour nor a material diffuse colour. Linear RGB in [0, 1].
  Eigen::Vector3f default_colour{0.7f, 0.7f, 0.7f};
};

/// What the file held, before instances were expanded (for diagnostics and tests).
struct MeshImportReport {
  std::size_t source_meshes = 0;  ///< distinct aiMesh objects in the scene
  std::size_t instances = 0;      ///< node references to them (= parts before dropping empties)
  std::size_t dropped_primitives = 0;  ///< points and lines ignored (no area, no collision)
  std::vector<std::string> unused_colour_keys;  ///< part_colours keys that matched no part
};

/// Loads `path` (OBJ, COLLADA, glTF, STL, PLY, FBX, …). The model is named after the file stem.
/// Throws AssetError if the file is missing, unreadable, has no triangles or non-finite vertices.
Model load_mesh(const std::string& path, const MeshImportOptions& opts = {},
                MeshImportReport* report = nullptr);

/// Rotation from roll, pitch, yaw in degrees, aerospace Z-Y-X order: Rz(yaw) · Ry(pitch) ·
/// Rx(roll).
Eigen::Matrix3d rotation_from_rpy_deg(const Eigen::Vector3d& rpy_deg);

}  // namespace rvs::engine
