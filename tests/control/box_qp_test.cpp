// Tests of the box-QP solver: KKT on random problems, brute force on small ones, warm start,
// ill-conditioning, bad input, and that solve() never allocates.
#include "control/box_qp.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/QR>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "support/allocation_counter.hpp"

namespace rvs {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Fixed-seed generator with its own mapping to [lo, hi): std distributions differ between
// standard libraries, and these problems must be the same everywhere.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  double uniform(double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(engine_() >> 11) * 0x1.0p-53;
  }
  int integer(int lo, int hi) {
    return lo + static_cast<int>(engine_() % static_cast<std::uint64_t>(hi - lo + 1));
  }

 private:
  std::mt19937_64 engine_;
};

struct Problem {
  Eigen::MatrixXd H;
  Eigen::VectorXd h, lower, upper;
};

// H = AᵀA/n + δI, well conditioned; h large enough against the box that bounds become active.
Problem random_problem(Rng& rng, int n, bool with_infinite_bounds) {
  Problem p;
  Eigen::MatrixXd A(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) A(i, j) = rng.uniform(-1.0, 1.0);
  }
  p.H = A.transpose() * A / n;
  p.H.diagonal().array() += rng.uniform(0.05, 0.5);
  p.h.resize(n);
  p.lower.resize(n);
  p.upper.resize(n);
  for (int i = 0; i < n; ++i) {
    p.h[i] = rng.uniform(-2.0, 2.0);
    const double center = rng.uniform(-0.5, 0.5);
    const double half_width = rng.uniform(0.05, 1.0);
    p.lower[i] = center - half_width;
    p.upper[i] = center + half_width;
    if (with_infinite_bounds) {
      const double kind = rng.uniform(0.0, 1.0);
      if (kind < 0.1) {
        p.lower[i] = -kInf;
      } else if (kind < 0.2) {
        p.upper[i] = kInf;
      } else if (kind < 0.25) {
        p.lower[i] = -kInf;
        p.upper[i] = kInf;
      } else if (kind < 0.27) {
        p.upper[i] = p.lower[i];  // a fixed variable
      }
    }
  }
  return p;
}

double objective(const Problem& p, const Eigen::VectorXd& x) { return 0.5 * x.dot(p.H * x) + p.h.dot(x); }

// Gradient scale: what the solver can resolve the gradient to.
double gradient_scale(const Problem& p, const Eigen::VectorXd& x) {
  const double row_sum = p.H.cwiseAbs().rowwise().sum().maxCoeff();
  return std::max(1.0, p.h.lpNorm<Eigen::Infinity>() + row_sum * x.lpNorm<Eigen::Infinity>());
}

// Largest KKT violation relative to the gradient scale; feasibility is checked exactly.
double kkt_violation(const Problem& p, const Eigen::VectorXd& x) {
  const Eigen::VectorXd g = p.H * x + p.h;
  const double scale = gradient_scale(p, x);
  double worst = 0.0;
  for (int i = 0; i < x.size(); ++i) {
    EXPECT_TRUE(std::isfinite(x[i]));
    EXPECT_GE(x[i], p.lower[i]) << "variable " << i;
    EXPECT_LE(x[i], p.upper[i]) << "variable " << i;
    if (p.lower[i] == p.upper[i]) continue;
    double violation = 0.0;
    if (x[i] == p.lower[i]) {
      violation = std::max(0.0, -g[i]);
    } else if (x[i] == p.upper[i]) {
      violation = std::max(0.0, g[i]);
    } else {
      violation = std::abs(g[i]);
    }
    worst = std::max(worst, violation / scale);
  }
  return worst;
}

