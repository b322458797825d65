// The on-manifold iterative MPC: parameter validation, the hover goal (21), optimality of one
// solve, and closed loops on the robocentric model (displacement, 30° roll, a 7.4 m/s throw).
#include "control/impc.hpp"

#include <gtest/gtest.h>

#include <cstdio>

#include "manifold/s2.hpp"
#include "manifold/so3.hpp"
#include "model_sim.hpp"
#include "support/allocation_counter.hpp"
#include "support/random_samples.hpp"

namespace rvs {
namespace {

using tools::ModelSimCase;
using tools::ModelSimSpec;

bool inputs_within_bounds(const tools::ModelSimResult& r) {
  for (const auto& s : r.samples) {
    if ((s.u.array() < r.settings.u_min.array()).any() || (s.u.array() > r.settings.u_max.array()).any()) return false;
  }
  return true;
}

void expect_invalid(ImpcSettings s, const std::string& names) {
  const auto goal = make_hover_goal<HoverTwoTargetsLayout>(Vec3(2, 0, 0), Vec3(0, 0, 9.81), Vec3(0, 1, 0));
  try {
    Impc<HoverTwoTargetsLayout> impc(s, goal);
    ADD_FAILURE() << "accepted impossible settings (" << names << ")";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(names), std::string::npos) << e.what();
  }
}

// The stage weight in the chart at x_h, assembled from the parts: diagonal on p, v and g (the chart
// at g e3 is roll, pitch), the (heading, tilt) r block turned into the chart. Impc::stage_weight is
// what the solver uses; the DirectionWeight tests check what the r block means.
template <class L>
Eigen::Matrix<double, L::kTangentDim, L::kTangentDim> chart_weight(const TaskWeights& w, const HoverGoal<L>& goal) {
  Eigen::Matrix<double, L::kTangentDim, L::kTangentDim> W = Eigen::Matrix<double, L::kTangentDim, L::kTangentDim>::Zero();
  for (Part p : L::kOrder) {
    const int t = L::tangent(p);
    if (p == Part::kP) W.template block<3, 3>(t, t).diagonal() = w.p;
    if (p == Part::kV) W.template block<3, 3>(t, t).diagonal() = w.v;
    if (p == Part::kG) W.template block<2, 2>(t, t).diagonal() = w.g;
    if (p == Part::kR) W.template block<2, 2>(t, t) = direction_weight(goal.x_h[Part::kR], goal.x_h[Part::kG], w.r);
  }
  return W;
}

// The cost δrᵀ W δr of the target direction turned by `angle` about `axis` from r_h.
double direction_cost(const Vec3& r_h, const Vec3& axis, double angle, const Vec2& heading_tilt) {
  const Vec3 r = so3::Exp(angle * axis.normalized()) * r_h;
  const Vec2 dr = s2::boxminus(r, r_h);
  return dr.dot(direction_weight(r_h, Vec3(0, 0, 9.81), heading_tilt) * dr);
}

TEST(DirectionWeight, TheHeadingWeightMeansTheHeadingWhereverTheChartPutsIt) {
  // The pair in front (r_h along body y: the heading is the chart's second column) and the pair on
  // the ground under a downward camera (r_h along body -x: the first) — and one seen from below.
  const Vec2 paper_hover(180.0, 10.0);  // (heading, tilt)
  for (const Vec3& r_h : {Vec3(0, 1, 0), Vec3(-1, 0, 0), Vec3(0.6, 0.0, 0.8)}) {
    const Vec3 heading_axis = (Vec3::UnitZ() - r_h.z() * r_h).normalized();
    const Vec3 tilt_axis = r_h.cross(heading_axis);
    for (double angle : {0.05, -0.3}) {
      EXPECT_NEAR(direction_cost(r_h, heading_axis, angle, paper_hover), 180.0 * angle * angle, 1e-9) << r_h.transpose();
      EXPECT_NEAR(direction_cost(r_h, tilt_axis, angle, paper_hover), 10.0 * angle * angle, 1e-9) << r_h.transpose();
    }
    // A turn about both axes at once costs the sum: the two are orthogonal in the weight too.
    const Vec3 both = 0.2 * heading_axis + 0.1 * tilt_axis;
    EXPECT_NEAR(direction_cost(r_h, both, both.norm(), paper_hover), 180.0 * 0.04 + 10.0 * 0.01, 1e-9);
  }
}

TEST(DirectionWeight, AVerticalPairHasOnlyTilt) {
  const Mat2 W = direction_weight(Vec3(0, 0, 1), Vec3(0, 0, 9.81), Vec2(180.0, 10.0));
  EXPECT_TRUE(W.isApprox(10.0 * Mat2::Identity(), 1e-12)) << W;
}

// Two targets stacked vertically (r = ±g/|g| in any attitude), the goal taken while the drone is
// rolled 10°: the goal's direction must be vertical in the level goal attitude, r_h = (0, 0, ±1), or
// the goal asks for an attitude that is level and rolled at once (constraint (3)) and the hover
// settles off its goal. Closed loop on the model: within 0.1 m of the goal 6 s after it is set.
TEST(Impc, AVerticalPairsGoalIsVerticalAndTheHoverReachesIt) {
  using L = HoverTwoTargetsLayout;
  const Mat3 roll = so3::Exp(Vec3(-10.0 * M_PI / 180.0, 0.0, 0.0));  // body vectors of a 10° roll
  ManifoldState<L> x;
  x[Part::kP] = roll * Vec3(2.5, 0.0, 0.3);
  x[Part::kV].setZero();
  x[Part::kG] = roll * Vec3(0, 0, 9.81);
  x[Part::kR] = roll * Vec3(0, 0, -1);  // target j straight above target i
  const auto goal = make_hover_goal<L>(Vec3(x[Part::kP] - 0.5 * Vec3::UnitX()), x[Part::kG], x[Part::kR]);
  EXPECT_LT((Vec3(goal.x_h[Part::kR]) - Vec3(0, 0, -1)).norm(), 1e-12) << goal.x_h[Part::kR].transpose();

  {
    Impc<L> impc(ImpcSettings::paper_hover(), goal);
    ManifoldState<L> y = x;
    for (int k = 0; k < 300; ++k) {  // 6 s at 50 Hz, the model integrated at 1 kHz
      const Vec4 u = impc.solve(y).command;
      for (int i = 0; i < 20; ++i) y = RobocentricModel<L>::step(y, body_input_from_command(u), 0.001);
    }
    EXPECT_LT((Vec3(y[Part::kP]) - Vec3(goal.x_h[Part::kP])).norm(), 0.1) << y[Part::kP].transpose();
  }
}

TEST(Impc, StageWeightIsThePartsWeightsInTheChart) {
  const ImpcSettings s = ImpcSettings::paper_hover();
  const auto goal = make_hover_goal<HoverTwoTargetsLayout>(Vec3(2, -0.25, 0), Vec3(0, 0, 9.81), Vec3(0, 1, 0));
  Impc<HoverTwoTargetsLayout> impc(s, goal);
  EXPECT_TRUE(impc.stage_weight().isApprox(chart_weight(s.Q, goal), 1e-12));
  // r_h along body y: the chart's second coordinate is the heading, so the paper's 180 lands there.
  const int t = HoverTwoTargetsLayout::tangent(Part::kR);
  EXPECT_NEAR(impc.stage_weight()(t + 1, t + 1), 180.0, 1e-9);
  EXPECT_NEAR(impc.stage_weight()(t, t), 10.0, 1e-9);
}

TEST(ImpcSettings, ImpossibleParametersAreNamed) {
  EXPECT_TRUE(ImpcSettings::paper_hover().validate().empty());
  EXPECT_TRUE(ImpcSettings::paper_avoid().validate().empty());
  ImpcSettings s = ImpcSettings::paper_hover();
  s.horizon = 0;
  expect_invalid(s, "horizon");
  s = ImpcSettings::paper_hover();
  s.u_min[1] = 4.0;
  expect_invalid(s, "u_min");
  s = ImpcSettings::paper_hover();
  s.R[3] = 0.0;
  expect_invalid(s, "R");
  s = ImpcSettings::paper_hover();
  s.Q.v[2] = -1.0;
  expect_invalid(s, "Q");
  s = ImpcSettings::paper_hover();
  s.dt = std::nan("");
  expect_invalid(s, "dt");
  s = ImpcSettings::paper_hover();
  s.max_iterations = 0;
  expect_invalid(s, "N_iter");
}

TEST(HoverGoal, ReferenceDirectionRespectsTheGravityConstraint) {
  testing::Samples s(40);
  for (int i = 0; i < 1000; ++i) {
    const Vec3 g0 = s.on_sphere(9.81), r0 = s.on_sphere(1.0);
    const auto goal = make_hover_goal<HoverTwoTargetsLayout>(Vec3(2, 0, 0), g0, r0);
    const Vec3 r_h = goal.x_h[Part::kR];
    ASSERT_TRUE(r_h.allFinite());
    EXPECT_NEAR(r_h.norm(), 1.0, 1e-12);
    EXPECT_NEAR(9.81 * r_h.z(), g0.dot(r0), 1e-9);  // (3): r_hᵀ g_h = c
  }
  // Vertically stacked targets: c/g rounds past ±1; the goal stays finite.
  const auto stacked = make_hover_goal<HoverTwoTargetsLayout>(Vec3(2, 0, 0), Vec3(0, 0, 9.81),
                                                              Vec3(0, 0, 1.0 + 1e-16));
  EXPECT_TRUE(stacked.x_h.all_finite());
}

TEST(Impc, RejectsNonFiniteStatesWithAFiniteCommand) {
  const auto goal = make_hover_goal<HoverTwoTargetsLayout>(Vec3(2, 0, 0), Vec3(0, 0, 9.81), Vec3(0, 1, 0));
  Impc<HoverTwoTargetsLayout> impc(ImpcSettings::paper_hover(), goal);
  ManifoldState<HoverTwoTargetsLayout> x = goal.x_h;
  x[Part::kV].x() = std::nan("");
  const ImpcResult r = impc.solve(x);
  EXPECT_EQ(r.status, ImpcStatus::kRejectedNonFinite);
  EXPECT_TRUE(r.command.allFinite());
  EXPECT_EQ(r.command, goal.u_h);
}

// A diverged filter can hand the controller a finite but absurd state. Linearised at the hover
// point the solve just saturates; rolled out from the state, the QP fails (BoxQpSolver refuses the
// overflowing problem) and the clamped warm start is used. Either way the MPC must return a finite
// command inside the bounds, and its next solve from a sane state must not inherit the absurdity.
// (Impc::solve's last guard, kNumericalFailure, is defence in depth: no input found reaches it.)
TEST(Impc, NeverReturnsNaNFromAnAbsurdFiniteState) {
  const auto goal = make_hover_goal<HoverTwoTargetsLayout>(Vec3(2, 0, 0), Vec3(0, 0, 9.81), Vec3(0, 1, 0));
  for (auto reference : {ImpcSettings::Reference::kHoverPoint, ImpcSettings::Reference::kRollout}) {
    ImpcSettings settings = ImpcSettings::paper_hover();
    settings.reference = reference;
    Impc<HoverTwoTargetsLayout> impc(settings, goal);
    for (double big : {1e10, 1e100, 1e200, 1e300}) {
      ManifoldState<HoverTwoTargetsLayout> x = goal.x_h;
      x[Part::kP] = Vec3(big, -big, big);
      x[Part::kV] = Vec3(big, 0.0, -big);
      ASSERT_TRUE(x.all_finite());
      const ImpcResult r = impc.solve(x);
      std::printf("[ absurd state ] reference %d, |x| ~ %.0e: %s, command (%.2f, %.2f, %.2f, %.2f)\n",
                  static_cast<int>(reference), big, to_string(r.status), r.command[0], r.command[1], r.command[2], r.command[3]);
      EXPECT_TRUE(r.command.allFinite());
      EXPECT_TRUE((r.command.array() >= settings.u_min.array()).all() && (r.command.array() <= settings.u_max.array()).all());
      if (r.status == ImpcStatus::kNumericalFailure) {
        EXPECT_EQ(r.command, goal.u_h);
      }
      const ImpcResult next = impc.solve(goal.x_h);
      EXPECT_TRUE(next.command.allFinite());
    }
    // After the absurd states, a sane one is solved as if they had never been.
    Impc<HoverTwoTargetsLayout> fresh(settings, goal);
    impc.reset();
    EXPECT_LT((impc.solve(goal.x_h).command - fresh.solve(goal.x_h).command).norm(), 1e-9);
  }
}

TEST(Impc, AtTheHoverPointCommandsHover) {
  const auto goal = make_hover_goal<HoverTwoTargetsLayout>(Vec3(2, 0, 0), Vec3(0, 0, 9.81), Vec3(0, 1, 0));
  for (auto reference : {ImpcSettings::Reference::kHoverPoint, ImpcSettings::Reference::kRollout}) {
    ImpcSettings s = ImpcSettings::paper_hover();
    s.reference = reference;
    Impc<HoverTwoTargetsLayout> impc(s, goal);
    const ImpcResult r = impc.solve(goal.x_h);
    EXPECT_LT((r.command - goal.u_h).norm(), 1e-9);
  }
}

// The flight computer builds its controller before the goal exists and sets the goal later. The
// LQR terminal cost belongs to the goal (ω × p_h couples pitch to the target's body height): a
// cost-to-go left from the placeholder goal made the full simulation hold the target 0.12 m off
// in height and limit-cycle in pitch. After set_goal the controller must be the one built with it.
TEST(Impc, SetGoalGivesTheControllerBuiltForThatGoal) {
  using L = HoverTwoTargetsLayout;
  const auto goal = make_hover_goal<L>(Vec3(2.0, -0.25, 0.0), Vec3(0, 0, 9.81), Vec3(0.07, 1, 0).normalized());
  const ImpcSettings s = ImpcSettings::paper_hover();
  ASSERT_EQ(s.terminal, ImpcSettings::Terminal::kLqr);
  Impc<L> built(s, goal);
  Impc<L> later(s, HoverGoal<L>{});
  later.set_goal(goal);
  // The offset state seen in the simulation: target 0.12 m low in B, heading 0.07 rad off.
  ManifoldState<L> x = goal.x_h;
  x[Part::kP] += Vec3(0.003, 0.006, 0.12);
  x[Part::kR] = Vec3(0.07, 1.0, 0.0).normalized();
  const Vec4 u_built = built.solve(x).command;
  const Vec4 u_later = later.solve(x).command;
  EXPECT_LT((u_built - u_later).norm(), 1e-9) << u_built.transpose() << " vs " << u_later.transpose();
  EXPECT_LT(u_later[3], goal.u_h[3] - 1.0) << "0.12 m too high must command a descent";

  // Closed loop on the model from the paper's displacement, goal set after construction.
  Impc<L> loop(s, HoverGoal<L>{});
  const auto goal2 = make_hover_goal<L>(Vec3(2.0, -0.25, 0.0), Vec3(0, 0, 9.81), Vec3(0, 1, 0));
  loop.set_goal(goal2);
  ManifoldState<L> y = goal2.x_h;
  y[Part::kP] += Vec3(0.5, 0.0, 0.0);
  for (int k = 0; k < 250; ++k) {  // 5 s at 50 Hz, the model integrated at 1 kHz
    const Vec4 u = loop.solve(y).command;
    for (int i = 0; i < 20; ++i) y = RobocentricModel<L>::step(y, body_input_from_command(u), 0.001);
  }
  EXPECT_LT((y[Part::kP] - goal2.x_h[Part::kP]).norm(), 0.01);
  EXPECT_LT(y[Part::kV].norm(), 0.01);
}

// With enough iterations the roll-out of the solution is a local optimum of the nonlinear
// problem (13): no feasible single-input perturbation lowers the cost.
// The plan's cost equals the solver's, and no input nudged by ±1e-4 inside its box lowers it.
template <class CostOf>
void expect_local_optimum(const std::vector<Vec4>& plan, const CostOf& cost_of, const ImpcResult& r,
                          const ImpcSettings& s) {
  const double best = cost_of(plan);
  EXPECT_NEAR(best, r.cost, 1e-9 * best);
  for (int k = 0; k < s.horizon; ++k) {
    for (int i = 0; i < 4; ++i) {
      for (double h : {-1e-4, 1e-4}) {
        auto u = plan;
        u[k][i] = std::clamp(u[k][i] + h, s.u_min[i], s.u_max[i]);
        EXPECT_GE(cost_of(u), best - 1e-9 * best) << "k " << k << " input " << i;
      }
    }
  }
}

TEST(Impc, IteratedSolutionIsALocalOptimumOfTheNonlinearCost) {
  ModelSimSpec spec;
  spec.scenario = ModelSimCase::kHoverRoll;
  spec.duration = 0.001;
  const auto run = tools::run_model_sim(spec);
  ImpcSettings s = ImpcSettings::paper_hover();
  s.reference = ImpcSettings::Reference::kRollout;
  s.max_iterations = 30;
  s.tolerance = 1e-9;
  s.terminal = ImpcSettings::Terminal::kWeights;  // the cost re-evaluated below uses diagonal P_N = Q
  const auto x0 = run.samples.front().x;
  ManifoldState<HoverTwoTargetsLayout> x;
  for (Part p : HoverTwoTargetsLayout::kOrder) x[p] = x0[p];
  Impc<HoverTwoTargetsLayout> impc(s, run.goal);
  const ImpcResult r = impc.solve(x);
  ASSERT_EQ(r.status, ImpcStatus::kOk) << to_string(r.status);
  EXPECT_GT(r.active_bounds, 0) << "this start should saturate some inputs";
  // Re-evaluate the cost with each input nudged inside the box.
  const auto& plan = impc.planned_inputs();
  auto cost_of = [&](const std::vector<Vec4>& u) {
    using M = RobocentricModel<HoverTwoTargetsLayout>;
    auto xk = x;
    double c = 0.0;
    const auto& g = impc.goal();
    for (int k = 0; k <= s.horizon; ++k) {
      const auto e = xk.boxminus(g.x_h);
      c += e.dot(chart_weight(s.Q, g) * e);
      if (k < s.horizon) {
        const Vec4 du = u[k] - g.u_h;
        c += du.dot(s.R.cwiseProduct(du));
        xk = M::step(xk, body_input_from_command(u[k]), s.dt);
      }
    }
    return c;
  };
  expect_local_optimum(plan, cost_of, r, s);
}

// The avoidance cost (13) + (23) of a plan from x, evaluated independently of Impc.
double avoid_cost(const ManifoldState<AvoidLayout>& x, const std::vector<Vec4>& u, const HoverGoal<AvoidLayout>& goal,
                  const ImpcSettings& s) {
  using M = RobocentricModel<AvoidLayout>;
  auto xk = x;
  double c = 0.0;
  const auto W = chart_weight(s.Q, goal), W_terminal = chart_weight(s.P_N, goal);
  for (int k = 0; k <= s.horizon; ++k) {
    const auto e = xk.boxminus(goal.x_h);
    c += e.dot((k == s.horizon ? W_terminal : W) * e);
    const double violation = std::max(s.safe_distance * s.safe_distance - xk[Part::kPObs].squaredNorm(), 0.0);
    c += s.obstacle_weight * violation * violation;
    if (k < s.horizon) {
      const Vec4 du = u[k] - goal.u_h;
      c += du.dot(s.R.cwiseProduct(du));
      xk = M::step(xk, body_input_from_command(u[k]), s.dt);
    }
  }
  return c;
}

TEST(Impc, LineSearchNeverRaisesTheNonlinearCost) {
  // In closed loop each solve starts from the last plan, shifted. After a jump of the state (a dodge,
  // a target back in view) that plan is poor, and whole Gauss–Newton steps from it can end above its
  // cost; with the line search a solve never ends above the plan it started from.
  using L = AvoidLayout;
  ImpcSettings s = ImpcSettings::paper_avoid();
  s.horizon = 20;
  s.terminal = ImpcSettings::Terminal::kWeights;
  const auto goal = make_hover_goal<L>(Vec3(2, 0, 0), Vec3(0, 0, 9.81), Vec3(0, 1, 0));
  testing::Samples rng(21);
  auto random_state = [&] {
    ManifoldState<L> x = goal.x_h;
    x[Part::kP] = Vec3(rng.uniform(0.5, 5), rng.uniform(-3, 3), rng.uniform(-2, 2));
    x[Part::kV] = Vec3(rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-2, 2));
    x[Part::kG] = Vec3(rng.uniform(-5, 5), rng.uniform(-5, 5), 9.0).normalized() * 9.81;
    x[Part::kPObs] = Vec3(rng.uniform(0.5, 1.8), rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5));
    x[Part::kVObs] = Vec3(-rng.uniform(3, 10), 0, 0);
    return x;
  };
  s.dt = 0.1;  // coarse steps: the model is far more nonlinear over one step
  int raised_without = 0, solves = 0;
  for (int i = 0; i < 60; ++i) {
    const ManifoldState<L> first = random_state(), second = random_state();
    for (int halvings : {0, 4}) {
      ImpcSettings si = s;
      si.line_search_halvings = halvings;
      Impc<L> impc(si, goal);
      impc.solve(first);
      std::vector<Vec4> warm = impc.planned_inputs();  // the shift solve() applies to it
      for (int k = 0; k + 1 < s.horizon; ++k) warm[k] = warm[k + 1];
      const double start = avoid_cost(second, warm, goal, s);
      const ImpcResult r = impc.solve(second);
      if (halvings == 0) {
        raised_without += r.cost > start * (1 + 1e-9);
      } else {
        ++solves;
        EXPECT_LE(r.cost, start * (1 + 1e-9)) << "pair " << i;
      }
    }
  }
  EXPECT_GT(raised_without, 0) << "no case where whole steps raise the cost: the test shows nothing";
  std::printf("whole steps raised the cost in %d of %d solves; with the line search in none\n", raised_without, solves);
}

