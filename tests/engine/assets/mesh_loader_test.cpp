// Tests for engine/assets/mesh_loader: third-party fixtures against their README numbers, our own
// generated quadrotor and ball, the generator's determinism, and bad input files.
#include "engine/assets/mesh_loader.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "asset_test_support.hpp"

namespace rvs::engine {
namespace {

using test::closed_surface_defect;
using test::find_part;
using test::part_bounds;
using test::ScratchDir;
using test::signed_volume;
using test::source_path;

constexpr double kMillimetre = 1e-3;

std::string fixture_dir() { return std::string(RVS_SOURCE_DIR) + "/../shared/fixtures/meshes"; }

// ---------------------------------------------------------------------------------------------
// Third-party fixtures: the numbers are the table in shared/fixtures/meshes/README.md.

struct FixtureCase {
  const char* file;
  std::size_t source_meshes;  // the README's "meshes": distinct meshes in the file
  std::size_t vertices;       // summed over placed instances (after JoinIdenticalVertices)
  std::size_t faces;
  Eigen::Vector3d min, max;  // metres, after node transforms, ±1 mm (the table has 3 decimals)
};

void PrintTo(const FixtureCase& c, std::ostream* os) { *os << c.file; }

class FixtureTest : public ::testing::TestWithParam<FixtureCase> {};

TEST_P(FixtureTest, MatchesReadmeTable) {
  const FixtureCase& c = GetParam();
  const std::string path = fixture_dir() + "/" + c.file;
  if (!std::filesystem::exists(path))
    GTEST_SKIP() << "third-party fixture " << path << " is absent (it lives in ../shared, outside "
                 << "the repository); nothing to compare against";
  MeshImportReport report;
  const Model model = load_mesh(path, {}, &report);
  EXPECT_EQ(report.source_meshes, c.source_meshes);
  EXPECT_EQ(model.vertex_count(), c.vertices);
  EXPECT_EQ(model.triangle_count(), c.faces);
  EXPECT_EQ(report.dropped_primitives, 0u);
  const Eigen::AlignedBox3d box = model.bounds();
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(box.min()[i], c.min[i], kMillimetre) << "axis " << i;
    EXPECT_NEAR(box.max()[i], c.max[i], kMillimetre) << "axis " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(
    SharedFixtures, FixtureTest,
    ::testing::Values(
        FixtureCase{"cf2.dae", 37, 10908, 9434, {-0.051, -0.013, -0.055}, {0.046, 0.019, 0.051}},
        FixtureCase{
            "pelican.dae", 1, 20768, 13836, {-0.228, -0.228, -0.084}, {0.228, 0.228, 0.101}},
        FixtureCase{
            "propeller_cw.dae", 1, 597, 199, {-0.119, -1.001, -0.144}, {0.123, 1.001, 0.015}}),
    [](const auto& info) {
      std::string name = info.param.file;
      return name.substr(0, name.find('.'));
    });

class Cf2Test : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = fixture_dir() + "/cf2.dae";
    if (!std::filesystem::exists(path_)) GTEST_SKIP() << "fixture " << path_ << " is absent";
  }
  std::string path_;
};

// The README's 37 meshes are distinct meshes; the propeller mesh is placed four times, so the
// model has 40 parts and the vertex count (10908) counts all four propellers.
TEST_F(Cf2Test, OnePartPerInstanceNamedAfterItsNode) {
  MeshImportReport report;
  const Model model = load_mesh(path_, {}, &report);
  EXPECT_EQ(report.instances, 40u);
  ASSERT_EQ(model.parts.size(), 40u);
  EXPECT_EQ(model.name, "cf2");
  for (const char* name : {"pcb", "Motors2_003", "Propeller_mockup", "Propeller_mockup_003"})
    EXPECT_NE(find_part(model, name), nullptr) << name;
  // The four propeller instances share one mesh but sit at different places.
  const Eigen::Vector3d a = part_bounds(*find_part(model, "Propeller_mockup")).center();
  const Eigen::Vector3d b = part_bounds(*find_part(model, "Propeller_mockup_001")).center();
  EXPECT_GT((a - b).norm(), 0.03);
}

TEST_F(Cf2Test, ColoursComeFromManifestThenMaterialThenDefault) {
  MeshImportOptions opts;
  opts.part_colours["pcb"] = {0.0f, 0.0f, 1.0f};
  opts.part_colours["Entity-37307_001-mesh"] = {1.0f, 0.0f, 0.0f};  // the propeller's mesh name
  opts.part_colours["no_such_part"] = {0.0f, 1.0f, 0.0f};
  MeshImportReport report;
  const Model model = load_mesh(path_, opts, &report);
  EXPECT_TRUE(find_part(model, "pcb")->colour.isApprox(Eigen::Vector3f(0, 0, 1)));
  EXPECT_TRUE(find_part(model, "Propeller_mockup_002")->colour.isApprox(Eigen::Vector3f(1, 0, 0)));
  // Material "green_medium_gloss_plastic": Kd (0.11, 0.18, 0.00) in the file.
  EXPECT_NEAR(find_part(model, "Part3")->colour.y(), 0.18f, 0.01f);
  EXPECT_EQ(report.unused_colour_keys, std::vector<std::string>{"no_such_part"});
}

TEST(MeshLoader, FileWithoutMaterialsGetsTheDefaultColour) {
  const std::string path = fixture_dir() + "/pelican.dae";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "fixture " << path << " is absent";
  MeshImportOptions opts;
  opts.default_colour = {0.2f, 0.4f, 0.6f};
  const Model model = load_mesh(path, opts);
  ASSERT_EQ(model.parts.size(), 1u);
  EXPECT_TRUE(model.parts[0].colour.isApprox(opts.default_colour));
}

TEST(MeshLoader, AppliesScaleThenRotationThenTranslation) {
  const std::string path = fixture_dir() + "/propeller_cw.dae";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "fixture " << path << " is absent";
  MeshImportOptions opts;
  opts.scale = Eigen::Vector3d::Constant(0.1);                       // 2 units → 0.2 m
  opts.rotation = rotation_from_rpy_deg(Eigen::Vector3d(0, 0, 90));  // file y → model -x
  opts.translation = Eigen::Vector3d(0, 0, -0.05);
  const Eigen::AlignedBox3d box = load_mesh(path, opts).bounds();
  EXPECT_NEAR(box.min().x(), -0.10012, 1e-4);
  EXPECT_NEAR(box.max().x(), 0.10012, 1e-4);
  EXPECT_NEAR(box.min().y(), -0.01187, 1e-4);  // file x → model y
  EXPECT_NEAR(box.max().y(), 0.01231, 1e-4);
  EXPECT_NEAR(box.min().z(), -0.01443 - 0.05, 1e-4);
  EXPECT_NEAR(box.max().z(), 0.00146 - 0.05, 1e-4);
}

TEST(MeshLoader, RpyIsZyxAerospaceOrder) {
  const Eigen::Matrix3d r = rotation_from_rpy_deg(Eigen::Vector3d(90, 0, 90));
  // Roll first about x (y → z), then yaw about z (x → y): y ends on z, x ends on y.
  EXPECT_TRUE((r * Eigen::Vector3d::UnitY()).isApprox(Eigen::Vector3d::UnitZ(), 1e-12));
  EXPECT_TRUE((r * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
}

// ---------------------------------------------------------------------------------------------
// Our own assets (assets/, generated by tools/generate_quadrotor_mesh.py).

void expect_closed_and_outward(const Model& model) {
  for (const auto& part : model.parts) {
    EXPECT_EQ(closed_surface_defect(part), "") << "part " << part.name;
    EXPECT_GT(signed_volume(part), 0.0) << "part " << part.name << " faces inward";
  }
}

class Q250Test : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { model_ = load_mesh(source_path("assets/quadrotor/q250.obj")); }
  static const TriangleMesh& part(const std::string& name) {
    const TriangleMesh* p = find_part(model_, name);
    if (p == nullptr) throw std::runtime_error("no part " + name);
    return *p;
  }
  static Model model_;
};
Model Q250Test::model_;

TEST_F(Q250Test, HasEveryNamedPart) {
  std::vector<std::string> names = {"body", "camera", "camera_mount", "skid_left", "skid_right"};
  for (const char* corner : {"fl", "fr", "rl", "rr"})
    for (const char* kind : {"arm_", "motor_", "prop_", "leg_"})
      names.push_back(kind + std::string(corner));
  for (const auto& name : names) EXPECT_NE(find_part(model_, name), nullptr) << name;
  EXPECT_EQ(model_.parts.size(), names.size());
}

TEST_F(Q250Test, PartsAreClosedAndOutward) { expect_closed_and_outward(model_); }

TEST_F(Q250Test, IsQ250Sized) {
  const Eigen::Vector3d size = model_.bounds().sizes();
  // 250 mm between motor axes plus a 5" propeller radius on each side.
  EXPECT_NEAR(size.x(), 0.25 / std::sqrt(2.0) + 2 * 0.064, 0.01);
  EXPECT_NEAR(size.y(), 0.25 / std::sqrt(2.0) + 2 * 0.064, 0.01);
  EXPECT_GT(size.z(), 0.05);
  EXPECT_LT(size.z(), 0.15);
}

TEST_F(Q250Test, MotorsInXLayoutWith250mmDiagonal) {
  const auto centre = [](const std::string& name) {
    Eigen::Vector3d c = part_bounds(part(name)).center();
    c.z() = 0.0;
    return c;
  };
  EXPECT_NEAR((centre("motor_fl") - centre("motor_rr")).norm(), 0.25, 0.005);
  EXPECT_NEAR((centre("motor_fr") - centre("motor_rl")).norm(), 0.25, 0.005);
  // FRD: front is +x, left is -y.
  EXPECT_TRUE(centre("motor_fl").isApprox(Eigen::Vector3d(0.0884, -0.0884, 0), 0.01));
  EXPECT_TRUE(centre("motor_rr").isApprox(Eigen::Vector3d(-0.0884, 0.0884, 0), 0.01));
}

TEST_F(Q250Test, PropellersAboveMotorsAndSkidsAtTheBottom) {
  for (const char* corner : {"fl", "fr", "rl", "rr"}) {
    const auto prop = part_bounds(part(std::string("prop_") + corner));
    const auto motor = part_bounds(part(std::string("motor_") + corner));
    EXPECT_LT(prop.max().z(), motor.min().z()) << corner << ": above is -z in FRD";
    EXPECT_NEAR(prop.sizes().x() / 2, 0.064, 0.001) << corner;
  }
  EXPECT_DOUBLE_EQ(part_bounds(part("skid_left")).max().z(), model_.bounds().max().z());
}

TEST_F(Q250Test, CameraIsAD455AheadOfTheCentreOfMass) {
  const auto camera = part_bounds(part("camera"));
  EXPECT_NEAR(camera.center().x(), 0.10, 0.005);
  EXPECT_GT(camera.min().x(), 0.0);
  EXPECT_NEAR(camera.sizes().x(), 0.026, kMillimetre);  // depth along the lens axis (+x)
  EXPECT_NEAR(camera.sizes().y(), 0.124, kMillimetre);
  EXPECT_NEAR(camera.sizes().z(), 0.029, kMillimetre);
}

TEST_F(Q250Test, ColoursComeFromTheMtl) {
  EXPECT_NEAR(part("prop_fl").colour.x(), 0.85f, 1e-3f);
  EXPECT_NEAR(part("prop_rl").colour.x(), 0.10f, 1e-3f);
}

TEST(BallMesh, UnitIcosphereScalesToTennisBall) {
  MeshImportOptions opts;
  opts.scale = Eigen::Vector3d::Constant(0.0335);
  const Model model = load_mesh(source_path("assets/ball/ball.obj"), opts);
  ASSERT_EQ(model.parts.size(), 1u);
  const TriangleMesh& ball = model.parts[0];
  EXPECT_EQ(ball.name, "ball");
  EXPECT_EQ(ball.vertices.size(), 642u);  // 3 subdivisions
  EXPECT_EQ(ball.triangles.size(), 1280u);
  for (const auto& v : ball.vertices) ASSERT_NEAR(v.norm(), 0.0335, 1e-6);
  expect_closed_and_outward(model);
  const double sphere = 4.0 / 3.0 * M_PI * std::pow(0.0335, 3);
  EXPECT_NEAR(signed_volume(ball) / sphere, 1.0, 0.03);
}

TEST(BallMesh, MirroringScaleKeepsTrianglesOutward) {
  MeshImportOptions opts;
  opts.scale = Eigen::Vector3d(-1.0, 1.0, 1.0);
  const Model model = load_mesh(source_path("assets/ball/ball.obj"), opts);
  EXPECT_GT(signed_volume(model.parts[0]), 0.0);
}

// ---------------------------------------------------------------------------------------------
// The generator writes the committed files, byte for byte, every time.

TEST(Generator, IsDeterministicAndMatchesCommittedAssets) {
  if (std::system("python3 --version > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "python3 is absent; cannot run tools/generate_quadrotor_mesh.py";
  const ScratchDir first, second;
  for (const ScratchDir* dir : {&first, &second}) {
    const std::string command = "python3 \"" + source_path("tools/generate_quadrotor_mesh.py") +
                                "\" --out-dir \"" + dir->path() + "\"";
    ASSERT_EQ(std::system(command.c_str()), 0) << command;
  }
  for (const char* file : {"quadrotor/q250.obj", "quadrotor/q250.mtl", "ball/ball.obj"}) {
    const std::string a = test::read_bytes(first.file(file));
    ASSERT_FALSE(a.empty()) << file;
    EXPECT_EQ(a, test::read_bytes(second.file(file))) << file << " differs between two runs";
    EXPECT_EQ(a, test::read_bytes(source_path(std::string("assets/") + file)))
        << "assets/" << file << " is stale: re-run tools/generate_quadrotor_mesh.py and commit";
  }
}

// ---------------------------------------------------------------------------------------------
// Bad inputs: an AssetError that names the file and the reason.

void expect_asset_error(const std::string& path, const std::vector<std::string>& fragments) {
  try {
    load_mesh(path);
    ADD_FAILURE() << "no AssetError for " << path;
  } catch (const AssetError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(path), std::string::npos)
        << "message does not name the file: " << message;
    for (const auto& fragment : fragments)
      EXPECT_NE(message.find(fragment), std::string::npos)
          << "missing \"" << fragment << "\" in: " << message;
  }
}

std::string random_bytes(std::size_t n) {
  std::mt19937 generator(20240611);  // the engine's sequence is fixed by the standard
  std::string bytes(n, '\0');
  for (auto& b : bytes) b = static_cast<char>(generator() & 0xFF);
  return bytes;
}

TEST(MeshLoaderErrors, MissingFile) {
  const ScratchDir dir;
  expect_asset_error(dir.file("nowhere.obj"), {"not found"});
}

TEST(MeshLoaderErrors, GarbageWithUnknownExtensionReportsAssimpError) {
  const ScratchDir dir;
  expect_asset_error(dir.write("garbage.bin", random_bytes(4096)),
                     {"cannot read mesh file", "No suitable reader"});
}

TEST(MeshLoaderErrors, GarbageStlReportsAssimpError) {
  const ScratchDir dir;
  expect_asset_error(dir.write("garbage.stl", random_bytes(4096)),
                     {"cannot read mesh file", "STL"});
}

TEST(MeshLoaderErrors, GarbageColladaReportsAssimpError) {
  const ScratchDir dir;
  expect_asset_error(dir.write("garbage.dae", random_bytes(4096)), {"cannot read mesh file"});
}

TEST(MeshLoaderErrors, GarbageObjIsEmpty) {
  // The OBJ reader skips lines it does not understand, so random bytes read as an empty scene.
  const ScratchDir dir;
  expect_asset_error(dir.write("garbage.obj", random_bytes(4096)), {"no meshes"});
}

TEST(MeshLoaderErrors, EmptyFile) {
  const ScratchDir dir;
  expect_asset_error(dir.write("empty.obj", ""), {"empty"});
}

TEST(MeshLoaderErrors, ObjWithVerticesButNoFaces) {
  const ScratchDir dir;
  expect_asset_error(dir.write("points.obj", "o cloud\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"),
                     {"no meshes"});
}

TEST(MeshLoaderErrors, ObjWithOnlyLines) {
  const ScratchDir dir;
  expect_asset_error(dir.write("lines.obj", "o wire\nv 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\nl 2 3\n"),
                     {"no triangles"});
}

TEST(MeshLoaderErrors, NanVertex) {
  const ScratchDir dir;
  expect_asset_error(dir.write("nan.obj", "o tri\nv 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n"),
                     {"non-finite vertex", "nan"});
}

TEST(MeshLoaderErrors, InfiniteVertex) {
  const ScratchDir dir;
  expect_asset_error(dir.write("inf.obj", "o tri\nv 0 0 0\nv 1 0 0\nv inf 1 0\nf 1 2 3\n"),
                     {"non-finite vertex", "inf"});
}

TEST(MeshLoaderErrors, ADirectoryIsNotAMesh) {
  const ScratchDir dir;
  expect_asset_error(dir.path(), {"not a regular file"});
}

}  // namespace
}  // namespace rvs::engine
