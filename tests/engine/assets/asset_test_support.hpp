// Helpers shared by the asset tests: a scratch folder, file writers and mesh-topology checks.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <utility>

#include "engine/geometry/triangle_mesh.hpp"

namespace rvs::engine::test {

inline std::string source_path(const std::string& relative) {
  return std::string(RVS_SOURCE_DIR) + "/" + relative;
}

/// A folder under the system temp dir, removed with everything in it when the test ends.
class ScratchDir {
 public:
  ScratchDir() {
    static int counter = 0;
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    const std::string test = info ? std::string(info->test_suite_name()) + "_" + info->name() : "x";
    path_ = std::filesystem::temp_directory_path() / ("rvs_assets_" + std::to_string(::getpid()) +
                                                      "_" + std::to_string(counter++) + "_" + test);
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  std::string path() const { return path_.string(); }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

  /// Writes `content` byte for byte and returns the file's path.
  std::string write(const std::string& name, const std::string& content) const {
    const std::string p = file(name);
    std::filesystem::create_directories(std::filesystem::path(p).parent_path());
    std::ofstream(p, std::ios::binary) << content;
    return p;
  }

 private:
  std::filesystem::path path_;
};

inline std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// Every undirected edge is used by exactly two triangles, once in each direction (closed and
/// consistently oriented). Returns an empty string when it holds, else what went wrong.
inline std::string closed_surface_defect(const TriangleMesh& mesh) {
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  for (const auto& [edge, count] : directed) {
    if (count != 1)
      return "edge " + std::to_string(edge.first) + "->" + std::to_string(edge.second) + " used " +
             std::to_string(count) + " times in the same direction";
    if (directed.count({edge.second, edge.first}) == 0)
      return "edge " + std::to_string(edge.first) + "-" + std::to_string(edge.second) +
             " is a boundary (one triangle only)";
  }
  return {};
}

/// Volume enclosed by a closed mesh; positive when its triangles face outward.
inline double signed_volume(const TriangleMesh& mesh) {
  double six_v = 0.0;
  for (const auto& t : mesh.triangles)
    six_v += mesh.vertices[t[0]].dot(mesh.vertices[t[1]].cross(mesh.vertices[t[2]]));
  return six_v / 6.0;
}

inline const TriangleMesh* find_part(const Model& model, const std::string& name) {
  for (const auto& p : model.parts)
    if (p.name == name) return &p;
  return nullptr;
}

inline Eigen::AlignedBox3d part_bounds(const TriangleMesh& mesh) {
  Eigen::AlignedBox3d box;
  for (const auto& v : mesh.vertices) box.extend(v);
  return box;
}

}  // namespace rvs::engine::test
