// The robocentric models: the continuous equations against an independent world-frame rigid-body
// simulation, the discrete step, and every analytic Jacobian of (19) against central differences.
#include "model/robocentric_model.hpp"

#include <gtest/gtest.h>

#include "manifold/so3.hpp"
#include "support/random_samples.hpp"

namespace rvs {
namespace {


BodyInput random_input(testing::Samples& s) {
  return {s.uniform_vector<3>(-4.0, 4.0), s.uniform_vector<3>(-15.0, 5.0)};
}

enum class Scheme { kEuler, kSecondOrder };

template <class L>
void check_jacobians(std::uint64_t seed, Scheme scheme = Scheme::kEuler) {
  using M = RobocentricModel<L>;
  using State = ManifoldState<L>;
  constexpr int n = L::kTangentDim;
  testing::Samples s(seed);
  const double dt = 0.02, h = 1e-6;
  for (int trial = 0; trial < 200; ++trial) {
    const State x = testing::random_state<L>(s);
    const BodyInput in = random_input(s);
    typename M::MatX F_x;
    typename M::MatIn F_in;
    auto step = [&](const State& s0, const BodyInput& u) {
      return scheme == Scheme::kEuler ? M::step(s0, u, dt) : M::step_second_order(s0, u, dt);
    };
    if (scheme == Scheme::kEuler) M::step_jacobians(x, in, dt, &F_x, &F_in);
    else M::step_second_order_jacobians(x, in, dt, &F_x, &F_in);
    const State next = step(x, in);

    typename M::MatX Nx;
    for (int j = 0; j < n; ++j) {
      const auto e = (h * M::State::Tangent::Unit(j)).eval();
      Nx.col(j) = (step(x.boxplus(e), in).boxminus(next) - step(x.boxplus(-e), in).boxminus(next)) / (2 * h);
    }
    typename M::MatIn Nin;
    for (int j = 0; j < 6; ++j) {
      BodyInput plus = in, minus = in;
      if (j < 3) { plus.body_rate[j] += h; minus.body_rate[j] -= h; }
      else { plus.specific_force[j - 3] += h; minus.specific_force[j - 3] -= h; }
      Nin.col(j) = (step(x, plus).boxminus(next) - step(x, minus).boxminus(next)) / (2 * h);
    }
    EXPECT_LE((F_x - Nx).norm() / Nx.norm(), 1e-6) << "trial " << trial << "\nanalytic\n" << F_x << "\nnumeric\n" << Nx;
    EXPECT_LE((F_in - Nin).norm() / Nin.norm(), 1e-6) << "trial " << trial << "\nanalytic\n" << F_in << "\nnumeric\n" << Nin;
    // The MPC's thrust column is minus the specific-force z column.
    const auto F_u = M::command_jacobian(F_in);
    EXPECT_TRUE(F_u.col(3).isApprox(-Nin.col(5), 1e-6));
  }
}

TEST(RobocentricModel, JacobiansMatchCentralDifferencesHoverOneTarget) { check_jacobians<HoverOneTargetLayout>(30); }
TEST(RobocentricModel, JacobiansMatchCentralDifferencesHoverTwoTargets) { check_jacobians<HoverTwoTargetsLayout>(31); }
TEST(RobocentricModel, JacobiansMatchCentralDifferencesAvoid) { check_jacobians<AvoidLayout>(32); }
TEST(RobocentricModel, JacobiansMatchCentralDifferencesFilterState) {
  check_jacobians<Append<AvoidLayout, Part::kBg, Part::kBa>::type>(33);
}

TEST(RobocentricModel, SecondOrderStepJacobiansMatchCentralDifferences) {
  check_jacobians<Append<HoverTwoTargetsLayout, Part::kBg, Part::kBa>::type>(35, Scheme::kSecondOrder);
  check_jacobians<Append<AvoidLayout, Part::kBg, Part::kBa>::type>(36, Scheme::kSecondOrder);
}

// The filter's step is second-order accurate: against the exact solution for held ω and f (a
// fine integration), its one-step error shrinks ~1000× for 10× smaller steps (local error
// O(Δt³)); Euler's only ~100× (O(Δt²)).
TEST(RobocentricModel, SecondOrderStepIsSecondOrderAccurate) {
  using L = AvoidLayout;
  using M = RobocentricModel<L>;
  testing::Samples s(37);
  const auto x = testing::random_state<L>(s);
  const BodyInput in = random_input(s);
  auto exact = [&](double dt) {
    auto xe = x;
    for (int i = 0; i < 2000; ++i) xe = M::step_second_order(xe, in, dt / 2000);
    return xe;
  };
  auto error = [&](double dt, bool second) {
    const auto approx = second ? M::step_second_order(x, in, dt) : M::step(x, in, dt);
    return approx.boxminus(exact(dt)).norm();
  };
  EXPECT_GT(error(0.01, true) / error(0.001, true), 500.0);
  EXPECT_LT(error(0.01, false) / error(0.001, false), 150.0);
  EXPECT_LT(error(0.0025, true), 0.1 * error(0.0025, false));
}

TEST(RobocentricModel, JacobiansAreFiniteAtTheSphereChartSingularity) {
  using L = HoverTwoTargetsLayout;
  using M = RobocentricModel<L>;
  ManifoldState<L> x;
  x[Part::kP] = Vec3(2, 0, 0);
  x[Part::kV] = Vec3::Zero();
  x[Part::kG] = Vec3(0, 0, -9.81);  // upside down
  x[Part::kR] = Vec3(0, 0, -1);
  M::MatX F_x;
  M::MatIn F_in;
  M::step_jacobians(x, {Vec3(1, 2, 3), Vec3(0, 0, -9.81)}, 0.02, &F_x, &F_in);
  EXPECT_TRUE(F_x.allFinite());
  EXPECT_TRUE(F_in.allFinite());
  EXPECT_TRUE(M::step(x, {Vec3(1, 2, 3), Vec3::Zero()}, 0.02).all_finite());
}

// Independent check of the equations themselves: a rigid body flown in the world frame with a
// constant body rate and specific force, targets and a free-falling ball fixed in the world; the
// body-frame quantities it implies must evolve as the model says.
TEST(RobocentricModel, ContinuousModelAgreesWithWorldFrameRigidBody) {
  using L = AvoidLayout;
  using M = RobocentricModel<L>;
  const Vec3 g_W(0, 0, 9.81);
  const Vec3 target_i(3.0, -0.25, -1.5), target_j(3.0, 0.25, -1.2);
  const Vec3 w_B(0.3, -0.5, 0.8), f_B(0.5, -0.2, -10.5);
  const Mat3 R0 = so3::Exp(Vec3(0.1, -0.2, 0.4));
  const Vec3 x0(0.2, 0.1, -1.4), v0(0.5, -0.3, 0.2);
  const Vec3 ball0(2.0, 1.0, -2.0), ball_v0(-6.0, -1.0, -2.0);

  // Truth at time t: R(t) = R0 Exp(ω t); position by fine integration of a_W = R f + g.
  auto body_state = [&](double t) {
    const int steps = 20000;
    const double h = t / steps;
    Vec3 x = x0, v = v0;
    for (int k = 0; k < steps; ++k) {  // midpoint rule: second order, error ~1e-9 here
      const Mat3 Rm = R0 * so3::Exp(w_B * (k + 0.5) * h);
      const Vec3 a = Rm * f_B + g_W;
      x += h * v + 0.5 * h * h * a;
      v += h * a;
    }
    const Mat3 R = R0 * so3::Exp(w_B * t);
    const Vec3 ball = ball0 + ball_v0 * t + 0.5 * g_W * t * t;
    const Vec3 ball_v = ball_v0 + g_W * t;
    ManifoldState<L> s;
    s[Part::kP] = R.transpose() * (target_i - x);
    s[Part::kV] = R.transpose() * v;
    s[Part::kPObs] = R.transpose() * (ball - x);
    s[Part::kVObs] = R.transpose() * ball_v;
    s[Part::kG] = R.transpose() * g_W;
    s[Part::kR] = R.transpose() * (target_j - target_i).normalized();
    return s;
  };
  const double t = 0.5, h = 1e-4;
  const auto numeric = ((body_state(t + h).x - body_state(t - h).x) / (2 * h)).eval();
  const auto model = M::derivative(body_state(t), {w_B, f_B});
  EXPECT_LT((numeric - model).norm(), 1e-5) << "numeric " << numeric.transpose() << "\nmodel   " << model.transpose();
}

TEST(RobocentricModel, DiscreteStepIsFirstOrderInDt) {
  using L = AvoidLayout;
  using M = RobocentricModel<L>;
  testing::Samples s(34);
  const auto x = testing::random_state<L>(s);
  const BodyInput in = random_input(s);
  // The step agrees with the derivative to first order: the error shrinks ~linearly with dt.
  auto error = [&](double dt) { return ((M::step(x, in, dt).x - x.x) / dt - M::derivative(x, in)).norm(); };
  EXPECT_LT(error(1e-4), 0.05);
  EXPECT_NEAR(error(1e-4) / error(1e-5), 10.0, 0.1);
}

TEST(RobocentricModel, HoverIsAnEquilibrium) {  // Theorem 1
  using L = HoverTwoTargetsLayout;
  using M = RobocentricModel<L>;
  ManifoldState<L> x;
  x[Part::kP] = Vec3(2.5, 0, 0);
  x[Part::kV].setZero();
  x[Part::kG] = Vec3(0, 0, 9.81);
  x[Part::kR] = Vec3(0, 1, 0);
  const auto next = M::step(x, body_input_from_command(Vec4(0, 0, 0, 9.81)), 0.02);
  EXPECT_LT(next.boxminus(x).norm(), 1e-15);
}

}  // namespace
}  // namespace rvs
