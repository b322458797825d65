// Parses and validates asset manifests. Every error names the manifest, the JSON path of the key
// and what would be right, because a manifest is hand-edited and read once at start-up.
#include "engine/assets/asset_manifest.hpp"

#include "engine/core/text.hpp"
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <sstream>
#include <system_error>
#include <vector>

namespace rvs::engine {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

const std::vector<std::string> kTopLevelKeys = {
    "name",     "description",   "file",    "scale",   "rotation_rpy_deg",
    "rotation", "translation_m", "colours", "mass_kg", "inertia_kg_m2"};

// Orthonormality and symmetry are checked relative to these (values come from hand-typed JSON).
constexpr double kRotationTolerance = 1e-6;
constexpr double kSymmetryRelativeTolerance = 1e-9;
constexpr double kMomentRelativeTolerance = 1e-6;

std::string format_number(double x) {
  std::ostringstream out;
  out << x;
  return out.str();
}

std::string quoted(const std::string& s) { return '"' + s + '"'; }

std::string join(const std::vector<std::string>& items, std::size_t max_items = 30) {
  std::string out;
  for (std::size_t i = 0; i < items.size() && i < max_items; ++i) out += (i ? ", " : "") + items[i];
  if (items.size() > max_items) out += ", … (" + std::to_string(items.size()) + " in all)";
  return out;
}

/// Reads one manifest; knows the file name so every error can say where it is.
class ManifestReader {
 public:
  explicit ManifestReader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& json_path, const std::string& reason) const {
    throw AssetError(file_ + ": " + json_path + ": " + reason);
  }

  void check_keys(const json& object, const std::string& path,
                  const std::vector<std::string>& allowed) const {
    for (const auto& item : object.items()) {
      const std::string& key = item.key();
      if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
      std::string reason = "unknown key " + quoted(key);
      if (const std::string near = closest(key, allowed); !near.empty())
        reason += "; did you mean " + quoted(near) + "?";
      fail(path + "." + key, reason + " (allowed keys: " + join(allowed) + ")");
    }
  }

  const json& required(const json& object, const std::string& key, const std::string& what) const {
    auto it = object.find(key);
    if (it == object.end())
      fail("$." + key, "missing required key " + quoted(key) + " (" + what + ")");
    return *it;
  }

  double number(const json& j, const std::string& path) const {
    if (!j.is_number()) fail(path, "expected a number, got " + std::string(j.type_name()));
    const double x = j.get<double>();
    if (!std::isfinite(x)) fail(path, "expected a finite number");
    return x;
  }

  double positive_number(const json& j, const std::string& path, const std::string& unit) const {
    const double x = number(j, path);
    if (!(x > 0.0)) fail(path, "must be > 0" + unit + " (got " + format_number(x) + ")");
    return x;
  }

  std::string string(const json& j, const std::string& path) const {
    if (!j.is_string()) fail(path, "expected a string, got " + std::string(j.type_name()));
    return j.get<std::string>();
  }

  const json& array(const json& j, const std::string& path, std::size_t size,
                    const std::string& what) const {
    if (!j.is_array() || j.size() != size)
      fail(path, "expected " + what + ", got " +
                     (j.is_array() ? "an array of " + std::to_string(j.size())
                                   : std::string(j.type_name())));
    return j;
  }

  Eigen::Vector3d vector3(const json& j, const std::string& path, const std::string& what) const {
    array(j, path, 3, what);
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) v[i] = number(j[i], path + "[" + std::to_string(i) + "]");
    return v;
  }

  Eigen::Matrix3d matrix3(const json& j, const std::string& path, const std::string& what) const {
    array(j, path, 3, what);
    Eigen::Matrix3d m;
    for (int r = 0; r < 3; ++r)
      m.row(r) = vector3(j[r], path + "[" + std::to_string(r) + "]", what).transpose();
    return m;
  }

 private:
  static std::string closest(const std::string& key, const std::vector<std::string>& allowed) {
    std::string best;
    std::size_t best_distance = std::max<std::size_t>(2, key.size() / 3) + 1;
    for (const auto& candidate : allowed) {
      const std::size_t d = edit_distance(key, candidate);
      if (d < best_distance) best = candidate, best_distance = d;
    }
    return best;
  }

  std::string file_;
};