TEST(BoxQp, RandomProblemsMeetKkt) {
  Rng rng(20240611);
  BoxQpSolver solver(100);
  int total_updates = 0;
  int total_active = 0;
  double worst = 0.0;
  for (int trial = 0; trial < 240; ++trial) {
    const int n = rng.integer(4, 100);
    const Problem p = random_problem(rng, n, trial % 2 == 1);
    Eigen::VectorXd x(n);
    for (int i = 0; i < n; ++i) x[i] = trial % 3 == 0 ? 0.0 : rng.uniform(-2.0, 2.0);
    const BoxQpResult result = solver.solve(p.H, p.h, p.lower, p.upper, x);
    ASSERT_EQ(result.status, BoxQpStatus::kConverged) << "trial " << trial << " n " << n;
    const double violation = kkt_violation(p, x);
    EXPECT_LE(violation, 1e-8) << "trial " << trial << " n " << n;
    worst = std::max(worst, violation);
    total_updates += result.factor_updates;
    total_active += result.active_bounds;
  }
  // "Exact for its active set": far below the 1e-8 the test demands.
  EXPECT_LE(worst, 1e-12);
  EXPECT_GT(total_updates, 0) << "the factor-update path was never exercised";
  EXPECT_GT(total_active, 240) << "too few active bounds for a meaningful test";
}

// Global minimum by enumeration: each variable at its lower bound, upper bound or free. Every
// face minimiser that is feasible is a candidate; the best of them is the solution.
Eigen::VectorXd brute_force(const Problem& p) {
  const int n = static_cast<int>(p.h.size());
  int assignments = 1;
  for (int i = 0; i < n; ++i) assignments *= 3;
  Eigen::VectorXd best;
  double best_value = kInf;
  std::vector<int> state(n);
  for (int code = 0; code < assignments; ++code) {
    int rest = code;
    bool possible = true;
    std::vector<int> free;
    Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
    for (int i = 0; i < n; ++i) {
      state[i] = rest % 3;
      rest /= 3;
      if (state[i] == 0) {
        free.push_back(i);
      } else {
        const double bound = state[i] == 1 ? p.lower[i] : p.upper[i];
        possible &= std::isfinite(bound);
        x[i] = bound;
      }
    }
    if (!possible) continue;
    const int m = static_cast<int>(free.size());
    Eigen::MatrixXd H_ff(m, m);
    Eigen::VectorXd rhs(m);
    const Eigen::VectorXd g_fixed = p.H * x + p.h;
    for (int a = 0; a < m; ++a) {
      rhs[a] = -g_fixed[free[a]];
      for (int b = 0; b < m; ++b) H_ff(a, b) = p.H(free[a], free[b]);
    }
    const Eigen::VectorXd x_free = H_ff.ldlt().solve(rhs);
    bool feasible = true;
    for (int a = 0; a < m; ++a) {
      const int i = free[a];
      feasible &= x_free[a] >= p.lower[i] - 1e-12 && x_free[a] <= p.upper[i] + 1e-12;
      x[i] = std::clamp(x_free[a], p.lower[i], p.upper[i]);
    }
    if (!feasible) continue;
    const double value = objective(p, x);
    if (value < best_value) {
      best_value = value;
      best = x;
    }
  }
  return best;
}

TEST(BoxQp, MatchesBruteForceOnSmallProblems) {
  Rng rng(7);
  BoxQpSolver solver(7);
  for (int trial = 0; trial < 150; ++trial) {
    const int n = rng.integer(1, 7);
    const Problem p = random_problem(rng, n, trial % 2 == 1);
    const Eigen::VectorXd expected = brute_force(p);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
    const BoxQpResult result = solver.solve(p.H, p.h, p.lower, p.upper, x);
    ASSERT_EQ(result.status, BoxQpStatus::kConverged) << "trial " << trial;
    const double value_scale = std::max(1.0, std::abs(objective(p, expected)));
    EXPECT_NEAR(objective(p, x), objective(p, expected), 1e-9 * value_scale) << "trial " << trial;
    EXPECT_LE((x - expected).lpNorm<Eigen::Infinity>(), 1e-9) << "trial " << trial;
  }
}

TEST(BoxQp, WarmStartFromSolutionTakesOneIteration) {
  Rng rng(99);
  BoxQpSolver solver(60);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = rng.integer(10, 60);
    const Problem p = random_problem(rng, n, trial % 2 == 1);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
    ASSERT_EQ(solver.solve(p.H, p.h, p.lower, p.upper, x).status, BoxQpStatus::kConverged);
    const Eigen::VectorXd solution = x;
    const BoxQpResult again = solver.solve(p.H, p.h, p.lower, p.upper, x);
    EXPECT_EQ(again.status, BoxQpStatus::kConverged);
    EXPECT_EQ(again.iterations, 1) << "trial " << trial;
    EXPECT_LE(again.factorizations, 1);
    EXPECT_LE((x - solution).lpNorm<Eigen::Infinity>(), 1e-12);
  }
}

