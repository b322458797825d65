// CollisionChecker against real FCL: analytic box and sphere distances, a 30 m/s ball through a thin
// arm (continuous check), near misses, contact episodes, ball removal, bad models, cost per step.
#include "engine/collision/collision_checker.hpp"

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/distance.h>
#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>

#include "support/allocation_counter.hpp"
#include "support/random_samples.hpp"

namespace rvs::engine {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDt = 1e-3;                // s, physics step
constexpr double kTennisRadius = 0.0335;    // m

// ---------------------------------------------------------------------------------------------------
// Meshes built here, so the tests know their exact geometry.

// A closed box (12 triangles, counter-clockwise from outside) centred at `centre`, rotated by `R`.
TriangleMesh box_mesh(const std::string& name, const Eigen::Vector3d& half,
                      const Eigen::Vector3d& centre = Eigen::Vector3d::Zero(),
                      const Eigen::Matrix3d& R = Eigen::Matrix3d::Identity()) {
  TriangleMesh m;
  m.name = name;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d corner((i & 1) ? half.x() : -half.x(), (i & 2) ? half.y() : -half.y(),
                                 (i & 4) ? half.z() : -half.z());
    m.vertices.push_back(centre + R * corner);
  }
  // Faces -x, +x, -y, +y, -z, +z as two triangles each, wound for outward normals.
  const int faces[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  for (const auto& f : faces) {
    m.triangles.emplace_back(f[0], f[1], f[2]);
    m.triangles.emplace_back(f[0], f[2], f[3]);
  }
  return m;
}

// A closed prism with an n-gon section around the body z axis (motors, propeller discs).
TriangleMesh disc_mesh(const std::string& name, const Eigen::Vector3d& centre, double radius,
                       double z_top, double z_bottom, int n) {
  TriangleMesh m;
  m.name = name;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * kPi * i / n;
    const Eigen::Vector3d rim(centre.x() + radius * std::cos(a), centre.y() + radius * std::sin(a),
                              0.0);
    m.vertices.push_back(rim + Eigen::Vector3d(0, 0, z_top));
    m.vertices.push_back(rim + Eigen::Vector3d(0, 0, z_bottom));
  }
  const int top = static_cast<int>(m.vertices.size());
  m.vertices.push_back(Eigen::Vector3d(centre.x(), centre.y(), z_top));
  m.vertices.push_back(Eigen::Vector3d(centre.x(), centre.y(), z_bottom));
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    m.triangles.emplace_back(2 * i, 2 * j, 2 * i + 1);
    m.triangles.emplace_back(2 * j, 2 * j + 1, 2 * i + 1);
    m.triangles.emplace_back(top, 2 * j, 2 * i);
    m.triangles.emplace_back(top + 1, 2 * i + 1, 2 * j + 1);
  }
  return m;
}

Model box_model(const Eigen::Vector3d& half) {
  Model model;
  model.name = "box";
  model.parts.push_back(box_mesh("box", half));
  return model;
}

