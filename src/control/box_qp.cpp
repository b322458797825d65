// Projected-Newton active-set solver for the MPC's box-constrained QP (see box_qp.hpp).
// A primal-dual active-set phase finds the active set fast; Bertsekas' projected Newton (as in
// Tassa's iLQG boxQP) finishes with guaranteed convergence. One Cholesky factor, updated in place.
#include "control/box_qp.hpp"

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

// Changing more than 1/kRefactorRatio of the free set at once costs more in O(n²) updates than one
// O(n³/3) factorization (measured at n = 48).
constexpr int kRefactorRatio = 6;

// bound_state_ values.
constexpr int kAtLower = -1;
constexpr int kFree = 0;
constexpr int kAtUpper = 1;
constexpr int kUnassigned = 2;

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// In-place lower Cholesky factor of the block's lower triangle; false unless positive definite.
// This is Eigen's unblocked LLT (llt_inplace::unblocked, one matrix-vector product per column).
// Eigen::LLT switches to its blocked variant from 32 columns on, which at the MPC's 30–50 free
// variables is 1.6–1.9× slower than this loop (measured on the target's 2-core machine).
bool cholesky_in_place(Eigen::Ref<Eigen::MatrixXd> L) {
  const Eigen::Index m = L.rows();
  for (Eigen::Index k = 0; k < m; ++k) {
    const Eigen::Index below = m - k - 1;
    const double pivot = L(k, k) - L.row(k).head(k).squaredNorm();
    if (!(pivot > 0.0)) return false;
    const double diagonal = std::sqrt(pivot);
    L(k, k) = diagonal;
    if (below > 0) {
      L.col(k).tail(below).noalias() -= L.block(k + 1, 0, below, k) * L.row(k).head(k).transpose();
      L.col(k).tail(below) /= diagonal;
    }
  }
  return true;
}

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
      factor_(Eigen::MatrixXd::Zero(capacity_, capacity_)),
      gradient_(Eigen::VectorXd::Zero(capacity_)),
      clipped_excess_(Eigen::VectorXd::Zero(capacity_)),
      step_(Eigen::VectorXd::Zero(capacity_)),
      candidate_(Eigen::VectorXd::Zero(capacity_)),
      work_(Eigen::VectorXd::Zero(capacity_)),
      order_(Eigen::VectorXi::Zero(capacity_)),
      position_(Eigen::VectorXi::Constant(capacity_, -1)),
      free_flag_(Eigen::VectorXi::Zero(capacity_)),
      clipped_index_(Eigen::VectorXi::Zero(capacity_)),
      bound_state_(Eigen::VectorXi::Zero(capacity_)) {}

bool BoxQpSolver::refactor(const Eigen::Ref<const Eigen::MatrixXd>& H, int n) {
  int m = 0;
  for (int i = 0; i < n; ++i) {
    if (free_flag_[i]) {
      order_[m] = i;
      position_[i] = m++;
    } else {
      position_[i] = -1;
    }
  }
  // Ascending order makes row ≥ column in H as in H_ff: only H's lower triangle is read.
  for (int c = 0; c < m; ++c) {
    const int j = order_[c];
    for (int r = c; r < m; ++r) factor_(r, c) = H(order_[r], j);
  }
  factored_count_ = m;
  return cholesky_in_place(factor_.topLeftCorner(m, m));
}

void BoxQpSolver::remove_from_factor(int k) {
  // With L = [L11 0 0; l21ᵀ λ 0; L31 w L33], deleting row and column k leaves [L11 0; L31 L33'] where
  // L33' L33'ᵀ = L33 L33ᵀ + w wᵀ: an update, never a downdate, so it is as stable as a fresh factor.
  const int m = factored_count_;
  const int t = m - k - 1;
  auto w = work_.head(t);
  w = factor_.col(k).segment(k + 1, t);
  for (int j = 0; j < k; ++j) {
    double* column = factor_.col(j).data();
    std::copy(column + k + 1, column + m, column + k);
  }
  for (int j = k + 1; j < m; ++j) {
    const double* from = factor_.col(j).data();
    std::copy(from + j, from + m, factor_.col(j - 1).data() + j - 1);
  }
  for (int j = 0; j < t; ++j) {
    const int c = k + j;
    const double diagonal = factor_(c, c);
    const double updated = std::sqrt(diagonal * diagonal + w[j] * w[j]);
    const double cosine = updated / diagonal;
    const double sine = w[j] / diagonal;
    factor_(c, c) = updated;
    auto column = factor_.col(c).segment(c + 1, t - j - 1);
    auto rest = w.segment(j + 1, t - j - 1);
    column = (column + sine * rest) / cosine;
    rest = cosine * rest - sine * column;
  }
  position_[order_[k]] = -1;
  for (int p = k; p + 1 < m; ++p) {
    order_[p] = order_[p + 1];
    position_[order_[p]] = p;
  }
  --factored_count_;
}

