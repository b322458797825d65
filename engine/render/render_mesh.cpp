// Crease-angle normals and index buffers for the renderer (see render_mesh.hpp).
#include "engine/render/render_mesh.hpp"

#include "engine/core/units.hpp"

#include <cmath>
#include <cstring>
#include <map>
#include <tuple>

#include "engine/render/egl_context.hpp"

namespace rvs::engine {
namespace {

using VertexKey = std::tuple<int, float, float, float>;  // source vertex, normal

void check_part(const Model& model, const TriangleMesh& part) {
  const int n = static_cast<int>(part.vertices.size());
  for (const auto& t : part.triangles)
    for (int k = 0; k < 3; ++k)
      if (t[k] < 0 || t[k] >= n)
        throw RenderError("model '" + model.name + "', part '" + part.name + "': triangle index " +
                          std::to_string(t[k]) + " out of range (" + std::to_string(n) + " vertices)");
}

// Appends one part's vertices and indices to `out`.
void append_part(const TriangleMesh& part, double cos_crease, RenderMesh* out) {
  const std::size_t nt = part.triangles.size();
  std::vector<Eigen::Vector3d> area_normal(nt), unit_normal(nt);
  std::vector<std::vector<int>> faces_of(part.vertices.size());
  for (std::size_t t = 0; t < nt; ++t) {
    const Eigen::Vector3i& f = part.triangles[t];
    area_normal[t] = (part.vertices[f[1]] - part.vertices[f[0]]).cross(part.vertices[f[2]] - part.vertices[f[0]]);
    const double len = area_normal[t].norm();
    unit_normal[t] = len > 0.0 ? Eigen::Vector3d(area_normal[t] / len) : Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) faces_of[f[k]].push_back(static_cast<int>(t));
  }
  RenderPart range;
  range.first_index = static_cast<std::uint32_t>(out->indices.size());
  range.index_count = static_cast<std::uint32_t>(3 * nt);
  range.colour = part.colour;
  std::map<VertexKey, std::uint32_t> emitted;
  for (std::size_t t = 0; t < nt; ++t) {
    for (int k = 0; k < 3; ++k) {
      const int v = part.triangles[t][k];
      // The same faces in the same order for every smooth corner of v: bit-identical normals, so
      // those corners share one vertex.
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (int f : faces_of[v])
        if (unit_normal[f].dot(unit_normal[t]) >= cos_crease) sum += area_normal[f];
      const double len = sum.norm();
      const Eigen::Vector3f normal = (len > 0.0 ? Eigen::Vector3d(sum / len) : unit_normal[t]).cast<float>();
      const VertexKey key{v, normal.x(), normal.y(), normal.z()};
      auto [it, inserted] = emitted.try_emplace(key, static_cast<std::uint32_t>(out->vertices.size()));
      if (inserted) {
        RenderVertex rv;
        const Eigen::Vector3f p = part.vertices[v].cast<float>();
        std::memcpy(rv.position, p.data(), sizeof rv.position);
        std::memcpy(rv.normal, normal.data(), sizeof rv.normal);
        out->vertices.push_back(rv);
      }
      out->indices.push_back(it->second);
    }
  }
  out->parts.push_back(range);
}

}  // namespace

RenderMesh build_render_mesh(const Model& model, double crease_deg) {
  if (model.triangle_count() == 0)
    throw RenderError("model '" + model.name + "' has no triangles to render");
  const double cos_crease = std::cos(deg_to_rad(crease_deg));
  RenderMesh mesh;
  for (const auto& part : model.parts) {
    if (part.triangles.empty()) continue;
    check_part(model, part);
    append_part(part, cos_crease, &mesh);
  }
  return mesh;
}

}  // namespace rvs::engine
