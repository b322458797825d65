// Box-constrained convex QP: min ½ xᵀHx + hᵀx  s.t.  lower ≤ x ≤ upper, H symmetric positive
// definite. The iMPC's condensed problem (20) has exactly this form. No QP library is packaged for
// Debian 12, so this is a compact projected-Newton active-set solver on Eigen's Cholesky.
#pragma once

#include <Eigen/Core>

#include "interface/onboard_settings.hpp"

namespace rvs {

enum class BoxQpStatus {
  kConverged,
  kMaxIterations,       ///< x is feasible and the best iterate found, but not proven optimal
  kNotPositiveDefinite, ///< a diagonal entry ≤ 0, or the free-variable Hessian failed to factor
  kInvalidInput,        ///< sizes disagree, non-finite data (or Hx overflows), lower > upper, n > capacity
};

const char* to_string(BoxQpStatus status);

struct BoxQpResult {
  BoxQpStatus status = BoxQpStatus::kInvalidInput;
  int iterations = 0;
  int factorizations = 0;  ///< full Cholesky factorizations of the free block
  int factor_updates = 0;  ///< variables added to or removed from the factor (O(n²) each)
  int active_bounds = 0;  ///< variables at a bound at the solution
};

/// Projected Newton (Bertsekas 1982; the boxQP of Tassa's iLQG): Newton steps on the variables not
/// held at a bound, a projected Armijo search, one Cholesky factor of the free block kept across
/// iterations by O(n²) row/column updates. Two safeguards keep it from jamming on ill-conditioned H:
/// variables the step would push out of the box stay at their bound, and a short arc is compared
/// with the straight step to the first bound in the way.
class BoxQpSolver {
 public:
  /// Allocates all workspace for problems of up to `capacity` variables; solve() never allocates.
  explicit BoxQpSolver(int capacity);

  /// Solves the QP. On entry x holds the warm start (projected onto the box); on exit the solution.
  /// Only the lower triangle of H is read.
  BoxQpResult solve(const Eigen::Ref<const Eigen::MatrixXd>& H, const Eigen::Ref<const Eigen::VectorXd>& h,
                    const Eigen::Ref<const Eigen::VectorXd>& lower,
                    const Eigen::Ref<const Eigen::VectorXd>& upper, Eigen::Ref<Eigen::VectorXd> x,
                    const BoxQpSettings& settings = {});

  int capacity() const { return capacity_; }

 private:
  using ConstMatrixRef = Eigen::Ref<const Eigen::MatrixXd>;
  using ConstVectorRef = Eigen::Ref<const Eigen::VectorXd>;

  /// Factors H_ff afresh for the variables flagged in free_flag_, in ascending order.
  bool refactor(const ConstMatrixRef& H, int n);
  /// Deletes factor position k: a rank-1 update of the trailing block, O((free − k)²).
  void remove_from_factor(int k);
  /// Appends `variable` as the last factor position: one forward substitution, O(free²).
  bool append_to_factor(const ConstMatrixRef& H, int variable);
  /// Brings the factor to the free set in free_flag_: updates for a few changes, else refactor().
  bool update_factor(const ConstMatrixRef& H, int n, int free_count, int additions, int removals,
                     BoxQpResult& result);
  /// step_ = −H_ff⁻¹ g_f in factor order; false if it is not finite.
  bool newton_step(const ConstVectorRef& g, int free_count);
  /// Brings the factor to the free set and sets step_, holding at their bound the variables that
  /// the step would push out (see the .cpp); false if H_ff is not positive definite.
  bool consistent_newton_step(const ConstMatrixRef& H, const ConstVectorRef& g, const ConstVectorRef& lower,
                              const ConstVectorRef& upper, const ConstVectorRef& x, int n, double tolerance,
                              bool changed, int additions, int removals, int& free_count,
                              BoxQpResult& result);

  int capacity_;
  int factored_count_ = -1;          // variables in the factor; −1: no factor yet
  Eigen::MatrixXd factor_;           // lower Cholesky factor of H_ff in factor order (top-left)
  Eigen::VectorXd gradient_;         // Hx + h at the iterate
  Eigen::VectorXd step_;             // Newton step on the free variables, in factor order
  Eigen::VectorXd candidate_;        // line-search candidate
  Eigen::VectorXd work_;             // scratch column for factor updates
  Eigen::VectorXd clipped_excess_;   // e: how far the bounds moved the clipped components
  Eigen::VectorXi order_;            // variable at each factor position
  Eigen::VectorXi position_;         // factor position of each variable, −1 if not in the factor
  Eigen::VectorXi free_flag_;        // 1 where the variable is free at the iterate
  Eigen::VectorXi clipped_index_;    // variables the bounds clipped in the line search
  Eigen::VectorXi held_index_;       // variables held at their bound against the gradient
};

}  // namespace rvs
