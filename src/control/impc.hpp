// On-manifold iterative MPC (paper Sec. III-C–E, Eqs. (13)–(24)). Each solve linearises the
// robocentric model and the cost around a reference trajectory, condenses the box-constrained QP
// (20) in δu, solves it with BoxQpSolver, rolls the new inputs out through the nonlinear model and
// repeats until ‖δu‖ < tol or N_iter. Warm-started from the previous solution shifted by one step.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "control/box_qp.hpp"
#include "control/condensing.hpp"
#include "control/predicted_miss.hpp"
#include "interface/onboard_settings.hpp"
#include "manifold/s2.hpp"
#include "manifold/state.hpp"
#include "model/robocentric_model.hpp"

namespace rvs {

/// The (heading, tilt) weight of a target direction turned into the chart at r_h (see TaskWeights):
/// the 2×2 matrix W with δrᵀ W δr = w_heading θ_heading² + w_tilt θ_tilt² for δr = r ⊟ r_h; g_h is
/// the hover gravity direction that defines the heading axis.
Mat2 direction_weight(const Vec3& r_h, const Vec3& g_h, const Vec2& heading_tilt);

/// The hover goal (x_h, u_h) of Theorem 1.
template <class L>
struct HoverGoal {
  ManifoldState<L> x_h;
  Vec4 u_h = Vec4(0.0, 0.0, 0.0, 9.81);
};

/// x_h = (p_h, 0, g e3, r_h) with r_h from Eq. (21): c = g0ᵀ r0, heading angle θ (0 in the paper).
/// Targets stacked vertically (|c| → g) leave the heading free; r_h is then (0, 0, sign c).
template <class L>
HoverGoal<L> make_hover_goal(const Vec3& p_h, const Vec3& g0, const Vec3& r0, double gravity = 9.81,
                             double heading = 0.0);

enum class ImpcStatus {
  kOk,
  kNotConverged,        ///< N_iter reached with ‖δu‖ above tolerance (the command is still usable)
  kQpFailed,            ///< the QP failed; the command is the warm start's first input, clamped
  kRejectedNonFinite,   ///< x_init was not finite; the command is the hover input u_h
  kNumericalFailure,    ///< the solve produced non-finite inputs (e.g. an overflowing roll-out from an
                        ///< absurd x_init); the command is u_h and the warm start is dropped
};
const char* to_string(ImpcStatus status);

struct ImpcResult {
  ImpcStatus status = ImpcStatus::kOk;
  Vec4 command = Vec4::Zero();  ///< u_0 = (ω, a_T), inside [u_min, u_max]
  int iterations = 0;
  int qp_iterations = 0;
  int active_bounds = 0;        ///< bounds active in the last QP
  double cost = 0.0;            ///< nonlinear cost (13) of the final roll-out
  double last_step_norm = 0.0;  ///< max_k ‖δu_k‖ of the last iteration
};

template <class L>
class Impc {
 public:
  using Model = RobocentricModel<L>;
  using State = ManifoldState<L>;
  static constexpr int kN = L::kTangentDim;
  static constexpr int kM = 4;

  /// Throws std::invalid_argument naming the parameter when the settings are impossible.
  Impc(const ImpcSettings& settings, const HoverGoal<L>& goal);

  /// A new goal. The LQR terminal cost (Terminal::kLqr) is the model linearised at x_h, so it is
  /// recomputed here: ω × p couples pitch to the target's body height in proportion to p_h, and a
  /// cost-to-go from another goal (e.g. the placeholder the controller was built with) is wrong.
  void set_goal(const HoverGoal<L>& goal);
  const HoverGoal<L>& goal() const { return goal_; }
  const ImpcSettings& settings() const { return settings_; }

  /// One solve from x_init (the filter's estimate). Never allocates.
  ImpcResult solve(const State& x_init);

  /// Forget the warm start (e.g. after the filter re-initialised).
  void reset() { has_warm_start_ = false; }

  /// The planned inputs and the predicted states of the last solve (k = 0..N-1 and 0..N).
  const std::vector<Vec4>& planned_inputs() const { return u_; }
  const std::vector<State>& predicted_states() const { return x_bar_; }
  /// The condensed QP (20) in δu of the last linearisation: H (its lower block triangle; the solver
  /// reads no more) and h. For tests of the condensing against the explicit prediction matrix.
  const Eigen::MatrixXd& condensed_hessian() const { return H_; }
  const Eigen::VectorXd& condensed_gradient() const { return h_; }
  /// The stage weight Q in the chart at x_h (block-diagonal; the r block is the (heading, tilt)
  /// weight turned into the chart, see TaskWeights).
  const typename Model::MatX& stage_weight() const { return q_; }

