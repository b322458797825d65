// Tests for engine/assets/asset_manifest: the committed manifests load with the documented
// values, and every kind of bad manifest gives an AssetError naming the file, JSON path and reason.
#include "engine/assets/asset_manifest.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "asset_test_support.hpp"

namespace rvs::engine {
namespace {

using test::find_part;
using test::ScratchDir;
using test::source_path;

TEST(CommittedManifests, QuadrotorLoadsWithMassProperties) {
  const Asset asset = load_asset(source_path("assets/quadrotor/manifest.json"));
  EXPECT_EQ(asset.name, "q250");
  EXPECT_EQ(asset.model.name, "q250");
  EXPECT_GE(asset.mass.mass_kg, 0.8);
  EXPECT_LE(asset.mass.mass_kg, 1.0);
  EXPECT_NEAR(asset.mass.inertia_kg_m2(0, 0), 0.0045, 1e-9);
  EXPECT_NEAR(asset.mass.inertia_kg_m2(2, 2), 0.0080, 1e-9);
  ASSERT_NE(find_part(asset.model, "camera"), nullptr);
  EXPECT_TRUE(
      find_part(asset.model, "camera")->colour.isApprox(Eigen::Vector3f(0.2f, 0.2f, 0.22f)));
  EXPECT_NEAR(asset.model.bounds().sizes().x(), 0.305, 0.01);
}

TEST(CommittedManifests, BallIsATennisBall) {
  const AssetManifest manifest = load_manifest(source_path("assets/ball/manifest.json"));
  EXPECT_TRUE(manifest.import.scale.isApprox(Eigen::Vector3d::Constant(0.0335)));
  const Asset asset = load_asset(manifest);
  EXPECT_EQ(asset.name, "tennis_ball");
  EXPECT_DOUBLE_EQ(asset.mass.mass_kg, 0.057);
  EXPECT_TRUE(asset.mass.inertia_kg_m2.isDiagonal());
  const Eigen::Vector3d size = asset.model.bounds().sizes();
  EXPECT_NEAR(size.x(), 2 * 0.0335, 1e-6);
  EXPECT_NEAR(size.z(), 2 * 0.0335, 1e-6);
  // No .mtl: the manifest's default colour applies, not assimp's grey default material.
  EXPECT_TRUE(asset.model.parts[0].colour.isApprox(Eigen::Vector3f(0.78f, 0.88f, 0.18f)));
}

/// A scratch folder with a copy of the ball mesh and a manifest beside it.
class ManifestTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_.write("ball.obj", test::read_bytes(source_path("assets/ball/ball.obj")));
  }

  std::string write_manifest(const std::string& json) const {
    return dir_.write("manifest.json", json);
  }

  /// Loads the manifest (and the asset) and expects an AssetError with all `fragments`.
  void expect_error(const std::string& json, const std::vector<std::string>& fragments) const {
    const std::string path = write_manifest(json);
    try {
      load_asset(path);
      ADD_FAILURE() << "no AssetError for manifest " << json;
    } catch (const AssetError& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find(path), std::string::npos) << "file not named: " << message;
      for (const auto& fragment : fragments)
        EXPECT_NE(message.find(fragment), std::string::npos)
            << "missing \"" << fragment << "\" in: " << message;
    }
  }

  ScratchDir dir_;
};

constexpr const char* kMassAndInertia =
    R"("mass_kg": 0.057, "inertia_kg_m2": [3.6e-5, 3.6e-5, 3.6e-5])";

std::string manifest_with(const std::string& extra) {
  return std::string(R"({"file": "ball.obj", )") + extra + "}";
}

TEST_F(ManifestTest, MinimalManifestUsesDefaults) {
  const AssetManifest m = load_manifest(write_manifest(manifest_with(kMassAndInertia)));
  EXPECT_EQ(m.name, "ball");
  EXPECT_EQ(m.mesh_path, dir_.file("ball.obj"));
  EXPECT_TRUE(m.import.scale.isApprox(Eigen::Vector3d::Ones()));
  EXPECT_TRUE(m.import.rotation.isIdentity());
  EXPECT_TRUE(m.import.translation.isZero());
}