TEST(Impc, AvoidanceSolutionWithAnObstacleInsideDIsALocalOptimum) {
  // The same check for the avoidance layout (16 tangent dimensions, the sparse condensing over
  // A_k's pattern, the obstacle cost (23) active), with a long horizon.
  using L = AvoidLayout;
  ImpcSettings s = ImpcSettings::paper_avoid();
  s.horizon = 20;
  s.reference = ImpcSettings::Reference::kRollout;
  s.max_iterations = 200;
  s.tolerance = 1e-8;  // Gauss–Newton converges linearly here (the obstacle residual is not zero)
  s.terminal = ImpcSettings::Terminal::kWeights;
  const auto goal = make_hover_goal<L>(Vec3(2, 0, 0), Vec3(0, 0, 9.81), Vec3(0, 1, 0));
  ManifoldState<L> x = goal.x_h;
  x[Part::kP] = Vec3(2.1, -0.1, 0.05);
  x[Part::kV] = Vec3(0.2, 0.1, 0.0);
  x[Part::kPObs] = Vec3(1.6, 0.15, -0.05);  // inside d = 2 m, closing at 6 m/s
  x[Part::kVObs] = Vec3(-6.0, 0.0, 0.0);
  Impc<L> impc(s, goal);
  const ImpcResult r = impc.solve(x);
  ASSERT_EQ(r.status, ImpcStatus::kOk) << to_string(r.status) << " after " << r.iterations << ", last step " << r.last_step_norm;
  const auto& plan = impc.planned_inputs();
  auto cost_of = [&](const std::vector<Vec4>& u) { return avoid_cost(x, u, goal, s); };
  EXPECT_GT(r.active_bounds, 0) << "the dodge should saturate some inputs";
  expect_local_optimum(plan, cost_of, r, s);
}