TEST(BoxQp, IllConditionedHessianConverges) {
  Rng rng(100000000);
  const int n = 30;
  BoxQpSolver solver(n);
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::MatrixXd A(n, n);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) A(i, j) = rng.uniform(-1.0, 1.0);
    }
    const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(A).householderQ();
    Eigen::VectorXd eigenvalues(n);
    for (int i = 0; i < n; ++i) eigenvalues[i] = std::pow(10.0, 8.0 * i / (n - 1));  // condition 1e8
    Problem p = random_problem(rng, n, trial % 2 == 1);
    p.H = Q * eigenvalues.asDiagonal() * Q.transpose();
    p.H = 0.5 * (p.H + p.H.transpose()).eval();
    p.h *= 1e4;
    Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
    const BoxQpResult result = solver.solve(p.H, p.h, p.lower, p.upper, x);
    ASSERT_EQ(result.status, BoxQpStatus::kConverged) << "trial " << trial;
    EXPECT_LE(kkt_violation(p, x), 1e-8) << "trial " << trial;
    // Plain projected Newton jams here (hundreds of iterations); the safeguards keep it short.
    EXPECT_LE(result.iterations, 50) << "trial " << trial;
  }
}

TEST(BoxQp, IndefiniteHessianIsReported) {
  BoxQpSolver solver(3);
  Problem p;
  p.H.resize(3, 3);
  p.H << 1.0, 2.0, 0.0,  //
      2.0, 1.0, 0.0,     //
      0.0, 0.0, 1.0;     // eigenvalues 3, −1, 1: positive diagonal, yet indefinite
  p.h = Eigen::Vector3d(0.1, -0.2, 0.3);
  p.lower = Eigen::Vector3d::Constant(-10.0);
  p.upper = Eigen::Vector3d::Constant(10.0);
  // From the centre every variable is free, so the indefinite block reaches the Cholesky. (Where the
  // box keeps the indefinite directions clamped, a KKT point is found and reported as converged.)
  Eigen::VectorXd x = Eigen::Vector3d(0.0, 0.0, kNaN);
  EXPECT_EQ(solver.solve(p.H, p.h, p.lower, p.upper, x).status, BoxQpStatus::kNotPositiveDefinite);
  EXPECT_TRUE(x.allFinite());
  EXPECT_TRUE((x.array() >= p.lower.array()).all() && (x.array() <= p.upper.array()).all());

  p.H(0, 0) = -1.0;  // caught even though the box might have kept that variable clamped
  x.setZero();
  EXPECT_EQ(solver.solve(p.H, p.h, p.lower, p.upper, x).status, BoxQpStatus::kNotPositiveDefinite);
  EXPECT_TRUE(x.allFinite());
}

TEST(BoxQp, InvalidInputIsRejectedAndLeavesXFinite) {
  Rng rng(5);
  const Problem good = random_problem(rng, 6, false);
  BoxQpSolver solver(6);
  const Eigen::VectorXd start = Eigen::VectorXd::Constant(6, 0.25);

  auto expect_invalid = [&](const Problem& p, const char* what) {
    Eigen::VectorXd x = start;
    EXPECT_EQ(solver.solve(p.H, p.h, p.lower, p.upper, x).status, BoxQpStatus::kInvalidInput) << what;
    EXPECT_EQ(x, start) << what;
  };
  Problem p = good;
  p.lower[2] = p.upper[2] + 1.0;
  expect_invalid(p, "lower > upper");
  p = good;
  p.lower[1] = kNaN;
  expect_invalid(p, "NaN bound");
  p = good;
  p.lower[1] = kInf;
  expect_invalid(p, "lower bound +inf");
  p = good;
  p.H(4, 1) = kNaN;
  expect_invalid(p, "NaN in H");
  p = good;
  p.H(3, 3) = kInf;
  expect_invalid(p, "inf in H");
  p = good;
  p.h[5] = kNaN;
  expect_invalid(p, "NaN in h");
  p = good;
  p.h.conservativeResize(5);
  expect_invalid(p, "h too short");
  p = good;
  p.H.conservativeResize(6, 5);
  expect_invalid(p, "H not square");

  Eigen::VectorXd short_x = Eigen::VectorXd::Zero(5);
  EXPECT_EQ(solver.solve(good.H, good.h, good.lower, good.upper, short_x).status, BoxQpStatus::kInvalidInput);

  BoxQpSolver small(5);
  Eigen::VectorXd x = start;
  EXPECT_EQ(small.solve(good.H, good.h, good.lower, good.upper, x).status, BoxQpStatus::kInvalidInput);
  EXPECT_EQ(x, start);

  // A NaN warm start never survives, even when the input is rejected.
  x = start;
  x[0] = kNaN;
  p = good;
  p.h[0] = kNaN;
  EXPECT_EQ(solver.solve(p.H, p.h, p.lower, p.upper, x).status, BoxQpStatus::kInvalidInput);
  EXPECT_TRUE(x.allFinite());
}

