// The condensing recursions (control/condensing.hpp): a state block that neither the cost nor the
// rest of the dynamics reach adds only exact zeros, so condensing without it gives the same QP, to
// the bit. This is what lets the avoidance iMPC drop the ball's states while the ball is far.
#include "control/condensing.hpp"

#include <gtest/gtest.h>

#include <random>

namespace rvs {
namespace {

constexpr int kFull = 16, kInputs = 4, kHorizon = 20;
// As in AvoidLayout's tangent: p, v (0–5), the ball's p_obs, v_obs (6–11), g, r (12–15).
constexpr int kBallBegin = 6, kBallEnd = 12, kKept = kFull - (kBallEnd - kBallBegin);
bool is_ball(int i) { return i >= kBallBegin && i < kBallEnd; }

struct Problem {
  condensing::Stages<kFull, kInputs> full;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(kInputs * kHorizon, kInputs * kHorizon);
  Eigen::VectorXd h = Eigen::VectorXd::Zero(kInputs * kHorizon);
};

// Random stages with the robocentric structure: the drone's rows of A_k never read the ball's
// states (the ball's rows read the drone's), a third of A's entries are zero, and the cost reaches
// the ball only if `ball_in_cost`.
Problem random_problem(bool ball_in_cost, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> value(-1.0, 1.0);
  std::bernoulli_distribution keep(0.35);
  Problem p;
  p.full.resize(kHorizon);
  for (int k = 0; k < kHorizon; ++k) {
    auto& A = p.full.A[k];
    for (int c = 0; c < kFull; ++c) {
      for (int r = 0; r < kFull; ++r) {
        const bool reaches_ball_from_drone = !is_ball(r) && is_ball(c);
        A(r, c) = r == c ? 1.0 + 0.01 * value(rng) : (!reaches_ball_from_drone && keep(rng) ? 0.1 * value(rng) : 0.0);
      }
    }
    p.full.B[k] = Eigen::Matrix<double, kFull, kInputs>::NullaryExpr([&] { return keep(rng) ? value(rng) : 0.0; });
  }
  for (int k = 1; k <= kHorizon; ++k) {
    Eigen::Matrix<double, kFull, kFull> G = Eigen::Matrix<double, kFull, kFull>::NullaryExpr([&] { return value(rng); });
    Eigen::Matrix<double, kFull, 1> q = Eigen::Matrix<double, kFull, 1>::NullaryExpr([&] { return value(rng); });
    for (int i = 0; i < kFull; ++i) {
      if (is_ball(i) && !ball_in_cost) {
        G.row(i).setZero();
        G.col(i).setZero();
        q[i] = 0.0;
      }
    }
    p.full.M[k] = G * G.transpose();
    p.full.q[k] = q;
  }
  p.full.c[0] = Eigen::Matrix<double, kFull, 1>::NullaryExpr([&] { return value(rng); });
  return p;
}

// The same problem on the states outside the ball's block, in ascending order.
condensing::Stages<kKept, kInputs> without_ball(const condensing::Stages<kFull, kInputs>& full) {
  std::array<int, kKept> index{};
  for (int i = 0, n = 0; i < kFull; ++i) {
    if (!is_ball(i)) index[n++] = i;
  }
  condensing::Stages<kKept, kInputs> s;
  s.resize(kHorizon);
  condensing::restrict_to(kHorizon, full, index, s);
  return s;
}

// Lower block triangle and gradient of both condensings; true where every entry is bit-identical.
bool same_qp_without_the_ball(bool ball_in_cost, unsigned seed) {
  Problem p = random_problem(ball_in_cost, seed);
  condensing::Stages<kKept, kInputs> reduced = without_ball(p.full);
  condensing::condense(kHorizon, p.full, p.H, p.h);
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(p.H.rows(), p.H.cols());
  Eigen::VectorXd h = Eigen::VectorXd::Zero(p.h.size());
  condensing::condense(kHorizon, reduced, H, h);
  const Eigen::MatrixXd full_lower = p.H.triangularView<Eigen::Lower>();
  const Eigen::MatrixXd reduced_lower = H.triangularView<Eigen::Lower>();
  return (full_lower.array() == reduced_lower.array()).all() && (p.h.array() == h.array()).all();
}

TEST(Condensing, AStateBlockOutsideTheCostAndTheDronesDynamicsChangesNoBitOfTheQp) {
  for (unsigned seed = 1; seed <= 20; ++seed) EXPECT_TRUE(same_qp_without_the_ball(false, seed)) << "seed " << seed;
}

TEST(Condensing, DroppingABlockTheCostReachesChangesTheQp) {
  // The check above can fail: with the ball in the cost, its states shape H and h.
  for (unsigned seed = 1; seed <= 5; ++seed) EXPECT_FALSE(same_qp_without_the_ball(true, seed)) << "seed " << seed;
}

}  // namespace
}  // namespace rvs