// The avoidance settings solved to convergence (for the local-optimum checks), with diagonal P_N.
ImpcSettings converged_avoid_settings(int horizon) {
  ImpcSettings s = ImpcSettings::paper_avoid();
  s.horizon = horizon;
  s.max_iterations = 200;
  s.tolerance = 1e-8;
  s.terminal = ImpcSettings::Terminal::kWeights;
  return s;
}

TEST(Impc, WithTheInputChangeWeightTheSolutionIsALocalOptimumOfItsCost) {
  // The same check with Σ_k ‖u_k − u_{k−1}‖²_S in the cost: on a cold start the first step's change
  // is free; on the next solve u_{−1} is the command the first one returned.
  using L = AvoidLayout;
  ImpcSettings s = converged_avoid_settings(20);
  s.R_change = Vec4(2.0, 2.0, 1.0, 0.05);
  const auto goal = make_hover_goal<L>(Vec3(2, 0, 0), Vec3(0, 0, 9.81), Vec3(0, 1, 0));
  ManifoldState<L> x = goal.x_h;
  x[Part::kP] = Vec3(2.1, -0.1, 0.05);
  x[Part::kV] = Vec3(0.2, 0.1, 0.0);
  x[Part::kPObs] = Vec3(1.6, 0.15, -0.05);
  x[Part::kVObs] = Vec3(-6.0, 0.0, 0.0);
  auto cost_with_changes = [&](const ManifoldState<L>& from, const std::vector<Vec4>& u, const Vec4* before) {
    double c = avoid_cost(from, u, goal, s);
    for (int k = 0; k < s.horizon; ++k) {
      if (k == 0 && !before) continue;
      const Vec4 change = u[k] - (k > 0 ? u[k - 1] : *before);
      c += change.dot(s.R_change.cwiseProduct(change));
    }
    return c;
  };
  Impc<L> impc(s, goal);
  const ImpcResult first = impc.solve(x);
  ASSERT_EQ(first.status, ImpcStatus::kOk) << to_string(first.status);
  expect_local_optimum(impc.planned_inputs(), [&](const std::vector<Vec4>& u) { return cost_with_changes(x, u, nullptr); },
                       first, s);

  const Vec4 previous = first.command;
  ManifoldState<L> next = x;
  next[Part::kPObs] += 0.02 * x[Part::kVObs];
  const ImpcResult second = impc.solve(next);
  ASSERT_EQ(second.status, ImpcStatus::kOk) << to_string(second.status);
  expect_local_optimum(impc.planned_inputs(),
                       [&](const std::vector<Vec4>& u) { return cost_with_changes(next, u, &previous); }, second, s);
}

