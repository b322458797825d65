// The plant flying in the real Bullet world: hover, rate-step tracking per axis, a ball hit,
// determinism with disturbances, and an allocation-free step.
#include "engine/vehicle/quadrotor_plant.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "engine/sensors/imu_model.hpp"
#include "engine/vehicle/airframe_hull.hpp"
#include "interface/onboard_settings.hpp"
#include "support/allocation_counter.hpp"

namespace rvs::engine {
namespace {

constexpr double kG = 9.81;

struct Sim {
  QuadrotorParams params;
  PhysicsWorld world;
  QuadrotorPlant plant;

  explicit Sim(const Eigen::Vector3d& world_p, std::uint64_t seed = 1)
      : plant(params, Random(seed)) {
    Eigen::Isometry3d world_T_body = Eigen::Isometry3d::Identity();
    world_T_body.translation() = world_p;
    world.add_quadrotor(quadrotor_body_spec(params, approximate_hull_points(params), world_T_body));
    plant.reset(kG);
  }
  void step() {
    plant.step(&world);
    world.step();
  }
};

double tilt(const QuadrotorState& s) {  // angle between z_B and z_W (rad)
  return std::acos(std::min(1.0, s.world_T_body.linear()(2, 2)));
}

TEST(QuadrotorPlant, HoldsAltitudeAndAttitudeAtHoverThrust) {
  Sim sim(Eigen::Vector3d(0, 0, -1.5));
  RateThrustCommand cmd;
  cmd.thrust_acc = kG;
  sim.plant.set_command(cmd);
  double max_dz = 0.0, max_tilt = 0.0, max_rate = 0.0, max_xy = 0.0;
  for (int n = 0; n < 5000; ++n) {
    sim.step();
    const QuadrotorState s = sim.world.quadrotor_state();
    max_dz = std::max(max_dz, std::abs(s.world_T_body.translation().z() + 1.5));
    max_xy = std::max(max_xy, s.world_T_body.translation().head<2>().norm());
    max_tilt = std::max(max_tilt, tilt(s));
    max_rate = std::max(max_rate, s.body_rate.norm());
  }
  std::printf("[ hover ] 5 s: max |dz| %.2e m, max xy %.2e m, max tilt %.2e rad, max |w| %.2e rad/s\n",
              max_dz, max_xy, max_tilt, max_rate);
  EXPECT_LT(max_dz, 0.01);
  EXPECT_LT(max_tilt, 1e-3);
  EXPECT_LT(max_xy, 0.01);
  for (double t : sim.plant.motor_thrusts()) EXPECT_NEAR(t, sim.params.mass * kG / 4.0, 1e-6);
}

// Time after which the rate stays within 10 % of a 2 rad/s step (s), and the worst cross-axis rate.
struct StepResult {
  double settle_time = 0.0;
  double overshoot = 0.0;
  double max_cross = 0.0;
};

StepResult rate_step(int axis, double step = 2.0) {
  Sim sim(Eigen::Vector3d(0, 0, -20.0));
  RateThrustCommand cmd;
  cmd.thrust_acc = kG;
  sim.plant.set_command(cmd);
  for (int n = 0; n < 100; ++n) sim.step();
  cmd.body_rate[axis] = step;
  sim.plant.set_command(cmd);
  StepResult r;
  const int steps = 600;
  for (int n = 1; n <= steps; ++n) {
    sim.step();
    const Eigen::Vector3d w = sim.world.quadrotor_state().body_rate;
    if (std::abs(w[axis] - step) >= 0.1 * step) r.settle_time = n * sim.world.dt();
    r.overshoot = std::max(r.overshoot, w[axis] / step - 1.0);
    for (int a = 0; a < 3; ++a)
      if (a != axis) r.max_cross = std::max(r.max_cross, std::abs(w[a]));
  }
  return r;
}

TEST(QuadrotorPlant, TracksRateStepsOnEveryAxis) {
  const char* names[] = {"roll", "pitch", "yaw"};
  StepResult r[3];
  for (int axis = 0; axis < 3; ++axis) {
    r[axis] = rate_step(axis);
    std::printf("[ rate step ] %-5s 2 rad/s: within 10 %% after %.3f s, overshoot %.1f %%, "
                "max cross-axis %.3f rad/s\n",
                names[axis], r[axis].settle_time, 100.0 * r[axis].overshoot, r[axis].max_cross);
  }
  EXPECT_LE(r[0].settle_time, 0.1);
  EXPECT_LE(r[1].settle_time, 0.1);
  // Yaw is torque-limited: rotor drag gives ~0.1 N m at hover thrust, about 18 rad/s² on Izz.
  EXPECT_LE(r[2].settle_time, 0.25);
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_LT(r[axis].overshoot, 0.1);
    EXPECT_LT(r[axis].max_cross, 0.1);
  }
}

TEST(QuadrotorPlant, HoveringDroneIsKnockedByABall) {
  Sim sim(Eigen::Vector3d(0, 0, -1.5));
  RateThrustCommand cmd;
  cmd.thrust_acc = kG;
  sim.plant.set_command(cmd);
  for (int n = 0; n < 200; ++n) sim.step();
  BallSpec ball;
  ball.world_p = Eigen::Vector3d(0.0, -1.2, -1.5);
  ball.world_v = Eigen::Vector3d(0.0, 12.0, -0.5);
  const int id = sim.world.spawn_ball(ball);
  int first_contact = -1;
  double vy_after = 0.0;
  for (int n = 0; n < 300; ++n) {
    sim.step();
    if (first_contact < 0 && sim.world.ball_touches_quadrotor(id)) first_contact = n;
    if (first_contact >= 0 && n == first_contact + 20) vy_after = sim.world.quadrotor_state().world_v.y();
  }
  ASSERT_GE(first_contact, 0);
  // 20 ms after the hit, before a tilt left by the hit turns the thrust sideways. A central hit
  // with Bullet's combined restitution 0.75 × 0.3 would give 0.87 m/s, a fully elastic one
  // 1.43 m/s (the ball brings 0.68 kg m/s); off-centre hits give less.
  std::printf("[ hit while hovering ] contact at %.3f s, drone v_y 20 ms later %.3f m/s\n",
              first_contact * sim.world.dt(), vy_after);
  EXPECT_GT(vy_after, 0.5);
  EXPECT_LT(vy_after, 1.45);
}

// A 2 s run through every source of change: command, push, torque, sudden rotation, ball, IMU.
std::vector<double> scripted_run() {
  Sim sim(Eigen::Vector3d(0, 0, -1.5), 99);
  ImuModel imu(ImuSpec{}, Random(5));
  ImuSample sample;
  RateThrustCommand cmd;
  cmd.thrust_acc = kG;
  sim.plant.set_command(cmd);
  std::vector<double> trace;
  for (int n = 0; n < 2000; ++n) {
    if (n == 100) {
      ForceDisturbance push;
      push.force = Eigen::Vector3d(3.0, 0.0, 0.0);
      push.duration = 0.3;
      sim.world.apply_force(push);
    }
    if (n == 500) {
      TorqueDisturbance twist;
      twist.torque = Eigen::Vector3d(0.0, 0.02, 0.0);
      twist.duration = 0.1;
      sim.world.apply_torque(twist);
    }
    if (n == 800) sim.world.apply_rate_impulse(Eigen::Vector3d(3.0, -1.0, 0.5));
    if (n == 900) {
      BallSpec ball;
      ball.world_p = Eigen::Vector3d(-1.5, 0.0, -1.5);
      ball.world_v = Eigen::Vector3d(10.0, 0.3, -1.0);
      sim.world.spawn_ball(ball);
    }
    if (n == 1200) {
      cmd.body_rate = Eigen::Vector3d(0.5, -0.3, 0.8);
      cmd.thrust_acc = 11.0;
      sim.plant.set_command(cmd);
    }
    sim.step();
    const QuadrotorState s = sim.world.quadrotor_state();
    ImuTruth truth{sim.world.time(), s.world_T_body.linear(), s.world_v, s.body_rate};
    if (imu.step(truth, &sample)) {
      trace.insert(trace.end(), sample.gyro.data(), sample.gyro.data() + 3);
      trace.insert(trace.end(), sample.accel.data(), sample.accel.data() + 3);
    }
  }
  const QuadrotorState s = sim.world.quadrotor_state();
  trace.insert(trace.end(), s.world_T_body.data(), s.world_T_body.data() + 16);
  trace.insert(trace.end(), s.world_v.data(), s.world_v.data() + 3);
  trace.insert(trace.end(), s.world_omega.data(), s.world_omega.data() + 3);
  for (double t : sim.plant.motor_thrusts()) trace.push_back(t);
  return trace;
}

TEST(QuadrotorPlant, IdenticalRunsWithDisturbancesAreBitIdentical) {
  const std::vector<double> a = scripted_run();
  const std::vector<double> b = scripted_run();
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(double)));
}

