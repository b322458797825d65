// On-manifold iterative MPC (paper Sec. III-C–E, Eqs. (13)–(24)). Each solve linearises the
// robocentric model and the cost around a reference trajectory, condenses the box-constrained QP
// (20) in δu, solves it with BoxQpSolver, rolls the new inputs out through the nonlinear model and
// repeats until ‖δu‖ < tol or N_iter. Warm-started from the previous solution shifted by one step.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "control/box_qp.hpp"
#include "manifold/state.hpp"
#include "model/robocentric_model.hpp"

namespace rvs {

/// State weights by part (m, m/s, rad). Obstacle parts carry no weight (Sec. III-E): only the
/// obstacle cost (23) looks at them.
///
/// The spheres are weighted by what their error rotation means, not by chart coordinates: an S²
/// error x ⊟ x_h is a rotation axis in the tangent plane at x_h, and which chart column is the
/// heading depends on where x_h points (for r_h along body y, IKFoM's e3 chart has the heading
/// second; for r_h along body −x, first). Weights on chart coordinates would mean "heading" for one
/// target layout and "roll" for another.
///   g = (roll, pitch): g_h = g e3, the chart at e3 is (rotation about e1, about e2).
///   r = (heading, tilt): heading is the rotation of the target direction about the hover gravity
///       direction (a yaw of the drone relative to the pair), tilt the rotation about the axis
///       perpendicular to it and r_h (a roll of the drone about the pair's normal). A vertical pair
///       has no heading; both components are then tilt.
struct TaskWeights {
  Vec3 p = Vec3::Zero();
  Vec3 v = Vec3::Zero();
  Vec2 g = Vec2::Zero();
  Vec2 r = Vec2::Zero();  ///< (heading, tilt)
};

struct ImpcSettings {
  double dt = 0.02;          ///< s, sampling interval of the model (50 Hz)
  int horizon = 12;          ///< N
  int max_iterations = 1;    ///< N_iter
  double tolerance = 1e-3;   ///< stop when max_k ‖δu_k‖ is below this
  TaskWeights Q;             ///< stage weights
  TaskWeights P_N;           ///< terminal weights when terminal = kWeights (the paper: P_N = Q)
  /// Terminal cost: the paper's diagonal P_N, or the LQR cost-to-go over lqr_horizon of the model
  /// linearised at hover (the Riccati recursion for Q, R). With P_N = Q the paper's 0.24 s hover
  /// horizon sees too little of the future: on the model itself the paper's hover weights then do
  /// not return from the 0.5 m displacement (README, "The paper's controller as published").
  enum class Terminal { kWeights, kLqr } terminal = Terminal::kLqr;
  /// Terminal::kLqr: the horizon of the LQR cost-to-go (s). Finite because the two-target model
  /// has no infinite-horizon cost: the angle between gravity and the target pair is a mode no input
  /// reaches (control/riccati.hpp), and its share of the cost-to-go grows in proportion to this
  /// horizon. On the modes the inputs reach, 100 s is converged. The invariant's share matters in
  /// flight: the charts of g and r are not exactly consistent at large tilts, so it penalises a
  /// steep attitude at the end of the horizon (README, "Why the defaults are what they are").
  double lqr_horizon = 100.0;
  Vec4 R = Vec4::Ones();     ///< input weights (ω_x, ω_y, ω_z, a_T)
  Vec4 u_min = Vec4::Zero(); ///< (rad/s, rad/s, rad/s, m/s²)
  Vec4 u_max = Vec4::Zero();
  double safe_distance = 2.0;     ///< d (m), Eq. (23)
  double obstacle_weight = 600.0; ///< Q_obs, Eq. (23)
  /// The first linearisation: around the hover point (x_h, u_h), as the paper does for hover
  /// (Sec. III-D), or around the roll-out of the warm start from the current state.
  enum class Reference { kHoverPoint, kRollout } reference = Reference::kRollout;
  BoxQpSettings qp;
  /// Backtracking on the nonlinear cost: a step that does not lower it is halved up to this many
  /// times (0: every Gauss–Newton step taken whole, as the paper's iMPC does). See Impc::take_step.
  /// Off by default: it helps the recovery after a dodge but weakens the dodge itself, since halved
  /// steps are tamer than the full ones the lagging plant needs (README, "Why the defaults are
  /// what they are").
  int line_search_halvings = 0;

  /// Sec. IV-E: N = 12, N_iter = 1, linearised around the hover point.
  static ImpcSettings paper_hover();
  /// Sec. IV-F: N = 4, N_iter = 3, d = 2 m, Q_obs = 600.
  static ImpcSettings paper_avoid();

  /// Empty when usable; otherwise a message naming the parameter and what would be right.
  std::string validate() const;
};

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
  double nonlinear_cost() const;
  void linearise_and_condense(const Tangent& dx0);
  MatX stage_weights(const TaskWeights& w) const;
  MatX lqr_cost_to_go() const;
  void set_weights();  // q_ and terminal_ for the current goal (the r block depends on r_h)

  ImpcSettings settings_;
  HoverGoal<L> goal_;
  MatX q_;         // Q in the chart at x_h (block-diagonal, see stage_weights)
  MatX terminal_;  // P_N in the chart at x_h (stage_weights(P_N) or the Riccati solution)
  BoxQpSolver qp_;
  bool has_warm_start_ = false;

  // Trajectory (x̄_k, ū_k) and per-stage linearisation, sized once.
  std::vector<Vec4> u_, u_backup_;
  std::vector<State> x_bar_;
  std::vector<MatX> A_, Lambda_;
  std::vector<MatU> B_;
  std::vector<MatX> M_;              // cost Hessian of state k (k = 1..N)
  std::vector<Tangent> m_, c_, lambda_;
  std::vector<Eigen::Matrix<double, kM, kN>> BtLambda_;
  Eigen::MatrixXd H_;
  Eigen::VectorXd h_, lower_, upper_, du_;
};

extern template class Impc<HoverOneTargetLayout>;
extern template class Impc<HoverTwoTargetsLayout>;
extern template class Impc<AvoidLayout>;

}  // namespace rvs