// Icosahedron subdivided `levels` times, vertices pushed onto the sphere of radius R.
Model icosphere_model(double R, int levels) {
  const double p = (1.0 + std::sqrt(5.0)) / 2.0;
  TriangleMesh m;
  m.name = "icosphere";
  m.vertices = {{-1, p, 0}, {1, p, 0}, {-1, -p, 0}, {1, -p, 0}, {0, -1, p}, {0, 1, p},
                {0, -1, -p}, {0, 1, -p}, {p, 0, -1}, {p, 0, 1}, {-p, 0, -1}, {-p, 0, 1}};
  m.triangles = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                 {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                 {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                 {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (auto& v : m.vertices) v = R * v.normalized();
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<int, int>, int> midpoint;
    auto mid = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      const auto it = midpoint.find(key);
      if (it != midpoint.end()) return it->second;
      m.vertices.push_back(R * (m.vertices[a] + m.vertices[b]).normalized());
      return midpoint[key] = static_cast<int>(m.vertices.size()) - 1;
    };
    std::vector<Eigen::Vector3i> finer;
    for (const auto& t : m.triangles) {
      const int ab = mid(t[0], t[1]), bc = mid(t[1], t[2]), ca = mid(t[2], t[0]);
      finer.emplace_back(t[0], ab, ca);
      finer.emplace_back(t[1], bc, ab);
      finer.emplace_back(t[2], ca, bc);
      finer.emplace_back(ab, bc, ca);
    }
    m.triangles = finer;
  }
  Model model;
  model.name = "icosphere";
  model.parts.push_back(m);
  return model;
}

// One thin arm along body x: 0.25 m x 0.02 m x 0.01 m, centred at the origin.
const Eigen::Vector3d kArmHalf(0.125, 0.010, 0.005);
Model arm_model() {
  Model model;
  model.name = "arm";
  model.parts.push_back(box_mesh("arm", kArmHalf));
  return model;
}

// A Q250-like quadrotor in FRD: body, X arms, motors (24-gons), propeller discs (48-gons); ~1200
// triangles, the size of the real asset.
Model quad_model() {
  Model model;
  model.name = "quad";
  model.parts.push_back(box_mesh("body", {0.055, 0.030, 0.020}, {0, 0, -0.010}));
  for (int k = 0; k < 4; ++k) {
    const double yaw = kPi / 4.0 + k * kPi / 2.0;
    const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Vector3d tip = R * Eigen::Vector3d(0.125, 0, 0);
    model.parts.push_back(box_mesh("arm" + std::to_string(k), {0.0675, 0.007, 0.002},
                                   R * Eigen::Vector3d(0.0675, 0, 0), R));
    model.parts.push_back(disc_mesh("motor" + std::to_string(k), tip, 0.014, -0.020, -0.002, 24));
    model.parts.push_back(disc_mesh("prop" + std::to_string(k), tip, 0.064, -0.026, -0.024, 48));
  }
  return model;
}

// Distance from a point to a solid axis-aligned box centred at the origin (0 inside).
double box_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& half) {
  return (p.cwiseAbs() - half).cwiseMax(0.0).norm();
}

Eigen::Isometry3d random_pose(testing::Samples& s) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Eigen::Vector4d q = s.normal_vector<4>();
  T.linear() = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  T.translation() = s.uniform_vector<3>(-5.0, 5.0);
  return T;
}

// A ball at rest at `world_p` (prev = current), checked once.
void check_static(CollisionChecker& checker, BallId id, const Eigen::Isometry3d& world_T_body,
                  const Eigen::Vector3d& world_p, double t) {
  const std::vector<BallMotion> balls{{id, world_p, world_p}};
  checker.step(t - kDt, t, world_T_body, world_T_body, balls);
}

// Fires a ball in a straight line at `velocity` (m/s) from `world_p0` for `steps` 1 ms steps
// against a drone at rest at `world_T_body`; returns the clearance at every step instant.
std::vector<double> fire(CollisionChecker& checker, BallId id, const Eigen::Isometry3d& world_T_body,
                         const Eigen::Vector3d& world_p0, const Eigen::Vector3d& velocity,
                         int steps) {
  std::vector<double> clearances;
  std::vector<BallMotion> balls(1);
  for (int k = 1; k <= steps; ++k) {
    balls[0] = {id, world_p0 + (k - 1) * kDt * velocity, world_p0 + k * kDt * velocity};
    checker.step((k - 1) * kDt, k * kDt, world_T_body, world_T_body, balls);
    clearances.push_back(checker.ball(id).clearance);
  }
  return clearances;
}

// ---------------------------------------------------------------------------------------------------