json parse_file(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw AssetError(path + ": manifest file not found");
  std::ifstream in(path);
  if (!in) throw AssetError(path + ": cannot open manifest file");
  try {
    return json::parse(in);
  } catch (const json::parse_error& e) {
    throw AssetError(path + ": invalid JSON: " + e.what());
  }
}

std::string resolve_mesh_path(const ManifestReader& reader, const std::string& manifest_path,
                              const json& root) {
  const std::string file =
      reader.string(reader.required(root, "file", "mesh file, relative to the manifest"), "$.file");
  if (file.empty()) reader.fail("$.file", "must name a mesh file, got an empty string");
  const fs::path resolved = (fs::path(manifest_path).parent_path() / file).lexically_normal();
  std::error_code ec;
  if (!fs::is_regular_file(resolved, ec))
    reader.fail("$.file", "mesh file " + quoted(file) + " not found at " +
                              quoted(resolved.string()) +
                              " (paths are relative to the manifest's folder)");
  return resolved.string();
}

Eigen::Vector3d read_scale(const ManifestReader& reader, const json& root) {
  auto it = root.find("scale");
  if (it == root.end()) return Eigen::Vector3d::Ones();
  if (it->is_number()) return Eigen::Vector3d::Constant(reader.positive_number(*it, "$.scale", ""));
  const Eigen::Vector3d s =
      reader.vector3(*it, "$.scale", "a number or an array of 3 numbers (per file axis)");
  for (int i = 0; i < 3; ++i)
    if (!(s[i] > 0.0))
      reader.fail("$.scale[" + std::to_string(i) + "]",
                  "must be > 0 (got " + format_number(s[i]) + ")");
  return s;
}

Eigen::Matrix3d read_rotation(const ManifestReader& reader, const json& root) {
  const auto rpy = root.find("rotation_rpy_deg");
  const auto matrix = root.find("rotation");
  if (rpy != root.end() && matrix != root.end())
    reader.fail("$.rotation", "give either \"rotation\" or \"rotation_rpy_deg\", not both");
  if (rpy != root.end())
    return rotation_from_rpy_deg(
        reader.vector3(*rpy, "$.rotation_rpy_deg", "[roll, pitch, yaw] in degrees"));
  if (matrix == root.end()) return Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d r =
      reader.matrix3(*matrix, "$.rotation", "a 3x3 matrix as 3 rows of 3 numbers");
  const double orthogonality_error = (r.transpose() * r - Eigen::Matrix3d::Identity()).norm();
  if (orthogonality_error > kRotationTolerance || r.determinant() < 0.0)
    reader.fail("$.rotation",
                "not a proper rotation (|R^T R - I| = " + format_number(orthogonality_error) +
                    ", det = " + format_number(r.determinant()) +
                    "); expected an orthonormal matrix with det +1, model_R_file");
  return r;
}

Eigen::Vector3f read_colour(const ManifestReader& reader, const json& j, const std::string& path) {
  const Eigen::Vector3d c = reader.vector3(j, path, "[r, g, b], each in [0, 1]");
  for (int i = 0; i < 3; ++i)
    if (c[i] < 0.0 || c[i] > 1.0)
      reader.fail(path + "[" + std::to_string(i) + "]",
                  "colour component " + format_number(c[i]) + " is outside [0, 1]");
  return c.cast<float>();
}

void read_colours(const ManifestReader& reader, const json& root, MeshImportOptions& import) {
  auto it = root.find("colours");
  if (it == root.end()) return;
  if (!it->is_object())
    reader.fail("$.colours",
                "expected an object {part name: [r, g, b], \"default\": [r, g, b]}, got " +
                    std::string(it->type_name()));
  for (const auto& item : it->items()) {
    const Eigen::Vector3f colour = read_colour(reader, item.value(), "$.colours." + item.key());
    if (item.key() == "default")
      import.default_colour = colour;
    else
      import.part_colours[item.key()] = colour;
  }
}

