// Assimp → rvs Model: walks the node hierarchy so instanced and transformed parts land where the
// file puts them, then applies the asset's scale/rotation. Assimp types stay inside this file.
#include "engine/assets/mesh_loader.hpp"

#include "engine/core/units.hpp"

#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <Eigen/Geometry>
#include <assimp/Importer.hpp>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <system_error>

namespace rvs::engine {
namespace {

namespace fs = std::filesystem;

/// Where a part comes from: one aiMesh seen through one node.
struct MeshInstance {
  const aiMesh* mesh;
  std::string name;
  Eigen::Affine3d file_T_mesh;  // accumulated node transforms
};

[[noreturn]] void fail(const std::string& path, const std::string& reason) {
  throw AssetError(path + ": " + reason);
}

std::string format_vector(const aiVector3D& v) {
  std::ostringstream out;
  out << '(' << v.x << ", " << v.y << ", " << v.z << ')';
  return out.str();
}

void require_readable_file(const std::string& path) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (!fs::exists(status)) {
    std::string hint;
    if (fs::path(path).is_relative())
      hint = " (relative paths are taken from the working directory " +
             fs::current_path(ec).string() + ")";
    fail(path, "mesh file not found" + hint);
  }
  if (!fs::is_regular_file(status)) fail(path, "not a regular file; expected a mesh file");
  // Assimp's messages for a 0-byte file vary by format ("too small", "no suitable reader").
  if (fs::file_size(path, ec) == 0 && !ec) fail(path, "the file is empty (0 bytes)");
}

Eigen::Affine3d to_eigen(const aiMatrix4x4& m) {
  Eigen::Matrix4d e;
  e << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, m.d1, m.d2, m.d3,
      m.d4;
  return Eigen::Affine3d(e);
}

// Checked on the raw import, before JoinIdenticalVertices: NaN compares unequal to everything and
// the vertex welder would silently fold a NaN vertex into a neighbour.
void require_finite_vertices(const std::string& path, const aiScene& scene) {
  for (unsigned m = 0; m < scene.mNumMeshes; ++m) {
    const aiMesh& mesh = *scene.mMeshes[m];
    for (unsigned i = 0; i < mesh.mNumVertices; ++i) {
      const aiVector3D& v = mesh.mVertices[i];
      if (std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z)) continue;
      fail(path, "non-finite vertex " + format_vector(v) + " (vertex " + std::to_string(i) +
                     " of mesh '" + mesh.mName.C_Str() +
                     "'); every coordinate must be a finite number");
    }
  }
}

std::string part_name(const aiNode& node, const aiMesh& mesh, unsigned slot, unsigned mesh_index) {
  const std::string node_name = node.mName.C_Str();
  const std::string mesh_name = mesh.mName.C_Str();
  // Node names are what CAD exports and OBJ `o` lines name; mesh names are often generated.
  if (!node_name.empty() && node.mNumMeshes == 1) return node_name;
  const std::string suffix = mesh_name.empty() ? std::to_string(slot) : mesh_name;
  if (!node_name.empty()) return node_name + "/" + suffix;
  return mesh_name.empty() ? "mesh" + std::to_string(mesh_index) : mesh_name;
}

void collect_instances(const aiScene& scene, const aiNode& node,
                       const Eigen::Affine3d& file_T_parent, std::vector<MeshInstance>& out) {
  const Eigen::Affine3d file_T_node = file_T_parent * to_eigen(node.mTransformation);
  for (unsigned k = 0; k < node.mNumMeshes; ++k) {
    const aiMesh* mesh = scene.mMeshes[node.mMeshes[k]];
    out.push_back({mesh, part_name(node, *mesh, k, node.mMeshes[k]), file_T_node});
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c)
    collect_instances(scene, *node.mChildren[c], file_T_node, out);
}

Eigen::Vector3f clamp_colour(const Eigen::Vector3f& c) { return c.cwiseMax(0.0f).cwiseMin(1.0f); }

Eigen::Vector3f pick_colour(const aiScene& scene, const MeshInstance& inst,
                            const MeshImportOptions& opts) {
  if (auto it = opts.part_colours.find(inst.name); it != opts.part_colours.end()) return it->second;
  if (auto it = opts.part_colours.find(inst.mesh->mName.C_Str()); it != opts.part_colours.end())
    return it->second;
  if (inst.mesh->mMaterialIndex < scene.mNumMaterials) {
    const aiMaterial& mat = *scene.mMaterials[inst.mesh->mMaterialIndex];
    aiColor4D kd;
    // Assimp invents "DefaultMaterial" (grey) for files without materials; that is not the
    // file's choice, so the asset's default colour wins.
    if (mat.GetName() != aiString(AI_DEFAULT_MATERIAL_NAME) &&
        mat.Get(AI_MATKEY_COLOR_DIFFUSE, kd) == aiReturn_SUCCESS)
      return clamp_colour(Eigen::Vector3f(kd.r, kd.g, kd.b));
  }
  return opts.default_colour;
}