// FCL's BVH-versus-sphere distance ends in an analytic point-triangle projection and, with
// rel_err = abs_err = 0, the traversal is exact (it prunes only boxes farther than the best so far).
// So the result is the true distance to rounding, and 1e-9 m is a fair bound (FCL's GJK tolerance,
// 1e-6, does not enter this path).
TEST(CollisionChecker, BoxDistanceMatchesAnalyticAtRandomPoses) {
  const Eigen::Vector3d half(0.10, 0.05, 0.02);
  CollisionChecker checker(box_model(half));
  testing::Samples s(20240611);
  int checked = 0;
  for (int i = 0; i < 400 && checked < 200; ++i) {
    const double r = s.uniform(0.01, 0.05);
    const Eigen::Vector3d body_p = s.uniform_vector<3>(-0.6, 0.6);
    const double expected = box_distance(body_p, half) - r;
    if (expected <= 1e-4) continue;  // overlap is tested below
    const Eigen::Isometry3d world_T_body = random_pose(s);
    checker.add_ball(i, r);
    check_static(checker, i, world_T_body, world_T_body * body_p, 1.0);
    const BallClearance& b = checker.ball(i);
    EXPECT_NEAR(b.clearance, expected, 1e-9) << "pose " << i << ", body_p " << body_p.transpose();
    EXPECT_FALSE(b.clearance_is_lower_bound);
    EXPECT_FALSE(b.in_contact);
    checker.remove_ball(i);
    ++checked;
  }
  EXPECT_GE(checked, 100);
  EXPECT_TRUE(checker.events().empty());
}

TEST(CollisionChecker, OverlapIsReportedWithPenetrationAndContactPoint) {
  const Eigen::Vector3d half(0.10, 0.05, 0.02);
  CollisionChecker checker(box_model(half));
  testing::Samples s(7);
  for (int i = 0; i < 50; ++i) {
    const double r = 0.03;
    // Centre outside the +z face, closer to it than the radius.
    const double gap = s.uniform(0.001, 0.029);
    const Eigen::Vector3d body_p(s.uniform(-0.09, 0.09), s.uniform(-0.04, 0.04), half.z() + gap);
    const Eigen::Isometry3d world_T_body = random_pose(s);
    checker.add_ball(i, r);
    check_static(checker, i, world_T_body, world_T_body * body_p, 2.0 + i);
    const BallClearance& b = checker.ball(i);
    EXPECT_NEAR(b.clearance, gap - r, 1e-9);
    EXPECT_TRUE(b.in_contact);
    ASSERT_EQ(checker.events().size(), static_cast<std::size_t>(i + 1));
    const ContactEvent& e = checker.events().back();
    EXPECT_EQ(e.ball_id, i);
    EXPECT_NEAR(e.t, 2.0 + i, 1e-12);  // no relative motion: the overlap is seen at the instant
    EXPECT_NEAR(e.penetration, r - gap, 1e-9);
    EXPECT_FALSE(e.between_steps);
    const Eigen::Vector3d body_contact(body_p.x(), body_p.y(), half.z());
    EXPECT_LT((e.world_p_contact - world_T_body * body_contact).norm(), 1e-9);
    checker.remove_ball(i);
  }
  EXPECT_LT(checker.min_clearance(), 0.0);
}

