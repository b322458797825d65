// PhysicsWorld against closed-form physics: ballistics, drag, restitution, disturbances, momentum
// exchange with the drone, the hull reduction, the principal frame and determinism. Real Bullet.
#include "engine/world/physics_world.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <cstring>

#include <LinearMath/btAlignedAllocator.h>

#include <atomic>
#include <cstdlib>

#include "engine/core/random.hpp"
#include "engine/vehicle/airframe_hull.hpp"
#include "support/allocation_counter.hpp"

namespace rvs::engine {
namespace {

constexpr double kG = 9.81;

// Bullet allocates through btAlignedAlloc (malloc), which the operator-new counter cannot see.
std::atomic<long> g_bullet_allocations{0};
void* counting_bullet_alloc(size_t size) {
  ++g_bullet_allocations;
  return std::malloc(size);
}

QuadrotorBodySpec drone_spec(const Eigen::Vector3d& world_p) {
  QuadrotorBodySpec spec;
  spec.mass = 0.9;
  spec.inertia = Eigen::Vector3d(0.0030, 0.0038, 0.0060).asDiagonal();
  spec.hull_points = approximate_hull_points();
  spec.world_T_body.translation() = world_p;
  return spec;
}

WorldSpec zero_gravity() {
  WorldSpec spec;
  spec.gravity.setZero();
  return spec;
}

// Bullet's integrator is semi-implicit (symplectic) Euler: v_{n} = v_{n−1} + g Δt, then
// x_n = x_{n−1} + v_n Δt. Hence x_n = x_0 + v_0 t_n + ½ g t_n² + ½ g Δt t_n: the position runs ahead
// of the analytic parabola by ½ g Δt t, i.e. 4.9 mm after 1 s at 1 kHz. The test compares with this
// exact discrete expectation at 0.1 mm (single-precision Bullet), and checks that the gap to the
// analytic path is that first-order term and nothing else.
TEST(PhysicsWorld, DroppedBallFollowsTheBallisticPath) {
  PhysicsWorld world;
  BallSpec ball;
  ball.air_drag = false;
  ball.world_p = Eigen::Vector3d(0.0, 0.0, -6.0);
  ball.world_v = Eigen::Vector3d(1.5, -0.5, -2.0);
  const int id = world.spawn_ball(ball);

  const double dt = world.dt();
  double max_discrete_error = 0.0, max_analytic_error = 0.0, max_residual = 0.0;
  BallState s;
  for (int n = 1; n <= 1000; ++n) {
    world.step();
    ASSERT_TRUE(world.ball_state(id, &s));
    const double t = n * dt;
    const Eigen::Vector3d g(0, 0, kG);
    const Eigen::Vector3d analytic = ball.world_p + ball.world_v * t + 0.5 * g * t * t;
    const Eigen::Vector3d discrete = analytic + 0.5 * g * dt * t;  // = Σ_k v_k Δt
    const Eigen::Vector3d p = s.world_T_ball.translation();
    max_discrete_error = std::max(max_discrete_error, (p - discrete).norm());
    max_analytic_error = std::max(max_analytic_error, (p - analytic).norm());
    max_residual = std::max(max_residual, std::abs((p - analytic).norm() - 0.5 * kG * dt * t));
    // Velocity is exact for constant acceleration: v_n = v_0 + g t_n.
    ASSERT_LT((s.world_v - (ball.world_v + g * t)).norm(), 1e-4) << "step " << n;
  }
  std::printf("[ ballistic ] 1 s at 1 kHz: |p - discrete| max %.2e m, |p - analytic| max %.2e m "
              "(1/2 g dt t = %.2e m)\n",
              max_discrete_error, max_analytic_error, 0.5 * kG * dt * 1.0);
  EXPECT_LT(max_discrete_error, 1e-4);
  EXPECT_LT(max_residual, 1e-4);
  EXPECT_NEAR(max_analytic_error, 0.5 * kG * dt * 1.0, 1e-4);
}

// Horizontal throw without gravity: m v' = −k v² has v(t) = v0 / (1 + k v0 t / m).
TEST(PhysicsWorld, BallAirDragMatchesQuadraticLaw) {
  PhysicsWorld world(zero_gravity());
  BallSpec ball;
  ball.world_p = Eigen::Vector3d(0.0, 0.0, -5.0);
  ball.world_v = Eigen::Vector3d(25.0, 0.0, 0.0);
  const int id = world.spawn_ball(ball);
  for (int n = 0; n < 1000; ++n) world.step();
  BallState s;
  ASSERT_TRUE(world.ball_state(id, &s));
  const double k = 0.5 * ball.air_density * ball.drag_coefficient * M_PI * ball.radius * ball.radius;
  const double expected = 25.0 / (1.0 + k * 25.0 * 1.0 / ball.mass);
  std::printf("[ drag ] 25 m/s -> %.4f m/s after 1 s (law %.4f)\n", s.world_v.x(), expected);
  EXPECT_NEAR(s.world_v.x(), expected, 0.005 * expected);
  EXPECT_LT(s.world_v.x(), 20.0);  // visibly slowed: a tennis ball loses ~ a third in 1 s at 25 m/s
}

TEST(PhysicsWorld, BallBouncesOffTheGroundWithItsRestitution) {
  PhysicsWorld world;
  BallSpec ball;
  ball.air_drag = false;
  ball.world_p = Eigen::Vector3d(0.0, 0.0, -1.0);
  const int id = world.spawn_ball(ball);
  BallState s;
  double impact_speed = 0.0, rebound_speed = 0.0;
  for (int n = 0; n < 1000; ++n) {
    world.step();
    ASSERT_TRUE(world.ball_state(id, &s));
    if (s.world_v.z() > 0.0) impact_speed = std::max(impact_speed, s.world_v.z());
    if (impact_speed > 0.0 && s.world_v.z() < 0.0) {
      rebound_speed = -s.world_v.z();
      break;
    }
  }
  ASSERT_GT(impact_speed, 4.0);
  std::printf("[ bounce ] impact %.3f m/s, rebound %.3f m/s, ratio %.3f\n", impact_speed,
              rebound_speed, rebound_speed / impact_speed);
  EXPECT_NEAR(rebound_speed / impact_speed, ball.restitution, 0.04);
  EXPECT_LT(s.world_T_ball.translation().z(), 0.0);  // above the ground, never through it
}

TEST(PhysicsWorld, BallsSpawnAndRemoveById) {
  PhysicsWorld world;
  BallSpec a;
  a.world_p = Eigen::Vector3d(0, 0, -2);
  BallSpec b = a;
  b.world_p.x() = 1.0;
  b.radius = 0.05;
  const int ia = world.spawn_ball(a);
  const int ib = world.spawn_ball(b);
  EXPECT_NE(ia, ib);
  EXPECT_EQ(world.ball_count(), 2u);
  const int it = world.add_target(TargetSpec{});
  world.step();

  WorldSnapshot snap = world.snapshot();
  ASSERT_EQ(snap.balls.size(), 2u);
  EXPECT_EQ(snap.balls[0].id, ia);
  EXPECT_EQ(snap.balls[1].id, ib);
  EXPECT_DOUBLE_EQ(snap.balls[1].radius, 0.05);
  ASSERT_EQ(snap.targets.size(), 1u);
  EXPECT_EQ(snap.targets[0].id, it);
  EXPECT_FALSE(snap.has_quadrotor);
  EXPECT_DOUBLE_EQ(snap.t, world.dt());

  EXPECT_TRUE(world.remove_ball(ia));
  EXPECT_FALSE(world.remove_ball(ia));
  EXPECT_FALSE(world.remove_ball(42));
  BallState s;
  EXPECT_FALSE(world.ball_state(ia, &s));
  EXPECT_TRUE(world.ball_state(ib, &s));
  const int ic = world.spawn_ball(a);
  EXPECT_NE(ic, ia);  // ids are not reused
  world.step();
  world.snapshot(&snap);
  ASSERT_EQ(snap.balls.size(), 2u);
  EXPECT_EQ(snap.balls[0].id, ib);
  EXPECT_EQ(snap.balls[1].id, ic);
}

TEST(PhysicsWorld, StaticTargetStaysWhereItHangs) {
  PhysicsWorld world(zero_gravity());  // a straight shot, so it cannot miss
  TargetSpec target;
  target.world_p = Eigen::Vector3d(2.0, 0.0, -1.2);
  world.add_target(target);
  BallSpec ball;
  ball.air_drag = false;
  ball.world_p = target.world_p + Eigen::Vector3d(-1.0, 0.0, 0.0);
  ball.world_v = Eigen::Vector3d(6.0, 0.0, 0.0);
  const int id = world.spawn_ball(ball);
  BallState s;
  bool bounced = false;
  for (int n = 0; n < 400; ++n) {
    world.step();
    world.ball_state(id, &s);
    bounced = bounced || s.world_v.x() < 0.0;
  }
  EXPECT_TRUE(bounced);  // it hit the target and came back
  const WorldSnapshot snap = world.snapshot();
  EXPECT_EQ(snap.targets[0].world_p, target.world_p);
  EXPECT_TRUE(snap.targets[0].bracket);
}

TEST(PhysicsWorld, HullIsReducedToAtMostHundredPointsAndKeepsItsExtent) {
  // A 700-point cloud: two dense prop-disc rings and a sphere cap, like a real mesh.
  std::vector<Eigen::Vector3d> cloud;
  Random rng(7);
  for (int i = 0; i < 700; ++i) {
    const double a = rng.uniform(0.0, 2.0 * M_PI);
    const double r = i % 2 ? 0.15 : rng.uniform(0.0, 0.15);
    cloud.emplace_back(r * std::cos(a), r * std::sin(a), rng.uniform(-0.03, 0.08));
  }
  PhysicsWorld world;
  QuadrotorBodySpec spec = drone_spec(Eigen::Vector3d(0, 0, -1));
  spec.hull_points = cloud;
  world.add_quadrotor(spec);
  const auto& hull = world.quadrotor_hull_points();
  EXPECT_LE(hull.size(), 100u);
  EXPECT_GE(hull.size(), 50u);
  Eigen::AlignedBox3d in, out;
  for (const auto& p : cloud) in.extend(p);
  for (const auto& p : hull) out.extend(p);
  // The hull was shrunk by the margin that Bullet adds back: extents agree to the margin.
  const Eigen::Vector3d m = Eigen::Vector3d::Constant(spec.collision_margin);
  EXPECT_LT(((out.max() + m) - in.max()).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LT(((out.min() - m) - in.min()).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(PhysicsWorld, DroneRestsOnItsSkids) {
  PhysicsWorld world;
  world.add_quadrotor(drone_spec(Eigen::Vector3d(0, 0, -0.3)));
  for (int n = 0; n < 1500; ++n) world.step();
  const QuadrotorState s = world.quadrotor_state();
  // Skid bottoms are 0.081 m below the CoM.
  EXPECT_NEAR(s.world_T_body.translation().z(), -0.081, 2e-3);
  EXPECT_LT(s.world_v.norm(), 1e-3);
  EXPECT_LT(s.body_rate.norm(), 1e-2);
  EXPECT_GT(s.world_T_body.linear()(2, 2), 0.9999);  // level
}

// With a non-diagonal tensor B is not principal; Bullet integrates in the eigenvector frame and the
// world converts back. A spin about a principal axis is a steady, torque-free motion.
TEST(PhysicsWorld, NonDiagonalInertiaIsIntegratedInItsPrincipalFrame) {
  const Eigen::Matrix3d body_R_tilted =
      Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Matrix3d J_principal = Eigen::Vector3d(0.003, 0.004, 0.006).asDiagonal();
  const Eigen::Matrix3d J = body_R_tilted * J_principal * body_R_tilted.transpose();

  PhysicsWorld world(zero_gravity());
  QuadrotorBodySpec spec = drone_spec(Eigen::Vector3d(0, 0, -2));
  spec.inertia = J;
  spec.world_T_body.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d spin_axis = body_R_tilted.col(0);  // the smallest principal axis, in B
  spec.body_rate = 5.0 * spin_axis;
  world.add_quadrotor(spec);

  const Eigen::Matrix3d D = world.body_R_principal().transpose() * J * world.body_R_principal();
  EXPECT_LT((D - Eigen::Matrix3d(D.diagonal().asDiagonal())).norm(), 1e-12);
  QuadrotorState s = world.quadrotor_state();
  EXPECT_LT((s.world_T_body.linear() - spec.world_T_body.linear()).norm(), 1e-6);
  EXPECT_LT((s.body_rate - spec.body_rate).norm(), 1e-5);

  const Eigen::Vector3d world_L0 = s.world_T_body.linear() * J * s.body_rate;
  for (int n = 0; n < 1000; ++n) world.step();
  s = world.quadrotor_state();
  const Eigen::Vector3d world_L = s.world_T_body.linear() * J * s.body_rate;
  EXPECT_LT((s.body_rate - spec.body_rate).norm(), 1e-3);
  EXPECT_LT((world_L - world_L0).norm(), 1e-3 * world_L0.norm());
}

TEST(PhysicsWorld, ForceAndTorqueDisturbancesLastTheirDuration) {
  PhysicsWorld world(zero_gravity());
  world.add_quadrotor(drone_spec(Eigen::Vector3d(0, 0, -2)));
  ForceDisturbance push;
  push.force = Eigen::Vector3d(4.5, 0.0, 0.0);  // 5 m/s² on 0.9 kg
  push.duration = 0.2;
  ASSERT_TRUE(world.apply_force(push));
  for (int n = 0; n < 400; ++n) world.step();
  QuadrotorState s = world.quadrotor_state();
  EXPECT_NEAR(s.world_v.x(), 5.0 * 0.2, 1e-4);  // Δv = F t / m, and nothing after 0.2 s
  EXPECT_LT(s.body_rate.norm(), 1e-6);          // at the CoM: no rotation

  TorqueDisturbance twist;
  twist.torque = Eigen::Vector3d(0.0, 0.0, 0.006);  // 1 rad/s² about z
  twist.frame = Frame::kBody;
  twist.duration = 0.5;
  ASSERT_TRUE(world.apply_torque(twist));
  for (int n = 0; n < 700; ++n) world.step();
  s = world.quadrotor_state();
  EXPECT_NEAR(s.body_rate.z(), 0.5, 1e-4);

  // A body-frame force off the CoM also turns the body: τ = r × F.
  PhysicsWorld world2(zero_gravity());
  world2.add_quadrotor(drone_spec(Eigen::Vector3d(0, 0, -2)));
  ForceDisturbance tap;
  tap.force = Eigen::Vector3d(0.0, 0.0, -0.3);  // up
  tap.frame = Frame::kBody;
  tap.body_point = Eigen::Vector3d(0.0, 0.1, 0.0);  // on the right arm: rolls left (−x)
  tap.duration = 0.01;
  ASSERT_TRUE(world2.apply_force(tap));
  for (int n = 0; n < 10; ++n) world2.step();
  s = world2.quadrotor_state();
  EXPECT_NEAR(s.body_rate.x(), -0.1 * 0.3 * 0.01 / 0.0030, 2e-3);
  EXPECT_NEAR(s.world_v.z(), -0.3 * 0.01 / 0.9, 1e-5);
}

TEST(PhysicsWorld, RateImpulseAddsToTheBodyRate) {
  PhysicsWorld world(zero_gravity());
  QuadrotorBodySpec spec = drone_spec(Eigen::Vector3d(0, 0, -2));
  spec.world_T_body.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(0, 1, 1).normalized()).toRotationMatrix();
  spec.body_rate = Eigen::Vector3d(0.1, 0.0, 0.0);
  world.add_quadrotor(spec);
  world.apply_rate_impulse(Eigen::Vector3d(0.0, 3.0, 0.0));
  EXPECT_LT((world.quadrotor_state().body_rate - Eigen::Vector3d(0.1, 3.0, 0.0)).norm(), 1e-5);
}

// The ball hits the drone's rear: a Bullet contact, and the momentum goes into the drone.
TEST(PhysicsWorld, ThrownBallPushesTheDrone) {
  PhysicsWorld world(zero_gravity());
  world.add_quadrotor(drone_spec(Eigen::Vector3d(0, 0, -2)));
  BallSpec ball;
  ball.air_drag = false;
  ball.world_p = Eigen::Vector3d(-1.0, 0.0, -2.0);
  ball.world_v = Eigen::Vector3d(10.0, 0.0, 0.0);
  const int id = world.spawn_ball(ball);
  const Eigen::Vector3d p0 = ball.mass * ball.world_v;

  bool touched = false;
  for (int n = 0; n < 300; ++n) {
    world.step();
    touched = touched || world.ball_touches_quadrotor(id);
  }
  EXPECT_TRUE(touched);
  const QuadrotorState drone = world.quadrotor_state();
  BallState b;
  ASSERT_TRUE(world.ball_state(id, &b));
  const Eigen::Vector3d p1 = 0.9 * drone.world_v + ball.mass * b.world_v;
  std::printf("[ hit ] drone v (%.3f %.3f %.3f) m/s, ball v (%.3f %.3f %.3f) m/s, |dp| %.2e\n",
              drone.world_v.x(), drone.world_v.y(), drone.world_v.z(), b.world_v.x(),
              b.world_v.y(), b.world_v.z(), (p1 - p0).norm());
  EXPECT_GT(drone.world_v.x(), 0.4);           // visibly pushed (perfectly plastic: 0.60 m/s)
  EXPECT_LT(b.world_v.x(), 0.5 * ball.world_v.x());  // the ball lost most of its forward speed
  EXPECT_LT((p1 - p0).norm(), 0.01 * p0.norm());  // momentum conserved
}

void run_scripted(PhysicsWorld* world) {
  world->add_quadrotor(drone_spec(Eigen::Vector3d(0, 0, -1.0)));
  world->add_target(TargetSpec{Eigen::Vector3d(1.0, 0.0, -1.2)});
  BallSpec ball;
  ball.world_p = Eigen::Vector3d(-2.0, 0.1, -1.5);
  ball.world_v = Eigen::Vector3d(8.0, 0.0, -2.0);
  world->spawn_ball(ball);
  ForceDisturbance push;
  push.force = Eigen::Vector3d(0.0, 2.0, -8.0);
  push.frame = Frame::kBody;
  push.body_point = Eigen::Vector3d(0.05, 0.0, 0.0);
  push.duration = 0.5;
  for (int n = 0; n < 2000; ++n) {
    if (n == 100) world->apply_force(push);
    if (n == 700) world->apply_rate_impulse(Eigen::Vector3d(2.0, -1.0, 0.5));
    world->step();
  }
}

TEST(PhysicsWorld, IdenticalRunsAreBitIdentical) {
  PhysicsWorld a, b;
  run_scripted(&a);
  run_scripted(&b);
  const WorldSnapshot sa = a.snapshot(), sb = b.snapshot();
  const QuadrotorState &qa = sa.quadrotor, &qb = sb.quadrotor;
  EXPECT_EQ(0, std::memcmp(qa.world_T_body.data(), qb.world_T_body.data(), 16 * sizeof(double)));
  EXPECT_EQ(0, std::memcmp(qa.world_v.data(), qb.world_v.data(), 3 * sizeof(double)));
  EXPECT_EQ(0, std::memcmp(qa.world_omega.data(), qb.world_omega.data(), 3 * sizeof(double)));
  ASSERT_EQ(sa.balls.size(), 1u);
  EXPECT_EQ(0, std::memcmp(sa.balls[0].world_T_ball.data(), sb.balls[0].world_T_ball.data(),
                           16 * sizeof(double)));
  EXPECT_EQ(0, std::memcmp(sa.balls[0].world_v.data(), sb.balls[0].world_v.data(), 3 * sizeof(double)));
  // The run did something: the drone was pushed and fell, the ball flew.
  EXPECT_GT(std::abs(qa.world_T_body.translation().y()), 0.05);
  EXPECT_GT(sa.balls[0].world_T_ball.translation().x(), 0.0);
}

// The ground pairs skipped while clear of the ground change nothing: a drone that lands, rests, is
// lifted off and lands again, and a ball that bounces beside it, step for step bit-identical.
TEST(PhysicsWorld, SkippingGroundPairsClearOfItChangesNoBit) {
  WorldSpec skipping, testing_all;
  testing_all.skip_ground_pairs_clear_of_it = false;
  PhysicsWorld a(skipping), b(testing_all);
  BallSpec ball;
  ball.world_p = Eigen::Vector3d(0.4, 0.0, -0.8);
  ball.world_v = Eigen::Vector3d(0.0, 0.5, 0.0);
  double lowest = 0.0, highest = 0.0;
  for (PhysicsWorld* w : {&a, &b}) {
    w->add_quadrotor(drone_spec(Eigen::Vector3d(0, 0, -0.4)));
    w->spawn_ball(ball);
  }
  for (int n = 0; n < 3000; ++n) {
    if (n == 1000) {  // lift off for 0.3 s, then fall back
      ForceDisturbance up;
      up.force = Eigen::Vector3d(0.5, 0.0, -20.0);
      up.duration = 0.3;
      a.apply_force(up);
      b.apply_force(up);
    }
    a.step();
    b.step();
    const QuadrotorState qa = a.quadrotor_state(), qb = b.quadrotor_state();
    ASSERT_EQ(0, std::memcmp(qa.world_T_body.data(), qb.world_T_body.data(), 16 * sizeof(double))) << "step " << n;
    ASSERT_EQ(0, std::memcmp(qa.world_v.data(), qb.world_v.data(), 3 * sizeof(double))) << "step " << n;
    ASSERT_EQ(0, std::memcmp(qa.world_omega.data(), qb.world_omega.data(), 3 * sizeof(double))) << "step " << n;
    const WorldSnapshot sa = a.snapshot(), sb = b.snapshot();
    ASSERT_EQ(0, std::memcmp(sa.balls[0].world_T_ball.data(), sb.balls[0].world_T_ball.data(), 16 * sizeof(double)));
    lowest = std::max(lowest, qa.world_T_body.translation().z());
    highest = std::min(highest, qa.world_T_body.translation().z());
  }
  EXPECT_GT(lowest, -0.09) << "the drone rested on its skids";
  EXPECT_LT(highest, -0.3) << "and was lifted well clear of the ground";
}

TEST(PhysicsWorld, SteppingAllocatesNothing) {
  btAlignedAllocSetCustom(counting_bullet_alloc, std::free);  // same free as Bullet's default
  PhysicsWorld world;
  world.add_quadrotor(drone_spec(Eigen::Vector3d(0, 0, -1.0)));
  BallSpec resting;  // bounces, then rolls on the ground: contacts come and go
  resting.world_p = Eigen::Vector3d(2.0, 0.0, -0.5);
  world.spawn_ball(resting);
  BallSpec flying;  // high above everything, with drag
  flying.world_p = Eigen::Vector3d(0.0, 3.0, -60.0);
  flying.world_v = Eigen::Vector3d(5.0, 0.0, -10.0);
  world.spawn_ball(flying);
  ForceDisturbance push;  // away from the resting ball
  push.force = Eigen::Vector3d(-1, 0, 0);
  push.duration = 10.0;
  world.apply_force(push);
  WorldSnapshot snap;
  for (int n = 0; n < 500; ++n) world.step();  // first contacts size Bullet's solver pools
  world.snapshot(&snap);
  rvs::testing::AllocationScope scope;
  const long bullet_before = g_bullet_allocations;
  for (int n = 0; n < 1000; ++n) {
    world.add_quadrotor_force(Eigen::Vector3d(0, 0, -8.8), Eigen::Vector3d::Zero());
    world.step();
    world.snapshot(&snap);
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(g_bullet_allocations - bullet_before, 0);
  EXPECT_GT(bullet_before, 0);  // the hook was live while the world was built
}

}  // namespace
}  // namespace rvs::engine
