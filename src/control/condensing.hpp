// Condensing of the iMPC's linearised problem into the QP (20) in δu (see impc.hpp), on fixed-size
// stage matrices of tangent dimension n. The backward recursions
//   Λ_N = M_N,  Λ_k = M_k + A_kᵀ Λ_{k+1} A_k,     λ_k = M_k c_k + m_k + A_kᵀ λ_{k+1},
//   H_ij = B_iᵀ Λ_{i+1} Φ(i+1, j+1) B_j (i ≥ j),   h_j = B_jᵀ λ_{j+1},
// where c_k is the free response of δx_0 and (M_k, m_k) the Gauss–Newton model of the stage cost.
// No N·n × N·m prediction matrix. The products with A_k and B_k run over their nonzeros only (A_k
// is a quarter to a third full), H by block rows (B_iᵀ Λ_{i+1} A_i ⋯ A_{j+1}) B_j: cost
// O(N n nnz(A) + N² m nnz(A)) instead of O(N n³ + N² n² m).
//
// Every product here is an ordered sum over the pattern's rows, so a state block that neither the
// cost nor the drone's dynamics reach (the ball's, while it is outside the safe distance) adds only
// exact zeros: condensing the other states alone, kept in ascending order, gives the same H and h,
// which is what lets the avoidance iMPC condense ten states instead of sixteen while no ball is
// near (Impc::condense_drone_states).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cstddef>
#include <vector>

#include "model/jacobian_products.hpp"

namespace rvs::condensing {

using jacobian::Pattern;
using jacobian::times_sparse;
using jacobian::times_vector_sparse;
using jacobian::transpose_times_sparse;

// The stage data of one linearisation at tangent dimension n with m inputs, sized once.
template <int n, int m>
struct Stages {
  using MatN = Eigen::Matrix<double, n, n>;
  using MatB = Eigen::Matrix<double, n, m>;
  using VecN = Eigen::Matrix<double, n, 1>;
  std::vector<MatN> A, M, Lambda;  // A_k (k < N); M_k, Λ_k (k = 1..N)
  std::vector<MatB> B;
  std::vector<VecN> q, c, lambda;  // q_k: the cost gradient m_k; c_k: the free response
  std::vector<Eigen::Matrix<double, m, n>> BtLambda;