 private:
  using MatX = typename Model::MatX;
  using MatU = typename Model::MatU;
  using Tangent = typename State::Tangent;

  void roll_out(const State& x0);
  bool take_step(const State& x_init, int iteration, double* step_norm);
  ImpcResult iterate(const State& x_init);
  bool climb_start_applies(const State& x_init) const;
  double nonlinear_cost() const;
  void linearise_and_condense(const Tangent& dx0);
  void condense_drone_states();
  void add_input_change_cost();
  double descent_below_limit(const State& x) const;  // max(h − dive_limit, 0) (dive_weight)
  double tilt_above_limit(const State& x) const;     // max(cos(tilt_limit) − ĝ_z, 0) (tilt_weight)
  PredictedMiss miss_from(const State& x) const;
  int miss_stage() const;
  void add_miss_cost(const PredictedMiss& miss, const Vec3& x_g, MatX* M, Tangent* m) const;
  // weight · r² in its Gauss–Newton model about the stage: M += weight J Jᵀ, m += weight r J.
  static void add_squared_residual(double weight, double r, const Tangent& J, MatX* M, Tangent* m) {
    M->noalias() += weight * J * J.transpose();
    *m += weight * r * J;
  }
  // ∂(ĝᵀa)/∂δg in the S² chart at g, ĝ = g/‖g‖: (a − ĝ ĝᵀa)ᵀ / ‖g‖ times the chart's basis.
  static Vec2 gravity_direction_gradient(const Vec3& g, const Vec3& a) {
    const Vec3 down = g.normalized();
    const Vec3 d = (a - down.dot(a) * down) / g.norm();
    return (d.transpose() * s2::boxplus_jacobian(g)).transpose();
  }
  MatX stage_weights(const TaskWeights& w) const;
  MatX lqr_cost_to_go() const;
  void set_weights();  // q_ and terminal_ for the current goal (the r block depends on r_h)

  ImpcSettings settings_;
  HoverGoal<L> goal_;
  double goal_height_ = 0.0;  // ĝ_hᵀ p_h: the goal's height along gravity, from which a descent counts
  MatX q_;         // Q in the chart at x_h (block-diagonal, see stage_weights)
  MatX terminal_;  // P_N in the chart at x_h (stage_weights(P_N) or the Riccati solution)
  BoxQpSolver qp_;
  bool has_warm_start_ = false;
  Vec4 last_command_ = Vec4::Zero();  // u_{−1} of the input-change cost, while has_warm_start_

  // The drone's own states: the tangent coordinates outside the ball's parts (p_obs, v_obs).
  static constexpr int drone_dim() { return L::has(Part::kPObs) ? kN - 6 : kN; }
  static constexpr int kDroneDim = drone_dim();
  static constexpr std::array<int, kDroneDim> drone_coordinates() {
    std::array<int, kDroneDim> index{};
    int count = 0;
    for (Part p : L::kOrder) {
      if (p == Part::kPObs || p == Part::kVObs) continue;
      for (int i = 0; i < tangent_size(p); ++i) index[count++] = L::tangent(p) + i;
    }
    return index;
  }

  // Trajectory (x̄_k, ū_k) and per-stage linearisation, sized once: stages_ for the whole state,
  // drone_stages_ for the drone's states alone, condensed instead while the ball is in no stage's
  // cost (outside the safe distance at every stage, no predicted-miss term).
  std::vector<Vec4> u_, u_backup_, u_other_;  // u_other_: the warm start's plan while the climb's is solved
  std::vector<State> x_bar_;
  condensing::Stages<kN, kM> stages_;
  condensing::Stages<kDroneDim, kM> drone_stages_;
  Eigen::MatrixXd H_;
  Eigen::VectorXd h_, lower_, upper_, du_;
};

extern template class Impc<HoverOneTargetLayout>;
extern template class Impc<HoverTwoTargetsLayout>;
extern template class Impc<AvoidLayout>;

}  // namespace rvs
