// A model's parts turned into what the GPU draws: one interleaved vertex array (position, normal)
// and one index array, with each part's index range and colour.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "engine/geometry/triangle_mesh.hpp"

namespace rvs::engine {

struct RenderVertex {
  float position[3];  ///< m, model frame
  float normal[3];    ///< unit, model frame
};

struct RenderPart {
  std::uint32_t first_index = 0;  ///< into RenderMesh::indices
  std::uint32_t index_count = 0;  ///< 3 per triangle
  Eigen::Vector3f colour{0.7f, 0.7f, 0.7f};  ///< linear RGB
};

struct RenderMesh {
  std::vector<RenderVertex> vertices;
  std::vector<std::uint32_t> indices;
  std::vector<RenderPart> parts;
};

/// Vertex normals with a crease angle: a triangle corner takes the area-weighted mean normal of
/// the triangles around its vertex that are within crease_deg of its own triangle, so a ball is
/// smooth and an arm's box keeps sharp edges. Corners with the same normal share a vertex.
/// Throws RenderError for a model with no triangles or with an index out of range.
RenderMesh build_render_mesh(const Model& model, double crease_deg = 40.0);

}  // namespace rvs::engine