// The icosphere is inscribed in the sphere of radius R and contains the ball of radius r_in (the
// smallest distance from the centre to a face plane), so for a centre at distance D outside it the
// distance to the mesh lies in [D - R, D - r_in]: the faceting error is R - r_in.
TEST(CollisionChecker, IcosphereDistanceWithinFacetingError) {
  const double R = 0.1;
  const Model model = icosphere_model(R, 3);
  const TriangleMesh& m = model.parts[0];
  double r_in = R;
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d n =
        (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]).normalized();
    r_in = std::min(r_in, std::abs(n.dot(m.vertices[t[0]])));
  }
  const double faceting = R - r_in;
  ASSERT_GT(faceting, 0.0);
  ASSERT_LT(faceting, 1e-3);  // 1280 faces: under a millimetre on a 10 cm sphere

  CollisionChecker checker(model);
  EXPECT_EQ(checker.triangle_count(), 1280u);
  EXPECT_NEAR(checker.bounding_radius(), R, 1e-12);
  testing::Samples s(99);
  for (int i = 0; i < 200; ++i) {
    const double r = s.uniform(0.01, 0.05);
    const double D = s.uniform(R + r + 2e-3, 0.8);
    const Eigen::Isometry3d world_T_body = random_pose(s);
    const Eigen::Vector3d body_p = s.on_sphere(D);
    checker.add_ball(i, r);
    check_static(checker, i, world_T_body, world_T_body * body_p, 1.0);
    const double c = checker.ball(i).clearance;
    EXPECT_GE(c, D - R - r - 1e-12);
    EXPECT_LE(c, D - R - r + faceting + 1e-12);
    checker.remove_ball(i);
  }
}

// The checker runs FCL's traversal nodes itself (to avoid fcl::distance's per-call allocations);
// this pins its answers to the public fcl::distance on the same BVH, for the point query (clearance
// at an instant) and the segment query (minimum over a step), so an FCL change cannot slip by.
TEST(CollisionChecker, AgreesWithPublicFclDistance) {
  const Model model = quad_model();
  fcl::BVHModel<fcl::OBBRSSd> bvh;
  bvh.beginModel();
  for (const auto& part : model.parts) {
    std::vector<fcl::Vector3d> v(part.vertices.begin(), part.vertices.end());
    std::vector<fcl::Triangle> t;
    for (const auto& tri : part.triangles) t.emplace_back(tri[0], tri[1], tri[2]);
    bvh.addSubModel(v, t);
  }
  bvh.endModel();
  auto fcl_distance = [&](const fcl::CollisionGeometryd& shape, const fcl::Transform3d& tf) {
    fcl::DistanceRequestd request;
    request.gjk_solver_type = fcl::GST_INDEP;
    request.distance_tolerance = 1e-9;
    fcl::DistanceResultd result;
    fcl::distance(&bvh, fcl::Transform3d::Identity(), &shape, tf, request, result);
    return result.min_distance;
  };

  CollisionChecker checker(model);
  testing::Samples s(4242);
  const double r = 0.02;
  int compared = 0;
  for (int i = 0; i < 300; ++i) {
    const Eigen::Vector3d a = s.uniform_vector<3>(-0.3, 0.3);
    const Eigen::Vector3d b = a + s.uniform_vector<3>(-0.04, 0.04);
    // A point, not a sphere of radius r: FCL 0.7 reads an uninitialised leaf distance when a
    // sphere overlaps a face (valgrind shows it), which is why the checker queries points too.
    const fcl::Sphered point(0.0);
    const double da = fcl_distance(point, fcl::Transform3d(Eigen::Translation3d(a))) - r;
    const double db = fcl_distance(point, fcl::Transform3d(Eigen::Translation3d(b))) - r;
    fcl::Capsuled capsule(0.0, (b - a).norm());
    fcl::Transform3d tf = fcl::Transform3d::Identity();
    tf.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), (b - a).normalized())
                      .toRotationMatrix();
    tf.translation() = 0.5 * (a + b);
    const double dseg = fcl_distance(capsule, tf);
    if (da <= 1e-4 || db <= 1e-4 || dseg <= r + 1e-4) continue;  // contacts are tested elsewhere
    checker.add_ball(i, r);
    const std::vector<BallMotion> balls{{i, a, b}};
    checker.step(0.0, kDt, Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity(), balls);
    EXPECT_NEAR(checker.ball(i).clearance, db, 1e-12);
    EXPECT_NEAR(checker.ball(i).min_clearance, dseg - r, 1e-9);
    checker.remove_ball(i);
    ++compared;
  }
  EXPECT_GE(compared, 100);
  EXPECT_TRUE(checker.events().empty());
}

