// Iterated on-manifold EKF (see iterated_ekf.hpp). The update solves, by Gauss–Newton on the
// manifold, min ‖(x ⊞ δ) ⊟ x̂‖²_{P⁻¹} + ‖z ⊟ h(x ⊞ δ)‖²_{R⁻¹}: with η = e + Jδ (e = x ⊟ x̂,
// J the chart change of s2::boxminus_jacobian) it is the Kalman update in x̂'s chart with
// H' = H J⁻¹, and the posterior is mapped back to the chart at the final estimate.
#include "estimation/iterated_ekf.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <array>
#include <cmath>

#include "estimation/covariance_step.hpp"

namespace rvs {

const char* to_string(EkfStatus status) {
  switch (status) {
    case EkfStatus::kOk: return "ok";
    case EkfStatus::kNotInitialised: return "not initialised";
    case EkfStatus::kRejectedNonFinite: return "rejected: non-finite input";
    case EkfStatus::kRejectedOutOfOrder: return "rejected: out of order";
    case EkfStatus::kRejectedTooOld: return "rejected: older than the replay history";
    case EkfStatus::kRejectedByGate: return "rejected: innovation gate";
    case EkfStatus::kNoMeasurement: return "no usable measurement";
    case EkfStatus::kRejectedSingularChart: return "rejected: singular chart change";
  }
  return "?";
}

namespace {


// Longest propagation step: Euler on p and v stays accurate well beyond the IMU period, but a gap
// in the IMU stream must not become one long step.
constexpr double kMaxPropagationStep = 0.005;

}  // namespace

template <class TL>
IteratedEkf<TL>::IteratedEkf(const EkfSettings& settings)
    : settings_(settings), history_(static_cast<std::size_t>(std::max(settings.history_length, 2))) {}

template <class TL>
typename IteratedEkf<TL>::TaskState IteratedEkf<TL>::task_state() const {
  TaskState out;
  for (Part p : TL::kOrder) out[p] = state_[p];
  if constexpr (kHasObstacle) {
    if (!obstacle_tracked_) {
      // Park an untracked obstacle far ahead at rest, so the obstacle cost (23) is exactly zero.
      out[Part::kPObs] = kParkedObstacle;
      out[Part::kVObs].setZero();
    }
  }
  return out;
}

template <class TL>
Vec3 IteratedEkf<TL>::corrected_body_rate() const {
  return held_.gyro - state_[Part::kBg];
}

template <class TL>
double IteratedEkf<TL>::corrected_thrust() const {
  return (held_.accel - state_[Part::kBa]).norm();
}

template <class TL>
EkfStatus IteratedEkf<TL>::add_imu(const ImuSample& imu, double noise_scale) {
  if (!std::isfinite(imu.t) || !imu.gyro.allFinite() || !imu.accel.allFinite() || !(noise_scale >= 1.0)) {
    return EkfStatus::kRejectedNonFinite;
  }
  if (has_imu_ && imu.t < time_) return EkfStatus::kRejectedOutOfOrder;
  if (initialised_) propagate_to(imu.t);
  else time_ = imu.t;
  held_ = imu;
  held_noise_scale_ = noise_scale;
  has_imu_ = true;
  if (initialised_) push_history();
  return initialised_ ? EkfStatus::kOk : EkfStatus::kNotInitialised;
}

template <class TL>
void IteratedEkf<TL>::reset() {
  initialised_ = false;
  obstacle_tracked_ = false;
  history_size_ = 0;
  last_nis_ = 0.0;
  last_dof_ = 0;
}

template <class TL>
void IteratedEkf<TL>::propagate_to(double t) {
  ImuNoise q = settings_.imu;
  q.gyro_noise_density *= held_noise_scale_;
  q.accel_noise_density *= held_noise_scale_;
  const int tg = Layout::tangent(Part::kBg);
  const int ta = Layout::tangent(Part::kBa);
  // An untracked obstacle is not estimated: it keeps its state and covariance (no ballistic drift
  // under gravity, no variance growing as (100 t)²) until a measurement initialises it.
  [[maybe_unused]] Eigen::Matrix<double, 6, 1> frozen_obstacle;
  [[maybe_unused]] Eigen::Matrix<double, 6, 6> frozen_obstacle_cov;
  [[maybe_unused]] const bool freeze = kHasObstacle && !obstacle_tracked_;
  if constexpr (kHasObstacle) {
    static_assert(Layout::tangent(Part::kVObs) == Layout::tangent(Part::kPObs) + 3);
    frozen_obstacle << state_[Part::kPObs], state_[Part::kVObs];
    frozen_obstacle_cov = cov_.template block<6, 6>(Layout::tangent(Part::kPObs), Layout::tangent(Part::kPObs));
  }
  double remaining = t - time_;
  while (remaining > 1e-12) {
    const double dt = std::min(remaining, kMaxPropagationStep);
    const BodyInput in{held_.gyro - state_[Part::kBg], held_.accel - state_[Part::kBa]};
    typename Model::MatX F;
    typename Model::MatIn F_in;
    Model::step_second_order_jacobians(state_, in, dt, &F, &F_in);
    // ω = ω_m - b_g and a = a_m - b_a: the biases enter exactly as minus the inputs do (Eq. (6)).
    // (Only the task rows: the bias rows keep their identity blocks.)
    constexpr int kTask = TL::kTangentDim;
    static_assert(Layout::tangent(Part::kBg) == kTask, "biases follow the task parts");
    F.template block<kTask, 3>(0, tg) = -F_in.template topLeftCorner<kTask, 3>();
    F.template block<kTask, 3>(0, ta) = -F_in.template topRightCorner<kTask, 3>();
    state_ = Model::step_second_order(state_, in, dt);

    // Discrete white noise on the held sample has variance σ²/dt; the bias walks σ_b² dt. An
    // untracked ball's block is left out of the step: the drone's states do not depend on it, so
    // the rest comes out the same (covariance_step::propagate); the ball keeps its frozen state and
    // covariance, and its covariance with the rest is zeroed (nonzero on the first frozen step).
    const double gyro_variance = q.gyro_noise_density * q.gyro_noise_density / dt;
    const double accel_variance = q.accel_noise_density * q.accel_noise_density / dt;
    const double gyro_walk = q.gyro_random_walk * q.gyro_random_walk * dt;
    const double accel_walk = q.accel_random_walk * q.accel_random_walk * dt;
    static constexpr auto kAll = covariance_step::all_coordinates<kN>();
    if constexpr (kHasObstacle) {
      if (freeze) {
        constexpr int to = Layout::tangent(Part::kPObs);
        static constexpr auto kWithoutBall = covariance_step::without_ball<kN>(to);
        covariance_step::propagate<kN - 6>(kWithoutBall, F, F_in, gyro_variance, accel_variance, tg, ta, gyro_walk,
                                           accel_walk, &cov_);
        state_[Part::kPObs] = frozen_obstacle.head<3>();
        state_[Part::kVObs] = frozen_obstacle.tail<3>();
        cov_.template middleRows<6>(to).setZero();
        cov_.template middleCols<6>(to).setZero();
        cov_.template block<6, 6>(to, to) = frozen_obstacle_cov;
      } else {
        covariance_step::propagate<kN>(kAll, F, F_in, gyro_variance, accel_variance, tg, ta, gyro_walk, accel_walk, &cov_);
      }
    } else {
      covariance_step::propagate<kN>(kAll, F, F_in, gyro_variance, accel_variance, tg, ta, gyro_walk, accel_walk, &cov_);
    }
    time_ += dt;
    remaining -= dt;
  }
  time_ = t;
  if constexpr (kHasObstacle) {
    if (obstacle_tracked_ && time_ - last_obstacle_t_ > settings_.obstacle_timeout) obstacle_tracked_ = false;
  }
}

template <class TL>
bool IteratedEkf<TL>::try_initialise(const TaskMeasurement& z) {
  if (!has_imu_ || !z.has_target) return false;
  if (kHasDirection && !z.has_direction) return false;
  const double a = held_.accel.norm();
  if (std::abs(a - settings_.gravity) > settings_.rest_accel_tolerance) return false;

  state_.x.setZero();
  state_[Part::kP] = z.body_p;
  state_[Part::kG] = has_gravity_prior_ ? Vec3(gravity_prior_ * settings_.gravity) : Vec3(-held_.accel * (settings_.gravity / a));
  has_gravity_prior_ = false;
  if constexpr (kHasDirection) state_[Part::kR] = z.body_r.normalized();
  cov_.setZero();
  auto set_sigma = [&](Part p, double sigma) {
    const int t = Layout::tangent(p);
    for (int i = 0; i < tangent_size(p); ++i) cov_(t + i, t + i) = sigma * sigma;
  };
  set_sigma(Part::kP, settings_.target_sigma);
  set_sigma(Part::kV, settings_.initial_velocity_sigma);
  set_sigma(Part::kG, settings_.initial_gravity_sigma);
  if constexpr (kHasDirection) set_sigma(Part::kR, settings_.direction_sigma);
  set_sigma(Part::kBg, settings_.initial_gyro_bias_sigma);
  set_sigma(Part::kBa, settings_.initial_accel_bias_sigma);
  if constexpr (kHasObstacle) {
    set_sigma(Part::kPObs, 100.0);
    set_sigma(Part::kVObs, 100.0);
  }
  obstacle_tracked_ = false;
  initialised_ = true;
  history_size_ = 0;
  push_history();
  return true;
}

template <class TL>
void IteratedEkf<TL>::init_obstacle(const Vec3& body_p_obs) {
  if constexpr (kHasObstacle) {
    const int tp = Layout::tangent(Part::kPObs);
    const int tv = Layout::tangent(Part::kVObs);
    state_[Part::kPObs] = body_p_obs;
    state_[Part::kVObs].setZero();
    // Forget any correlation with the old (parked) obstacle.
    cov_.template middleRows<6>(tp).setZero();
    cov_.template middleCols<6>(tp).setZero();
    static_assert(Layout::tangent(Part::kVObs) == Layout::tangent(Part::kPObs) + 3);
    const double sp = settings_.obstacle_sigma, sv = settings_.initial_obstacle_velocity_sigma;
    cov_.template block<3, 3>(tp, tp).diagonal().setConstant(sp * sp);
    cov_.template block<3, 3>(tv, tv).diagonal().setConstant(sv * sv);
    obstacle_tracked_ = true;
  }
}

template <class TL>
void IteratedEkf<TL>::push_history() {
  history_head_ = (history_head_ + 1) % static_cast<int>(history_.size());
  history_size_ = std::min(history_size_ + 1, static_cast<int>(history_.size()));
  Snapshot& s = history_[history_head_];
  s.t = time_;
  s.state = state_;
  s.cov = cov_;
  s.held = held_;
  s.held_noise_scale = held_noise_scale_;
}

template <class TL>
EkfStatus IteratedEkf<TL>::add_measurement(const TaskMeasurement& z) {
  if (!std::isfinite(z.t_capture) || (z.has_target && !z.body_p.allFinite()) ||
      (z.has_direction && (!z.body_r.allFinite() || z.body_r.norm() < 1e-9)) ||
      (z.has_obstacle && !z.body_p_obs.allFinite())) {
    return EkfStatus::kRejectedNonFinite;
  }
  if (!initialised_) return try_initialise(z) ? EkfStatus::kOk : EkfStatus::kNotInitialised;
  if (z.t_capture >= time_) {
    propagate_to(z.t_capture);
    const EkfStatus status = update(z);
    push_history();
    return status;
  }

  // A late measurement: restart from the newest snapshot at or before its capture time, apply it
  // there, then replay the IMU samples that came after.
  const int size = static_cast<int>(history_.size());
  int back = 0;
  while (back < history_size_ && history_[(history_head_ - back + size) % size].t > z.t_capture) ++back;
  if (back == history_size_) return EkfStatus::kRejectedTooOld;
  const double resume_time = time_;
  const int start = (history_head_ - back + size) % size;
  const Snapshot& from = history_[start];
  state_ = from.state;
  cov_ = from.cov;
  time_ = from.t;
  held_ = from.held;
  held_noise_scale_ = from.held_noise_scale;
  propagate_to(z.t_capture);
  const EkfStatus status = update(z);
  for (int k = back - 1; k >= 0; --k) {
    Snapshot& s = history_[(history_head_ - k + size) % size];
    propagate_to(s.t);
    held_ = s.held;
    held_noise_scale_ = s.held_noise_scale;
    s.state = state_;
    s.cov = cov_;
  }
  propagate_to(resume_time);
  return status;
}

template <class TL>
EkfStatus IteratedEkf<TL>::update(const TaskMeasurement& z) {
  using MeasVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxMeas, 1>;
  using MeasJac = Eigen::Matrix<double, Eigen::Dynamic, kN, Eigen::RowMajor, kMaxMeas, kN>;
  using MeasCov = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxMeas, kMaxMeas>;
  using Gain = Eigen::Matrix<double, kN, Eigen::Dynamic, 0, kN, kMaxMeas>;

  bool use_obstacle = false;
  if constexpr (kHasObstacle) {
    if (z.has_obstacle) {
      if (!obstacle_tracked_) init_obstacle(z.body_p_obs);
      use_obstacle = true;
      last_obstacle_t_ = z.t_capture;
    }
  }
  const bool use_target = z.has_target;
  const bool use_direction = kHasDirection && z.has_direction;
  const int m = (use_target ? 3 : 0) + (use_direction ? 2 : 0) + (use_obstacle ? 3 : 0);
  if (m == 0) return EkfStatus::kNoMeasurement;

  MeasCov R = MeasCov::Zero(m, m);
  {
    int row = 0;
    auto fill = [&](bool used, int size, double sigma) {
      if (!used) return;
      R.diagonal().segment(row, size).setConstant(sigma * sigma);
      row += size;
    };
    fill(use_target, 3, settings_.target_sigma);
    fill(use_direction, 2, settings_.direction_sigma);
    fill(use_obstacle, 3, settings_.obstacle_sigma);
  }

  const State prior = state_;
  State x = state_;
  MeasVec r(m);
  MeasJac H(m, kN);
  MeasJac Hp(m, kN);
  Gain K(kN, m);
  Covariance Jinv;
  int iteration = 0;
  for (; iteration < std::max(1, settings_.max_iterations); ++iteration) {
    const Tangent e = x.boxminus(prior);
    if (!invert_chart_change<Layout>(x.boxminus_jacobian(prior), &Jinv)) return EkfStatus::kRejectedSingularChart;
    H.setZero();
    int row = 0;
    if (use_target) {
      r.template segment<3>(row) = z.body_p - x[Part::kP];
      H.template block<3, 3>(row, Layout::tangent(Part::kP)).setIdentity();
      row += 3;
    }
    if constexpr (kHasDirection) {
      if (use_direction) {
        // Residual in the chart at the measurement: 0 = (r ⊞ δ) ⊟ r_m + n_r.
        const Vec3 rm = z.body_r.normalized();
        r.template segment<2>(row) = -s2::boxminus(x[Part::kR], rm);
        H.template block<2, 2>(row, Layout::tangent(Part::kR)) = s2::boxminus_jacobian(x[Part::kR], rm);
        row += 2;
      }
    }
    if constexpr (kHasObstacle) {
      if (use_obstacle) {
        r.template segment<3>(row) = z.body_p_obs - x[Part::kPObs];
        H.template block<3, 3>(row, Layout::tangent(Part::kPObs)).setIdentity();
        row += 3;
      }
    }
    Hp.noalias() = H * Jinv;
    const Gain PHt = cov_ * Hp.transpose();
    MeasCov S = R;
    S.noalias() += Hp * PHt;
    const Eigen::LLT<MeasCov> llt(S);
    if (llt.info() != Eigen::Success) return EkfStatus::kRejectedByGate;
    if (iteration == 0) {
      last_nis_ = r.dot(llt.solve(r));
      last_dof_ = m;
      if (last_nis_ > settings_.innovation_gate) return EkfStatus::kRejectedByGate;
    }
    K = llt.solve(PHt.transpose()).transpose();
    MeasVec innovation = r;
    innovation.noalias() += Hp * e;
    const Tangent delta = Jinv * (K * innovation - e);
    x = x.boxplus(delta);
    if (delta.norm() < settings_.iteration_tolerance) {
      ++iteration;
      break;
    }
  }
  last_iterations_ = iteration;

  // Joseph form in the prior's chart, then into the chart at the new estimate.
  Covariance IKH = Covariance::Identity();
  IKH.noalias() -= K * Hp;
  Covariance post = IKH * cov_ * IKH.transpose();
  post.noalias() += K * R * K.transpose();
  if (!invert_chart_change<Layout>(x.boxminus_jacobian(prior), &Jinv)) return EkfStatus::kRejectedSingularChart;
  cov_ = Jinv * post * Jinv.transpose();
  cov_ = 0.5 * (cov_ + cov_.transpose());
  state_ = x;
  return EkfStatus::kOk;
}

template class IteratedEkf<HoverOneTargetLayout>;
template class IteratedEkf<HoverTwoTargetsLayout>;
template class IteratedEkf<AvoidLayout>;

}  // namespace rvs
