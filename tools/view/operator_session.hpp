// What the operator of `rvs view` does to a run, recorded so that it replays: throws and pushes
// stamped with the 1 kHz tick where they took effect, applied through the same SimulationControl
// as the script's events, and written back as a Lua scenario (`Save as scenario`). No window here:
// the recording and the replay are tested headless.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/sim/simulation.hpp"

namespace rvs::view {

/// One recorded operator action, in the world frame, explicit enough to replay without re-solving.
struct OperatorAction {
  enum class Kind { kThrow, kPush };
  Kind kind = Kind::kThrow;
  std::int64_t tick = 0;  ///< the 1 ms tick at whose start it took effect
  Eigen::Vector3d world_from = Eigen::Vector3d::Zero();      ///< throw: launch point (m, W)
  Eigen::Vector3d world_velocity = Eigen::Vector3d::Zero();  ///< throw: launch velocity (m/s, W)
  Eigen::Vector3d world_force = Eigen::Vector3d::Zero();     ///< push: force (N, W)
  double duration = 0.0;                                     ///< push: s
};

/// A scenario's script with the operator in front of it: on each tick, first the operator's
/// requested actions, then the script's own events. Operator actions go first so that the saved
/// scenario, which lists them before the original script, fires them in the same order within a
/// tick (events of one tick fire in the order they were scheduled).
class OperatorScript final : public engine::ScenarioScript {
 public:
  /// `script` may be null (a scenario without events); it must outlive this.
  explicit OperatorScript(engine::ScenarioScript* script);

  /// Throws a ball at the next tick from world_from, aimed at where the drone is then, at `speed`
  /// (m/s; the default ball, with drag).
  void request_throw(const Eigen::Vector3d& world_from, double speed);
  /// Pushes the drone from the next tick with a world force (N) for `duration` s.
  void request_push(const Eigen::Vector3d& world_force, double duration);

  void on_tick(double t, engine::SimulationControl& sim) override;
  std::vector<std::pair<std::string, double>> parameters() const override;

  /// Every action that took effect, in order.
  const std::vector<OperatorAction>& recorded() const { return recorded_; }
  /// Why the last request could not be carried out (a throw that cannot reach), or empty.
  const std::string& last_rejection() const { return rejection_; }

 private:
  engine::ScenarioScript* script_;
  std::vector<OperatorAction> pending_, recorded_;
  std::string rejection_;
};

/// The saved scenario: a header, the recorded actions as at(t, …) events at their exact ticks,
/// then the original script's text unchanged. `rvs run` on it replays the session.
std::string session_scenario(const std::string& original_text, const std::string& original_path,
                             const std::vector<OperatorAction>& actions);

/// Where a click throws from: the point where the ray (direction need not be unit) leaves a sphere
/// of `radius` around the drone — its far side, so that a click on the drone throws from beyond it,
/// towards the viewer: the chase view looks over the drone's shoulder, and a ball from the near
/// side would come from behind the drone's camera — or, when the ray misses the sphere, the
/// sphere's point nearest the ray. Kept at least 0.1 m above the ground.
Eigen::Vector3d throw_origin(const Eigen::Vector3d& world_eye, const Eigen::Vector3d& world_ray,
                             const Eigen::Vector3d& world_drone, double radius);

/// The push a held key gives: `body_x`, `body_y` in {-1, 0, 1} (forward, right) in the drone's
/// horizontal frame (its yaw only), scaled to `force` N, in the world frame.
Eigen::Vector3d horizontal_push(const Eigen::Isometry3d& world_T_body, int body_x, int body_y, double force);

}  // namespace rvs::view
