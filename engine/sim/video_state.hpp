// What the episode video and the operator window draw each frame: the true scene (drone, targets,
// thrown balls), the onboard status and what perception saw in the onboard image. Filled by the
// game loop; nothing here feeds back into the simulation.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <utility>
#include <vector>

#include "interface/onboard_io.hpp"

namespace rvs::engine {

/// A thrown ball in flight, as the physics has it.
struct VideoBall {
  int id = -1;  ///< the physics' ball id: the same ball keeps it from frame to frame (its trail)
  Eigen::Isometry3d world_T_ball = Eigen::Isometry3d::Identity();
  double radius = 0.0;  ///< m
};

/// One video frame's worth of state, all from the game loop (true poses, onboard status).
struct VideoState {
  double t = 0.0;
  Eigen::Isometry3d world_T_body = Eigen::Isometry3d::Identity();
  std::vector<std::pair<Eigen::Vector3d, double>> targets;  ///< centre (W), radius
  std::vector<VideoBall> balls;
  /// m, true: from the drone's hull to the nearest ball's or target's surface (+inf: none).
  double clearance = 0.0;
  double position_error = 0.0;   ///< m, true
  std::string controller;        ///< e.g. "avoid iMPC N=15"
  bool goal_set = false;           ///< the hover goal is set and a controller flies
  bool obstacle_tracked = false;
  /// Avoid task: the avoidance iMPC flew the last command; false while the hover iMPC flies the
  /// return after a dodge.
  bool avoidance_engaged = false;
  bool approaching_goal = false;   ///< avoid task: the hover iMPC flies to a goal just set
  std::string onboard_mode;        ///< the fault supervisor's mode, e.g. "nominal", "prediction-only"
  double obstacle_distance = 0.0;  ///< m, the estimate ‖p̂_obs‖: ball centre to drone centre
  double safe_distance = 0.0;      ///< m, d of Eq. (23); 0: no avoidance (a hover task)
  bool slow = false;               ///< inside a slow-motion stretch (set by EpisodeVideo)
};

/// A detected ball in the onboard image and what the tracker named it.
struct VideoDetection {
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  double radius_px = 0.0;
  int id = -1;  ///< the tracker's id: 0 … kMaxTargets-1 targets (0, 1: i, j); kObstacleId; -1 not identified
  bool has_depth = false;
};

}  // namespace rvs::engine
