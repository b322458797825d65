// The IBVS baseline (control/ibvs.hpp): the virtual image plane really removes roll and pitch, the
// moment features are the targets' centroid in the virtual frame, α follows the yaw, and the cascade
// hovers at the goal, turns the thrust towards it when away, and stays finite and inside its bounds.
#include "control/ibvs.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "manifold/so3.hpp"
#include "support/random_samples.hpp"

namespace rvs {
namespace {

constexpr double kG = 9.81;
// The downward camera of scripts/paper/compare_*.lua: camera x → body y, camera y → −body x, z → z.
const Mat3 kBodyRCamera = (Mat3() << 0, -1, 0, 1, 0, 0, 0, 0, 1).finished();
// Four ground targets (world NED, z = 0 is the ground) in a 0.6 × 0.4 m rectangle.
const std::array<Vec3, 4> kTargets{Vec3(0.3, -0.2, 0), Vec3(-0.3, -0.2, 0), Vec3(0.3, 0.2, 0), Vec3(-0.3, 0.2, 0)};

struct Pose {
  Mat3 world_R_body = Mat3::Identity();
  Vec3 world_p = Vec3(0, 0, -1);
};

Mat3 rpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
          Eigen::AngleAxisd(roll, Vec3::UnitX())).toRotationMatrix();
}

// The targets in C seen from a pose (camera at the body origin), and gravity in B.
std::array<Vec3, kMaxTargets> view(const Pose& x) {
  std::array<Vec3, kMaxTargets> c{};
  for (int k = 0; k < 4; ++k) c[k] = kBodyRCamera.transpose() * (x.world_R_body.transpose() * (kTargets[k] - x.world_p));
  return c;
}
Vec3 body_gravity(const Pose& x) { return x.world_R_body.transpose() * Vec3(0, 0, kG); }

IbvsController goal_at_one_metre() {
  IbvsController c{IbvsSettings{}};
  c.set_goal(view(Pose{}), 4, kBodyRCamera, kG);
  return c;
}

TEST(Ibvs, VirtualPlaneRemovesRollAndPitch) {
  testing::Samples rng(3);
  const IbvsController c = goal_at_one_metre();
  for (int i = 0; i < 200; ++i) {
    Pose level;
    level.world_p = Vec3(rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), rng.uniform(-3.0, -0.8));
    const double yaw = rng.uniform(-1.0, 1.0);
    level.world_R_body = rpy(0, 0, yaw);
    Pose tilted = level;
    tilted.world_R_body = rpy(rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), yaw);
    const ImageMoments a = image_moments(view(level), 4, kBodyRCamera, body_gravity(level), c.goal().area, 1.0);
    const ImageMoments b = image_moments(view(tilted), 4, kBodyRCamera, body_gravity(tilted), c.goal().area, 1.0);
    ASSERT_TRUE(a.valid && b.valid);
    EXPECT_LT((a.s - b.s).norm(), 1e-9);
    EXPECT_NEAR(a.alpha, b.alpha, 1e-9);
  }
}

TEST(Ibvs, FeaturesAreTheTargetsCentroidInTheVirtualFrame) {
  // With the goal's a* and Z*, (x_n, y_n, a_n) is the centroid relative to the camera in V (x right,
  // y back, z down) in metres, wherever the drone is above the targets (level, heading 0).
  const IbvsController c = goal_at_one_metre();
  EXPECT_NEAR(c.goal().s.z(), 1.0, 1e-12);
  EXPECT_LT(c.goal().s.head<2>().norm(), 1e-12);
  testing::Samples rng(5);
  for (int i = 0; i < 100; ++i) {
    Pose x;
    x.world_p = Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-3.0, -0.5));
    x.world_R_body = rpy(rng.uniform(-0.4, 0.4), rng.uniform(-0.4, 0.4), 0.0);
    const ImageMoments m = image_moments(view(x), 4, kBodyRCamera, body_gravity(x), c.goal().area, 1.0);
    ASSERT_TRUE(m.valid);
    const Vec3 centroid_world = -x.world_p;  // targets' centroid is the world origin
    const Vec3 expected(centroid_world.y(), -centroid_world.x(), centroid_world.z());
    EXPECT_LT((m.s - expected).norm(), 1e-9) << "at " << x.world_p.transpose();
  }
}

