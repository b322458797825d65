// Products with the robocentric models' Jacobians over their nonzero entries. The Jacobians of one
// step (A_k, B_k in the iMPC, F in the filter) are a quarter to a half full, and at their sizes
// (10–22) Eigen's dense products go through its blocked GEMM, packing included, which dominated
// both the iMPC solve and the filter's propagation in the profiles (gebp_kernel, gemm_pack).
// Every product here is an ordered sum over the pattern's rows (ascending), so zero rows of the
// dense operand add exact zeros and cannot change a result.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

namespace rvs::jacobian {

// Where Jacobians can be nonzero: the union of their nonzero entries over a sequence (the
// iMPC's horizon) or of one matrix, by column. The robocentric A_k are a quarter to a third full
// (avoidance: 65 of 256 entries — the rotations on the diagonal blocks, the Δt couplings, the
// gravity columns; hover: 35 of 100), B_k about half.
template <int Rows, int Cols = Rows>
struct Pattern {
  std::array<std::uint16_t, Cols + 1> start;  // column c's entries are [start[c], start[c + 1])
  std::array<std::uint8_t, Rows * Cols> row;

  template <class Mat>
  Pattern(const std::vector<Mat>& A, int stages) {
    Eigen::Array<bool, Rows, Cols> used = Eigen::Array<bool, Rows, Cols>::Constant(false);
    for (int k = 0; k < stages; ++k) used = used || (A[k].array() != 0.0);
    build(used);
  }
  template <class Mat>
  explicit Pattern(const Mat& A) {
    build(A.array() != 0.0);
  }

 private:
  template <class Used>
  void build(const Used& used) {
    static_assert(Rows <= 255, "row indices are bytes");
    int count = 0;
    for (int c = 0; c < Cols; ++c) {
      start[c] = static_cast<std::uint16_t>(count);
      for (int r = 0; r < Rows; ++r) {  // branch-free: every entry is written, used ones are kept
        row[count] = static_cast<std::uint8_t>(r);
        count += used(r, c);
      }
    }
    start[Cols] = static_cast<std::uint16_t>(count);
  }
};

// out = X A with A zero outside the pattern: column c of the product is Σ_r A(r, c) X.col(r),
// summed in a local column (registers) and stored once. X and out are fixed-size and column-major;
// X's columns are mapped with their alignment known, so each term is a short run of aligned packet
// operations without run-time peeling.
template <class MatX, class MatA, int Rows, int Cols, class Out>
void times_sparse(const MatX& X, const MatA& A, const Pattern<Rows, Cols>& pattern, Out& out) {
  constexpr int n = MatX::RowsAtCompileTime;
  static_assert(n == Out::RowsAtCompileTime && !MatX::IsRowMajor && !Out::IsRowMajor, "column-major, same height");
  using Column = Eigen::Matrix<double, n, 1>;
  constexpr int kAlign = n % 2 == 0 ? Eigen::Aligned16 : Eigen::Unaligned;
  for (int c = 0; c < Cols; ++c) {
    Column sum = Column::Zero();
    for (int k = pattern.start[c]; k < pattern.start[c + 1]; ++k) {
      const int r = pattern.row[k];
      sum += A(r, c) * Eigen::Map<const Column, kAlign>(X.data() + n * r);
    }
    Eigen::Map<Column, kAlign>(out.data() + n * c) = sum;
  }
}

// out = Aᵀ x with A zero outside the pattern, each entry an ordered sum over the pattern's rows.
template <class MatA, int Rows, int Cols, class VecX, class Out>
void transpose_times_sparse(const MatA& A, const Pattern<Rows, Cols>& pattern, const VecX& x, Out& out) {
  for (int c = 0; c < Cols; ++c) {
    double sum = 0.0;
    for (int k = pattern.start[c]; k < pattern.start[c + 1]; ++k) sum += A(pattern.row[k], c) * x[pattern.row[k]];
    out[c] = sum;
  }
}

// out = A x with A zero outside the pattern, accumulated column by column.
template <class MatA, int Rows, int Cols, class VecX, class Out>
void times_vector_sparse(const MatA& A, const Pattern<Rows, Cols>& pattern, const VecX& x, Out& out) {
  out.setZero();
  for (int c = 0; c < Cols; ++c) {
    for (int k = pattern.start[c]; k < pattern.start[c + 1]; ++k) out[pattern.row[k]] += A(pattern.row[k], c) * x[c];
  }
}

}  // namespace rvs::jacobian
