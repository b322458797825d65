// The covariance half of the filter's propagation step (iterated_ekf.cpp), on a chosen set of the
// tangent coordinates so that a block the step does not need (an untracked ball) can be left out.
#pragma once

#include <Eigen/Core>
#include <array>

#include "model/jacobian_products.hpp"

namespace rvs::covariance_step {

// One step of P ← F P Fᵀ + G Σ Gᵀ + the bias walks on coordinates `index` of the filter's tangent
// (ascending): F P Fᵀ over F's nonzeros (a third of them) as Y = P Fᵀ, then Yᵀ Fᵀ = (F P Fᵀ)ᵀ, and
// G Σ Gᵀ as six outer products (Σ diagonal; a 16 × 3 by 3 × 16 product would go through GEMM).
// Every entry is the same ordered sum over the pattern's rows whichever coordinates are kept, so
// leaving out a block that F does not reach from the others and whose covariance with them is
// zero (an untracked ball) gives the other entries bit for bit.
template <int n, int full, class MatIn>
void propagate(const std::array<int, n>& index, const Eigen::Matrix<double, full, full>& F, const MatIn& F_in,
               double gyro_variance, double accel_variance, int tg, int ta, double gyro_walk, double accel_walk,
               Eigen::Matrix<double, full, full>* cov) {
  using Mat = Eigen::Matrix<double, n, n>;
  Mat Ft, P;
  Eigen::Matrix<double, n, 6> G;
  if constexpr (n == full) {
    Ft = F.transpose();
    P = *cov;
    G = F_in;
  } else {
    for (int c = 0; c < n; ++c) {
      for (int r = 0; r < n; ++r) {
        Ft(r, c) = F(index[c], index[r]);
        P(r, c) = (*cov)(index[r], index[c]);
      }
      G.row(c) = F_in.row(index[c]);
    }
  }
  const jacobian::Pattern<n> pattern(Ft);
  Mat Y, next;
  jacobian::times_sparse(P, Ft, pattern, Y);
  const Mat Yt = Y.transpose();
  jacobian::times_sparse(Yt, Ft, pattern, next);
  for (int j = 0; j < 6; ++j) {
    const auto g = G.col(j);
    next.noalias() += ((j < 3 ? gyro_variance : accel_variance) * g) * g.transpose();
  }
  for (int c = 0; c < n; ++c) {
    const int i = index[c];
    if (i >= tg && i < tg + 3) next(c, c) += gyro_walk;
    if (i >= ta && i < ta + 3) next(c, c) += accel_walk;
  }
  if constexpr (n == full) {
    *cov = 0.5 * (next + next.transpose());
  } else {
    const Mat symmetric = 0.5 * (next + next.transpose());
    for (int c = 0; c < n; ++c)
      for (int r = 0; r < n; ++r) (*cov)(index[r], index[c]) = symmetric(r, c);
  }
}

template <int n>
constexpr std::array<int, n> all_coordinates() {
  std::array<int, n> index{};
  for (int i = 0; i < n; ++i) index[i] = i;
  return index;
}

// Every coordinate but the six of the ball's block starting at `first`.
template <int n>
constexpr std::array<int, n - 6> without_ball(int first) {
  std::array<int, n - 6> index{};
  int count = 0;
  for (int i = 0; i < n; ++i)
    if (i < first || i >= first + 6) index[count++] = i;
  return index;
}

}  // namespace rvs::covariance_step