// A 5 mm pellet at 30 m/s crosses the 10 mm arm (contact span 20 mm of travel) between two step
// instants 30 mm apart, so no instant sees an overlap: only the continuous check can catch it.
TEST(CollisionChecker, FastBallThroughThinArmIsCaughtBetweenSteps) {
  CollisionChecker checker(arm_model());
  const double r = 0.005;
  checker.add_ball(1, r);
  Eigen::Isometry3d world_T_body = Eigen::Isometry3d::Identity();
  world_T_body.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  world_T_body.translation() = Eigen::Vector3d(1.0, -2.0, -1.5);
  // Straight up through the arm (−z body) at x = 0.05; instants at z = +0.015 + 0.030 k.
  const Eigen::Vector3d body_v(0.0, 0.0, -30.0);
  const Eigen::Vector3d body_p0(0.05, 0.0, 0.015 + 0.030 * 5);
  const auto clearances = fire(checker, 1, world_T_body, world_T_body * body_p0,
                               world_T_body.linear() * body_v, 12);
  for (double c : clearances) EXPECT_GT(c, 0.0);  // a discrete check would have seen nothing

  ASSERT_EQ(checker.events().size(), 1u);
  const ContactEvent& e = checker.events()[0];
  // Centre at z = +0.015 at t = 5 ms; first touch when it reaches +0.010: 1/6 ms later.
  const double t_touch = 5e-3 + 0.005 / 30.0;
  EXPECT_NEAR(e.t, t_touch, 1e-3);
  EXPECT_NEAR(e.t, t_touch, 1e-7);
  EXPECT_EQ(e.ball_id, 1);
  EXPECT_TRUE(e.between_steps);
  EXPECT_EQ(e.penetration, 0.0);
  EXPECT_LT((e.world_p_contact - world_T_body * Eigen::Vector3d(0.05, 0.0, 0.005)).norm(), 1e-6);
  EXPECT_EQ(checker.min_clearance(), 0.0);
  EXPECT_EQ(checker.ball(1).min_clearance, 0.0);
  EXPECT_EQ(checker.ball(1).contact_count, 1u);
  EXPECT_FALSE(checker.ball(1).in_contact);  // it came out the other side
}

// The same with a tennis ball and with the drone moving and yawing fast, so the sweep is done
// along a relative path that is not a world-frame straight line.
TEST(CollisionChecker, FastBallAgainstMovingRotatingArm) {
  CollisionChecker checker(arm_model());
  checker.add_ball(3, kTennisRadius);
  const Eigen::Vector3d drone_v(2.0, -1.0, 0.5);  // m/s, world
  const double yaw_rate = 10.0;                   // rad/s
  auto pose = [&](double t) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(yaw_rate * t, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T.translation() = drone_v * t;
    return T;
  };
  // Ball from below the arm's tip region, straight up in the world at 30 m/s; it reaches the arm's
  // lower face plane (z = +0.005 + r) at t = 10.5 ms in world terms.
  const double t_hit = 10.5e-3;
  const Eigen::Vector3d world_v(0.0, 0.0, -30.0);
  const Eigen::Vector3d world_hit =
      pose(t_hit) * Eigen::Vector3d(0.08, 0.0, 0.005 + kTennisRadius);
  std::vector<BallMotion> balls(1);
  int first_overlap_step = -1;
  for (int k = 1; k <= 25; ++k) {
    const double t0 = (k - 1) * kDt, t1 = k * kDt;
    balls[0] = {3, world_hit + (t0 - t_hit) * world_v, world_hit + (t1 - t_hit) * world_v};
    checker.step(t0, t1, pose(t0), pose(t1), balls);
    if (first_overlap_step < 0 && checker.ball(3).clearance <= 0.0) first_overlap_step = k;
  }
  ASSERT_EQ(checker.events().size(), 1u);
  const ContactEvent& e = checker.events()[0];
  // The arm's own motion between instants (0.5 m/s up, 10 rad/s yaw) shifts the touch by far less
  // than a step.
  EXPECT_NEAR(e.t, t_hit, 1e-3);
  EXPECT_NEAR(e.t, t_hit, 1e-5);
  EXPECT_GT(e.t, 10e-3);
  EXPECT_LE(e.t, 11e-3);
  EXPECT_EQ(first_overlap_step, 11);  // the instant at 11 ms overlaps; the event time is earlier
  EXPECT_LE(checker.min_clearance(), 0.0);
}