bool BoxQpSolver::append_to_factor(const Eigen::Ref<const Eigen::MatrixXd>& H, int variable) {
  // The new last row l of L solves L11 l = H_f,v; the new pivot H_vv − |l|² is positive iff the
  // enlarged block stays positive definite.
  const int m = factored_count_;
  auto row = work_.head(m);
  for (int k = 0; k < m; ++k) {
    const int other = order_[k];
    row[k] = other > variable ? H(other, variable) : H(variable, other);
  }
  factor_.topLeftCorner(m, m).triangularView<Eigen::Lower>().solveInPlace(row);
  const double pivot = H(variable, variable) - row.squaredNorm();
  if (!(pivot > 0.0)) return false;
  factor_.row(m).head(m) = row.transpose();
  factor_(m, m) = std::sqrt(pivot);
  order_[m] = variable;
  position_[variable] = m;
  ++factored_count_;
  return true;
}

bool BoxQpSolver::update_factor(const Eigen::Ref<const Eigen::MatrixXd>& H, int n, int free_count,
                                int additions, int removals, BoxQpResult& result) {
  if (factored_count_ < 0 || (additions + removals) * kRefactorRatio > free_count) {
    ++result.factorizations;
    return refactor(H, n);
  }
  result.factor_updates += additions + removals;
  // Remove from the back so that the positions still to visit do not move.
  for (int k = factored_count_ - 1; k >= 0 && removals > 0; --k) {
    if (!free_flag_[order_[k]]) {
      remove_from_factor(k);
      --removals;
    }
  }
  for (int i = 0; i < n && additions > 0; ++i) {
    if (free_flag_[i] && position_[i] < 0) {
      if (!append_to_factor(H, i)) return false;
      --additions;
    }
  }
  return true;
}

bool BoxQpSolver::newton_step(const Eigen::Ref<const Eigen::VectorXd>& g, int free_count) {
  auto d = step_.head(free_count);
  for (int k = 0; k < free_count; ++k) d[k] = -g[order_[k]];
  const auto L = factor_.topLeftCorner(free_count, free_count).triangularView<Eigen::Lower>();
  L.solveInPlace(d);
  L.adjoint().solveInPlace(d);
  return d.allFinite();  // fails only for a numerically singular H_ff
}

