// Projected-Newton active-set solver for the MPC's box-constrained QP (see box_qp.hpp): Bertsekas'
// method as in Tassa's iLQG boxQP, on one Cholesky factor of the free block that is updated in place.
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

// Cost model that picks between updating the factor and refactoring, in units of one multiply-add
// of the factorization (m³/3 for m free variables): appending a variable costs about m², removing
// the one at position k about 4.5 (m − k)² (Givens rotations run slower than the Cholesky's
// matrix-vector products, at the MPC's m = 24..48).
constexpr double kAppendCost = 1.0;
constexpr double kRemoveCost = 4.5;

// Below this accepted step length the projected arc has jammed against the bounds; the straight
// step to the first blocking bound is then tried as well and the better of the two taken.
constexpr double kShortArc = 0.5;

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// In-place lower Cholesky factor of the block's lower triangle; false unless positive definite.
// Right-looking, four columns at a time: factor a panel of four columns, then subtract its rank-4
// product from the trailing lower triangle one column at a time, four multiply-adds per element
// loaded. At the MPC's 40–80 free variables the matrix outgrows the L1 cache, and the left-looking
// variant (one matrix-vector product over the whole left block per column, Eigen's unblocked LLT)
// reads it column by column with one multiply-add per element; Eigen's blocked LLT pays for its
// packing at these sizes.
bool cholesky_in_place(Eigen::Ref<Eigen::MatrixXd> L) {
  const Eigen::Index m = L.rows();
  const Eigen::Index stride = L.outerStride();
  double* const a = L.data();
  auto column = [&](Eigen::Index c) { return a + c * stride; };
  for (Eigen::Index j = 0; j < m; j += 4) {
    const Eigen::Index panel_end = std::min<Eigen::Index>(j + 4, m);
    for (Eigen::Index k = j; k < panel_end; ++k) {
      double* ck = column(k);
      if (!(ck[k] > 0.0)) return false;
      const double diagonal = std::sqrt(ck[k]);
      ck[k] = diagonal;
      for (Eigen::Index i = k + 1; i < m; ++i) ck[i] /= diagonal;
      for (Eigen::Index c = k + 1; c < panel_end; ++c) {
        double* cc = column(c);
        const double f = ck[c];
        for (Eigen::Index i = c; i < m; ++i) cc[i] -= f * ck[i];
      }
    }
    if (panel_end - j < 4) break;  // the last, partial panel has no trailing block
    const double* p0 = column(j);
    const double* p1 = column(j + 1);
    const double* p2 = column(j + 2);
    const double* p3 = column(j + 3);
    for (Eigen::Index c = panel_end; c < m; ++c) {
      double* cc = column(c);
      const double f0 = p0[c], f1 = p1[c], f2 = p2[c], f3 = p3[c];
      for (Eigen::Index i = c; i < m; ++i) cc[i] -= f0 * p0[i] + f1 * p1[i] + f2 * p2[i] + f3 * p3[i];
    }
  }
  return true;
}

// Solves L y = b in place (b → y) for the m × m lower-triangular L stored column-major with the
// given column stride. Four columns at a time: one pass over the rest of y per four columns, which
// at these sizes is 1.4–1.6× faster than Eigen's triangular solve for a vector.
void forward_substitute(const double* L, Eigen::Index stride, double* y, int m) {
  int j = 0;
  for (; j + 4 <= m; j += 4) {
    const double* c0 = L + j * stride;
    const double* c1 = c0 + stride;
    const double* c2 = c1 + stride;
    const double* c3 = c2 + stride;
    const double y0 = y[j] / c0[j];
    const double y1 = (y[j + 1] - c0[j + 1] * y0) / c1[j + 1];
    const double y2 = (y[j + 2] - c0[j + 2] * y0 - c1[j + 2] * y1) / c2[j + 2];
    const double y3 = (y[j + 3] - c0[j + 3] * y0 - c1[j + 3] * y1 - c2[j + 3] * y2) / c3[j + 3];
    y[j] = y0;
    y[j + 1] = y1;
    y[j + 2] = y2;
    y[j + 3] = y3;
    for (int i = j + 4; i < m; ++i) y[i] -= c0[i] * y0 + c1[i] * y1 + c2[i] * y2 + c3[i] * y3;
  }
  for (; j < m; ++j) {
    const double* c = L + j * stride;
    const double yj = y[j] / c[j];
    y[j] = yj;
    for (int i = j + 1; i < m; ++i) y[i] -= c[i] * yj;
  }
}

