// Iterated on-manifold EKF for the robocentric states (paper Sec. III-A, Eqs. (6), (7)), in the
// IKFoM error-state form: the mean lives on the manifold, the covariance on its tangent space.
// The filter state is the task state plus IMU biases (b_g, b_a). IMU samples drive the prediction;
// target, direction and obstacle measurements, stamped with their capture time, drive iterated
// updates — a measurement older than the newest IMU sample is applied at its own time and the
// stored IMU samples are replayed on top (camera latency).
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <vector>

#include "interface/onboard_io.hpp"
#include "interface/onboard_settings.hpp"
#include "manifold/state.hpp"
#include "model/robocentric_model.hpp"

namespace rvs {

/// Measurements of one camera frame in the body frame, as the filter consumes them.
struct TaskMeasurement {
  double t_capture = 0.0;  ///< s
  bool has_target = false;
  Vec3 body_p = Vec3::Zero();       ///< target i (m)
  bool has_direction = false;
  Vec3 body_r = Vec3::UnitY();      ///< unit direction from target i to target j
  bool has_obstacle = false;
  Vec3 body_p_obs = Vec3::Zero();   ///< obstacle centre (m)
};

enum class EkfStatus {
  kOk,
  kNotInitialised,       ///< nothing to do until the first measurement (and IMU near rest)
  kRejectedNonFinite,    ///< input contained NaN or Inf; the filter is unchanged
  kRejectedOutOfOrder,   ///< IMU sample older than the filter time
  kRejectedTooOld,       ///< measurement older than the replay history
  kRejectedByGate,       ///< innovation test failed (outlier or diverged filter)
  kNoMeasurement,        ///< the measurement held nothing this filter uses
  kRejectedSingularChart,  ///< an iterate's chart change had a singular or non-finite sphere block
                           ///< (an iterate at the antipode of the prior); the filter is unchanged
};

/// The inverse of a chart-change Jacobian J = ∂(x ⊞ δ ⊟ x_prior)/∂δ: identity on the vector parts,
/// the 2 × 2 inverse on each sphere part. False, with *inverse unspecified, when a sphere block is
/// not finite or is singular (|det| ≤ 1e-12 ‖block‖²): its inverse would be garbage, not a number
/// the update could use.
template <class L, class Mat>
bool invert_chart_change(const Mat& J, Mat* inverse) {
  *inverse = Mat::Identity();
  for (Part p : L::kOrder) {
    if (geometry_of(p) != Geometry::kSphere) continue;
    const int t = L::tangent(p);
    const Eigen::Matrix2d block = J.template block<2, 2>(t, t);
    const double det = block.determinant();
    if (!block.allFinite() || !(std::abs(det) > 1e-12 * std::max(block.squaredNorm(), 1e-300))) return false;
    inverse->template block<2, 2>(t, t) = block.inverse();
  }
  return true;
}
const char* to_string(EkfStatus status);

template <class TaskLayout>
class IteratedEkf {
 public:
  using Layout = typename Append<TaskLayout, Part::kBg, Part::kBa>::type;
  using State = ManifoldState<Layout>;
  using TaskState = ManifoldState<TaskLayout>;
  static constexpr int kN = Layout::kTangentDim;
  using Tangent = typename State::Tangent;
  using Covariance = Eigen::Matrix<double, kN, kN>;
  static constexpr bool kHasDirection = TaskLayout::has(Part::kR);
  static constexpr bool kHasObstacle = TaskLayout::has(Part::kPObs);

  explicit IteratedEkf(const EkfSettings& settings = {});

  /// Feeds one IMU sample (propagates to its time with the previous sample, then holds it).
  /// noise_scale multiplies the IMU noise densities while this sample is in force: a sample the
  /// flight computer replaced (imu_sanity.hpp) is a guess, not a measurement.
  EkfStatus add_imu(const ImuSample& imu, double noise_scale = 1.0);
  /// Forgets the estimate: the next measurement (with the IMU near rest) initialises the filter
  /// again, as at power-up. For a diverged filter (filter_health.hpp). Allocates nothing.
  void reset();
  /// Applies one frame of measurements at its capture time (initialises the filter if needed).
  EkfStatus add_measurement(const TaskMeasurement& z);
  /// The gravity direction (body) the next initialisation starts from instead of the
  /// accelerometer's: in flight the accelerometer measures the thrust, which points along the body
  /// axis at any tilt. For a re-initialisation in flight (flight_computer/level_hold.hpp).
  void set_gravity_prior(const Vec3& down) {
    if (down.allFinite() && down.norm() > 1e-6) {
      gravity_prior_ = down.normalized();
      has_gravity_prior_ = true;
    }
  }

  bool initialised() const { return initialised_; }
  bool obstacle_tracked() const { return obstacle_tracked_; }
  double time() const { return time_; }
  const State& state() const { return state_; }
  const Covariance& covariance() const { return cov_; }
  /// The estimate without biases: the MPC's x_init.
  TaskState task_state() const;
  /// Bias-corrected body rate ω = ω_m - b_g and thrust a_T = ‖a_m - b_a‖ (Sec. III-B).
  Vec3 corrected_body_rate() const;
  double corrected_thrust() const;
  /// Normalised innovation squared of the last update (for consistency checks and telemetry).
  double last_nis() const { return last_nis_; }
  /// Degrees of freedom of that update (the measurement's dimension).
  int last_dof() const { return last_dof_; }
  int last_iterations() const { return last_iterations_; }
  const EkfSettings& settings() const { return settings_; }

 private:
  using Model = RobocentricModel<Layout>;
  static constexpr int kMaxMeas = 3 + (kHasDirection ? 2 : 0) + (kHasObstacle ? 3 : 0);

  struct Snapshot {
    double t = 0.0;
    State state;
    Covariance cov;
    ImuSample held;  // the sample in force from t on
    double held_noise_scale = 1.0;
  };

  bool try_initialise(const TaskMeasurement& z);
  void propagate_to(double t);
  EkfStatus update(const TaskMeasurement& z);
  void init_obstacle(const Vec3& body_p_obs);
  void push_history();

  EkfSettings settings_;
  bool initialised_ = false;
  bool has_imu_ = false;
  bool obstacle_tracked_ = false;
  double last_obstacle_t_ = 0.0;
  double time_ = 0.0;
  State state_;
  Covariance cov_ = Covariance::Identity();
  ImuSample held_;
  double held_noise_scale_ = 1.0;
  Vec3 gravity_prior_ = Vec3::UnitZ();
  bool has_gravity_prior_ = false;
  double last_nis_ = 0.0;
  int last_dof_ = 0;
  int last_iterations_ = 0;

  std::vector<Snapshot> history_;  // ring buffer, allocated once
  int history_head_ = 0;           // index of the newest entry
  int history_size_ = 0;
};

extern template class IteratedEkf<HoverOneTargetLayout>;
extern template class IteratedEkf<HoverTwoTargetsLayout>;
extern template class IteratedEkf<AvoidLayout>;

}  // namespace rvs