// The three gradients of a residual r(a, b, c) of 3-vectors against central differences.
template <class Residual>
void expect_gradients(Residual r, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& dr_da, const Vec3& dr_db,
                      const Vec3& dr_dc) {
  const double h = 1e-6;
  for (int i = 0; i < 3; ++i) {
    const Vec3 e = h * Vec3::Unit(i);
    EXPECT_NEAR(dr_da[i], (r(a + e, b, c) - r(a - e, b, c)) / (2 * h), 1e-6) << "component " << i;
    EXPECT_NEAR(dr_db[i], (r(a, b + e, c) - r(a, b - e, c)) / (2 * h), 1e-6) << "component " << i;
    EXPECT_NEAR(dr_dc[i], (r(a, b, c + e) - r(a, b, c - e)) / (2 * h), 1e-6) << "component " << i;
  }
}

TEST(PredictedMiss, ItsDerivativesAreTheFiniteDifferencesOfTheMiss) {
  const Vec3 g(0.3, -0.2, 9.8);
  auto residual = [&](const Vec3& p, const Vec3& vo, const Vec3& v) { return predicted_miss(p, vo, v, g, 0.8, 2.0).residual; };
  const Vec3 p(3.0, 0.2, -0.1), vo(-7.0, 0.3, 0.5), v(0.4, -0.2, 0.1);
  const PredictedMiss miss = predicted_miss(p, vo, v, g, 0.8, 2.0);
  ASSERT_TRUE(miss.active);
  EXPECT_GT(miss.residual, 0.0);
  expect_gradients(residual, p, vo, v, miss.dr_dp_obs, miss.dr_dv_obs, miss.dr_dv);
  EXPECT_FALSE(predicted_miss(p, -vo, v, g, 0.8, 2.0).active) << "a receding ball misses";
  EXPECT_FALSE(predicted_miss(Vec3(3.0, 1.0, 0), vo, v, g, 0.8, 2.0).active) << "passes 1 m away";
  const PredictedMiss head_on = predicted_miss(Vec3(3, 0, 0), Vec3(-7, 0, 0), Vec3::Zero(), Vec3(0, 0, 9.81), 0.8, 2.0);
  ASSERT_TRUE(head_on.active);
  EXPECT_NEAR(head_on.residual, 0.8, 1e-12);
  EXPECT_GT(head_on.dr_dp_obs.z(), 0.99) << "head on, the miss opens upwards (body z is down): the ball lower, the drone higher";
}

TEST(BallisticMiss, ItsDerivativesAreTheFiniteDifferencesOfTheMiss) {
  const Vec3 p(3.0, 0.2, -0.6), vo(-5.0, 0.3, -1.0), g(0.3, -0.2, 9.8);
  auto residual = [&](const Vec3& pp, const Vec3& vv, const Vec3& gg) { return ballistic_miss(pp, vv, gg, 0.8, 2.0).residual; };
  const PredictedMiss miss = ballistic_miss(p, vo, g, 0.8, 2.0);
  ASSERT_TRUE(miss.active);
  EXPECT_GT(miss.residual, 0.0);
  expect_gradients(residual, p, vo, g, miss.dr_dp_obs, miss.dr_dv_obs, miss.dr_dg);
  // A rotation of the body turns the ball and gravity together: the miss and its derivative along
  // the rotation are zero.
  const Vec3 axis = Vec3(0.2, -0.5, 0.8).normalized();
  const Mat3 R = Eigen::AngleAxisd(0.3, axis).toRotationMatrix();
  EXPECT_NEAR(ballistic_miss(R * p, R * vo, R * g, 0.8, 2.0).residual, miss.residual, 1e-9);
  const Vec3 w = 0.7 * axis;  // d/dθ of (Exp(θ w) x) at 0 is w × x
  EXPECT_NEAR(miss.dr_dp_obs.dot(w.cross(p)) + miss.dr_dv_obs.dot(w.cross(vo)) + miss.dr_dg.dot(w.cross(g)), 0.0, 1e-9);
  EXPECT_FALSE(ballistic_miss(p, -vo, g, 0.8, 2.0).active) << "a receding ball misses";
}

