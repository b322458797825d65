// Box-constrained convex QP: min ½ xᵀHx + hᵀx  s.t.  lower ≤ x ≤ upper, H symmetric positive
// definite. The iMPC's condensed problem (20) has exactly this form. No QP library is packaged for
// Debian 12, so this is a compact projected-Newton active-set solver on Eigen's Cholesky.
#pragma once

#include <Eigen/Core>

namespace rvs {

struct BoxQpSettings {
  int max_iterations = 100;
  /// Converged when the projected gradient's infinity norm is below this (units of the objective).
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
  int capacity_;
  Eigen::MatrixXd factor_;   // Cholesky factor of the free block (capacity × capacity)
  Eigen::VectorXd gradient_, step_, candidate_, rhs_;
  Eigen::VectorXi free_index_;
  Eigen::Matrix<bool, Eigen::Dynamic, 1> is_free_;
};

}  // namespace rvs
