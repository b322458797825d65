// Mesh preparation for the GPU: smooth normals on the ball, sharp edges on a box, part ranges and
// colours kept, clear errors for models that cannot be drawn.
#include "engine/render/render_mesh.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "engine/assets/asset_manifest.hpp"
#include "engine/render/egl_context.hpp"

namespace rvs::engine {
namespace {

Eigen::Vector3f normal_of(const RenderVertex& v) { return Eigen::Vector3f(v.normal[0], v.normal[1], v.normal[2]); }
Eigen::Vector3f position_of(const RenderVertex& v) {
  return Eigen::Vector3f(v.position[0], v.position[1], v.position[2]);
}

// An axis-aligned box [lo, hi], 8 shared vertices, triangles counter-clockwise from outside.
TriangleMesh box(const std::string& name, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  TriangleMesh m;
  m.name = name;
  for (int i = 0; i < 8; ++i)
    m.vertices.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z());
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.triangles.emplace_back(q[0], q[1], q[2]);
    m.triangles.emplace_back(q[0], q[2], q[3]);
  }
  return m;
}

TEST(RenderMesh, BallIsSmoothWithRadialNormals) {
  const Model ball = load_asset(std::string(RVS_SOURCE_DIR) + "/assets/ball/manifest.json").model;
  const RenderMesh mesh = build_render_mesh(ball);
  EXPECT_EQ(mesh.vertices.size(), ball.vertex_count()) << "smooth corners must share vertices";
  EXPECT_EQ(mesh.indices.size(), 3 * ball.triangle_count());
  for (const RenderVertex& v : mesh.vertices) {
    EXPECT_NEAR(normal_of(v).norm(), 1.0f, 1e-5f);
    EXPECT_GT(normal_of(v).dot(position_of(v).normalized()), std::cos(2.0 * M_PI / 180.0));
  }
}

TEST(RenderMesh, BoxKeepsSharpEdges) {
  Model model;
  model.name = "box";
  model.parts.push_back(box("body", Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(1, 1, 1)));
  const RenderMesh mesh = build_render_mesh(model);
  ASSERT_EQ(mesh.vertices.size(), 24u) << "each corner of a box has three face normals";
  for (const RenderVertex& v : mesh.vertices) {
    const Eigen::Vector3f n = normal_of(v);
    EXPECT_NEAR(n.cwiseAbs().maxCoeff(), 1.0f, 1e-6f);
    // Outward: the normal's axis points the way the corner sits.
    int axis;
    n.cwiseAbs().maxCoeff(&axis);
    EXPECT_GT(n[axis] * v.position[axis], 0.0f);
  }
}

TEST(RenderMesh, PartsKeepTheirRangesAndColours) {
  Model model;
  model.name = "two parts";
  model.parts.push_back(box("a", Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 1, 1)));
  model.parts.push_back(box("b", Eigen::Vector3d(2, 0, 0), Eigen::Vector3d(3, 1, 1)));
  model.parts[0].colour = Eigen::Vector3f(1, 0, 0);
  model.parts[1].colour = Eigen::Vector3f(0, 0, 1);
  const RenderMesh mesh = build_render_mesh(model);
  ASSERT_EQ(mesh.parts.size(), 2u);
  EXPECT_EQ(mesh.parts[0].first_index, 0u);
  EXPECT_EQ(mesh.parts[0].index_count, 36u);
  EXPECT_EQ(mesh.parts[1].first_index, 36u);
  EXPECT_EQ(mesh.parts[1].colour, Eigen::Vector3f(0, 0, 1));
  for (std::uint32_t i = 36; i < 72; ++i) EXPECT_GE(mesh.vertices[mesh.indices[i]].position[0], 2.0f);
}

TEST(RenderMesh, ModelWithoutTrianglesIsAnError) {
  Model model;
  model.name = "empty thing";
  model.parts.emplace_back();
  try {
    build_render_mesh(model);
    FAIL() << "expected RenderError";
  } catch (const RenderError& e) {
    EXPECT_NE(std::string(e.what()).find("empty thing"), std::string::npos) << e.what();
  }
}

TEST(RenderMesh, IndexOutOfRangeIsAnError) {
  Model model;
  model.name = "broken";
  model.parts.push_back(box("body", Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 1, 1)));
  model.parts[0].triangles[3] = Eigen::Vector3i(0, 1, 8);
  EXPECT_THROW(build_render_mesh(model), RenderError);
}

}  // namespace
}  // namespace rvs::engine
