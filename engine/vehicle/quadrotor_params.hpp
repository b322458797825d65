// The airframe's parameters in one place: a Q250-class quadrotor (X layout, 5" props, Pixhawk 4
// mini, RGB-D camera) with its motors, drag and flight-controller gains. All frames are FRD.
#pragma once

#include <Eigen/Core>
#include <array>

namespace rvs::engine {

/// One motor + propeller: first-order thrust response with saturation.
struct MotorParams {
  double time_constant = 0.03;  ///< τ (s): 63 % of a thrust step after τ
  double max_thrust = 6.2;      ///< N per motor; 4 × 6.2 N / (0.9 kg · g) ≈ 2.8 thrust-to-weight
};

/// Body-rate PID, in angular-acceleration units so the gains do not depend on the inertia:
/// τ = J (Kp e + Ki ∫e − Kd ω̇) + ω × Jω (derivative on the measurement, not the error).
struct RateGains {
  // Roll/pitch: with the 30 ms motor lag, Kp and Kd place the closed loop near ω_n ≈ 34 rad/s,
  // ζ ≈ 0.8 (2 rad/s step: within 10 % after ≈ 0.085 s). Ki is kept low: it is there for trim
  // (CoM offset, asymmetric drag), and a large one leaves a slow tail after every step.
  // Yaw is torque-limited (rotor drag), so its gains matter less than its saturation.
  Eigen::Vector3d kp{35.0, 35.0, 20.0};  ///< 1/s (rad/s² per rad/s of error)
  Eigen::Vector3d ki{6.0, 6.0, 5.0};     ///< 1/s²
  Eigen::Vector3d kd{0.6, 0.6, 0.0};     ///< – (rad/s² per rad/s² of measured ω̇)
  /// Bound on the integral term Ki ∫e (rad/s²): the integrator's share of the authority.
  Eigen::Vector3d integral_limit{20.0, 20.0, 8.0};
  double derivative_cutoff_hz = 60.0;  ///< first-order low-pass on the measured ω̇ (Hz)
};

/// The whole airframe. Motor order follows PX4's quad X: 0 front-right, 1 rear-left, 2 front-left,
/// 3 rear-right.
struct QuadrotorParams {
  double mass = 0.9;  ///< kg, with battery and camera
  /// kg·m² about the CoM in B. Diagonal: the airframe is close to symmetric about its x–z and y–z
  /// planes; the camera ahead makes pitch a little stiffer than roll.
  Eigen::Matrix3d inertia = Eigen::Vector3d(0.0030, 0.0038, 0.0060).asDiagonal();
  /// Rotor hubs (m, B): 250 mm diagonal → (±0.0884, ±0.0884), prop plane 25 mm above the CoM.
  std::array<Eigen::Vector3d, 4> motor_positions{
      Eigen::Vector3d(0.0884, 0.0884, -0.025), Eigen::Vector3d(-0.0884, -0.0884, -0.025),
      Eigen::Vector3d(0.0884, -0.0884, -0.025), Eigen::Vector3d(-0.0884, 0.0884, -0.025)};
  /// Sign of each rotor's reaction torque about +z_B: a prop turning counter-clockwise seen from
  /// above (0 and 1 in PX4's X) pushes the body clockwise seen from above, i.e. +z_B (down).
  std::array<double, 4> motor_yaw_sign{+1.0, +1.0, -1.0, -1.0};
  MotorParams motor;
  double yaw_moment_coefficient = 0.012;  ///< reaction torque per thrust (N·m/N = m), 5" props
  /// Linear drag −D v_B (N per m/s, per body axis): rotor drag dominates sideways.
  Eigen::Vector3d linear_drag{0.25, 0.25, 0.10};
  RateGains rate;
  /// Std of the noise on the rate the flight controller measures (rad/s per 1 kHz sample); its own
  /// gyro, not the onboard stack's IMU. 0: the controller sees the true rate.
  double controller_gyro_noise = 0.0;

  /// Largest collective thrust acceleration with all motors at max (m/s²); ≈ 27.6 by default.
  double max_thrust_acc() const { return 4.0 * motor.max_thrust / mass; }
};

}  // namespace rvs::engine