// Solves Lᵀ x = y in place (y → x), L as in forward_substitute; four columns' dot products at once.
void back_substitute(const double* L, Eigen::Index stride, double* x, int m) {
  const int tail = m % 4;
  for (int j = m - 1; j >= m - tail; --j) {
    const double* c = L + j * stride;
    double sum = x[j];
    for (int i = j + 1; i < m; ++i) sum -= c[i] * x[i];
    x[j] = sum / c[j];
  }
  for (int j = m - tail - 4; j >= 0; j -= 4) {
    const double* c0 = L + j * stride;
    const double* c1 = c0 + stride;
    const double* c2 = c1 + stride;
    const double* c3 = c2 + stride;
    double s0 = x[j], s1 = x[j + 1], s2 = x[j + 2], s3 = x[j + 3];
    for (int i = j + 4; i < m; ++i) {
      const double xi = x[i];
      s0 -= c0[i] * xi;
      s1 -= c1[i] * xi;
      s2 -= c2[i] * xi;
      s3 -= c3[i] * xi;
    }
    const double x3 = s3 / c3[j + 3];
    const double x2 = (s2 - c2[j + 3] * x3) / c2[j + 2];
    const double x1 = (s1 - c1[j + 2] * x2 - c1[j + 3] * x3) / c1[j + 1];
    const double x0 = (s0 - c0[j + 1] * x1 - c0[j + 2] * x2 - c0[j + 3] * x3) / c0[j];
    x[j] = x0;
    x[j + 1] = x1;
    x[j + 2] = x2;
    x[j + 3] = x3;
  }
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
      step_(Eigen::VectorXd::Zero(capacity_)),
      candidate_(Eigen::VectorXd::Zero(capacity_)),
      work_(Eigen::VectorXd::Zero(capacity_)),
      clipped_excess_(Eigen::VectorXd::Zero(capacity_)),
      order_(Eigen::VectorXi::Zero(capacity_)),
      position_(Eigen::VectorXi::Constant(capacity_, -1)),
      free_flag_(Eigen::VectorXi::Zero(capacity_)),
      clipped_index_(Eigen::VectorXi::Zero(capacity_)),
      held_index_(Eigen::VectorXi::Zero(capacity_)) {}

bool BoxQpSolver::refactor(const ConstMatrixRef& H, int n) {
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
  double* w = work_.data();
  std::copy(factor_.col(k).data() + k + 1, factor_.col(k).data() + m, w);
  for (int j = 0; j < k; ++j) {  // L31 moves up one row
    double* column = factor_.col(j).data();
    std::copy(column + k + 1, column + m, column + k);
  }
  // L33 moves up and left by one while the Givens rotations fold w in, one column at a time: old
  // column k + 1 + j becomes column k + j, whose old contents are already consumed.
  for (int j = 0; j < t; ++j) {
    const double* from = factor_.col(k + 1 + j).data() + k + 1 + j;
    double* to = factor_.col(k + j).data() + k + j;
    const double diagonal = from[0];
    const double updated = std::sqrt(diagonal * diagonal + w[j] * w[j]);
    const double cosine = updated / diagonal;
    const double sine = w[j] / diagonal;
    const double inverse_cosine = diagonal / updated;
    to[0] = updated;
    double* rest = w + j + 1;
    for (int q = 1; q < t - j; ++q) {
      const double value = (from[q] + sine * rest[q - 1]) * inverse_cosine;
      to[q] = value;
      rest[q - 1] = cosine * rest[q - 1] - sine * value;
    }
  }
  position_[order_[k]] = -1;
  for (int p = k; p + 1 < m; ++p) {
    order_[p] = order_[p + 1];
    position_[order_[p]] = p;
  }
  --factored_count_;
}

bool BoxQpSolver::append_to_factor(const ConstMatrixRef& H, int variable) {
  // The new last row l of L solves L11 l = H_f,v; the new pivot H_vv − |l|² is positive iff the
  // enlarged block stays positive definite.
  const int m = factored_count_;
  auto row = work_.head(m);
  for (int k = 0; k < m; ++k) {
    const int other = order_[k];
    row[k] = other > variable ? H(other, variable) : H(variable, other);
  }
  forward_substitute(factor_.data(), factor_.outerStride(), row.data(), m);
  const double pivot = H(variable, variable) - row.squaredNorm();
  if (!(pivot > 0.0)) return false;
  factor_.row(m).head(m) = row.transpose();
  factor_(m, m) = std::sqrt(pivot);
  order_[m] = variable;
  position_[variable] = m;
  ++factored_count_;
  return true;
}

bool BoxQpSolver::update_factor(const ConstMatrixRef& H, int n, int free_count, int additions, int removals,
                                BoxQpResult& result) {
  bool refactoring = factored_count_ < 0;
  if (!refactoring) {
    const double m = free_count;
    double update_cost = kAppendCost * additions * m * m;
    for (int k = 0; k < factored_count_; ++k) {
      if (free_flag_[order_[k]]) continue;
      const double trailing = factored_count_ - 1 - k;
      update_cost += kRemoveCost * trailing * trailing;
    }
    refactoring = update_cost > m * m * m / 3.0;
  }
  if (refactoring) {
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

bool BoxQpSolver::newton_step(const ConstVectorRef& g, int free_count) {
  auto d = step_.head(free_count);
  for (int k = 0; k < free_count; ++k) d[k] = -g[order_[k]];
  forward_substitute(factor_.data(), factor_.outerStride(), d.data(), free_count);
  back_substitute(factor_.data(), factor_.outerStride(), d.data(), free_count);
  return d.allFinite();  // fails only for a numerically singular H_ff
}

bool BoxQpSolver::consistent_newton_step(const ConstMatrixRef& H, const ConstVectorRef& g,
                                         const ConstVectorRef& lower, const ConstVectorRef& upper,
                                         const ConstVectorRef& x, int n, double tolerance,
                                         bool changed, int additions, int removals, int& free_count,
                                         BoxQpResult& result) {
  // A variable at a bound with an inward gradient is free, yet the Newton step of the whole free
  // block may push it outward. The projection then pins it while its coupling still bends the other
  // components, the arc search collapses to α → 0, and plain projected Newton crawls (hundreds of
  // iterations at condition 1e8). Such variables are held at their bound and the step is taken
  // without them.
  int held = 0;
  if (additions > 0 && factored_count_ >= 0) {
    // Variables about to be freed sit at a bound, and most are pushed straight back out. So step
    // without them first, then free only those whose own step would point inward: freeing j alone
    // gives d_j = −(g_j + H_jf d_f) / s_j with s_j > 0 its Schur complement. This saves appending,
    // removing and re-solving for each of the others.
    int candidates = 0;
    for (int i = 0; i < n && candidates < additions; ++i) {
      if (free_flag_[i] && position_[i] < 0) {
        free_flag_[i] = 0;
        held_index_[candidates++] = i;
      }
    }
    free_count -= additions;
    if (!update_factor(H, n, free_count, 0, removals, result) || !newton_step(g, free_count)) return false;
    int accepted = 0;
    for (int a = 0; a < candidates; ++a) {
      const int j = held_index_[a];
      double r = g[j];
      for (int k = 0; k < free_count; ++k) {
        const int i = order_[k];
        r += (i > j ? H(i, j) : H(j, i)) * step_[k];
      }
      const bool at_lower = x[j] <= lower[j];
      const bool at_upper = x[j] >= upper[j];
      const bool inward = (at_lower && !at_upper && r < 0.0) || (at_upper && !at_lower && r > 0.0);
      if (inward) {
        free_flag_[j] = 1;
        ++accepted;
      } else {
        held_index_[held++] = j;
      }
    }
    if (accepted > 0) {
      free_count += accepted;
      if (!update_factor(H, n, free_count, accepted, 0, result) || !newton_step(g, free_count)) return false;
    }
  } else {
    if (changed && !update_factor(H, n, free_count, additions, removals, result)) return false;
    if (!newton_step(g, free_count)) return false;
  }
  // The step of the whole block may still push a freed variable out: hold it and step again.
  for (;;) {
    int pushed_out = 0;
    for (int k = 0; k < free_count; ++k) {
      const int i = order_[k];
      if ((x[i] <= lower[i] && step_[k] < 0.0) || (x[i] >= upper[i] && step_[k] > 0.0)) {
        free_flag_[i] = 0;
        held_index_[held++] = i;
        ++pushed_out;
      }
    }
    if (pushed_out == 0) break;
    free_count -= pushed_out;
    if (!update_factor(H, n, free_count, 0, pushed_out, result) || !newton_step(g, free_count)) return false;
  }
  if (held == 0) return true;
  double free_gradient = 0.0;
  for (int k = 0; k < free_count; ++k) free_gradient = std::max(free_gradient, std::abs(g[order_[k]]));
  if (free_gradient > tolerance) return true;
  // x already minimises the remaining face, so holding them all leaves no descent. Free only the one
  // with the largest gradient: with g_f = 0 its step is −(H_ff⁻¹)_jj g_j, which points inward.
  int released = held_index_[0];
  for (int a = 1; a < held; ++a) {
    if (std::abs(g[held_index_[a]]) > std::abs(g[released])) released = held_index_[a];
  }
  free_flag_[released] = 1;
  ++free_count;
  return update_factor(H, n, free_count, 1, 0, result) && newton_step(g, free_count);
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
  auto reject = [&]() {
    for (Eigen::Index i = 0; i < x.size(); ++i) {
      if (!std::isfinite(x[i])) x[i] = 0.0;
    }
    result.status = BoxQpStatus::kInvalidInput;
    return result;
  };
  if (H.rows() != n || H.cols() != n || lower.size() != n || upper.size() != n || x.size() != n ||
      n > capacity_ || settings.max_iterations < 0 || !(settings.tolerance >= 0.0)) {
    return reject();
  }
  double h_inf = 0.0;
  for (int i = 0; i < n; ++i) {
    // `!(l <= u)` also catches NaN bounds; a bound at the wrong infinity leaves no finite x.
    if (!std::isfinite(h[i]) || !(lower[i] <= upper[i]) || lower[i] == kInfinity || upper[i] == -kInfinity) {
      return reject();
    }
    h_inf = std::max(h_inf, std::abs(h[i]));
  }
  if (n == 0) {  // nothing to solve (and Eigen's products over empty maps bind null references: UB)
    result.status = BoxQpStatus::kConverged;
    return result;
  }
  // Project the warm start (a non-finite entry restarts from the projection of 0), keeping a copy
  // in case H turns out to be invalid.
  auto saved = candidate_.head(n);
  saved = x;
  for (int i = 0; i < n; ++i) {
    const double start = std::isfinite(x[i]) ? x[i] : 0.0;
    x[i] = std::clamp(start, lower[i], upper[i]);
  }
  // A NaN or ±inf anywhere in H's lower triangle reaches g even where x is 0 (NaN·0 = inf·0 = NaN),
  // so checking g costs O(n) instead of a scan over H; overflow in Hx is rejected the same way.
  auto g = gradient_.head(n);
  g.noalias() = H.selfadjointView<Eigen::Lower>() * x;
  g += h;
  if (!g.allFinite()) {
    x = saved;
    return reject();
  }
  // A non-positive diagonal entry proves H indefinite whatever the active set, even if that
  // variable would stay clamped and its column never reach the Cholesky.
  double H_max = 0.0;  // max |H_ij| = max H_ii for H ⪰ 0; with |x|∞ it bounds the rounding in g
  for (int i = 0; i < n; ++i) {
    if (!(H(i, i) > 0.0)) {
      result.status = BoxQpStatus::kNotPositiveDefinite;
      return result;
    }
    H_max = std::max(H_max, H(i, i));
  }

  factored_count_ = -1;
  position_.head(n).setConstant(-1);
  bool last_step_exact = false;  // x minimises the objective on the face of the factored free set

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
    if (!consistent_newton_step(H, g, lower, upper, x, n, tolerance, changed, additions, removals, free_count,
                                result)) {
      result.status = BoxQpStatus::kNotPositiveDefinite;
      break;
    }
    const auto d = step_.head(free_count);
    double g_dot_d = 0.0;
    for (int k = 0; k < free_count; ++k) g_dot_d += g[order_[k]] * d[k];

    // Projected Armijo search along x(α) = P(x + α d). Write x(α) − x = α d + e, e nonzero only
    // where the bounds clip; since H_ff d = −g_f the objective change needs no product with H:
    //   q(x(α)) − q(x) = α(1 − α/2) gᵀd + (1 − α) gᵀe + ½ eᵀH e,   O(free + clipped²).
    auto trial = candidate_.head(n);
    trial = x;
    bool accepted = false;
    bool exact = false;
    double accepted_change = 0.0;
    double alpha = 1.0;
    for (int attempt = 0; attempt < kMaxLineSearchSteps; ++attempt, alpha *= kBacktrack) {
      int clipped_count = 0;
      double g_dot_e = 0.0;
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
        accepted = exact = true;
        accepted_change = 0.5 * g_dot_d;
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
      const double predicted = alpha * g_dot_d + g_dot_e;  // gᵀ(x(α) − x) < 0
      const double change = alpha * (1.0 - 0.5 * alpha) * g_dot_d + (1.0 - alpha) * g_dot_e + 0.5 * e_H_e;
      if (change <= kArmijo * predicted) {
        accepted = true;
        accepted_change = change;
        break;
      }
    }
    if (!accepted || alpha < kShortArc) {
      // Straight along d to the first bound in the way (the primal active-set step): no variable is
      // pushed out any more, so this is feasible, decreases q by reach(1 − reach/2) gᵀd, and adds
      // the blocking variable to the active set exactly.
      double reach = 1.0;
      int blocking = -1;
      for (int k = 0; k < free_count; ++k) {
        const int i = order_[k];
        const double room = d[k] > 0.0 ? upper[i] - x[i] : (d[k] < 0.0 ? lower[i] - x[i] : kInfinity);
        const double t = room / d[k];
        if (t < reach) {
          reach = t;
          blocking = k;
        }
      }
      const double change = reach * (1.0 - 0.5 * reach) * g_dot_d;
      if (blocking >= 0 && reach > 0.0 && (!accepted || change < accepted_change)) {
        for (int k = 0; k < free_count; ++k) {
          const int i = order_[k];
          trial[i] = std::clamp(x[i] + reach * d[k], lower[i], upper[i]);
        }
        const int i = order_[blocking];
        trial[i] = d[blocking] > 0.0 ? upper[i] : lower[i];
        accepted = true;
        exact = false;
      }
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
    last_step_exact = exact;
    ++result.iterations;
  }

  for (int i = 0; i < n; ++i) {
    if (x[i] == lower[i] || x[i] == upper[i]) ++result.active_bounds;
  }
  return result;
}

}  // namespace rvs
