// Triangle meshes as the engine uses them: loaded by assets/, drawn by the renderer, turned into
// Bullet convex hulls and FCL BVHs. Plain data, no library types.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <string>
#include <vector>

namespace rvs::engine {

/// One coloured part of a model (body, arm, propeller disc, …).
struct TriangleMesh {
  std::string name;
  std::vector<Eigen::Vector3d> vertices;   ///< metres, in the model frame (FRD for the drone)
  std::vector<Eigen::Vector3i> triangles;  ///< vertex indices, counter-clockwise seen from outside
  Eigen::Vector3f colour{0.7f, 0.7f, 0.7f};  ///< linear RGB in [0, 1]
};

/// A model: the parts of one asset, already scaled and rotated into its model frame.
struct Model {
  std::string name;
  std::vector<TriangleMesh> parts;

  std::size_t vertex_count() const {
    std::size_t n = 0;
    for (const auto& p : parts) n += p.vertices.size();
    return n;
  }
  std::size_t triangle_count() const {
    std::size_t n = 0;
    for (const auto& p : parts) n += p.triangles.size();
    return n;
  }
  /// The same model scaled about its origin so that its farthest vertex is `radius` away (a unit
  /// ball mesh drawn as a ball of that radius).
  Model scaled_to_radius(double radius) const {
    double farthest = 0.0;
    for (const auto& p : parts)
      for (const auto& v : p.vertices) farthest = std::max(farthest, v.norm());
    Model m = *this;
    for (auto& p : m.parts)
      for (auto& v : p.vertices) v *= radius / farthest;
    return m;
  }
  Eigen::AlignedBox3d bounds() const {
    Eigen::AlignedBox3d box;
    for (const auto& p : parts)
      for (const auto& v : p.vertices) box.extend(v);
    return box;
  }
};

}  // namespace rvs::engine