TEST(QuadrotorPlant, StepAllocatesNothing) {
  Sim sim(Eigen::Vector3d(0, 0, -1.5));
  ImuModel imu(ImuSpec{}, Random(5));
  ImuSample sample;
  RateThrustCommand cmd;
  cmd.thrust_acc = kG;
  cmd.body_rate = Eigen::Vector3d(0.2, 0.1, 0.3);
  sim.plant.set_command(cmd);
  for (int n = 0; n < 100; ++n) sim.step();
  rvs::testing::AllocationScope scope;
  for (int n = 0; n < 1000; ++n) {
    sim.step();
    const QuadrotorState s = sim.world.quadrotor_state();
    imu.step(ImuTruth{sim.world.time(), s.world_T_body.linear(), s.world_v, s.body_rate}, &sample);
  }
  EXPECT_EQ(scope.allocations(), 0u);
}

TEST(QuadrotorPlant, MaxCollectiveLeavesRoomAboveTheAvoidanceLimit) {
  const QuadrotorParams params;
  const double thrust_to_weight = 4.0 * params.motor.max_thrust / (params.mass * kG);
  EXPECT_GT(thrust_to_weight, 2.5);
  EXPECT_LT(thrust_to_weight, 3.0);
  // At the avoidance bound on a_T (22 m/s²) each motor still has a fifth of its thrust for torque.
  const double avoidance_bound = rvs_avoid_settings().u_max[3];
  EXPECT_GT(params.max_thrust_acc(), avoidance_bound * 1.2) << avoidance_bound;
}

}  // namespace
}  // namespace rvs::engine