TriangleMesh convert(const aiScene& scene, const MeshInstance& inst,
                     const Eigen::Affine3d& model_T_file, const MeshImportOptions& opts,
                     std::size_t& dropped) {
  const aiMesh& mesh = *inst.mesh;
  const Eigen::Affine3d model_T_mesh = model_T_file * inst.file_T_mesh;
  // A mirroring transform (negative scale, left-handed file frame) turns counter-clockwise into
  // clockwise; swap two indices so triangles stay counter-clockwise seen from outside.
  const bool mirrored = model_T_mesh.linear().determinant() < 0.0;

  TriangleMesh part;
  part.name = inst.name;
  part.colour = pick_colour(scene, inst, opts);
  part.vertices.reserve(mesh.mNumVertices);
  for (unsigned i = 0; i < mesh.mNumVertices; ++i) {
    const aiVector3D& v = mesh.mVertices[i];
    part.vertices.push_back(model_T_mesh * Eigen::Vector3d(v.x, v.y, v.z));
  }
  part.triangles.reserve(mesh.mNumFaces);
  for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
    const aiFace& face = mesh.mFaces[f];
    if (face.mNumIndices != 3) {  // points and lines survive Triangulate; they have no surface
      ++dropped;
      continue;
    }
    const int a = static_cast<int>(face.mIndices[0]);
    const int b = static_cast<int>(face.mIndices[1]);
    const int c = static_cast<int>(face.mIndices[2]);
    part.triangles.emplace_back(a, mirrored ? c : b, mirrored ? b : c);
  }
  return part;
}

bool colour_key_used(const std::string& key, const std::vector<MeshInstance>& instances) {
  for (const auto& inst : instances)
    if (inst.name == key || key == inst.mesh->mName.C_Str()) return true;
  return false;
}

void require_finite_result(const std::string& path, const Model& model) {
  for (const auto& part : model.parts)
    for (const auto& v : part.vertices)
      if (!v.allFinite())
        fail(path, "part '" + part.name +
                       "' has non-finite vertices after its node transforms, scale and rotation;"
                       " check the file's node matrices and the manifest's scale");
}

}  // namespace

Eigen::Matrix3d rotation_from_rpy_deg(const Eigen::Vector3d& rpy_deg) {
  const Eigen::Vector3d rpy = rpy_deg * kRadPerDeg;
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Model load_mesh(const std::string& path, const MeshImportOptions& opts, MeshImportReport* report) {
  require_readable_file(path);

  Assimp::Importer importer;
  // Read raw, then post-process: the emptiness and finiteness checks must see the file as it is
  // (the validator's own "mNumMeshes is 0" is less clear, and welding hides NaN vertices).
  const aiScene* scene = importer.ReadFile(path, 0);
  if (scene == nullptr)
    fail(path, std::string("cannot read mesh file: ") + importer.GetErrorString());
  if (scene->mNumMeshes == 0 || scene->mRootNode == nullptr)
    fail(path,
         "the file holds no meshes (empty or not a mesh file); expected at least one"
         " triangle mesh");
  require_finite_vertices(path, *scene);
  scene = importer.ApplyPostProcessing(aiProcess_ValidateDataStructure | aiProcess_Triangulate |
                                       aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
  if (scene == nullptr)
    fail(path, std::string("cannot process mesh file: ") + importer.GetErrorString());

  std::vector<MeshInstance> instances;
  collect_instances(*scene, *scene->mRootNode, Eigen::Affine3d::Identity(), instances);

  Eigen::Affine3d model_T_file = Eigen::Affine3d::Identity();
  model_T_file.linear() = opts.rotation * opts.scale.asDiagonal();
  model_T_file.translation() = opts.translation;

  Model model;
  model.name = fs::path(path).stem().string();
  std::size_t dropped = 0;
  for (const auto& inst : instances) {
    TriangleMesh part = convert(*scene, inst, model_T_file, opts, dropped);
    if (!part.triangles.empty()) model.parts.push_back(std::move(part));
  }
  if (model.parts.empty())
    fail(path, "the file holds no triangles (" + std::to_string(scene->mNumMeshes) + " meshes, " +
                   std::to_string(instances.size()) +
                   " placed in the scene, none with a face of 3 or more vertices);"
                   " expected a closed surface mesh");
  require_finite_result(path, model);

  if (report != nullptr) {
    *report = {scene->mNumMeshes, instances.size(), dropped, {}};
    for (const auto& [key, colour] : opts.part_colours)
      if (!colour_key_used(key, instances)) report->unused_colour_keys.push_back(key);
  }
  return model;
}

}  // namespace rvs::engine