TEST(BallisticMiss, ALobThatPassesAboveOnItsLineComesDownOnTheDrone) {
  // 4 m ahead, 0.785 m above (body z is down), at 10 m/s level: the straight line passes 0.785 m
  // above, the arc falls ½ g t² = 0.785 m by the time it arrives (t = 0.4 s).
  const Vec3 p(4.0, 0.0, -0.785), vo(-10.0, 0.0, 0.0), g(0.0, 0.0, 9.81);
  const PredictedMiss line = predicted_miss(p, vo, Vec3::Zero(), g, 1.0, 2.0);
  const PredictedMiss arc = ballistic_miss(p, vo, g, 1.0, 2.0);
  ASSERT_TRUE(line.active);
  ASSERT_TRUE(arc.active);
  EXPECT_NEAR(line.residual, 1.0 - 0.785, 1e-9);
  EXPECT_GT(arc.residual, 0.99) << "the arc passes within 1 cm of the centre";
  EXPECT_NEAR(arc.time_to_closest, 0.4, 0.02);
}

// A solve with the predicted-miss term is a local optimum of the cost that includes it, for either
// model of the miss (relative: the drone moves on at its terminal velocity; position: at rest).
void expect_miss_solve_is_a_local_optimum(ImpcSettings::MissModel model) {
  using L = AvoidLayout;
  ImpcSettings s = converged_avoid_settings(10);
  // Gauss–Newton converges linearly on a large residual; the arc (whose miss turns with the tilt
  // through g) takes some hundreds of iterations to 1e-8.
  s.max_iterations = 2000;
  s.miss_model = model;
  s.miss_distance = 0.8;
  s.miss_weight = 5000.0;
  const auto goal = make_hover_goal<L>(Vec3(2, 0, 0), Vec3(0, 0, 9.81), Vec3(0, 1, 0));
  ManifoldState<L> x = goal.x_h;
  x[Part::kP] = Vec3(2.1, -0.1, 0.05);
  x[Part::kPObs] = Vec3(3.5, 0.1, -0.05);  // outside d, 0.5 s away: only the miss sees it
  // Thrown slightly upwards: on its arc it arrives at the drone's height (body z is down), on the
  // straight line from the horizon's end it passes 0.5 m above; either way within d_miss.
  x[Part::kVObs] = Vec3(-7.0, 0.0, -2.4);
  auto cost_of = [&](const ManifoldState<L>& from, const std::vector<Vec4>& u) {
    using M = RobocentricModel<L>;
    auto xk = from;
    for (int k = 0; k < s.horizon; ++k) xk = M::step(xk, body_input_from_command(u[k]), s.dt);
    const Vec3 v = model == ImpcSettings::MissModel::kRelative ? Vec3(xk[Part::kV]) : Vec3::Zero();
    const PredictedMiss miss =
        model == ImpcSettings::MissModel::kBallistic
            ? ballistic_miss(xk[Part::kPObs], xk[Part::kVObs], xk[Part::kG], s.miss_distance, 2.0)
            : predicted_miss(xk[Part::kPObs], xk[Part::kVObs], v, xk[Part::kG], s.miss_distance, 2.0);
    return avoid_cost(from, u, goal, s) + s.miss_weight * miss.residual * miss.residual;
  };
  Impc<L> impc(s, goal);
  const ImpcResult r = impc.solve(x);
  ASSERT_EQ(r.status, ImpcStatus::kOk) << to_string(r.status) << " iterations " << r.iterations << " step " << r.last_step_norm << " cost " << r.cost;
  expect_local_optimum(impc.planned_inputs(), [&](const std::vector<Vec4>& u) { return cost_of(x, u); }, r, s);
  ImpcSettings without = s;
  without.miss_weight = 0.0;
  Impc<L> plain(without, goal);
  plain.solve(x);
  EXPECT_GT((impc.planned_inputs()[0] - plain.planned_inputs()[0]).norm(), 0.1) << "the miss moves the first command";
}

TEST(Impc, WithThePredictedMissTheSolutionIsALocalOptimumOfItsCost) {
  expect_miss_solve_is_a_local_optimum(ImpcSettings::MissModel::kRelative);
}

TEST(Impc, WithThePositionMissModelTheSolutionIsALocalOptimumOfItsCost) {
  expect_miss_solve_is_a_local_optimum(ImpcSettings::MissModel::kPosition);
}

TEST(Impc, WithTheBallisticMissModelTheSolutionIsALocalOptimumOfItsCost) {
  expect_miss_solve_is_a_local_optimum(ImpcSettings::MissModel::kBallistic);
}

// A fast ball that passes within the horizon is receding at its end, so a miss measured there is
// none; measured from the step in which it crosses (MissStage::kCrossing) it is the miss of the
// crossing itself, and the plan opens it.
TEST(Impc, TheMissOfABallThatPassesWithinTheHorizonCountsWhereItCrosses) {
  using L = AvoidLayout;
  ImpcSettings s = rvs_avoid_settings();
  s.actuation_delay = 0.0;
  s.obstacle_weight = 0.0;  // the miss alone sees the ball
  const auto goal = make_hover_goal<L>(Vec3(2, 0, 0), Vec3(0, 0, 9.81), Vec3(0, 1, 0));
  ManifoldState<L> x = goal.x_h;
  x[Part::kPObs] = Vec3(2.6, 0.05, 0.0);  // 13 m/s, passes 5 cm aside 0.2 s from now
  x[Part::kVObs] = Vec3(-13.0, 0.0, -0.98);  // ½ g t² of lift: level with the drone when it passes
  auto plan_of = [&](ImpcSettings::MissStage at, double weight) {
    ImpcSettings t = s;
    t.miss_at = at;
    t.miss_weight = weight;
    Impc<L> impc(t, goal);
    impc.solve(x);
    return impc;
  };
  // The closest approach of the ball to the drone's planned positions (body frame of each stage).
  auto closest_approach = [&](const Impc<L>& impc) {
    double closest = 1e9;
    for (const auto& xk : impc.predicted_states()) closest = std::min(closest, xk[Part::kPObs].norm());
    return closest;
  };
  const Impc<L> none = plan_of(ImpcSettings::MissStage::kHorizonEnd, 0.0);
  const Impc<L> at_end = plan_of(ImpcSettings::MissStage::kHorizonEnd, s.miss_weight);
  const Impc<L> at_crossing = plan_of(ImpcSettings::MissStage::kCrossing, s.miss_weight);
  const auto& end = at_end.predicted_states().back();
  ASSERT_GT(end[Part::kPObs].dot(end[Part::kVObs]), 0.0) << "the ball has passed by the horizon's end";
  EXPECT_EQ(at_end.planned_inputs(), none.planned_inputs()) << "at the horizon's end the miss is no term";
  ASSERT_LT(closest_approach(none), 0.1);
  EXPECT_GT(closest_approach(at_crossing), closest_approach(none) + 0.05) << "measured at the crossing, the plan opens the miss";
  EXPECT_GT((at_crossing.planned_inputs()[0] - none.planned_inputs()[0]).norm(), 0.5);
}