TEST(Ibvs, OrientationMomentTurnsAgainstTheYaw) {
  const IbvsController c = goal_at_one_metre();
  for (double yaw : {-1.2, -0.4, 0.1, 0.7, 1.3}) {
    Pose x;
    x.world_R_body = rpy(0.1, -0.2, yaw);
    const ImageMoments m = image_moments(view(x), 4, kBodyRCamera, body_gravity(x), c.goal().area, 1.0);
    double d = m.alpha - c.goal().alpha + yaw;  // α = α* − ψ, modulo π
    d -= M_PI * std::round(d / M_PI);
    EXPECT_NEAR(d, 0.0, 1e-9) << "yaw " << yaw;
  }
}

TEST(Ibvs, HoversAtTheGoal) {
  const IbvsController c = goal_at_one_metre();
  const auto r = c.command(view(Pose{}), 4, Vec3(0, 0, kG), Vec3::Zero());
  ASSERT_TRUE(r.servoing);
  EXPECT_LT(r.command.head<3>().norm(), 1e-9);
  EXPECT_NEAR(r.command[3], kG, 1e-9);
}

TEST(Ibvs, AwayFromTheGoalTheThrustTurnsTowardsItAndYawIsCorrected) {
  const IbvsController c = goal_at_one_metre();
  testing::Samples rng(9);
  for (int i = 0; i < 100; ++i) {
    Pose x;
    x.world_p = Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), -1.0);
    if (x.world_p.head<2>().norm() < 0.2) continue;
    const double yaw = rng.uniform(-0.5, 0.5);
    x.world_R_body = rpy(0, 0, yaw);
    const auto r = c.command(view(x), 4, body_gravity(x), Vec3::Zero());
    ASSERT_TRUE(r.servoing);
    // One small step of the commanded rate: the thrust (−b3, world) gains a component towards the goal.
    const Mat3 next = x.world_R_body * so3::Exp(Vec3(r.command.head<3>() * 0.01));
    const Vec3 thrust_world = -next.col(2);
    const Vec3 to_goal = -x.world_p;
    EXPECT_GT(thrust_world.head<2>().dot(to_goal.head<2>()), 0.0) << "at " << x.world_p.transpose();
    // And the yaw rate (about gravity) brings the heading back to 0.
    EXPECT_LT(r.command.head<3>().dot(body_gravity(x).normalized()) * yaw, 0.0) << "yaw " << yaw;
  }
}

TEST(Ibvs, CommandsAreFiniteAndInsideTheBoundsEverywhere) {
  IbvsSettings s;
  s.u_min = Vec4(-3, -3, -1, 2);
  s.u_max = Vec4(3, 3, 1, 15);
  IbvsController c(s);
  c.set_goal(view(Pose{}), 4, kBodyRCamera, kG);
  testing::Samples rng(13);
  for (int i = 0; i < 500; ++i) {
    Pose x;
    x.world_p = Vec3(rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-6, -0.3));
    x.world_R_body = rpy(rng.uniform(-1.2, 1.2), rng.uniform(-1.2, 1.2), rng.uniform(-3, 3));
    const Vec3 v(rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-5, 5));
    const int count = i % 5;  // 0 … 4 points: fewer than four is velocity damping only
    const auto r = c.command(view(x), count, body_gravity(x), v);
    ASSERT_TRUE(r.command.allFinite());
    EXPECT_TRUE((r.command.array() >= s.u_min.array()).all() && (r.command.array() <= s.u_max.array()).all());
    if (count < 4) {
      EXPECT_FALSE(r.servoing);
    }
  }
}

TEST(Ibvs, SettingsAreValidated) {
  IbvsSettings s;
  EXPECT_EQ(s.validate(), "");
  s.k_attitude = 0.0;
  EXPECT_NE(s.validate().find("k_attitude"), std::string::npos);
  s = IbvsSettings{};
  s.min_points = 2;
  EXPECT_NE(s.validate().find("min_points"), std::string::npos);
}

}  // namespace
}  // namespace rvs
