// Projected-Newton active-set solver for the MPC's box-constrained QP (see box_qp.hpp).
// Bertsekas' projected Newton in the form of Tassa's iLQG boxQP, on Eigen's in-place Cholesky.
#include "control/box_qp.hpp"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <limits>

namespace rvs {
namespace {

// Armijo constants of the projected line search. A step is accepted when the objective falls by at
// least kArmijo of the first-order prediction gᵀ(x(α) − x).
constexpr double kArmijo = 0.1;
constexpr double kBacktrack = 0.5;
// 0.5^60 ≈ 1e-18: a step that still fails to decrease is below roundoff, so searching on is futile.
constexpr int kMaxLineSearchSteps = 60;

constexpr double kInfinity = std::numeric_limits<double>::infinity();

}  // namespace

const char* to_string(BoxQpStatus status) {
  switch (status) {
    case BoxQpStatus::kConverged: return "converged";
    case BoxQpStatus::kMaxIterations: return "max iterations";
    case BoxQpStatus::kNotPositiveDefinite: return "not positive definite";
    case BoxQpStatus::kInvalidInput: return "invalid input";
  }
  return "unknown";
}

BoxQpSolver::BoxQpSolver(int capacity)
    : capacity_(std::max(capacity, 0)),
      factor_(capacity_, capacity_),
      gradient_(capacity_),
      trial_gradient_(capacity_),
      step_(capacity_),
      candidate_(capacity_),
      free_index_(capacity_) {
  factor_.setZero();
  gradient_.setZero();
  trial_gradient_.setZero();
  step_.setZero();
  candidate_.setZero();
  free_index_.setZero();
}

bool BoxQpSolver::factor_free_block(const Eigen::Ref<const Eigen::MatrixXd>& H, int free_count) {
  // Gather H_ff's lower triangle. free_index_ is ascending, so row index ≥ column index in H too:
  // only H's lower triangle is read.
  for (int c = 0; c < free_count; ++c) {
    const int j = free_index_[c];
    for (int r = c; r < free_count; ++r) factor_(r, c) = H(free_index_[r], j);
  }
  Eigen::Ref<Eigen::MatrixXd> block = factor_.topLeftCorner(free_count, free_count);
  const Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(block);  // factors in place, no allocation
  return llt.info() == Eigen::Success;
}

BoxQpResult BoxQpSolver::solve(const Eigen::Ref<const Eigen::MatrixXd>& H,
                               const Eigen::Ref<const Eigen::VectorXd>& h,
                               const Eigen::Ref<const Eigen::VectorXd>& lower,
                               const Eigen::Ref<const Eigen::VectorXd>& upper, Eigen::Ref<Eigen::VectorXd> x,
                               const BoxQpSettings& settings) {
  BoxQpResult result;
  const int n = static_cast<int>(h.size());

  // Invalid input leaves x as it was, except that a non-finite warm start is zeroed: callers in the
  // control loop may feed x straight to the actuators, and NaN must never leave this function.
  auto reject = [&](BoxQpStatus status) {
    for (Eigen::Index i = 0; i < x.size(); ++i) {
      if (!std::isfinite(x[i])) x[i] = 0.0;
    }
    result.status = status;
    return result;
  };

  if (H.rows() != n || H.cols() != n || lower.size() != n || upper.size() != n || x.size() != n ||
      n > capacity_ || settings.max_iterations < 0 || !(settings.tolerance >= 0.0)) {
    return reject(BoxQpStatus::kInvalidInput);
  }
  double h_inf = 0.0;
  for (int i = 0; i < n; ++i) {
    // `!(l <= u)` also catches NaN bounds; a bound at the wrong infinity leaves no finite x.
    if (!std::isfinite(h[i]) || !(lower[i] <= upper[i]) || lower[i] == kInfinity || upper[i] == -kInfinity) {
      return reject(BoxQpStatus::kInvalidInput);
    }
    h_inf = std::max(h_inf, std::abs(h[i]));
  }
  double H_max = 0.0;  // largest |H_ij|: with |x|∞ it bounds the rounding error in g = Hx + h
  for (int j = 0; j < n; ++j) {
    for (int i = j; i < n; ++i) {
      const double v = H(i, j);
      if (!std::isfinite(v)) return reject(BoxQpStatus::kInvalidInput);
      H_max = std::max(H_max, std::abs(v));
    }
  }

  // Project the warm start; a non-finite entry restarts from the projection of 0.
  for (int i = 0; i < n; ++i) {
    const double start = std::isfinite(x[i]) ? x[i] : 0.0;
    x[i] = std::clamp(start, lower[i], upper[i]);
  }
  // A non-positive diagonal entry proves H indefinite whatever the active set, even if that
  // variable would stay clamped and its column never reach the Cholesky.
  for (int i = 0; i < n; ++i) {
    if (!(H(i, i) > 0.0)) {
      result.status = BoxQpStatus::kNotPositiveDefinite;
      return result;
    }
  }

  auto g = gradient_.head(n);
  g.noalias() = H.selfadjointView<Eigen::Lower>() * x;
  g += h;

  int factored_count = -1;         // size of the free set whose factor sits in factor_; -1: none
  bool last_step_exact = false;    // x minimises the objective on the face of the last free set
  for (;;) {
    // Free set at x: everything except variables at a bound whose gradient pushes outward. Compare
    // it with the factored set while overwriting free_index_ in the same ascending order.
    bool changed = factored_count < 0;
    int free_count = 0;
    double projected_gradient = 0.0;
    double x_inf = 0.0;
    for (int i = 0; i < n; ++i) {
      const double gi = g[i];
      const double xi = x[i];
      x_inf = std::max(x_inf, std::abs(xi));
      const bool clamped = (xi <= lower[i] && gi > 0.0) || (xi >= upper[i] && gi < 0.0);
      if (clamped) continue;
      projected_gradient = std::max(projected_gradient, std::abs(gi));
      if (!changed && (free_count >= factored_count || free_index_[free_count] != i)) changed = true;
      free_index_[free_count++] = i;
    }
    if (free_count != factored_count) changed = true;

    // Relative tolerance: the gradient cannot be computed more accurately than its scale allows,
    // and scaling H and h together must not change when the solver stops.
    const double tolerance = settings.tolerance * std::max(h_inf, H_max * x_inf);
    // Every variable at a bound with an outward gradient: KKT holds exactly.
    if (free_count == 0) {
      result.status = BoxQpStatus::kConverged;
      break;
    }
    // Stop only at the exact minimiser of the current face (the last step was a full Newton step,
    // or the set it was taken on still stands), so the answer is exact for its active set.
    if (projected_gradient <= tolerance && (!changed || last_step_exact)) {
      result.status = BoxQpStatus::kConverged;
      break;
    }
    if (result.iterations >= settings.max_iterations) {
      result.status = BoxQpStatus::kMaxIterations;
      break;
    }
    if (changed) {
      ++result.factorizations;
      if (!factor_free_block(H, free_count)) {
        result.status = BoxQpStatus::kNotPositiveDefinite;
        break;
      }
      factored_count = free_count;
    }

    // Newton step on the free variables: H_ff d_f = −g_f.
    auto d = step_.head(free_count);
    for (int k = 0; k < free_count; ++k) d[k] = -g[free_index_[k]];
    const auto L = factor_.topLeftCorner(free_count, free_count).triangularView<Eigen::Lower>();
    L.solveInPlace(d);
    L.adjoint().solveInPlace(d);
    if (!d.allFinite()) {  // only a numerically singular H_ff gets here
      result.status = BoxQpStatus::kNotPositiveDefinite;
      break;
    }

    // Projected Armijo search along x(α) = P(x + α d).
    auto trial = candidate_.head(n);
    auto trial_g = trial_gradient_.head(n);
    trial = x;
    bool accepted = false;
    bool clipped = false;
    double alpha = 1.0;
    for (int attempt = 0; attempt < kMaxLineSearchSteps; ++attempt, alpha *= kBacktrack) {
      clipped = false;
      double predicted = 0.0;  // gᵀ(x(α) − x) < 0
      for (int k = 0; k < free_count; ++k) {
        const int i = free_index_[k];
        const double unclipped = x[i] + alpha * d[k];
        const double value = std::clamp(unclipped, lower[i], upper[i]);
        clipped |= value != unclipped;
        trial[i] = value;
        predicted += g[i] * (value - x[i]);
      }
      trial_g.noalias() = H.selfadjointView<Eigen::Lower>() * trial;
      trial_g += h;
      if (attempt == 0 && !clipped) {
        // The full, unclipped Newton step lands on the face minimiser, which cannot be worse than x.
        accepted = true;
        break;
      }
      // q(x + s) − q(x) = gᵀs + ½ sᵀHs = ½ sᵀ(g + g(x + s)): exact, without subtracting objectives.
      double decrease = 0.0;
      for (int k = 0; k < free_count; ++k) {
        const int i = free_index_[k];
        decrease += (trial[i] - x[i]) * (g[i] + trial_g[i]);
      }
      accepted = 0.5 * decrease <= kArmijo * predicted;
      if (accepted) break;
    }
    if (!accepted) {
      // No descent left above roundoff: x is as good as this arithmetic allows if its projected
      // gradient is small, otherwise it is the best iterate found.
      result.status = projected_gradient <= tolerance ? BoxQpStatus::kConverged : BoxQpStatus::kMaxIterations;
      break;
    }
    x = trial;
    g = trial_g;
    last_step_exact = alpha == 1.0 && !clipped;
    ++result.iterations;
  }

  for (int i = 0; i < n; ++i) {
    if (x[i] == lower[i] || x[i] == upper[i]) ++result.active_bounds;
  }
  return result;
}

}  // namespace rvs