// Centre 5 cm above the arm's centre line, crossing over it at 30 m/s with the instants 15 mm to
// either side: the closest approach lies between instants, and the sweep still records it.
TEST(CollisionChecker, NearMissAtFiveCentimetresNeverTouches) {
  CollisionChecker checker(arm_model());
  checker.add_ball(2, kTennisRadius);
  const Eigen::Isometry3d world_T_body = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d p0(0.0, -0.015 - 0.030 * 5, -0.05);
  const auto clearances = fire(checker, 2, world_T_body, p0, {0.0, 30.0, 0.0}, 12);
  EXPECT_TRUE(checker.events().empty());
  EXPECT_FALSE(checker.ball(2).in_contact);
  const double expected = 0.05 - kArmHalf.z() - kTennisRadius;  // to the arm's top face
  EXPECT_NEAR(checker.min_clearance(), expected, 1e-9);
  EXPECT_NEAR(checker.ball(2).min_clearance, expected, 1e-9);
  EXPECT_FALSE(checker.ball(2).min_clearance_is_lower_bound);
  // The instants alone would have missed the closest approach by about 0.3 mm.
  double instant_min = 1e9;
  for (double c : clearances) instant_min = std::min(instant_min, c);
  EXPECT_GT(instant_min, expected + 2e-4);
}

TEST(CollisionChecker, OneEventPerContactEpisode) {
  const Eigen::Vector3d half(0.10, 0.05, 0.02);
  CollisionChecker checker(box_model(half));
  checker.add_ball(4, 0.03);
  const Eigen::Isometry3d world_T_body = Eigen::Isometry3d::Identity();
  // Slowly in (0.2 m/s) until 5 mm deep, rest 100 steps, out, then in again.
  std::vector<double> z;
  for (double g = 0.05; g > -0.005; g -= 0.0002) z.push_back(half.z() + 0.03 + g);
  for (int k = 0; k < 100; ++k) z.push_back(z.back());
  for (int k = static_cast<int>(z.size()) - 101; k >= 0; --k) z.push_back(z[k]);
  for (double g = 0.05; g > -0.002; g -= 0.0002) z.push_back(half.z() + 0.03 + g);
  std::vector<BallMotion> balls(1);
  for (std::size_t k = 1; k < z.size(); ++k) {
    balls[0] = {4, {0.02, 0.01, z[k - 1]}, {0.02, 0.01, z[k]}};
    checker.step((k - 1) * kDt, k * kDt, world_T_body, world_T_body, balls);
  }
  ASSERT_EQ(checker.events().size(), 2u);
  EXPECT_EQ(checker.ball(4).contact_count, 2u);
  EXPECT_TRUE(checker.ball(4).in_contact);
  EXPECT_LT(checker.events()[0].t, checker.events()[1].t);
  EXPECT_NEAR(checker.ball(4).min_clearance, -0.005, 2e-4);
  for (const auto& e : checker.events()) EXPECT_LT(e.penetration, 1e-6);  // first touches
}

