// On-manifold iterative MPC (see impc.hpp): linearisation, the Gauss–Newton stage costs, the QP
// (condensed in control/condensing.hpp), the step and the warm start.
#include "control/impc.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "control/riccati.hpp"
#include "manifold/s2.hpp"

namespace rvs {

const char* to_string(ImpcSettings::MissModel model) {
  switch (model) {
    case ImpcSettings::MissModel::kRelative: return "relative";
    case ImpcSettings::MissModel::kPosition: return "position";
    case ImpcSettings::MissModel::kBallistic: return "ballistic";
  }
  return "?";
}

const char* to_string(ImpcSettings::MissStage stage) {
  return stage == ImpcSettings::MissStage::kCrossing ? "crossing" : "horizon-end";
}

const char* to_string(ImpcStatus status) {
  switch (status) {
    case ImpcStatus::kOk: return "ok";
    case ImpcStatus::kNotConverged: return "not converged";
    case ImpcStatus::kQpFailed: return "QP failed";
    case ImpcStatus::kRejectedNonFinite: return "rejected: non-finite state";
    case ImpcStatus::kNumericalFailure: return "numerical failure: non-finite inputs";
  }
  return "?";
}

ImpcSettings ImpcSettings::paper_hover() {
  ImpcSettings s;
  s.dt = 0.02;
  s.horizon = 12;
  s.max_iterations = 1;
  // r = (heading 180, tilt 10). The paper lists (180, 10) in its S² chart, which it does not give;
  // in the e3 chart of DESIGN.md a pair in front of the camera has the tilt first, and read that
  // way the heading weighs 10: a yaw is then the cheap answer to a sideways push (p_y moves by
  // p_x ψ), and the drone swings around the targets. Heading 180 is the reading the paper's push
  // figures support (README, "Why the defaults are what they are").
  s.Q = {Vec3(125, 40, 45), Vec3(80, 30, 10), Vec2(10, 10), Vec2(180, 10)};
  s.P_N = s.Q;
  s.R = Vec4(1, 2, 1, 0.2);
  s.u_min = Vec4(-3.5, -3.5, -1.75, 5.0);
  s.u_max = Vec4(3.5, 3.5, 1.75, 12.0);
  s.reference = Reference::kHoverPoint;
  return s;
}

ImpcSettings ImpcSettings::paper_avoid() {
  ImpcSettings s;
  s.dt = 0.02;
  s.horizon = 4;
  s.max_iterations = 3;
  // r = (heading 15, tilt 40): the paper's (40, 15) read in the e3 chart of a pair in front of the
  // camera, as every avoidance setting of rvs was tuned with; the hover weights are read the other
  // way (paper_hover). One reading for both tasks is the paper preset's open question.
  s.Q = {Vec3(80, 30, 30), Vec3(30, 5, 5), Vec2(10, 10), Vec2(15, 40)};
  s.P_N = s.Q;
  s.R = Vec4(0.6, 0.6, 0.4, 0.1);
  s.u_min = Vec4(-7, -7, -5, 2.0);
  s.u_max = Vec4(7, 7, 5, 16.0);
  s.safe_distance = 2.0;
  s.obstacle_weight = 600.0;
  s.reference = Reference::kRollout;
  // The paper's P_N = Q here: a hover cost-to-go over a 4-step (80 ms) horizon pulls back toward
  // hover harder than the obstacle cost can push; in the 7.4 m/s model test the closest approach
  // fell from 0.47 m to 0.28 m with the LQR terminal.
  s.terminal = Terminal::kWeights;
  return s;
}

std::string ImpcSettings::validate() const {
  std::ostringstream err;
  auto weights_ok = [](const TaskWeights& w) {
    return w.p.allFinite() && w.v.allFinite() && w.g.allFinite() && w.r.allFinite() &&
           (w.p.array() >= 0).all() && (w.v.array() >= 0).all() && (w.g.array() >= 0).all() &&
           (w.r.array() >= 0).all();
  };
  if (!(dt > 0.0) || !std::isfinite(dt)) err << "dt = " << dt << " s: must be a positive time step (e.g. 0.02)";
  else if (horizon < 1) err << "horizon N = " << horizon << ": must be at least 1 (paper: 12 hover, 4 avoid)";
  else if (horizon > 200) err << "horizon N = " << horizon << ": at most 200 steps are supported";
  else if (max_iterations < 1) err << "iterations N_iter = " << max_iterations << ": must be at least 1";
  else if (!(tolerance >= 0.0)) err << "tolerance = " << tolerance << ": must be non-negative";
  else if (line_search_halvings < 0 || line_search_halvings > 30)
    err << "line_search_halvings = " << line_search_halvings << ": from 0 (full steps) to 30";
  else if (!weights_ok(Q)) err << "Q: state weights must be finite and non-negative";
  else if (!weights_ok(P_N)) err << "P_N: terminal weights must be finite and non-negative";
  else if (!(lqr_horizon > 0.0 && lqr_horizon <= 1000.0))
    err << "lqr_horizon: the LQR terminal cost's horizon must be in (0, 1000] s (got " << lqr_horizon << ")";
  else if (!R.allFinite() || (R.array() <= 0).any())
    err << "R = (" << R.transpose() << "): input weights must be positive (the QP needs R > 0)";
  else if (!u_min.allFinite() || !u_max.allFinite() || (u_min.array() > u_max.array()).any())
    err << "u_min = (" << u_min.transpose() << ") / u_max = (" << u_max.transpose()
        << "): need finite bounds with u_min <= u_max in every component";
  else if (u_min[3] < 0.0) err << "u_min thrust = " << u_min[3] << " m/s²: a quadrotor cannot pull (need >= 0)";
  else if (!(safe_distance > 0.0)) err << "safe_distance d = " << safe_distance << " m: must be positive";
  else if (!(obstacle_weight >= 0.0)) err << "obstacle_weight Q_obs = " << obstacle_weight << ": must be non-negative";
  else if (!(miss_distance >= 0.0 && miss_weight >= 0.0) || !std::isfinite(miss_distance) || !std::isfinite(miss_weight))
    err << "miss_distance = " << miss_distance << " m, miss_weight = " << miss_weight << ": must be finite and non-negative";
  else if (!(actuation_delay >= 0.0 && actuation_delay <= 0.2))
    err << "actuation_delay = " << actuation_delay << " s: must be in [0, 0.2] s";
  else if (!R_change.allFinite() || (R_change.array() < 0.0).any())
    err << "R_change = (" << R_change.transpose() << "): input-change weights must be finite and non-negative";
  else if (climb_start && reference != Reference::kRollout)
    err << "climb_start: needs reference = rollout (a second start has no meaning around the hover point)";
  else if (!(dive_weight >= 0.0) || !std::isfinite(dive_weight) || !(dive_limit >= 0.0) || !std::isfinite(dive_limit))
    err << "dive_limit = " << dive_limit << " m, dive_weight = " << dive_weight << ": must be finite and non-negative";
  else if (!(dive_brake >= 0.0) || !std::isfinite(dive_brake))
    err << "dive_brake = " << dive_brake << " m/s²: must be finite and non-negative (0: the floor counts positions only)";
  else if (!(tilt_limit > 0.0 && tilt_limit < M_PI) || !(tilt_weight >= 0.0) || !std::isfinite(tilt_weight))
    err << "tilt_limit = " << tilt_limit << " rad, tilt_weight = " << tilt_weight
        << ": need 0 < tilt_limit < pi and a finite, non-negative weight";
  else if (!step_damping.allFinite() || (step_damping.array() < 0.0).any())
    err << "step_damping = (" << step_damping.transpose() << "): must be finite and non-negative (0: full steps)";
  return err.str();
}

template <class L>
HoverGoal<L> make_hover_goal(const Vec3& p_h, const Vec3& g0, const Vec3& r0, double gravity, double heading) {
  HoverGoal<L> goal;
  goal.x_h.x.setZero();
  goal.x_h[Part::kP] = p_h;
  goal.x_h[Part::kG] = Vec3(0.0, 0.0, gravity);
  if constexpr (L::has(Part::kR)) {
    const double c_over_g = std::clamp(g0.normalized().dot(r0.normalized()), -1.0, 1.0);  // (3)
    const double s = std::sqrt(std::max(0.0, 1.0 - c_over_g * c_over_g));
    // Vertically stacked targets (s → 0): (21) has no heading to hold, and r_h is the vertical of
    // the level goal attitude. (The observed r0 would not do: taken while the drone is tilted, it is
    // not vertical in the body, and a goal that is level with a tilted r_h breaks constraint (3).)
    goal.x_h[Part::kR] = s < 1e-6 ? Vec3(0.0, 0.0, c_over_g < 0.0 ? -1.0 : 1.0)
                                  : Vec3(s * std::sin(heading), s * std::cos(heading), c_over_g);
  }
  goal.u_h = Vec4(0.0, 0.0, 0.0, gravity);
  return goal;
}

template <class L>
Impc<L>::Impc(const ImpcSettings& settings, const HoverGoal<L>& goal)
    : settings_(settings), goal_(goal), qp_(kM * std::max(settings.horizon, 1)) {
  const std::string error = settings_.validate();
  if (!error.empty()) throw std::invalid_argument("iMPC settings: " + error);
  const int N = settings_.horizon;
  set_weights();
  u_.assign(N, goal_.u_h);
  u_backup_.assign(N, goal_.u_h);
  u_other_.assign(N, goal_.u_h);
  x_bar_.resize(N + 1);
  stages_.resize(N);
  if constexpr (kDroneDim < kN) drone_stages_.resize(N);
  H_.setZero(kM * N, kM * N);
  h_.setZero(kM * N);
  lower_.setZero(kM * N);
  upper_.setZero(kM * N);
  du_.setZero(kM * N);
}

template <class L>
void Impc<L>::set_goal(const HoverGoal<L>& goal) {
  goal_ = goal;
  set_weights();
}

template <class L>
void Impc<L>::set_weights() {
  goal_height_ = goal_.x_h[Part::kG].normalized().dot(goal_.x_h[Part::kP]);
  q_ = stage_weights(settings_.Q);
  terminal_ = settings_.terminal == ImpcSettings::Terminal::kLqr ? lqr_cost_to_go() : stage_weights(settings_.P_N);
}

Mat2 direction_weight(const Vec3& r_h, const Vec3& g_h, const Vec2& heading_tilt) {
  const Vec3 r = r_h.normalized();
  const Vec3 up = g_h.normalized();
  const Vec3 across = up - up.dot(r) * r;  // the heading axis: gravity's part across r_h
  if (across.norm() < 1e-6) return Mat2::Identity() * heading_tilt[1];
  const Vec3 heading_axis = across.normalized();
  const Vec3 tilt_axis = r.cross(heading_axis);
  // The chart's columns are an orthonormal basis of the tangent plane at r_h, so T is a rotation
  // from chart coordinates to (heading, tilt) ones and Tᵀ diag(w) T is the same cost in the chart.
  const Mat32 B = s2::basis(r);
  Mat2 T;
  T.row(0) = heading_axis.transpose() * B;
  T.row(1) = tilt_axis.transpose() * B;
  return T.transpose() * heading_tilt.asDiagonal() * T;
}

template <class L>
typename Impc<L>::MatX Impc<L>::stage_weights(const TaskWeights& w) const {
  MatX W = MatX::Zero();
  for (Part p : L::kOrder) {
    const int t = L::tangent(p);
    switch (p) {
      case Part::kP: W.template block<3, 3>(t, t).diagonal() = w.p; break;
      case Part::kV: W.template block<3, 3>(t, t).diagonal() = w.v; break;
      case Part::kG: W.template block<2, 2>(t, t).diagonal() = w.g; break;  // chart at e3: (roll, pitch)
      case Part::kR: W.template block<2, 2>(t, t) = direction_weight(goal_.x_h[Part::kR], goal_.x_h[Part::kG], w.r); break;
      default: break;  // obstacle parts: no state weight (Sec. III-E)
    }
  }
  return W;
}

template <class L>
typename Impc<L>::MatX Impc<L>::lqr_cost_to_go() const {
  // The LQR cost-to-go over lqr_horizon of the model linearised at (x_h, u_h) (control/riccati.hpp).
  // The obstacle parts carry no weight and do not act on the drone's own states, so their rows and
  // columns of P are zero: the recursion runs on the drone's states alone.
  MatX A;
  typename Model::MatIn F_in;
  Model::step_jacobians(goal_.x_h, body_input_from_command(goal_.u_h), settings_.dt, &A, &F_in);
  const MatU B = Model::command_jacobian(F_in);

  constexpr int kObstacleDim = (L::has(Part::kPObs) ? 3 : 0) + (L::has(Part::kVObs) ? 3 : 0);
  constexpr int kD = kN - kObstacleDim;
  std::array<int, kD> drone{};
  int n = 0;
  for (Part p : L::kOrder) {
    if (p == Part::kPObs || p == Part::kVObs) continue;
    for (int i = 0; i < tangent_size(p); ++i) drone[n++] = L::tangent(p) + i;
  }
  Eigen::Matrix<double, kD, kD> A_d, Q_d;
  Eigen::Matrix<double, kD, kM> B_d;
  for (int r = 0; r < kD; ++r) {
    B_d.row(r) = B.row(drone[r]);
    for (int c = 0; c < kD; ++c) {
      A_d(r, c) = A(drone[r], drone[c]);
      Q_d(r, c) = q_(drone[r], drone[c]);
    }
  }
  const long steps = std::lround(settings_.lqr_horizon / settings_.dt);
  const Eigen::Matrix<double, kD, kD> P_d =
      finite_horizon_cost_to_go<kD, kM>(A_d, B_d, Q_d, Eigen::Matrix4d(settings_.R.asDiagonal()), steps);
  MatX P = MatX::Zero();
  for (int r = 0; r < kD; ++r)
    for (int c = 0; c < kD; ++c) P(drone[r], drone[c]) = P_d(r, c);
  return P;
}

template <class L>
void Impc<L>::roll_out(const State& x0) {
  x_bar_[0] = x0;
  for (int k = 0; k < settings_.horizon; ++k) {
    x_bar_[k + 1] = Model::step(x_bar_[k], body_input_from_command(u_[k]), settings_.dt);
  }
}

template <class L>
void Impc<L>::linearise_and_condense(const Tangent& dx0) {
  const int N = settings_.horizon;
  for (int k = 0; k < N; ++k) {
    typename Model::MatIn F_in;
    Model::step_jacobians(x_bar_[k], body_input_from_command(u_[k]), settings_.dt, &stages_.A[k], &F_in);
    stages_.B[k] = Model::command_jacobian(F_in);
  }
  std::vector<MatX>& M = stages_.M;
  std::vector<Tangent>& m = stages_.q;
  bool ball_outside_cost = true;
  const int k_miss = miss_stage();

  // Gauss–Newton stage costs on δx_k (Eq. (18)): e ≈ e0 + E δx. E = ∂e/∂δx is block-diagonal
  // (identity on vectors, the 2×2 chart change on spheres; see boxminus_jacobian), so Eᵀ W E and
  // Eᵀ w are formed block by block.
  for (int k = 1; k <= N; ++k) {
    const Tangent e0 = x_bar_[k].boxminus(goal_.x_h);
    if (k == N) {
      std::array<Mat2, L::kParts> Es;  // the sphere parts' blocks of E
      MatX PE = terminal_;             // terminal_ E: the sphere columns mix
      for (int i = 0; i < L::kParts; ++i) {
        const Part p = L::kOrder[i];
        if (geometry_of(p) != Geometry::kSphere) continue;
        const int t = L::tangent(p);
        Es[i] = s2::boxminus_jacobian(x_bar_[k][p], goal_.x_h[p]);
        PE.template middleCols<2>(t) = (terminal_.template middleCols<2>(t) * Es[i]).eval();
      }
      M[k] = PE;  // Eᵀ (terminal_ E): the sphere rows mix
      m[k].noalias() = terminal_ * e0;
      for (int i = 0; i < L::kParts; ++i) {
        const Part p = L::kOrder[i];
        if (geometry_of(p) != Geometry::kSphere) continue;
        const int t = L::tangent(p);
        M[k].template middleRows<2>(t) = (Es[i].transpose() * PE.template middleRows<2>(t)).eval();
        m[k].template segment<2>(t) = (Es[i].transpose() * m[k].template segment<2>(t)).eval();
      }
    } else {
      // Q is block-diagonal, diagonal on the vector parts: part by part, W_s -> E_sᵀ W_s E_s on
      // the spheres (a dense Q e0 and a copy of Q per stage cost a quarter of a hover solve).
      M[k].setZero();
      for (Part p : L::kOrder) {
        const int t = L::tangent(p);
        if (geometry_of(p) == Geometry::kSphere) {
          const Mat2 Es = s2::boxminus_jacobian(x_bar_[k][p], goal_.x_h[p]);
          const Mat2 W = q_.template block<2, 2>(t, t);
          M[k].template block<2, 2>(t, t).noalias() = Es.transpose() * W * Es;
          m[k].template segment<2>(t).noalias() = Es.transpose() * (W * e0.template segment<2>(t));
        } else {
          const Vec3 w = q_.template block<3, 3>(t, t).diagonal();
          M[k].template block<3, 3>(t, t).diagonal() = w;
          m[k].template segment<3>(t) = w.cwiseProduct(e0.template segment<3>(t));
        }
      }
    }
    if (settings_.dive_weight > 0.0) {
      // r = ĝ_hᵀ p_h − ĝᵀ p + s (ĝᵀv)² / 2 − dive_limit, s = 1/dive_brake while the drone falls (ĝᵀv > 0),
      // else 0; active when positive. ∂r/∂δp = −ĝᵀ, ∂r/∂δv = s (ĝᵀv) ĝᵀ, and through the gravity
      // direction ∂r/∂g = (s (ĝᵀv) v − p)ᵀ (I − ĝĝᵀ) / ‖g‖ (a tilt turns the target and the velocity
      // in the body).
      const double below = descent_below_limit(x_bar_[k]);
      if (below > 0.0) {
        const Vec3 g = x_bar_[k][Part::kG];
        const Vec3 down = g.normalized();
        const Vec3 p = x_bar_[k][Part::kP];
        const Vec3 v = x_bar_[k][Part::kV];
        const double braking = settings_.dive_brake > 0.0 ? std::max(down.dot(v), 0.0) / settings_.dive_brake : 0.0;
        Tangent J = Tangent::Zero();
        J.template segment<3>(L::tangent(Part::kP)) = -down;
        J.template segment<3>(L::tangent(Part::kV)) = braking * down;
        J.template segment<2>(L::tangent(Part::kG)) = gravity_direction_gradient(g, braking * v - p);
        add_squared_residual(settings_.dive_weight, below, J, &M[k], &m[k]);
      }
    }
    if (settings_.tilt_weight > 0.0) {
      // r = cos(tilt_limit) − ĝ_z, active when positive; ∂r/∂g = −e3ᵀ (I − ĝĝᵀ) / ‖g‖.
      const double over = tilt_above_limit(x_bar_[k]);
      if (over > 0.0) {
        Tangent J = Tangent::Zero();
        J.template segment<2>(L::tangent(Part::kG)) = gravity_direction_gradient(x_bar_[k][Part::kG], -Vec3::UnitZ());
        add_squared_residual(settings_.tilt_weight, over, J, &M[k], &m[k]);
      }
    }
    if constexpr (L::has(Part::kPObs)) {
      // (23): r = d² - ‖p_obs‖², active when positive; ∂r/∂δp_obs = -2 p̄_obsᵀ.
      const int t = L::tangent(Part::kPObs);
      const Vec3 p_obs = x_bar_[k][Part::kPObs];
      const double d = settings_.safe_distance;
      const double violation = d * d - p_obs.squaredNorm();
      if (violation > 0.0) {
        ball_outside_cost = false;
        const Vec3 j = -2.0 * p_obs;
        M[k].template block<3, 3>(t, t).noalias() += settings_.obstacle_weight * j * j.transpose();
        m[k].template segment<3>(t) += settings_.obstacle_weight * violation * j;
      }
      if (k == k_miss) {
        const PredictedMiss miss = miss_from(x_bar_[k]);
        ball_outside_cost = ball_outside_cost && !miss.active;
        add_miss_cost(miss, x_bar_[k][Part::kG], &M[k], &m[k]);
      }
    }
  }
  stages_.c[0] = dx0;
  if (kDroneDim < kN && ball_outside_cost) {
    condense_drone_states();
  } else {
    condensing::condense(N, stages_, H_, h_);
  }
  for (int j = 0; j < N; ++j) h_.template segment<kM>(kM * j) += settings_.R.cwiseProduct(u_[j] - goal_.u_h);
  for (int i = 0; i < N; ++i) H_.template block<kM, kM>(kM * i, kM * i).diagonal() += settings_.R;
  if (!settings_.R_change.isZero()) add_input_change_cost();
  // Levenberg–Marquardt: on H only, so the step shrinks but its fixed point (h = 0) stays.
  if (!settings_.step_damping.isZero()) {
    for (int i = 0; i < N; ++i) H_.template block<kM, kM>(kM * i, kM * i).diagonal() += settings_.step_damping;
  }
}

// The ball's states reach neither the drone's dynamics nor, while it is in no stage's cost, the cost:
// their rows and columns of every Λ_k and λ_k are zero, and condensing the drone's states alone
// (in ascending order, so that every sum meets its terms in the same order) gives the same H and h
// (control/condensing.hpp) for about a third of the arithmetic.
template <class L>
void Impc<L>::condense_drone_states() {
  if constexpr (kDroneDim < kN) {
    condensing::restrict_to(settings_.horizon, stages_, drone_coordinates(), drone_stages_);
    condensing::condense(settings_.horizon, drone_stages_, H_, h_);
  }
}

// u ← clamp(u + α δu), rolled out. With the line search, α = 1, ½, ¼, … until the nonlinear cost
// (13) + (23) falls: a Gauss–Newton step taken far from its linearisation (a dodge, the targets
// out of view, metres from the goal) can overshoot, and full steps then chatter between the input
// bounds from one solve to the next. Returns false, with the plan restored, when no α lowers it.
// Not on a first iteration linearised at the hover point (Sec. III-D): there is no roll-out to
// compare with, and N_iter = 1 there is a real-time iteration by design.
template <class L>
bool Impc<L>::take_step(const State& x_init, int iteration, double* step_norm) {
  const int N = settings_.horizon;
  auto clamp = [&](const Vec4& u) { return Vec4(u.cwiseMax(settings_.u_min).cwiseMin(settings_.u_max)); };
  const bool search = settings_.line_search_halvings > 0 &&
                      (iteration > 0 || settings_.reference == ImpcSettings::Reference::kRollout);
  // x̄ is the roll-out of ū here. Near the optimum a step changes the cost by less than its
  // rounding, so "lower" allows that much.
  const double cost_before = search ? nonlinear_cost() : 0.0;
  const double accept_below = cost_before + 1e-10 * std::abs(cost_before);
  for (int k = 0; k < N; ++k) u_backup_[k] = u_[k];
  double alpha = 1.0;
  for (int halving = 0;; ++halving) {
    double step = 0.0;
    for (int k = 0; k < N; ++k) {
      const Vec4 duk = alpha * du_.template segment<kM>(kM * k);
      u_[k] = clamp(u_backup_[k] + duk);
      step = std::max(step, duk.norm());
    }
    roll_out(x_init);
    *step_norm = step;
    if (!search || nonlinear_cost() <= accept_below) return true;
    if (halving == settings_.line_search_halvings) break;
    alpha *= 0.5;
  }
  for (int k = 0; k < N; ++k) u_[k] = u_backup_[k];
  roll_out(x_init);
  *step_norm = 0.0;
  return false;
}

// The Gauss–Newton iterations from the plan in u_ (the warm start, or another start).
template <class L>
ImpcResult Impc<L>::iterate(const State& x_init) {
  ImpcResult result;
  const int N = settings_.horizon;
  Tangent dx0 = Tangent::Zero();
  if (settings_.reference == ImpcSettings::Reference::kHoverPoint) {
    // Sec. III-D: linearise around (x_h, u_h); the warm start only seeds the QP.
    for (int k = 0; k < N; ++k) du_.template segment<kM>(kM * k) = u_[k] - goal_.u_h;
    for (auto& u : u_) u = goal_.u_h;
    for (auto& x : x_bar_) x = goal_.x_h;
    dx0 = x_init.boxminus(goal_.x_h);
  } else {
    du_.setZero();
    roll_out(x_init);
  }

  result.status = ImpcStatus::kNotConverged;
  for (int it = 0; it < settings_.max_iterations; ++it) {
    linearise_and_condense(dx0);
    for (int k = 0; k < N; ++k) {
      lower_.template segment<kM>(kM * k) = settings_.u_min - u_[k];
      upper_.template segment<kM>(kM * k) = settings_.u_max - u_[k];
    }
    const BoxQpResult qp = qp_.solve(H_, h_, lower_, upper_, du_, settings_.qp);
    result.qp_iterations += qp.iterations;
    result.iterations = it + 1;
    if (qp.status != BoxQpStatus::kConverged && qp.status != BoxQpStatus::kMaxIterations) {
      result.status = ImpcStatus::kQpFailed;
      break;
    }
    result.active_bounds = qp.active_bounds;
    const bool improved = take_step(x_init, it, &result.last_step_norm);
    dx0.setZero();
    du_.setZero();
    if (!improved) break;  // no step along δu lowers the cost: keep the plan, stop iterating
    if (result.last_step_norm < settings_.tolerance) {
      result.status = ImpcStatus::kOk;
      break;
    }
  }
  if (result.status == ImpcStatus::kQpFailed) roll_out(x_init);
  return result;
}

// ImpcSettings::climb_start: a ball whose path from the estimate passes within d_miss.
template <class L>
bool Impc<L>::climb_start_applies(const State& x_init) const {
  if constexpr (!L::has(Part::kPObs)) {
    return false;
  } else {
    return settings_.climb_start && settings_.miss_distance > 0.0 && miss_from(x_init).active;
  }
}

template <class L>
ImpcResult Impc<L>::solve(const State& x_init) {
  ImpcResult result;
  const int N = settings_.horizon;
  auto clamp = [&](const Vec4& u) { return Vec4(u.cwiseMax(settings_.u_min).cwiseMin(settings_.u_max)); };
  if (!x_init.all_finite()) {
    result.status = ImpcStatus::kRejectedNonFinite;
    result.command = clamp(goal_.u_h);
    return result;
  }

  // Warm start: the previous plan shifted by one step (the last input repeated).
  if (has_warm_start_) {
    for (int k = 0; k + 1 < N; ++k) u_[k] = u_[k + 1];
  } else {
    for (auto& u : u_) u = goal_.u_h;
  }
  for (auto& u : u_) u = clamp(u);

  result = iterate(x_init);
  double cost = -1.0;  // the flown plan's nonlinear cost, once it is known
  if (climb_start_applies(x_init)) {
    const double cost_warm = nonlinear_cost();
    std::swap(u_, u_other_);
    for (auto& u : u_) u = clamp(Vec4(0.0, 0.0, 0.0, settings_.u_max[3]));
    const ImpcResult climb = iterate(x_init);
    const double cost_climb = nonlinear_cost();
    if (climb.status != ImpcStatus::kQpFailed && cost_climb < cost_warm) {
      result = climb;
      cost = cost_climb;
    } else {
      std::swap(u_, u_other_);
      roll_out(x_init);
      cost = cost_warm;
    }
  }
  if (settings_.max_iterations == 1 && result.status == ImpcStatus::kNotConverged) {
    result.status = ImpcStatus::kOk;  // N_iter = 1 is a real-time iteration by design, not a failure
  }
  // The MPC never returns NaN: a finite but absurd x_init (a diverged filter's) can overflow the
  // roll-out, and NaN would then spread through the warm start into every later solve.
  bool finite = true;
  for (const Vec4& u : u_) finite = finite && u.allFinite();
  if (!finite) {
    has_warm_start_ = false;
    result.status = ImpcStatus::kNumericalFailure;
    result.command = clamp(goal_.u_h);
    result.cost = 0.0;
    return result;
  }
  result.command = u_[0];
  result.cost = cost >= 0.0 ? cost : nonlinear_cost();
  has_warm_start_ = true;
  last_command_ = u_[0];
  return result;
}

template class Impc<HoverOneTargetLayout>;
template class Impc<HoverTwoTargetsLayout>;
template class Impc<AvoidLayout>;
template HoverGoal<HoverOneTargetLayout> make_hover_goal(const Vec3&, const Vec3&, const Vec3&, double, double);
template HoverGoal<HoverTwoTargetsLayout> make_hover_goal(const Vec3&, const Vec3&, const Vec3&, double, double);
template HoverGoal<AvoidLayout> make_hover_goal(const Vec3&, const Vec3&, const Vec3&, double, double);

}  // namespace rvs
