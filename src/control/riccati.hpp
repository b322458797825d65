// The LQR cost-to-go of a linear model over a finite number of steps, by doubling.
//
// One Riccati step maps a terminal cost P to the cost one step earlier,
//   Ric(P) = Q + Aᵀ P A − Aᵀ P B (R + Bᵀ P B)⁻¹ Bᵀ P A = Q + Aᵀ P (I + G P)⁻¹ A,   G = B R⁻¹ Bᵀ.
// n steps of it have the same form, Ricⁿ(P) = H + Âᵀ P (I + Ĝ P)⁻¹ Â, with a triple (Â, Ĝ, H) per
// segment of n steps; two segments compose in closed form (the step of the structure-preserving
// doubling algorithm, Chu, Fan, Lin, Linear Algebra Appl. 396, 2005, generalised to segments of
// different lengths), so Ricⁿ costs O(log n) compositions instead of n Riccati steps.
//
// Why finite: the robocentric two-target model has a mode no input reaches (a body rotation turns g
// and r together, so the angle between gravity and the target pair is fixed by the scene), and with
// weights on both g and r its infinite-horizon cost has no limit — it grows linearly along that mode.
//
// Fixed-size Eigen throughout: the iMPC calls this in flight when a goal is set, so it must not
// allocate.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>

namespace rvs {

/// n Riccati steps as one map: Ricⁿ(P) = H + Aᵀ P (I + G P)⁻¹ A.
template <int N>
struct RiccatiSegment {
  Eigen::Matrix<double, N, N> A = Eigen::Matrix<double, N, N>::Identity();
  Eigen::Matrix<double, N, N> G = Eigen::Matrix<double, N, N>::Zero();
  Eigen::Matrix<double, N, N> H = Eigen::Matrix<double, N, N>::Zero();  ///< Ricⁿ(0)
};

/// The segment `earlier` followed (towards the terminal cost) by `later`: Ric_earlier ∘ Ric_later.
/// With W = I + G_e H_l:  A = A_l W⁻¹ A_e,  G = G_l + A_l W⁻¹ G_e A_lᵀ,  H = H_e + A_eᵀ H_l W⁻¹ A_e.
template <int N>
RiccatiSegment<N> compose(const RiccatiSegment<N>& earlier, const RiccatiSegment<N>& later) {
  using MatN = Eigen::Matrix<double, N, N>;
  const Eigen::PartialPivLU<MatN> W(MatN::Identity() + earlier.G * later.H);
  const MatN W_inv_A = W.solve(earlier.A);
  RiccatiSegment<N> out;
  out.A = later.A * W_inv_A;
  out.G = later.G + later.A * W.solve(earlier.G) * later.A.transpose();
  out.H = earlier.H + earlier.A.transpose() * later.H * W_inv_A;
  out.G = (0.5 * (out.G + out.G.transpose())).eval();
  out.H = (0.5 * (out.H + out.H.transpose())).eval();
  return out;
}

/// Ricⁿ(P_0) with P_0 = Q: the cost-to-go of n + 1 stages of weight Q under the LQR, the terminal
/// stage included — what n steps of value iteration started at Q give, in O(log n) compositions.
template <int N, int M>
Eigen::Matrix<double, N, N> finite_horizon_cost_to_go(const Eigen::Matrix<double, N, N>& A,
                                                      const Eigen::Matrix<double, N, M>& B,
                                                      const Eigen::Matrix<double, N, N>& Q,
                                                      const Eigen::Matrix<double, M, M>& R, long steps) {
  RiccatiSegment<N> power;  // one step, then squared
  power.A = A;
  power.G = B * R.inverse() * B.transpose();
  power.H = Q;
  RiccatiSegment<N> total;  // the identity segment (no steps)
  for (long n = steps + 1; n > 0; n >>= 1) {  // Ric^(n+1)(0) = Ricⁿ(Q)
    if (n & 1) total = compose(total, power);
    if (n > 1) power = compose(power, power);
  }
  return total.H;
}

}  // namespace rvs