TEST(CollisionChecker, RemovedBallIsNoLongerReported) {
  CollisionChecker checker(arm_model());
  checker.add_ball(10, 0.005);
  checker.add_ball(11, 0.005);
  const Eigen::Isometry3d world_T_body = Eigen::Isometry3d::Identity();
  std::vector<BallMotion> balls(2);
  auto at = [](int k, double x) { return Eigen::Vector3d(x, 0.0, 0.046 - 0.010 * k); };
  // Both fall towards the arm at 10 m/s; 11 is removed before it arrives.
  for (int k = 1; k <= 2; ++k) {
    balls[0] = {10, at(k - 1, -0.05), at(k, -0.05)};
    balls[1] = {11, at(k - 1, 0.05), at(k, 0.05)};
    checker.step((k - 1) * kDt, k * kDt, world_T_body, world_T_body, balls);
  }
  EXPECT_TRUE(checker.remove_ball(11));
  EXPECT_FALSE(checker.remove_ball(11));
  EXPECT_FALSE(checker.has_ball(11));
  EXPECT_THROW(checker.ball(11), std::out_of_range);
  balls.resize(1);
  for (int k = 3; k <= 8; ++k) {
    balls[0] = {10, at(k - 1, -0.05), at(k, -0.05)};
    checker.step((k - 1) * kDt, k * kDt, world_T_body, world_T_body, balls);
  }
  ASSERT_EQ(checker.events().size(), 1u);
  EXPECT_EQ(checker.events()[0].ball_id, 10);
  EXPECT_EQ(checker.balls().size(), 1u);
  // Stepping a removed ball is a caller bug, and nothing is changed by the rejected call.
  balls.push_back({11, at(8, 0.05), at(9, 0.05)});
  EXPECT_THROW(checker.step(8 * kDt, 9 * kDt, world_T_body, world_T_body, balls), std::out_of_range);
  EXPECT_EQ(checker.events().size(), 1u);
  // The id can be reused; the new ball starts afresh.
  checker.add_ball(11, 0.02);
  EXPECT_EQ(checker.ball(11).contact_count, 0u);
  EXPECT_TRUE(std::isinf(checker.ball(11).min_clearance));
}

TEST(CollisionChecker, FarBallGetsALowerBound) {
  const Eigen::Vector3d half(0.10, 0.05, 0.02);
  CollisionChecker checker(box_model(half));
  CollisionCheckerConfig all_exact;
  all_exact.exact_distance_range = 1e9;
  CollisionChecker exact(box_model(half), all_exact);
  testing::Samples s(3);
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d body_p = s.on_sphere(s.uniform(1.3, 20.0));
    checker.add_ball(i, 0.03);
    exact.add_ball(i, 0.03);
    check_static(checker, i, Eigen::Isometry3d::Identity(), body_p, 1.0);
    check_static(exact, i, Eigen::Isometry3d::Identity(), body_p, 1.0);
    const BallClearance& b = checker.ball(i);
    EXPECT_TRUE(b.clearance_is_lower_bound);
    EXPECT_FALSE(exact.ball(i).clearance_is_lower_bound);
    EXPECT_NEAR(exact.ball(i).clearance, box_distance(body_p, half) - 0.03, 1e-9);
    EXPECT_LE(b.clearance, exact.ball(i).clearance);
    EXPECT_GT(b.clearance, 1.0);  // still far: the bound only kicks in beyond the exact range
    EXPECT_NEAR(b.clearance, body_p.norm() - half.norm() - 0.03, 1e-12);
  }
  EXPECT_TRUE(checker.min_clearance_is_lower_bound());
}