BoxQpResult BoxQpSolver::finish(Eigen::Ref<Eigen::VectorXd> x, const Eigen::Ref<const Eigen::VectorXd>& lower,
                                const Eigen::Ref<const Eigen::VectorXd>& upper, BoxQpResult& result) {
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    if (x[i] == lower[i] || x[i] == upper[i]) ++result.active_bounds;
  }
  return result;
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

  factored_count_ = -1;
  position_.head(n).setConstant(-1);
  bool last_step_exact = false;  // x minimises the objective on the face of the factored free set

  // Phase 1, primal-dual active set (Hintermüller, Ito & Kunisch 2002): guess the bound of each
  // variable from a diagonal Newton step y = x − g / H_ii, pin the guessed ones, minimise over the
  // rest exactly, repeat until the guess repeats (then KKT holds exactly). x_f may leave the box in
  // between, which is what lets it find an MPC's active set in 2–4 solves where the monotone
  // projected Newton needs about twice as many; it is not globally convergent, so phase 2 finishes.
  const int guesses = std::min(settings.primal_dual_iterations, settings.max_iterations);
  if (guesses > 0) bound_state_.head(n).setConstant(kUnassigned);
  while (result.iterations < guesses) {
    int free_count = 0;
    int additions = 0;
    int removals = 0;
    int changes = 0;
    bool pinned = false;
    for (int i = 0; i < n; ++i) {
      const double y = x[i] - g[i] / H(i, i);
      const int state = y < lower[i] ? kAtLower : (y > upper[i] ? kAtUpper : kFree);
      changes += state != bound_state_[i];
      bound_state_[i] = state;
      free_flag_[i] = state == kFree;
      if (state == kFree) {
        ++free_count;
        additions += position_[i] < 0;
      } else {
        removals += position_[i] >= 0;
        const double bound = state == kAtLower ? lower[i] : upper[i];
        pinned |= bound != x[i];
        x[i] = bound;
      }
    }
    if (changes == 0) {
      last_step_exact = true;
      break;
    }
    if (pinned) {
      g.noalias() = H.selfadjointView<Eigen::Lower>() * x;
      g += h;
    }
    if (!update_factor(H, n, free_count, additions, removals, result)) {
      result.status = BoxQpStatus::kNotPositiveDefinite;
      break;
    }
    if (!newton_step(g, free_count)) {
      result.status = BoxQpStatus::kNotPositiveDefinite;
      break;
    }
    for (int k = 0; k < free_count; ++k) x[order_[k]] += step_[k];
    g.noalias() = H.selfadjointView<Eigen::Lower>() * x;
    g += h;
    ++result.iterations;
  }
  if (guesses > 0) {
    // Back into the box for phase 2 (a no-op once the guess has settled, up to rounding).
    bool moved = false;
    for (int i = 0; i < n; ++i) {
      const double inside = std::clamp(x[i], lower[i], upper[i]);
      moved |= inside != x[i];
      x[i] = inside;
    }
    if (moved) {
      g.noalias() = H.selfadjointView<Eigen::Lower>() * x;
      g += h;
      last_step_exact = false;
    }
    if (result.status == BoxQpStatus::kNotPositiveDefinite) return finish(x, lower, upper, result);
  }

  // Phase 2, projected Newton (Bertsekas 1982; Tassa's boxQP): monotone and globally convergent.
  for (;;) {
    // Free set at x: everything except variables at a bound whose gradient pushes outward.
    int free_count = 0;
    int additions = 0;
    int removals = 0;
    double projected_gradient = 0.0;
    double x_inf = 0.0;
    for (int i = 0; i < n; ++i) {
      const double gi = g[i];
      const double xi = x[i];
      x_inf = std::max(x_inf, std::abs(xi));
      const bool is_free = !((xi <= lower[i] && gi > 0.0) || (xi >= upper[i] && gi < 0.0));
      free_flag_[i] = is_free;
      if (is_free) {
        projected_gradient = std::max(projected_gradient, std::abs(gi));
        ++free_count;
        additions += position_[i] < 0;
      } else {
        removals += position_[i] >= 0;
      }
    }
    const bool changed = factored_count_ < 0 || additions + removals > 0;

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
    if (changed && !update_factor(H, n, free_count, additions, removals, result)) {
      result.status = BoxQpStatus::kNotPositiveDefinite;
      break;
    }
    if (!newton_step(g, free_count)) {
      result.status = BoxQpStatus::kNotPositiveDefinite;
      break;
    }
    const auto d = step_.head(free_count);

    // Projected Armijo search along x(α) = P(x + α d). Write x(α) − x = α d + e, e nonzero only
    // where the bounds clip; since H_ff d = −g_f the objective change needs no product with H:
    //   q(x(α)) − q(x) = α(1 − α/2) gᵀd + (1 − α) gᵀe + ½ eᵀH e,   O(free + clipped²).
    double g_dot_d = 0.0;
    for (int k = 0; k < free_count; ++k) g_dot_d += g[order_[k]] * d[k];
    auto trial = candidate_.head(n);
    trial = x;
    bool accepted = false;
    int clipped_count = 0;
    double alpha = 1.0;
    for (int attempt = 0; attempt < kMaxLineSearchSteps; ++attempt, alpha *= kBacktrack) {
      clipped_count = 0;
      double g_dot_e = 0.0;
      double predicted = alpha * g_dot_d;  // gᵀ(x(α) − x) < 0
      for (int k = 0; k < free_count; ++k) {
        const int i = order_[k];
        const double unclipped = x[i] + alpha * d[k];
        const double value = std::clamp(unclipped, lower[i], upper[i]);
        trial[i] = value;
        if (value != unclipped) {
          const double e = value - unclipped;
          clipped_index_[clipped_count] = i;
          clipped_excess_[clipped_count++] = e;
          g_dot_e += g[i] * e;
        }
      }
      if (clipped_count == 0 && attempt == 0) {
        // The full, unclipped Newton step lands on the face minimiser, which cannot be worse than x.
        accepted = true;
        break;
      }
      double e_H_e = 0.0;
      for (int a = 0; a < clipped_count; ++a) {
        const int i = clipped_index_[a];
        double row = 0.5 * H(i, i) * clipped_excess_[a];
        for (int b = 0; b < a; ++b) {
          const int j = clipped_index_[b];
          row += (i > j ? H(i, j) : H(j, i)) * clipped_excess_[b];
        }
        e_H_e += 2.0 * row * clipped_excess_[a];
      }
      predicted += g_dot_e;
      const double change = alpha * (1.0 - 0.5 * alpha) * g_dot_d + (1.0 - alpha) * g_dot_e + 0.5 * e_H_e;
      accepted = change <= kArmijo * predicted;
      if (accepted) break;
    }
    if (!accepted) {
      // No descent left above roundoff: x is as good as this arithmetic allows if its projected
      // gradient is small, otherwise it is the best iterate found.
      result.status = projected_gradient <= tolerance ? BoxQpStatus::kConverged : BoxQpStatus::kMaxIterations;
      break;
    }
    x = trial;
    // Recomputed, not updated: no drift, so the final KKT check sees the true gradient.
    g.noalias() = H.selfadjointView<Eigen::Lower>() * x;
    g += h;
    last_step_exact = alpha == 1.0 && clipped_count == 0;
    ++result.iterations;
  }

  return finish(x, lower, upper, result);
}

}  // namespace rvs
