// The onboard I/O: the only door between the simulator (engine/) and the onboard
// stack (src/). Everything crossing it is a plain value with a timestamp, in the body frame B (FRD)
// or the camera frame C (OpenCV optical), SI units.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>

namespace rvs {

/// One IMU sample: what the flight computer's IMU driver delivers (400 Hz by default).
struct ImuSample {
  double t = 0.0;                          ///< sample time (s)
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();   ///< body rate ω_m (rad/s, B)
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();  ///< specific force a_m (m/s², B); 0 in free fall
};

/// The onboard stack's output, tracked by the flight controller's body-rate loop.
struct RateThrustCommand {
  double t = 0.0;                                       ///< time the command was computed (s)
  Eigen::Vector3d body_rate = Eigen::Vector3d::Zero();  ///< ω (rad/s, B)
  double thrust_acc = 0.0;                              ///< collective thrust acceleration a_T (m/s²)
};

/// Identities of what perception reports: static targets 0 … kMaxTargets − 1 (0 and 1 are the
/// robocentric model's targets i and j; a four-target layout adds 2 and 3, which the image-moment
/// baseline uses), and the one obstacle (paper Sec. II-B).
constexpr int kMaxTargets = 4;
constexpr int kObstacleId = kMaxTargets;

/// Where a state without a tracked obstacle keeps p_obs (m, B): 100 m ahead, far outside any safe
/// distance, so that the obstacle cost (23) of the iMPC and its gradient vanish.
inline const Eigen::Vector3d kParkedObstacle(100.0, 0.0, 0.0);

/// A target or obstacle seen by perception (or the oracle): its centre in the camera frame.
struct TargetObservation {
  int id = -1;                                          ///< tracked identity (0 … kMaxTargets-1: targets; kObstacleId)
  Eigen::Vector3d camera_p = Eigen::Vector3d::Zero();   ///< position in C (m)
};

/// All observations of one camera frame, stamped with the capture time (not the delivery time).
struct TargetMeasurements {
  static constexpr int kMaxObservations = kMaxTargets + 1;
  double t_capture = 0.0;  ///< s
  int count = 0;
  std::array<TargetObservation, kMaxObservations> observations{};
};

}  // namespace rvs