TEST(CollisionChecker, RejectsBadModelsAndBalls) {
  Model empty;
  empty.name = "quad";
  try {
    CollisionChecker checker(empty);
    FAIL() << "an empty model was accepted";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("'quad'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("no usable triangles"), std::string::npos) << msg;
  }
  Model no_triangles = empty;
  no_triangles.parts.push_back(box_mesh("body", {0.1, 0.1, 0.1}));
  no_triangles.parts[0].triangles.clear();
  EXPECT_THROW(CollisionChecker{no_triangles}, std::invalid_argument);

  Model bad_index = box_model({0.1, 0.1, 0.1});
  bad_index.parts[0].triangles[5] = Eigen::Vector3i(0, 1, 8);
  try {
    CollisionChecker checker(bad_index);
    FAIL() << "an out-of-range index was accepted";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("triangle 5"), std::string::npos) << msg;
    EXPECT_NE(msg.find("8 vertices"), std::string::npos) << msg;
  }

  CollisionChecker checker(box_model({0.1, 0.1, 0.1}));
  EXPECT_THROW(checker.add_ball(1, 0.0), std::invalid_argument);
  EXPECT_THROW(checker.add_ball(1, std::nan("")), std::invalid_argument);
  checker.add_ball(1, 0.03);
  EXPECT_THROW(checker.add_ball(1, 0.03), std::invalid_argument);
  const std::vector<BallMotion> balls{{1, {1, 0, 0}, {1, 0, 0}}};
  EXPECT_THROW(checker.step(1.0, 0.5, Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity(),
                            balls),
               std::invalid_argument);
}

// Three balls around a ~1200-triangle quadrotor flying and turning: one skimming 2-4 cm past the
// arms, one 0.5 m away (exact queries, cheap), one 3 m away (bound only). The steady state must not
// allocate, and a step must stay far below the 100 µs budget.
TEST(CollisionChecker, StepCostAndAllocationsWithThreeBalls) {
  const Model model = quad_model();
  CollisionChecker checker(model);
  EXPECT_GT(checker.triangle_count(), 1000u);
  checker.add_ball(0, kTennisRadius);
  checker.add_ball(1, kTennisRadius);
  checker.add_ball(2, kTennisRadius);
  auto pose = [](double t) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(0.5 * t, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T.translation() = Eigen::Vector3d(0.3 * t, 0.0, -1.0);
    return T;
  };
  // Body-frame orbits; the near one circles 0.10 m above the body at the height of the discs' edge.
  auto body_ball = [](int i, double t) -> Eigen::Vector3d {
    const double a = 3.0 * t + i;
    const double rho[3] = {0.17, 0.5, 3.0};
    return {rho[i] * std::cos(a), rho[i] * std::sin(a), -0.025 - 0.06 * (i == 0)};
  };
  std::vector<BallMotion> balls(3);
  auto run = [&](int k0, int k1) {
    for (int k = k0; k < k1; ++k) {
      const double t0 = k * kDt, t1 = (k + 1) * kDt;
      const Eigen::Isometry3d T0 = pose(t0), T1 = pose(t1);
      for (int i = 0; i < 3; ++i)
        balls[i] = {i, T0 * body_ball(i, t0), T1 * body_ball(i, t1)};
      checker.step(t0, t1, T0, T1, balls);
    }
  };
  run(0, 100);  // warm-up: FCL's static tables, first-step caches

  const int n = 5000;
  testing::AllocationScope allocations;
  const auto start = std::chrono::steady_clock::now();
  run(100, 100 + n);
  const double us = std::chrono::duration<double, std::micro>(
                        std::chrono::steady_clock::now() - start).count() / n;
  EXPECT_EQ(allocations.allocations(), 0u);
  std::printf("[ cost     ] %.2f us per step, 3 balls (clearances %.4f / %.3f / %.2f m%s)\n", us,
              checker.ball(0).clearance, checker.ball(1).clearance, checker.ball(2).clearance,
              checker.ball(2).clearance_is_lower_bound ? ", far one a bound" : "");
  EXPECT_TRUE(checker.events().empty());
  EXPECT_GT(checker.ball(0).min_clearance, 0.0);
  EXPECT_LT(checker.ball(0).min_clearance, 0.05);
  EXPECT_TRUE(checker.ball(2).clearance_is_lower_bound);
  // The cost is printed, not asserted: speed is a benchmark's business (a sanitizer build runs this
  // test at ~3x the cost).
}

}  // namespace
}  // namespace rvs::engine