TEST_F(ManifestTest, FullMatrixFormsAndVectorScale) {
  const AssetManifest m = load_manifest(write_manifest(manifest_with(
      R"("scale": [1, 2, 3], "rotation": [[0, -1, 0], [1, 0, 0], [0, 0, 1]],
         "translation_m": [0.1, 0, 0], "colours": {"ball": [1, 0, 0]}, "mass_kg": 1,
         "inertia_kg_m2": [[2, 0.1, 0], [0.1, 2, 0], [0, 0, 3]])")));
  EXPECT_TRUE(m.import.scale.isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_TRUE((m.import.rotation * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY()));
  EXPECT_DOUBLE_EQ(m.mass.inertia_kg_m2(0, 1), 0.1);
  EXPECT_TRUE(m.import.part_colours.at("ball").isApprox(Eigen::Vector3f(1, 0, 0)));
  const Asset asset = load_asset(m);
  EXPECT_NEAR(asset.model.bounds().max().x(), 0.1 + 2.0, 1e-6);  // y scaled by 2, turned onto x
}

TEST_F(ManifestTest, RpyDegrees) {
  const AssetManifest m = load_manifest(write_manifest(
      manifest_with(std::string(R"("rotation_rpy_deg": [0, 0, 90], )") + kMassAndInertia)));
  EXPECT_TRUE((m.import.rotation * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY()));
}

TEST_F(ManifestTest, MissingManifest) {
  const std::string path = dir_.file("absent.json");
  try {
    load_manifest(path);
    ADD_FAILURE();
  } catch (const AssetError& e) {
    EXPECT_NE(std::string(e.what()).find(path + ": manifest file not found"), std::string::npos)
        << e.what();
  }
}

TEST_F(ManifestTest, InvalidJsonNamesLine) {
  expect_error("{\n  \"file\": \"ball.obj\",\n  \"mass_kg\": \n}", {"invalid JSON", "line 4"});
}

TEST_F(ManifestTest, NotAnObject) { expect_error("[1, 2]", {"$:", "expected a JSON object"}); }

TEST_F(ManifestTest, MisspeltKeySuggestsTheRightOne) {
  expect_error(manifest_with(R"("mas_kg": 0.057, "inertia_kg_m2": [1, 1, 1])"),
               {"$.mas_kg", "unknown key \"mas_kg\"", "did you mean \"mass_kg\"?"});
  expect_error(manifest_with(std::string(R"("colors": {}, )") + kMassAndInertia),
               {"$.colors", "did you mean \"colours\"?"});
}

TEST_F(ManifestTest, MissingRequiredKeys) {
  expect_error(R"({"mass_kg": 1, "inertia_kg_m2": [1, 1, 1]})", {"$.file", "missing required key"});
  expect_error(manifest_with(R"("inertia_kg_m2": [1, 1, 1])"),
               {"$.mass_kg", "missing required key"});
  expect_error(manifest_with(R"("mass_kg": 1)"), {"$.inertia_kg_m2", "missing required key"});
}

TEST_F(ManifestTest, MissingMeshFile) {
  expect_error(std::string(R"({"file": "nope.obj", )") + kMassAndInertia + "}",
               {"$.file", "mesh file \"nope.obj\" not found", "relative to the manifest"});
}

TEST_F(ManifestTest, BrokenMeshNamesManifestAndMesh) {
  const std::string mesh =
      dir_.write("broken.obj", "o tri\nv 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n");
  expect_error(std::string(R"({"file": "broken.obj", )") + kMassAndInertia + "}",
               {"$.file", mesh, "non-finite vertex"});
}

TEST_F(ManifestTest, NonPositiveMass) {
  expect_error(manifest_with(R"("mass_kg": -0.5, "inertia_kg_m2": [1, 1, 1])"),
               {"$.mass_kg", "must be > 0 kg", "-0.5"});
  expect_error(manifest_with(R"("mass_kg": 0, "inertia_kg_m2": [1, 1, 1])"),
               {"$.mass_kg", "must be > 0 kg"});
}

TEST_F(ManifestTest, WrongTypes) {
  expect_error(manifest_with(R"("mass_kg": "heavy", "inertia_kg_m2": [1, 1, 1])"),
               {"$.mass_kg", "expected a number, got string"});
  expect_error(manifest_with(std::string(R"("scale": [1, 2], )") + kMassAndInertia),
               {"$.scale", "got an array of 2"});
  expect_error(manifest_with(std::string(R"("scale": [1, true, 1], )") + kMassAndInertia),
               {"$.scale[1]", "expected a number, got boolean"});
  expect_error(manifest_with(std::string(R"("colours": [1, 0, 0], )") + kMassAndInertia),
               {"$.colours", "expected an object"});
  expect_error(R"({"file": 3, "mass_kg": 1, "inertia_kg_m2": [1, 1, 1]})",
               {"$.file", "expected a string, got number"});
}

TEST_F(ManifestTest, AsymmetricInertia) {
  expect_error(
      manifest_with(R"("mass_kg": 1, "inertia_kg_m2": [[2, 0.1, 0], [0, 2, 0], [0, 0, 3]])"),
      {"$.inertia_kg_m2", "not symmetric", "[0][1] = 0.1", "[1][0] = 0"});
}

TEST_F(ManifestTest, InertiaNotPositiveDefinite) {
  expect_error(manifest_with(R"("mass_kg": 1, "inertia_kg_m2": [1, -1, 1])"),
               {"$.inertia_kg_m2", "not positive definite"});
  expect_error(manifest_with(R"("mass_kg": 1, "inertia_kg_m2": [[1, 2, 0], [2, 1, 0], [0, 0, 1]])"),
               {"$.inertia_kg_m2", "not positive definite"});
}

TEST_F(ManifestTest, InertiaNoRigidBodyHas) {
  expect_error(manifest_with(R"("mass_kg": 1, "inertia_kg_m2": [1, 1, 3])"),
               {"$.inertia_kg_m2", "I1 + I2 >= I3"});
}

TEST_F(ManifestTest, BadScaleAndRotation) {
  expect_error(manifest_with(std::string(R"("scale": -1, )") + kMassAndInertia),
               {"$.scale", "must be > 0"});
  expect_error(manifest_with(std::string(R"("scale": [1, 0, 1], )") + kMassAndInertia),
               {"$.scale[1]", "must be > 0"});
  expect_error(manifest_with(std::string(R"("rotation": [[1, 0, 0], [0, 1, 0], [0, 0, -1]], )") +
                             kMassAndInertia),
               {"$.rotation", "not a proper rotation"});
  expect_error(manifest_with(std::string(R"("rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
                                             "rotation_rpy_deg": [0, 0, 0], )") +
                             kMassAndInertia),
               {"$.rotation", "not both"});
}

TEST_F(ManifestTest, BadColours) {
  expect_error(
      manifest_with(std::string(R"("colours": {"ball": [1.5, 0, 0]}, )") + kMassAndInertia),
      {"$.colours.ball[0]", "outside [0, 1]"});
  expect_error(manifest_with(std::string(R"("colours": {"bal": [1, 0, 0]}, )") + kMassAndInertia),
               {"$.colours.bal", "no part named \"bal\"", "parts: ball"});
}

}  // namespace
}  // namespace rvs::engine
