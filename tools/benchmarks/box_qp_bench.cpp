// Benchmarks the box-QP solver on a problem shaped like the MPC's condensed QP (N=12, n=10, m=4):
// the 50 Hz control loop budgets it well under 30 µs.
#include <benchmark/benchmark.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

#include "control/box_qp.hpp"

namespace {

constexpr int kHorizon = 12;
constexpr int kStates = 10;
constexpr int kInputs = 4;
constexpr int kVariables = kHorizon * kInputs;  // 48

// Uniform in [lo, hi) from the raw 64-bit stream, so the problem is the same on every platform.
double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

struct CondensedQp {
  Eigen::MatrixXd H;
  Eigen::VectorXd h, lower, upper, warm_start;
};

// H = GᵀG + R with G the lower-block-triangular prediction matrix (block (i, j) = A^(i−j) B), h the
// gradient from a random initial error; symmetric bounds cut the largest quarter of the
// unconstrained inputs so that roughly a quarter of the variables end at a bound.
CondensedQp make_condensed_qp(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(kStates, kStates);
  for (int i = 0; i < kStates; ++i) {
    for (int j = 0; j < kStates; ++j) A(i, j) += uniform(rng, -0.05, 0.05);
  }
  Eigen::MatrixXd B(kStates, kInputs);
  for (int i = 0; i < kStates; ++i) {
    for (int j = 0; j < kInputs; ++j) B(i, j) = uniform(rng, -0.5, 0.5);
  }
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(kHorizon * kStates, kVariables);
  Eigen::MatrixXd power_B = B;  // A^k B
  for (int k = 0; k < kHorizon; ++k) {
    for (int j = 0; j + k < kHorizon; ++j) {
      G.block((j + k) * kStates, j * kInputs, kStates, kInputs) = power_B;
    }
    power_B = A * power_B;
  }
  Eigen::VectorXd error(kHorizon * kStates);
  for (int i = 0; i < error.size(); ++i) error[i] = uniform(rng, -1.0, 1.0);

  CondensedQp qp;
  qp.H = G.transpose() * G;
  qp.H.diagonal().array() += 0.1;
  qp.h = G.transpose() * error;
  const Eigen::VectorXd unconstrained = -qp.H.llt().solve(qp.h);
  std::vector<double> magnitude(unconstrained.data(), unconstrained.data() + kVariables);
  std::nth_element(magnitude.begin(), magnitude.begin() + 3 * kVariables / 4, magnitude.end(),
                   [](double a, double b) { return std::abs(a) < std::abs(b); });
  const double bound = std::abs(magnitude[3 * kVariables / 4]);
  qp.lower = Eigen::VectorXd::Constant(kVariables, -bound);
  qp.upper = Eigen::VectorXd::Constant(kVariables, bound);
  qp.warm_start = Eigen::VectorXd::Zero(kVariables);
  return qp;
}

void report(benchmark::State& state, const rvs::BoxQpResult& result) {
  state.counters["iterations"] = result.iterations;
  state.counters["factorizations"] = result.factorizations;
  state.counters["updates"] = result.factor_updates;
  state.counters["active"] = result.active_bounds;
  if (result.status != rvs::BoxQpStatus::kConverged) state.SkipWithError(rvs::to_string(result.status));
}

// Cold start from u = 0 (hover trim), the MPC's first solve.
void BM_BoxQp48(benchmark::State& state) {
  const CondensedQp qp = make_condensed_qp(48);
  rvs::BoxQpSolver solver(kVariables);
  Eigen::VectorXd x(kVariables);
  rvs::BoxQpResult result;
  for (auto _ : state) {
    x = qp.warm_start;
    result = solver.solve(qp.H, qp.h, qp.lower, qp.upper, x);
    benchmark::DoNotOptimize(x.data());
    benchmark::ClobberMemory();
  }
  report(state, result);
}
BENCHMARK(BM_BoxQp48);

// Steady state: warm start from the solution of the previous cycle's problem (h moved by ~10 %).
void BM_BoxQp48Warm(benchmark::State& state) {
  const CondensedQp qp = make_condensed_qp(48);
  rvs::BoxQpSolver solver(kVariables);
  std::mt19937_64 rng(4848);
  Eigen::VectorXd previous_h = qp.h;
  for (int i = 0; i < kVariables; ++i) previous_h[i] *= 1.0 + uniform(rng, -0.1, 0.1);
  Eigen::VectorXd warm_start = Eigen::VectorXd::Zero(kVariables);
  solver.solve(qp.H, previous_h, qp.lower, qp.upper, warm_start);
  Eigen::VectorXd x(kVariables);
  rvs::BoxQpResult result;
  for (auto _ : state) {
    x = warm_start;
    result = solver.solve(qp.H, qp.h, qp.lower, qp.upper, x);
    benchmark::DoNotOptimize(x.data());
    benchmark::ClobberMemory();
  }
  report(state, result);
}
BENCHMARK(BM_BoxQp48Warm);

}  // namespace