  void resize(int N) {
    A.resize(N);
    B.resize(N);
    BtLambda.resize(N);
    M.resize(N + 1);
    Lambda.resize(N + 1);
    q.resize(N + 1);
    c.resize(N + 1);
    lambda.resize(N + 1);
  }
};

// `to` = the stages of `from` restricted to the tangent coordinates `index` (ascending, so every
// sum of condense() meets its terms in the same order): A, B, M, q for a horizon of N and c_0.
template <std::size_t kept, int full, int m>
void restrict_to(int N, const Stages<full, m>& from, const std::array<int, kept>& index,
                 Stages<static_cast<int>(kept), m>& to) {
  constexpr int n = static_cast<int>(kept);
  for (int k = 0; k <= N; ++k) {
    for (int c = 0; c < n; ++c) {
      for (int r = 0; r < n; ++r) {
        if (k < N) to.A[k](r, c) = from.A[k](index[r], index[c]);
        if (k > 0) to.M[k](r, c) = from.M[k](index[r], index[c]);
      }
      if (k < N) to.B[k].row(c) = from.B[k].row(index[c]);
      if (k > 0) to.q[k][c] = from.q[k][index[c]];
    }
  }
  for (int r = 0; r < n; ++r) to.c[0][r] = from.c[0][index[r]];
}

// Block rows i0 … i0+K-1 of the condensed Hessian's lower block triangle, H_ij = V_ij B_j (i ≥ j)
// with V_ii = B_iᵀ Λ_{i+1} and V_i,j-1 = V_ij A_j. W stacks the K rows' V_ij while j sweeps down
// from the chunk's last row: row i joins at j = i (before that its V is zero, so the blocks written
// above the diagonal stay zero), and one sparse product per j advances all of them, sharing the
// per-entry overhead of the sparse products among K rows.
template <int K, int n, int m>
void condense_rows(int i0, const Stages<n, m>& s, const Pattern<n>& a_pattern, const Pattern<n, m>& b_pattern,
                   Eigen::MatrixXd& H) {
  using Stack = Eigen::Matrix<double, m * K, n>;
  Stack W = Stack::Zero(), WA;
  for (int j = i0 + K - 1; j >= 0; --j) {
    if (j >= i0) W.template middleRows<m>(m * (j - i0)) = s.BtLambda[j];
    Eigen::Matrix<double, m * K, m> Hj;
    times_sparse(W, s.B[j], b_pattern, Hj);
    H.template block<m * K, m>(m * i0, m * j) = Hj;
    if (j == 0) break;
    times_sparse(W, s.A[j], a_pattern, WA);
    W = WA;
  }
}

// out = q + M c for a dense M, accumulated column by column (an order that zero blocks of M and c
// cannot change).
template <int n>
void add_dense_times(const Eigen::Matrix<double, n, n>& M, const Eigen::Matrix<double, n, 1>& c,
                     Eigen::Matrix<double, n, 1>& out) {
  for (int j = 0; j < n; ++j) out += c[j] * M.col(j);
}

// From s.A, s.B, s.M, s.q and c_0 = s.c[0]: the lower block triangle of H (without R) and
// h_j = B_jᵀ λ_{j+1} (without R's term). M_k must be symmetric. Blocks of H above the diagonal
// are left as they are.
template <int n, int m>
void condense(int N, Stages<n, m>& s, Eigen::MatrixXd& H, Eigen::VectorXd& h) {
  using MatN = Eigen::Matrix<double, n, n>;
  using VecN = Eigen::Matrix<double, n, 1>;
  const Pattern<n> pattern(s.A, N);
  const Pattern<n, m> b_pattern(s.B, N);
  for (int k = 0; k < N; ++k) times_vector_sparse(s.A[k], pattern, s.c[k], s.c[k + 1]);
  s.Lambda[N] = s.M[N];
  s.lambda[N] = s.q[N];
  add_dense_times(s.M[N], s.c[N], s.lambda[N]);
  for (int k = N - 1; k >= 1; --k) {
    // Λ_k = M_k + A_kᵀ Λ_{k+1} A_k as ((Λ_{k+1} A_k)ᵀ A_k), Λ symmetric.
    MatN LA, AtL;
    times_sparse(s.Lambda[k + 1], s.A[k], pattern, LA);
    AtL = LA.transpose();
    times_sparse(AtL, s.A[k], pattern, s.Lambda[k]);
    s.Lambda[k] += s.M[k];
    VecN At_lambda;
    transpose_times_sparse(s.A[k], pattern, s.lambda[k + 1], At_lambda);
    s.lambda[k] = s.q[k];
    add_dense_times(s.M[k], s.c[k], s.lambda[k]);
    s.lambda[k] += At_lambda;
  }
  for (int j = 0; j < N; ++j) {
    Eigen::Matrix<double, n, m> LB;  // B_jᵀ Λ_{j+1} = (Λ_{j+1} B_j)ᵀ, Λ symmetric
    times_sparse(s.Lambda[j + 1], s.B[j], b_pattern, LB);
    s.BtLambda[j] = LB.transpose();
    Eigen::Matrix<double, m, 1> hj;
    transpose_times_sparse(s.B[j], b_pattern, s.lambda[j + 1], hj);
    h.template segment<m>(m * j) = hj;
  }
  // Lower block triangle, kChunk block rows at a time (the last chunk takes the remainder).
  constexpr int kChunk = 4;
  for (int i0 = 0; i0 < N; i0 += kChunk) {
    switch (std::min(kChunk, N - i0)) {
      case 4: condense_rows<4>(i0, s, pattern, b_pattern, H); break;
      case 3: condense_rows<3>(i0, s, pattern, b_pattern, H); break;
      case 2: condense_rows<2>(i0, s, pattern, b_pattern, H); break;
      default: condense_rows<1>(i0, s, pattern, b_pattern, H); break;
    }
  }
}

}  // namespace rvs::condensing