TEST(BoxQp, NonFiniteEntryAnywhereInTheLowerTriangleIsRejected) {
  Rng rng(13);
  const int n = 9;
  const Problem good = random_problem(rng, n, true);
  BoxQpSolver solver(n);
  for (const double bad : {kNaN, kInf, -kInf}) {
    for (int j = 0; j < n; ++j) {
      for (int i = j; i < n; ++i) {
        for (const bool zero_start : {true, false}) {  // x = 0 must not mask it (NaN·0, inf·0 = NaN)
          Problem p = good;
          p.H(i, j) = bad;
          Eigen::VectorXd x = zero_start ? Eigen::VectorXd::Zero(n) : Eigen::VectorXd::Constant(n, 0.3);
          const Eigen::VectorXd start = x;
          EXPECT_EQ(solver.solve(p.H, p.h, p.lower, p.upper, x).status, BoxQpStatus::kInvalidInput)
              << "H(" << i << ", " << j << ") = " << bad;
          EXPECT_EQ(x, start);
        }
      }
    }
  }
}

TEST(BoxQp, ReadsOnlyTheLowerTriangle) {
  Rng rng(11);
  const Problem p = random_problem(rng, 12, true);
  Problem garbage = p;
  for (int j = 1; j < 12; ++j) {
    for (int i = 0; i < j; ++i) garbage.H(i, j) = kNaN;
  }
  BoxQpSolver solver(12);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(12), y = Eigen::VectorXd::Zero(12);
  ASSERT_EQ(solver.solve(p.H, p.h, p.lower, p.upper, x).status, BoxQpStatus::kConverged);
  ASSERT_EQ(solver.solve(garbage.H, p.h, p.lower, p.upper, y).status, BoxQpStatus::kConverged);
  EXPECT_EQ(x, y);
}

TEST(BoxQp, EdgeCases) {
  BoxQpSolver solver(4);
  Eigen::MatrixXd H0(0, 0);
  Eigen::VectorXd v0(0), x0(0);
  EXPECT_EQ(solver.solve(H0, v0, v0, v0, x0).status, BoxQpStatus::kConverged);

  // A NaN warm start restarts from the projection of 0.
  Rng rng(3);
  const Problem p = random_problem(rng, 4, false);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(4), y = Eigen::VectorXd::Constant(4, kNaN);
  ASSERT_EQ(solver.solve(p.H, p.h, p.lower, p.upper, x).status, BoxQpStatus::kConverged);
  ASSERT_EQ(solver.solve(p.H, p.h, p.lower, p.upper, y).status, BoxQpStatus::kConverged);
  EXPECT_LE((x - y).lpNorm<Eigen::Infinity>(), 1e-12);

  // Every variable pinned by a degenerate box.
  Eigen::VectorXd pinned = Eigen::Vector4d(1.0, -2.0, 0.5, 0.0);
  y.setZero();
  const BoxQpResult fixed = solver.solve(p.H, p.h, pinned, pinned, y);
  EXPECT_EQ(fixed.status, BoxQpStatus::kConverged);
  EXPECT_EQ(y, pinned);
  EXPECT_EQ(fixed.active_bounds, 4);
}