void validate_inertia(const ManifestReader& reader, const Eigen::Matrix3d& inertia) {
  const std::string path = "$.inertia_kg_m2";
  const double tolerance = kSymmetryRelativeTolerance * inertia.cwiseAbs().maxCoeff();
  for (int r = 0; r < 3; ++r)
    for (int c = r + 1; c < 3; ++c)
      if (std::abs(inertia(r, c) - inertia(c, r)) > tolerance)
        reader.fail(path, "not symmetric: [" + std::to_string(r) + "][" + std::to_string(c) +
                              "] = " + format_number(inertia(r, c)) + " but [" + std::to_string(c) +
                              "][" + std::to_string(r) + "] = " + format_number(inertia(c, r)) +
                              "; an inertia tensor has I_xy = I_yx");
  const Eigen::Vector3d moments =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(inertia,
                                                     Eigen::EigenvaluesOnly)
          .eigenvalues();  // ascending
  const std::string listed = format_number(moments[0]) + ", " + format_number(moments[1]) + ", " +
                             format_number(moments[2]);
  if (!(moments[0] > 0.0))
    reader.fail(path, "not positive definite (principal moments " + listed +
                          " kg m^2); every principal moment must be > 0");
  // A rigid body's principal moments obey the triangle inequality; Bullet trusts them blindly.
  if (moments[0] + moments[1] < moments[2] * (1.0 - kMomentRelativeTolerance))
    reader.fail(path, "principal moments " + listed +
                          " kg m^2 violate I1 + I2 >= I3, so no rigid body has them");
}

MassProperties read_mass(const ManifestReader& reader, const json& root) {
  MassProperties mass;
  mass.mass_kg =
      reader.positive_number(reader.required(root, "mass_kg", "kg, > 0"), "$.mass_kg", " kg");
  const json& inertia = reader.required(root, "inertia_kg_m2",
                                        "[Ixx, Iyy, Izz] or a 3x3 matrix, kg m^2 about the CoM");
  const std::string what = "[Ixx, Iyy, Izz] or a 3x3 matrix (3 rows of 3 numbers)";
  if (inertia.is_array() && inertia.size() == 3 && inertia[0].is_number())
    mass.inertia_kg_m2 = reader.vector3(inertia, "$.inertia_kg_m2", what).asDiagonal();
  else
    mass.inertia_kg_m2 = reader.matrix3(inertia, "$.inertia_kg_m2", what);
  validate_inertia(reader, mass.inertia_kg_m2);
  return mass;
}

}  // namespace

AssetManifest load_manifest(const std::string& path) {
  const json root = parse_file(path);
  const ManifestReader reader(path);
  if (!root.is_object())
    reader.fail("$", "expected a JSON object, got " + std::string(root.type_name()));
  reader.check_keys(root, "$", kTopLevelKeys);

  AssetManifest manifest;
  manifest.manifest_path = path;
  manifest.mesh_path = resolve_mesh_path(reader, path, root);
  manifest.name = fs::path(manifest.mesh_path).stem().string();
  if (auto it = root.find("name"); it != root.end()) manifest.name = reader.string(*it, "$.name");
  if (auto it = root.find("description"); it != root.end()) reader.string(*it, "$.description");
  manifest.import.scale = read_scale(reader, root);
  manifest.import.rotation = read_rotation(reader, root);
  if (auto it = root.find("translation_m"); it != root.end())
    manifest.import.translation = reader.vector3(*it, "$.translation_m", "[x, y, z] in metres");
  read_colours(reader, root, manifest.import);
  manifest.mass = read_mass(reader, root);
  return manifest;
}

Asset load_asset(const AssetManifest& manifest) {
  MeshImportReport report;
  Asset asset{manifest.name, {}, manifest.mass};
  try {
    asset.model = load_mesh(manifest.mesh_path, manifest.import, &report);
  } catch (const AssetError& e) {
    // Say which manifest pulled the broken mesh in; the mesh's own message follows.
    throw AssetError(manifest.manifest_path + ": $.file: " + e.what());
  }
  asset.model.name = manifest.name;
  if (!report.unused_colour_keys.empty()) {
    std::vector<std::string> names;
    for (const auto& part : asset.model.parts) names.push_back(part.name);
    const std::string& key = report.unused_colour_keys.front();
    throw AssetError(manifest.manifest_path + ": $.colours." + key + ": no part named " +
                     quoted(key) + " in " + quoted(manifest.mesh_path) + " (parts: " + join(names) +
                     ")");
  }
  return asset;
}

Asset load_asset(const std::string& manifest_path) {
  return load_asset(load_manifest(manifest_path));
}

}  // namespace rvs::engine
