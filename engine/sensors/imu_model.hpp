// The onboard IMU (400 Hz, FRD at the CoM): true rate and specific force plus white noise, bias
// random walks (Kalibr units), a turn-on bias and saturation; and the driver faults:
// spikes (single corrupted samples) and a frozen driver that repeats its last sample.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>

#include "engine/core/random.hpp"
#include "interface/onboard_io.hpp"

namespace rvs::engine {

/// IMU parameters; defaults are a BMI088 / ICM-20602-class MEMS unit as on a Pixhawk 4 mini.
struct ImuSpec {
  double rate_hz = 400.0;  ///< sample rate (Hz)
  double gyro_noise_density = 2.4e-4;   ///< σ_g, rad/s/√Hz (0.014 °/s/√Hz)
  double accel_noise_density = 1.8e-3;  ///< σ_a, m/s²/√Hz (≈ 185 µg/√Hz)
  double gyro_random_walk = 2.0e-5;     ///< σ_bg, rad/s²/√Hz
  double accel_random_walk = 4.0e-4;    ///< σ_ba, m/s³/√Hz
  double gyro_turn_on_bias = 5.0e-3;    ///< std of the bias drawn at power-up (rad/s, per axis)
  double accel_turn_on_bias = 5.0e-2;   ///< std of the bias drawn at power-up (m/s², per axis)
  double gyro_range = 34.906585039886591;  ///< ±2000 °/s (rad/s): a reading clips here
  double accel_range = 235.359600;         ///< ±24 g (m/s², BMI088's widest range): clips here
  // Faults (off by default). Spikes come from their own random stream (set_fault_stream), so
  // turning them on changes no other draw.
  double spike_rate = 0.0;   ///< mean spikes per second; each corrupts one sample (Bernoulli per sample)
  double spike_gyro = 0.0;   ///< rad/s added to a spiking sample's rate, in a random direction
  double spike_accel = 0.0;  ///< m/s² added to a spiking sample's specific force, in a random direction
  Eigen::Vector3d world_gravity{0.0, 0.0, 9.81};  ///< m/s², W (must match the world's)
};

/// The body's true kinematics at one physics step.
struct ImuTruth {
  double t = 0.0;                                                 ///< s
  Eigen::Matrix3d world_R_body = Eigen::Matrix3d::Identity();     ///< attitude
  Eigen::Vector3d world_v = Eigen::Vector3d::Zero();              ///< CoM velocity (m/s, W)
  Eigen::Vector3d body_rate = Eigen::Vector3d::Zero();            ///< ω (rad/s, B)
};

class ImuModel {
 public:
  /// rng: the IMU's own stream (fork it from the run's generator). The turn-on bias is drawn here.
  ImuModel(const ImuSpec& spec, Random rng);

  /// Starts a run at this state: velocity history and the sample clock begin here.
  void reset(const ImuTruth& truth);

  /// Feed every physics step, after the world has stepped. Specific force is taken from the
  /// body's actual change of velocity, f_B = Rᵀ(Δv_W/Δt − g_W), so contacts, drag and pushes show
  /// up; it and the rate are averaged over the steps since the last sample (what an IMU's
  /// decimation filter does). When a sample is due (every 1/rate_hz s, on the first step at or
  /// after its time) fills `out` and returns true. The first call without reset() only resets.
  bool step(const ImuTruth& truth, ImuSample* out);

  /// The fault stream (spike times and directions). Default: a fixed seed.
  void set_fault_stream(Random rng) { fault_rng_ = rng; }
  /// A frozen driver: samples due before t_until repeat the last sample's values (with their own,
  /// advancing timestamps), as when the sensor's data registers stop updating.
  void freeze_until(double t_until) { frozen_until_ = std::max(frozen_until_, t_until); }

  /// What was injected so far (samples).
  int spikes_injected() const { return spikes_; }
  int saturated_samples() const { return saturated_; }  ///< a component clipped at the range
  int frozen_samples() const { return frozen_; }

  const Eigen::Vector3d& gyro_bias() const { return gyro_bias_; }    ///< rad/s, B (truth)
  const Eigen::Vector3d& accel_bias() const { return accel_bias_; }  ///< m/s², B (truth)
  /// Noise-free specific force of the last physics step (m/s², B), for tests and telemetry.
  const Eigen::Vector3d& true_specific_force() const { return step_specific_force_; }
  const ImuSpec& spec() const { return spec_; }

 private:
  Eigen::Vector3d draw(double sigma);
  static Eigen::Vector3d saturate(const Eigen::Vector3d& v, double range);
  void add_spike(ImuSample* out, bool apply);

  ImuSpec spec_;
  Random rng_;
  Eigen::Vector3d gyro_bias_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_bias_ = Eigen::Vector3d::Zero();

  bool started_ = false;
  double t_previous_ = 0.0;
  Eigen::Vector3d world_v_previous_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d step_specific_force_ = Eigen::Vector3d::Zero();

  // Sample clock: sample k is due at t_start_ + k / rate_hz (no accumulated rounding).
  double t_start_ = 0.0;
  long long next_sample_ = 1;
  // Integrals since the last sample.
  double interval_ = 0.0;
  Eigen::Vector3d rate_integral_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d force_integral_ = Eigen::Vector3d::Zero();

  // Faults.
  Random fault_rng_{0x1f2e3d4c5b6a7988ULL};
  double frozen_until_ = -1.0;
  bool has_output_ = false;
  ImuSample last_output_;
  int spikes_ = 0, saturated_ = 0, frozen_ = 0;
};

}  // namespace rvs::engine