TEST(BoxQp, MaxIterationsLeavesAFeasibleIterate) {
  Rng rng(17);
  const Problem p = random_problem(rng, 60, true);
  BoxQpSolver solver(60);
  BoxQpSettings settings;
  settings.max_iterations = 1;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(60);
  const BoxQpResult result = solver.solve(p.H, p.h, p.lower, p.upper, x, settings);
  EXPECT_EQ(result.status, BoxQpStatus::kMaxIterations);
  EXPECT_EQ(result.iterations, 1);
  EXPECT_TRUE((x.array() >= p.lower.array()).all() && (x.array() <= p.upper.array()).all());
}

TEST(BoxQp, ScalingTheProblemDoesNotChangeTheAnswer) {
  Rng rng(23);
  const Problem p = random_problem(rng, 40, true);
  Problem scaled = p;
  scaled.H *= 1e6;
  scaled.h *= 1e6;
  BoxQpSolver solver(40);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(40), y = Eigen::VectorXd::Zero(40);
  const BoxQpResult a = solver.solve(p.H, p.h, p.lower, p.upper, x);
  const BoxQpResult b = solver.solve(scaled.H, scaled.h, scaled.lower, scaled.upper, y);
  ASSERT_EQ(a.status, BoxQpStatus::kConverged);
  ASSERT_EQ(b.status, BoxQpStatus::kConverged);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_LE((x - y).lpNorm<Eigen::Infinity>(), 1e-12);
}

TEST(BoxQp, Deterministic) {
  Rng rng(31);
  const Problem p = random_problem(rng, 48, true);
  BoxQpSolver first(48), second(64);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(48), y = Eigen::VectorXd::Zero(48);
  first.solve(p.H, p.h, p.lower, p.upper, x);
  second.solve(p.H, p.h, p.lower, p.upper, y);
  EXPECT_EQ(x, y);  // bit for bit, and independent of the capacity
}

TEST(BoxQp, SolveDoesNotAllocate) {
  Rng rng(48);
  const Problem p = random_problem(rng, 48, true);
  const Problem big = random_problem(rng, 100, true);
  Problem bad = p;
  bad.h[3] = kNaN;
  Problem indefinite = p;
  indefinite.H(0, 0) = -1.0;
  // Inputs that are blocks of larger storage bind to the Ref parameters without a copy.
  Eigen::MatrixXd storage = Eigen::MatrixXd::Zero(60, 60);
  storage.topLeftCorner(48, 48) = p.H;
  Eigen::VectorXd x(48), y(100), z(60);

  BoxQpSolver solver(100);
  testing::AllocationScope scope;
  x.setZero();
  EXPECT_EQ(solver.solve(p.H, p.h, p.lower, p.upper, x).status, BoxQpStatus::kConverged);
  y.setZero();
  EXPECT_EQ(solver.solve(big.H, big.h, big.lower, big.upper, y).status, BoxQpStatus::kConverged);
  z.setZero();
  EXPECT_EQ(solver.solve(storage.topLeftCorner(48, 48), p.h, p.lower, p.upper, z.head(48)).status,
            BoxQpStatus::kConverged);
  EXPECT_EQ(solver.solve(bad.H, bad.h, bad.lower, bad.upper, x).status, BoxQpStatus::kInvalidInput);
  EXPECT_EQ(solver.solve(indefinite.H, indefinite.h, indefinite.lower, indefinite.upper, x).status,
            BoxQpStatus::kNotPositiveDefinite);
  EXPECT_EQ(scope.allocations(), 0u);
}

TEST(BoxQp, StatusNames) {
  EXPECT_STREQ(to_string(BoxQpStatus::kConverged), "converged");
  EXPECT_STREQ(to_string(BoxQpStatus::kMaxIterations), "max iterations");
  EXPECT_STREQ(to_string(BoxQpStatus::kNotPositiveDefinite), "not positive definite");
  EXPECT_STREQ(to_string(BoxQpStatus::kInvalidInput), "invalid input");
}

}  // namespace
}  // namespace rvs