// A lob that comes down a few centimetres above the drone's centre. From the warm start (hover)
// the predicted miss opens upwards of the path, i.e. downwards for the drone, and Gauss–Newton
// dives on minimum thrust; climbing over the path is the other side, with more thrust to spend.
ManifoldState<AvoidLayout> lob_just_above_the_centre(const HoverGoal<AvoidLayout>& goal) {
  ManifoldState<AvoidLayout> x = goal.x_h;
  x[Part::kPObs] = Vec3(3.0, 0.0, -0.3);     // body z is down: 0.3 m above
  x[Part::kVObs] = Vec3(-7.0, 0.0, -1.55);  // rising; its arc passes just above the centre
  return x;
}

// The rvs preset's avoidance iMPC on one start (no climb start) and solved from the state as given
// (no actuation-delay prediction): one term of the dodge's cost at a time.
ImpcSettings rvs_avoid_single_start() {
  ImpcSettings s = rvs_avoid_settings();
  s.actuation_delay = 0.0;
  s.climb_start = false;
  return s;
}

// The largest of f(x_k) over the states of the plan the last solve left.
template <class F>
double largest_over_plan(const Impc<AvoidLayout>& impc, F f) {
  double largest = 0.0;
  for (const auto& xk : impc.predicted_states()) largest = std::max(largest, f(xk));
  return largest;
}

TEST(Impc, TheClimbStartFliesTheCheaperOfTheTwoPlans) {
  using L = AvoidLayout;
  ImpcSettings s = rvs_avoid_single_start();
  const auto goal = make_hover_goal<L>(Vec3(2, 0, 0), Vec3(0, 0, 9.81), Vec3(0, 1, 0));
  const ManifoldState<L> x = lob_just_above_the_centre(goal);
  Impc<L> warm_only(s, goal);
  const ImpcResult warm = warm_only.solve(x);
  s.climb_start = true;
  Impc<L> both(s, goal);
  const ImpcResult chosen = both.solve(x);
  ASSERT_EQ(warm.status == ImpcStatus::kQpFailed, false);
  EXPECT_LT(warm.command[3], 9.81) << "from the warm start the dodge dives";
  EXPECT_GT(chosen.command[3], 9.81) << "the climb's plan is the one flown";
  EXPECT_LT(chosen.cost, warm.cost) << "and it is the cheaper one";

  // With no ball on its way there is no second start: the same plan as the warm start's alone.
  ManifoldState<L> calm = goal.x_h;
  calm[Part::kPObs] = Vec3(100.0, 0.0, 0.0);
  Impc<L> a(s, goal);
  s.climb_start = false;
  Impc<L> b(s, goal);
  a.solve(calm);
  b.solve(calm);
  EXPECT_EQ(a.planned_inputs(), b.planned_inputs());
}

TEST(Impc, TheDiveLimitHoldsTheDodgesPlanAboveItsFloor) {
  // The lob above the centre, from the warm start alone: the plan dives on minimum thrust. The
  // descent is measured as the drone's drop along gravity from the hover point, ĝ_hᵀ p_h − ĝᵀ p.
  using L = AvoidLayout;
  ImpcSettings s = rvs_avoid_single_start();
  s.dive_limit = 0.2;
  const auto goal = make_hover_goal<L>(Vec3(2, 0, 0), Vec3(0, 0, 9.81), Vec3(0, 1, 0));
  const ManifoldState<L> x = lob_just_above_the_centre(goal);
  auto deepest = [&](double weight) {
    ImpcSettings t = s;
    t.dive_weight = weight;
    Impc<L> impc(t, goal);
    impc.solve(x);
    return largest_over_plan(impc, [&](const ManifoldState<L>& xk) {
      return goal.x_h[Part::kG].normalized().dot(goal.x_h[Part::kP]) - xk[Part::kG].normalized().dot(xk[Part::kP]);
    });
  };
  const double free_dive = deepest(0.0);
  const double held = deepest(1e6);
  EXPECT_GT(free_dive, 0.35) << "without the floor the plan drops well below 0.2 m";
  EXPECT_LT(held, 0.25) << "with it the plan stays near its floor";
}

TEST(Impc, TheBrakingFloorStartsToBrakeAFallSooner) {
  // At the hover point, falling at 2 m/s, no ball near: braking at the 12.2 m/s² of net thrust
  // it stops 0.16 m down, well inside a 0.5 m floor. Held on its positions alone, the plan brakes
  // only as hard as its 0.4 s horizon needs; counted with a braking distance at dive_brake = 6 m/s²
  // (0.33 m at 2 m/s) the floor is nearer and the plan brakes harder at once.
  using L = AvoidLayout;
  ImpcSettings s = rvs_avoid_settings();
  s.actuation_delay = 0.0;
  s.dive_limit = 0.5;
  s.dive_weight = 1e5;
  const auto goal = make_hover_goal<L>(Vec3(2, 0, 0), Vec3(0, 0, 9.81), Vec3(0, 1, 0));
  ManifoldState<L> falling = goal.x_h;
  falling[Part::kPObs] = Vec3(100.0, 0.0, 0.0);
  falling[Part::kV] = Vec3(0.0, 0.0, 2.0);  // body z is down
  auto first_thrust = [&](double brake) {
    ImpcSettings t = s;
    t.dive_brake = brake;
    Impc<L> impc(t, goal);
    const ImpcResult r = impc.solve(falling);
    EXPECT_TRUE(r.status == ImpcStatus::kOk || r.status == ImpcStatus::kNotConverged) << to_string(r.status);
    return r.command[3];
  };
  const double positions_only = first_thrust(0.0);
  const double braked = first_thrust(6.0);
  EXPECT_GT(positions_only, 9.81) << "both brake";
  EXPECT_GT(braked, positions_only + 2.0) << "the braking distance makes the floor nearer: brake harder, sooner";
}

TEST(Impc, TheTiltCeilingKeepsTheDodgesPlanNearItsLimit) {
  // A ball just beside the centre, fast: the plan rolls hard to get out of its way.
  using L = AvoidLayout;
  ImpcSettings s = rvs_avoid_single_start();
  // 6°, so that the plan reaches past it; the cost is on the cosine, which moves little at small
  // tilts, hence the weight.
  s.tilt_limit = 0.1;
  const auto goal = make_hover_goal<L>(Vec3(2, 0, 0), Vec3(0, 0, 9.81), Vec3(0, 1, 0));
  ManifoldState<L> x = goal.x_h;
  x[Part::kPObs] = Vec3(2.5, 0.1, 0.0);
  x[Part::kVObs] = Vec3(-10.0, 0.0, -0.5);
  auto largest_tilt = [&](double weight) {
    ImpcSettings t = s;
    t.tilt_weight = weight;
    Impc<L> impc(t, goal);
    for (int k = 0; k < 5; ++k) impc.solve(x);  // converged from its own warm start
    return largest_over_plan(impc, [](const ManifoldState<L>& xk) {
      return std::acos(std::clamp(xk[Part::kG].normalized().z(), -1.0, 1.0));
    });
  };
  const double free_tilt = largest_tilt(0.0);
  const double held = largest_tilt(1e7);
  EXPECT_GT(free_tilt, 0.25) << "without the ceiling the plan tilts well past 6°";
  EXPECT_LT(held, 0.13) << "with it the plan stays near 6°";
}

