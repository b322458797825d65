// Box-constrained convex QP: min ½ xᵀHx + hᵀx  s.t.  lower ≤ x ≤ upper, H symmetric positive
// definite. The iMPC's condensed problem (20) has exactly this form. No QP library is packaged for
// Debian 12, so this is a compact projected-Newton active-set solver on Eigen's Cholesky.
#pragma once

#include <Eigen/Core>

namespace rvs {

struct BoxQpSettings {
  int max_iterations = 100;
  /// Converged when the projected gradient's infinity norm is below this times the gradient's scale
  /// max(|h|∞, max|H_ij|·|x|∞) (relative, so that rounding cannot stall it and scaling H, h is moot).
  double tolerance = 1e-10;
};

enum class BoxQpStatus {
  kConverged,
  kMaxIterations,       ///< x is feasible and the best iterate found, but not proven optimal
  kNotPositiveDefinite, ///< the free-variable Hessian failed to factor
  kInvalidInput,        ///< sizes disagree, non-finite data, lower > upper, or n > capacity
};

const char* to_string(BoxQpStatus status);

struct BoxQpResult {
  BoxQpStatus status = BoxQpStatus::kInvalidInput;
  int iterations = 0;
  int factorizations = 0;
  int active_bounds = 0;  ///< variables at a bound at the solution
};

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
  /// Gathers H_ff (free_index_'s first free_count entries) into factor_ and factors it in place.
  bool factor_free_block(const Eigen::Ref<const Eigen::MatrixXd>& H, int free_count);

  int capacity_;
  Eigen::MatrixXd factor_;           // Cholesky factor of the free block, top-left free × free
  Eigen::VectorXd gradient_;         // Hx + h at the iterate
  Eigen::VectorXd trial_gradient_;   // Hx + h at the line-search candidate
  Eigen::VectorXd step_;             // Newton step on the free variables, in free_index_ order
  Eigen::VectorXd candidate_;        // line-search candidate P(x + α d)
  Eigen::VectorXi free_index_;       // free variables, ascending
};

}  // namespace rvs
