// The iMPC's cost terms beyond the QP's tracking part (see impc.hpp): the nonlinear cost (13) +
// (23) that the line search and the reported cost use, and the two terms rvs adds to the paper's
// cost, each off by default: the input change between steps and the ball's predicted miss.
#include <algorithm>
#include <cmath>

#include "control/impc.hpp"
#include "control/predicted_miss.hpp"
#include "manifold/s2.hpp"

namespace rvs {

template <class L>
double Impc<L>::nonlinear_cost() const {
  const int N = settings_.horizon;
  const int k_miss = miss_stage();
  double cost = 0.0;
  for (int k = 0; k <= N; ++k) {
    const Tangent e = x_bar_[k].boxminus(goal_.x_h);
    cost += e.dot((k == N ? terminal_ : q_) * e);
    if (k < N) {
      const Vec4 du = u_[k] - goal_.u_h;
      cost += du.dot(settings_.R.cwiseProduct(du));
      if (k > 0 || has_warm_start_) {
        const Vec4 change = u_[k] - (k > 0 ? u_[k - 1] : last_command_);
        cost += change.dot(settings_.R_change.cwiseProduct(change));
      }
    }
    if (settings_.dive_weight > 0.0) {
      const double below = descent_below_limit(x_bar_[k]);
      cost += settings_.dive_weight * below * below;
    }
    if (settings_.tilt_weight > 0.0) {
      const double over = tilt_above_limit(x_bar_[k]);
      cost += settings_.tilt_weight * over * over;
    }
    if constexpr (L::has(Part::kPObs)) {
      const double d = settings_.safe_distance;
      const double violation = std::max(d * d - x_bar_[k][Part::kPObs].squaredNorm(), 0.0);
      cost += settings_.obstacle_weight * violation * violation;  // (23)
      if (k == k_miss) {
        const PredictedMiss miss = miss_from(x_bar_[k]);
        cost += settings_.miss_weight * miss.residual * miss.residual;
      }
    }
  }
  return cost;
}

// The descent below the hover point beyond dive_limit. The drone's displacement from its goal
// position, in the world, is R_h p_h − R p (p the target in the body, R the attitude); along gravity
// that is ĝ_hᵀ p_h − ĝᵀ p, with ĝ the gravity direction in the body: the yaw drops out, and a tilt
// that only turns the target in the image is no descent. With dive_brake, the distance the drone
// falls before it stops, braking at dive_brake from its downward speed ĝᵀv, counts as descent.
template <class L>
double Impc<L>::descent_below_limit(const State& x) const {
  const Vec3 down = x[Part::kG].normalized();
  double descent = goal_height_ - down.dot(x[Part::kP]);
  if (settings_.dive_brake > 0.0) {
    const double falling = std::max(down.dot(x[Part::kV]), 0.0);
    descent += falling * falling / (2.0 * settings_.dive_brake);
  }
  return std::max(descent - settings_.dive_limit, 0.0);
}

// How far the tilt is past tilt_limit, in its cosine: the gravity direction in the body is ĝ, and
// cos(tilt) = ĝ_z whatever the yaw.
template <class L>
double Impc<L>::tilt_above_limit(const State& x) const {
  return std::max(std::cos(settings_.tilt_limit) - x[Part::kG].normalized().z(), 0.0);
}

// Σ_k (u_k − u_{k−1})ᵀ S (u_k − u_{k−1}) in δu around ū: block-tridiagonal in H (S on the diagonal
// once per term a step appears in, −S below it) and S (Δ̄_k − Δ̄_{k+1}) in h, Δ̄_k = ū_k − ū_{k−1}.
// u_{−1} is the previous solve's command, fixed; without a warm start there is none, and the
// first step's change is free.
template <class L>
void Impc<L>::add_input_change_cost() {
  const int N = settings_.horizon;
  const Vec4& S = settings_.R_change;
  for (int k = 0; k < N; ++k) {
    const bool has_before = k > 0 || has_warm_start_;
    const bool has_after = k + 1 < N;
    auto diagonal = H_.template block<kM, kM>(kM * k, kM * k).diagonal();
    if (has_before) {
      diagonal += S;
      h_.template segment<kM>(kM * k) += S.cwiseProduct(u_[k] - (k > 0 ? u_[k - 1] : last_command_));
    }
    if (has_after) {
      diagonal += S;
      h_.template segment<kM>(kM * k) -= S.cwiseProduct(u_[k + 1] - u_[k]);
      H_.template block<kM, kM>(kM * (k + 1), kM * k).diagonal() -= S;
    }
  }
}

// The stage the miss is measured from (ImpcSettings::miss_at), 0 when none: stage 0 is the
// estimate, which no cost term of the solve can change.
template <class L>
int Impc<L>::miss_stage() const {
  if constexpr (!L::has(Part::kPObs)) {
    return 0;
  } else {
    const int N = settings_.horizon;
    if (!(settings_.miss_weight > 0.0)) return 0;
    if (settings_.miss_at == ImpcSettings::MissStage::kHorizonEnd) return N;
    // The last state before the ball stops closing in (on the path the miss model measures).
    const bool relative = settings_.miss_model == ImpcSettings::MissModel::kRelative;
    for (int k = 1; k <= N; ++k) {
      const State& x = x_bar_[k];
      const Vec3 closing_velocity = relative ? Vec3(x[Part::kVObs] - x[Part::kV]) : Vec3(x[Part::kVObs]);
      if (!(x[Part::kPObs].dot(closing_velocity) < 0.0)) return k - 1;
    }
    return N;
  }
}

template <class L>
PredictedMiss Impc<L>::miss_from(const State& x) const {
  if constexpr (L::has(Part::kPObs)) {
    constexpr double kMaxTime = 2.0;  // s: a closest approach further ahead is no threat yet
    if (settings_.miss_model == ImpcSettings::MissModel::kBallistic) {
      return ballistic_miss(x[Part::kPObs], x[Part::kVObs], x[Part::kG], settings_.miss_distance, kMaxTime);
    }
    const bool relative = settings_.miss_model == ImpcSettings::MissModel::kRelative;
    return predicted_miss(x[Part::kPObs], x[Part::kVObs], relative ? Vec3(x[Part::kV]) : Vec3::Zero(), x[Part::kG],
                          settings_.miss_distance, kMaxTime);
  }
  return {};
}

// Gauss–Newton on miss_weight r²: J = ∂r/∂δx is nonzero in the p_obs and v_obs blocks, in v's for
// the relative miss model (the position model takes the drone at rest: v is not in it), and in g's
// for the ballistic one (x_g: the gravity of the state linearised about).
template <class L>
void Impc<L>::add_miss_cost(const PredictedMiss& miss, const Vec3& x_g, MatX* M, Tangent* m) const {
  if constexpr (L::has(Part::kPObs)) {
    if (!miss.active) return;
    Tangent J = Tangent::Zero();
    J.template segment<3>(L::tangent(Part::kPObs)) = miss.dr_dp_obs;
    J.template segment<3>(L::tangent(Part::kVObs)) = miss.dr_dv_obs;
    if (settings_.miss_model == ImpcSettings::MissModel::kRelative) J.template segment<3>(L::tangent(Part::kV)) = miss.dr_dv;
    J.template segment<2>(L::tangent(Part::kG)) = (miss.dr_dg.transpose() * s2::boxplus_jacobian(x_g)).transpose();
    add_squared_residual(settings_.miss_weight, miss.residual, J, M, m);
  }
}

#define RVS_IMPC_COST_TERMS(L)                                                      \
  template double Impc<L>::nonlinear_cost() const;                                  \
  template void Impc<L>::add_input_change_cost();                                   \
  template double Impc<L>::descent_below_limit(const State&) const;                 \
  template double Impc<L>::tilt_above_limit(const State&) const;                    \
  template PredictedMiss Impc<L>::miss_from(const State&) const;                \
  template int Impc<L>::miss_stage() const;                                         \
  template void Impc<L>::add_miss_cost(const PredictedMiss&, const Vec3&, MatX*, Tangent*) const;
RVS_IMPC_COST_TERMS(HoverOneTargetLayout)
RVS_IMPC_COST_TERMS(HoverTwoTargetsLayout)
RVS_IMPC_COST_TERMS(AvoidLayout)
#undef RVS_IMPC_COST_TERMS

}  // namespace rvs
