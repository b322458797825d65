// The doubled finite-horizon Riccati recursion against the value iteration it replaces, and the
// property of the two-target model that makes the horizon finite.
#include "control/riccati.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include "control/impc.hpp"
#include "support/allocation_counter.hpp"

namespace rvs {
namespace {

template <int N, int M>
Eigen::Matrix<double, N, N> value_iteration(const Eigen::Matrix<double, N, N>& A, const Eigen::Matrix<double, N, M>& B,
                                            const Eigen::Matrix<double, N, N>& Q, const Eigen::Matrix<double, M, M>& R,
                                            int steps) {
  Eigen::Matrix<double, N, N> P = Q;
  for (int i = 0; i < steps; ++i) {
    const Eigen::Matrix<double, M, N> BtPA = B.transpose() * P * A;
    const Eigen::Matrix<double, M, M> S = R + B.transpose() * P * B;
    P = Q + A.transpose() * P * A - BtPA.transpose() * S.ldlt().solve(BtPA);
    P = (0.5 * (P + P.transpose())).eval();
  }
  return P;
}

// A robocentric hover model linearised at a hover goal, 50 Hz, with the paper's hover weights.
template <class L>
struct Linearisation {
  static constexpr int kN = L::kTangentDim;
  Eigen::Matrix<double, kN, kN> A, Q;
  Eigen::Matrix<double, kN, 4> B;
  Eigen::Matrix4d R;
};

template <class L>
Linearisation<L> hover_linearisation() {
  using Model = RobocentricModel<L>;
  const ImpcSettings s = ImpcSettings::paper_hover();
  const auto goal = make_hover_goal<L>(Vec3(2.5, -0.3, 0.1), Vec3(0, 0, 9.81), Vec3(0.05, 1, 0).normalized());
  Linearisation<L> out;
  typename Model::MatIn F_in;
  Model::step_jacobians(goal.x_h, body_input_from_command(goal.u_h), s.dt, &out.A, &F_in);
  out.B = Model::command_jacobian(F_in);
  out.Q = Impc<L>(s, goal).stage_weight();
  out.R = s.R.asDiagonal();
  return out;
}

template <int N>
double relative_difference(const Eigen::Matrix<double, N, N>& a, const Eigen::Matrix<double, N, N>& b) {
  return (a - b).norm() / b.norm();
}

TEST(Riccati, DoublingGivesWhatValueIterationGivesForEveryStepCount) {
  const auto m = hover_linearisation<HoverTwoTargetsLayout>();
  constexpr int kN = HoverTwoTargetsLayout::kTangentDim;
  for (int steps : {0, 1, 2, 3, 7, 64, 100, 1001, 5000}) {
    const auto doubled = finite_horizon_cost_to_go<kN, 4>(m.A, m.B, m.Q, m.R, steps);
    const auto iterated = value_iteration<kN, 4>(m.A, m.B, m.Q, m.R, steps);
    EXPECT_LT(relative_difference<kN>(doubled, iterated), 1e-9) << steps << " steps";
  }
}

// A rotation of the body turns g and r together: the angle between gravity and the pair is fixed by
// the scene, one mode of the ten that no input reaches. Weighted, it makes the cost-to-go grow in
// proportion to the horizon: there is no infinite-horizon LQR for this model.
TEST(Riccati, TheTwoTargetHoverModelHasAModeNoInputReachesAndItsCostGrowsWithTheHorizon) {
  const auto m = hover_linearisation<HoverTwoTargetsLayout>();
  constexpr int kN = HoverTwoTargetsLayout::kTangentDim;
  Eigen::Matrix<double, kN, 4 * kN> reach;
  Eigen::Matrix<double, kN, 4> AkB = m.B;
  for (int k = 0; k < kN; ++k, AkB = m.A * AkB) reach.middleCols<4>(4 * k) = AkB;
  const Eigen::JacobiSVD<Eigen::Matrix<double, kN, 4 * kN>> svd(reach);
  EXPECT_LT(svd.singularValues()[kN - 1], 1e-12 * svd.singularValues()[0]);
  EXPECT_GT(svd.singularValues()[kN - 2], 1e-4 * svd.singularValues()[0]);

  const auto P_1000 = finite_horizon_cost_to_go<kN, 4>(m.A, m.B, m.Q, m.R, 1000);
  const auto P_2000 = finite_horizon_cost_to_go<kN, 4>(m.A, m.B, m.Q, m.R, 2000);
  const auto P_3000 = finite_horizon_cost_to_go<kN, 4>(m.A, m.B, m.Q, m.R, 3000);
  EXPECT_NEAR((P_3000 - P_2000).norm(), (P_2000 - P_1000).norm(), 1e-6 * (P_2000 - P_1000).norm());
  EXPECT_GT((P_2000 - P_1000).norm(), 0.3 * P_1000.norm());
}

// The one-target model has no such mode: its cost-to-go converges, to the stabilising solution of
// the Riccati equation.
TEST(Riccati, TheOneTargetModelsCostToGoConvergesToAStabilisingSolution) {
  using L = HoverOneTargetLayout;
  const auto m = hover_linearisation<L>();
  constexpr int kN = L::kTangentDim;
  const auto P = finite_horizon_cost_to_go<kN, 4>(m.A, m.B, m.Q, m.R, 5000);
  const auto P_longer = finite_horizon_cost_to_go<kN, 4>(m.A, m.B, m.Q, m.R, 50000);
  EXPECT_LT(relative_difference<kN>(P, P_longer), 1e-9);
  const Eigen::Matrix4d S = m.R + m.B.transpose() * P * m.B;
  const Eigen::Matrix<double, 4, kN> K = S.ldlt().solve(m.B.transpose() * P * m.A);
  const Eigen::Matrix<double, kN, kN> closed = m.A - m.B * K;
  EXPECT_LT(closed.eigenvalues().cwiseAbs().maxCoeff(), 1.0);
}

TEST(Riccati, ComputingTheCostToGoAllocatesNothing) {
  const auto m = hover_linearisation<HoverTwoTargetsLayout>();
  constexpr int kN = HoverTwoTargetsLayout::kTangentDim;
  const testing::AllocationScope scope;
  const auto P = finite_horizon_cost_to_go<kN, 4>(m.A, m.B, m.Q, m.R, 5000);
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_TRUE(P.allFinite());
}

TEST(Riccati, ImpcRejectsAnLqrHorizonOutsideItsRange) {
  ImpcSettings s = ImpcSettings::paper_hover();
  s.lqr_horizon = 0.0;
  EXPECT_NE(s.validate().find("lqr_horizon"), std::string::npos);
  s.lqr_horizon = 1e9;
  EXPECT_NE(s.validate().find("lqr_horizon"), std::string::npos);
  s.lqr_horizon = 100.0;
  EXPECT_EQ(s.validate(), "");
}

}  // namespace
}  // namespace rvs