TEST(Impc, StepDampingShortensTheStepButKeepsTheOptimum) {
  using L = AvoidLayout;
  ImpcSettings s = converged_avoid_settings(10);
  s.miss_model = ImpcSettings::MissModel::kBallistic;
  s.miss_distance = 1.0;
  s.miss_weight = 10000.0;
  const auto goal = make_hover_goal<L>(Vec3(2, 0, 0), Vec3(0, 0, 9.81), Vec3(0, 1, 0));
  // A ball that passes 0.3 m to the right: one side to dodge to, one optimum (the lob above has
  // two, and a damped descent may settle in the other).
  ManifoldState<L> x = goal.x_h;
  x[Part::kPObs] = Vec3(3.0, 0.3, 0.0);
  x[Part::kVObs] = Vec3(-7.0, 0.0, -0.9);
  auto plan = [&](const Vec4& damping, int iterations) {
    ImpcSettings t = s;
    t.step_damping = damping;
    t.max_iterations = iterations;
    Impc<L> impc(t, goal);
    const ImpcResult r = impc.solve(x);
    return std::make_pair(r, impc.planned_inputs());
  };
  const Vec4 mu(100.0, 100.0, 100.0, 0.0);
  const auto [full_step, full_plan] = plan(Vec4::Zero(), 1);
  const auto [damped_step, damped_plan] = plan(mu, 1);
  EXPECT_LT(damped_step.last_step_norm, 0.9 * full_step.last_step_norm) << "a damped first step is shorter";
  // Damped, Gauss–Newton converges more slowly (linearly, at a rate set by μ against the curvature).
  const auto [converged, converged_plan] = plan(Vec4::Zero(), 20000);
  const auto [damped_converged, damped_converged_plan] = plan(mu, 20000);
  ASSERT_EQ(converged.status, ImpcStatus::kOk);
  ASSERT_EQ(damped_converged.status, ImpcStatus::kOk);
  for (int k = 0; k < s.horizon; ++k) {
    EXPECT_LT((converged_plan[k] - damped_converged_plan[k]).norm(), 1e-3) << "the damping leaves the optimum where it is, k = " << k;
  }
}

TEST(ImpcSettings, ANegativeStepDampingAndAClimbStartAroundTheHoverPointAreNamed) {
  ImpcSettings s = ImpcSettings::paper_avoid();
  s.step_damping = Vec4(1, -1, 0, 0);
  EXPECT_NE(s.validate().find("step_damping"), std::string::npos) << s.validate();
  s.step_damping = Vec4::Zero();
  s.dive_brake = -1.0;
  EXPECT_NE(s.validate().find("dive_brake"), std::string::npos) << s.validate();
  s.dive_brake = 0.0;
  s.tilt_limit = 0.0;
  EXPECT_NE(s.validate().find("tilt_limit"), std::string::npos) << s.validate();
  ImpcSettings h = ImpcSettings::paper_hover();
  h.climb_start = true;
  EXPECT_NE(h.validate().find("climb_start"), std::string::npos) << h.validate();
}

TEST(ImpcSettings, ANegativeInputChangeWeightIsNamed) {
  ImpcSettings s = ImpcSettings::paper_avoid();
  s.R_change = Vec4(1, -1, 0, 0);
  EXPECT_NE(s.validate().find("R_change"), std::string::npos) << s.validate();
}

// H = Γᵀ M̄ Γ + R̄ and h = Γᵀ m̄, with Γ's block (k, j) = A_{k-1} ⋯ A_{j+1} B_j (k > j) built
// explicitly: the recursion and the sparse products over A_k's pattern must give the same QP.
// (The optimality tests cannot see an error in H: the gradient alone fixes the optimum.) With the
// ball inside d the whole state is condensed; outside d on every stage, the drone's states alone.
void expect_condensed_qp_equals_explicit_form(const Vec3& p_obs0, bool ball_inside_d) {
  using L = AvoidLayout;
  using M = RobocentricModel<L>;
  constexpr int n = L::kTangentDim, m = 4;
  ImpcSettings s = ImpcSettings::paper_avoid();
  s.horizon = 12;
  s.max_iterations = 1;
  s.reference = ImpcSettings::Reference::kRollout;
  s.terminal = ImpcSettings::Terminal::kWeights;
  const auto goal = make_hover_goal<L>(Vec3(2, 0, 0), Vec3(0, 0, 9.81), Vec3(0, 1, 0));
  ManifoldState<L> x = goal.x_h;
  x[Part::kP] = Vec3(2.2, -0.3, 0.1);
  x[Part::kV] = Vec3(0.4, -0.2, 0.3);
  x[Part::kG] = Vec3(0.8, -0.6, 9.76).normalized() * 9.81;
  x[Part::kPObs] = p_obs0;
  x[Part::kVObs] = Vec3(-5.0, -0.4, 0.2);
  Impc<L> impc(s, goal);
  impc.solve(x);  // the first solve linearises around the roll-out of u_h from x
  const int N = s.horizon;
  std::vector<ManifoldState<L>> xs{x};
  std::vector<M::MatX> A(N);
  std::vector<M::MatU> B(N);
  for (int k = 0; k < N; ++k) {
    M::MatIn F_in;
    M::step_jacobians(xs[k], body_input_from_command(goal.u_h), s.dt, &A[k], &F_in);
    B[k] = M::command_jacobian(F_in);
    xs.push_back(M::step(xs[k], body_input_from_command(goal.u_h), s.dt));
  }
  Eigen::MatrixXd Gamma = Eigen::MatrixXd::Zero(N * n, N * m), Mbar = Eigen::MatrixXd::Zero(N * n, N * n);
  Eigen::VectorXd mbar(N * n);
  const auto W = chart_weight(s.Q, goal);
  for (int k = 1; k <= N; ++k) {
    const M::MatX E = xs[k].boxminus_jacobian(goal.x_h);
    M::MatX Mk = E.transpose() * W * E;
    Eigen::Matrix<double, n, 1> mk = E.transpose() * W * xs[k].boxminus(goal.x_h);
    const int t = L::tangent(Part::kPObs);
    const Vec3 p_obs = xs[k][Part::kPObs];
    const double violation = s.safe_distance * s.safe_distance - p_obs.squaredNorm();
    ASSERT_EQ(violation > 0.0, ball_inside_d) << "the obstacle should be " << (ball_inside_d ? "inside" : "outside")
                                              << " d all horizon";
    if (ball_inside_d) {
      Mk.block<3, 3>(t, t) += s.obstacle_weight * 4.0 * p_obs * p_obs.transpose();
      mk.segment<3>(t) += s.obstacle_weight * violation * -2.0 * p_obs;
    }
    Mbar.block<n, n>(n * (k - 1), n * (k - 1)) = Mk;
    mbar.segment<n>(n * (k - 1)) = mk;
    for (int j = 0; j < k; ++j) {
      M::MatU G = B[j];
      for (int i = j + 1; i < k; ++i) G = (A[i] * G).eval();
      Gamma.block<n, m>(n * (k - 1), m * j) = G;
    }
  }
  Eigen::MatrixXd H = Gamma.transpose() * Mbar * Gamma;
  for (int j = 0; j < N; ++j) H.block<m, m>(m * j, m * j).diagonal() += s.R;
  const Eigen::VectorXd h = Gamma.transpose() * mbar;
  const Eigen::MatrixXd H_lower = H.triangularView<Eigen::Lower>();
  const Eigen::MatrixXd got = impc.condensed_hessian().triangularView<Eigen::Lower>();
  EXPECT_LT((got - H_lower).norm(), 1e-9 * H.norm()) << "max abs difference " << (got - H_lower).cwiseAbs().maxCoeff();
  EXPECT_LT((impc.condensed_gradient() - h).norm(), 1e-9 * h.norm());
}

