// What a script's action becomes: a command, numbered as an event and checked when it is asked for
// (so an impossible one fails at the script's line), applied to the world by the events stage.
// SimulationControl's implementation (script_control.hpp) only ever creates these; nothing the
// script can reach touches the world.
#pragma once

#include <Eigen/Core>
#include <string>
#include <variant>

#include "engine/sensors/depth_noise.hpp"
#include "engine/world/physics_world.hpp"

namespace rvs::engine {

/// A ball leaves the hand: its launch point and velocity already resolved (aimed).
struct ThrowCommand {
  BallSpec ball;
};
/// A force on the drone (a push, or a wind in the world frame).
struct ForceCommand {
  ForceDisturbance force;
};
struct TorqueCommand {
  TorqueDisturbance torque;
};
/// Δω (rad/s, B) added to the body rate: the paper's sudden rotation.
struct SpinCommand {
  Eigen::Vector3d body_delta_omega = Eigen::Vector3d::Zero();
};
/// Target `index` (0-based; -1: all) hidden from the camera until t_end (s).
struct DropoutCommand {
  int index = -1;
  double t_end = 0.0;
};
/// The IMU driver repeats its last sample until t_end (s).
struct ImuFreezeCommand {
  double t_end = 0.0;
};
/// Frames captured until t_end (s) lose blocks of their depth image.
struct DepthHolesCommand {
  DepthHoles holes;
  double t_end = 0.0;
};

using Command = std::variant<ThrowCommand, ForceCommand, TorqueCommand, SpinCommand, DropoutCommand,
                             ImuFreezeCommand, DepthHolesCommand>;

/// A command with the event it belongs to (1-based, the index the script was given).
struct QueuedCommand {
  int event = 0;
  std::string name;  ///< the script's name for the event, if any
  Command command;
};

}  // namespace rvs::engine