TEST(Impc, CondensedQpEqualsTheExplicitPredictionMatrixForm) {
  expect_condensed_qp_equals_explicit_form(Vec3(1.5, 0.3, -0.2), true);
}

TEST(Impc, WithTheBallOutsideTheSafeDistanceTheDroneOnlyQpEqualsTheExplicitForm) {
  expect_condensed_qp_equals_explicit_form(Vec3(4.0, 0.3, -0.2), false);
}

TEST(ImpcClosedLoop, HoverConvergesFromThePapersDisplacement) {
  ModelSimSpec spec;
  spec.scenario = ModelSimCase::kHoverDisplacement;
  spec.duration = 5.0;
  const auto r = tools::run_model_sim(spec);
  EXPECT_TRUE(inputs_within_bounds(r));
  double t_within = -1.0;
  for (const auto& s : r.samples) {
    if (s.position_error >= 0.07) t_within = -1.0;
    else if (t_within < 0.0) t_within = s.t;
  }
  EXPECT_GE(t_within, 0.0);
  EXPECT_LT(t_within, 2.5) << "paper: error below 0.07 m after 2.5 s";
  EXPECT_LT(r.samples.back().position_error, 0.01);
  EXPECT_LT(r.samples.back().x[Part::kV].norm(), 0.01);
  std::printf("hover from -0.5 e1: below 0.07 m from t = %.2f s\n", t_within);
}

TEST(ImpcClosedLoop, HoverRecoversFromA30DegreeRoll) {
  ModelSimSpec spec;
  spec.scenario = ModelSimCase::kHoverRoll;
  // Position and tilt settle within ~2 s; the heading (r) is the slow mode: yawing back moves the
  // target sideways, so it needs a coordinated lateral translation (measured τ ≈ 4.5 s).
  spec.duration = 12.0;
  const auto r = tools::run_model_sim(spec);
  EXPECT_TRUE(inputs_within_bounds(r));
  const auto& last = r.samples.back();
  EXPECT_LT(last.position_error, 0.02);
  EXPECT_LT(s2::boxminus(last.x[Part::kG], Vec3(0, 0, 9.81)).norm(), 0.01);
  EXPECT_LT(s2::boxminus(last.x[Part::kR], r.goal.x_h[Part::kR]).norm(), 0.01);
}

constexpr double kBallRadius = 0.0335;
constexpr double kDroneRadius = 0.19;  // Q250: arm 0.125 m + 5" propeller 0.064 m

TEST(ImpcClosedLoop, AvoidanceDodgesABallThrownAt7_4MetresPerSecond) {
  ModelSimSpec spec;
  spec.scenario = ModelSimCase::kAvoidThrow;
  spec.duration = 1.5;
  const auto r = tools::run_model_sim(spec);
  EXPECT_TRUE(inputs_within_bounds(r));
  EXPECT_GT(r.min_obstacle_distance, kBallRadius + kDroneRadius);
  std::printf("avoid at 7.4 m/s: closest approach %.3f m\n", r.min_obstacle_distance);
}

TEST(ImpcClosedLoop, HoverControllerAloneIsHitByTheSameThrow) {
  ModelSimSpec spec;
  spec.scenario = ModelSimCase::kHoverThrow;
  spec.duration = 1.5;
  const auto r = tools::run_model_sim(spec);
  EXPECT_LT(r.min_obstacle_distance, kBallRadius + kDroneRadius);
}

// The paper's avoidance iMPC as published (N = 4, N_iter = 3, P_N = Q) on its own model, with the
// exact state and no simulator: it dodges, but cannot fly back; the LQR cost-to-go as its only
// change brings it back. README, "The paper's controller as published", builds on this: the
// failure needs no plant, sensor or estimator to explain it.
// Six seconds of the paper's controller for `scenario` on the model, with the given terminal cost.
tools::ModelSimResult fly_papers_controller(ModelSimCase scenario, ImpcSettings::Terminal terminal) {
  ModelSimSpec spec;
  spec.scenario = scenario;
  spec.duration = 6.0;
  spec.settings = scenario == ModelSimCase::kAvoidThrow ? ImpcSettings::paper_avoid() : ImpcSettings::paper_hover();
  spec.settings->terminal = terminal;
  return tools::run_model_sim(spec);
}

TEST(ImpcClosedLoop, ThePapersAvoidanceWithPNEqualsQDodgesButNeverReturns) {
  ASSERT_EQ(ImpcSettings::paper_avoid().terminal, ImpcSettings::Terminal::kWeights) << "the paper's P_N = Q";
  const auto r = fly_papers_controller(ModelSimCase::kAvoidThrow, ImpcSettings::Terminal::kWeights);
  EXPECT_GT(r.min_obstacle_distance, kBallRadius + kDroneRadius);
  EXPECT_GT(r.samples.back().position_error, 1.0);
  std::printf("paper avoidance, P_N = Q: closest approach %.3f m, %.1f m from the hover point after 6 s\n",
              r.min_obstacle_distance, r.samples.back().position_error);
}

TEST(ImpcClosedLoop, ThePapersAvoidanceWithTheLqrTerminalDodgesAndReturns) {
  const auto r = fly_papers_controller(ModelSimCase::kAvoidThrow, ImpcSettings::Terminal::kLqr);
  EXPECT_GT(r.min_obstacle_distance, kBallRadius + kDroneRadius);
  EXPECT_LT(r.samples.back().position_error, 0.01);
}

// The paper's hover iMPC (N = 12, N_iter = 1) with P_N = Q after the paper's 0.5 m displacement:
// still far outside the paper's 0.07 m after 6 s (the paper: within it after 2.5 s), where the LQR
// terminal (HoverConvergesFromThePapersDisplacement) is within it in under 2.5 s.
TEST(ImpcClosedLoop, ThePapersHoverWithPNEqualsQIsStillOffItsGoalAfterSixSeconds) {
  const auto r = fly_papers_controller(ModelSimCase::kHoverDisplacement, ImpcSettings::Terminal::kWeights);
  EXPECT_GT(r.samples.back().position_error, 0.07);
  std::printf("paper hover, P_N = Q: %.3f m from the goal after 6 s\n", r.samples.back().position_error);
}

TEST(Impc, SolveDoesNotAllocate) {
  ModelSimSpec spec;
  spec.scenario = ModelSimCase::kAvoidThrow;
  spec.duration = 0.2;
  const auto run = tools::run_model_sim(spec);
  HoverGoal<AvoidLayout> goal;
  goal.x_h[Part::kP] = run.goal.x_h[Part::kP];
  goal.x_h[Part::kG] = run.goal.x_h[Part::kG];
  goal.x_h[Part::kR] = run.goal.x_h[Part::kR];
  Impc<AvoidLayout> impc(ImpcSettings::paper_avoid(), goal);
  impc.solve(run.samples.front().x);
  // rvs's avoidance iMPC with its second start, which runs while the ball's miss is active.
  ImpcSettings flown = rvs_avoid_settings();
  flown.climb_start = true;
  Impc<AvoidLayout> rvs_impc(flown, goal);
  rvs_impc.solve(run.samples.front().x);
  testing::AllocationScope scope;
  for (const auto& s : run.samples) impc.solve(s.x);
  for (const auto& s : run.samples) rvs_impc.solve(s.x);
  EXPECT_EQ(scope.allocations(), 0u);
}

}  // namespace
}  // namespace rvs
