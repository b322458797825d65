// Ball-versus-drone collision monitoring with FCL: clearance every physics step, a continuous sweep
// between steps so fast balls cannot tunnel, the run's minimum clearance and every contact event.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <limits>
#include <memory>
#include <vector>

#include "engine/geometry/triangle_mesh.hpp"

namespace rvs::engine {

/// Identifies a ball for as long as it is registered (the world's ball index or handle).
using BallId = int;

/// Tuning of CollisionChecker; the defaults suit a ~0.3 m quadrotor and tennis balls at 1 kHz.
struct CollisionCheckerConfig {
  /// m: a ball whose clearance is provably above this (bounding-sphere bound) gets that bound
  /// instead of an exact FCL query. Nothing can touch from that far within one step.
  double exact_distance_range = 1.0;
  /// m: the sweep's time-of-impact search stops when the gap is this small.
  double time_of_impact_tolerance = 1e-7;
  /// Iterations of the time-of-impact search; a grazing sweep that runs out reports the time
  /// reached so far, which is still inside the step (the event time is then early by < 1 step).
  int time_of_impact_max_iterations = 64;
  /// Contact events reserved up front so that recording does not allocate in a normal run.
  std::size_t event_capacity = 1024;
  /// Balls reserved up front (registering more reallocates, which is fine between steps).
  std::size_t ball_capacity = 16;
};

/// One ball's centre at the previous and at the current physics step, world frame (NED), metres.
struct BallMotion {
  BallId id = 0;
  Eigen::Vector3d world_p_prev = Eigen::Vector3d::Zero();
  Eigen::Vector3d world_p = Eigen::Vector3d::Zero();
};

/// The beginning of a contact episode between one ball and the drone.
struct ContactEvent {
  double t = 0.0;                                     ///< s, first touch (inside the step's interval)
  BallId ball_id = 0;
  Eigen::Vector3d world_p_contact = Eigen::Vector3d::Zero();  ///< m, on the drone's surface, world
  double penetration = 0.0;  ///< m, overlap when recorded: 0 for a first touch found by the sweep
  bool between_steps = false;  ///< true when only the sweep saw it (no overlap at the step instant)
};

/// What is known about one registered ball. Clearance: surface-to-surface distance in metres,
/// negative while overlapping (minus the penetration depth).
struct BallClearance {
  BallId id = 0;
  double radius = 0.0;  ///< m
  double clearance = std::numeric_limits<double>::infinity();  ///< m, at the latest step instant
  bool clearance_is_lower_bound = false;  ///< true when the ball was too far for an exact query
  /// m, minimum since registration, including the motion between step instants (the sweep). It is
  /// conservative by at most the chord error of a rotating drone (micrometres at 1 kHz). Within a
  /// step whose path crosses the surface, the depth between instants is not resolved: 0 is kept.
  double min_clearance = std::numeric_limits<double>::infinity();
  bool min_clearance_is_lower_bound = false;
  double t_min_clearance = 0.0;  ///< s, end of the step whose interval held the minimum
  bool in_contact = false;       ///< the latest step's interval contained a contact
  std::size_t contact_count = 0;  ///< contact episodes so far
};

/// Checks the drone's triangle mesh against spheres (balls) once per physics step.
///
/// The mesh is a surface (FCL's BVH is a triangle soup): a ball wholly inside a closed part without
/// touching its faces is not seen, and penetration is measured to the nearest face. A ball can only
/// get there by crossing the surface, which the sweep reports as a contact.
/// Not thread-safe: queries reuse FCL traversal state held by the checker (one checker per world).
class CollisionChecker {
 public:
  /// Builds the BVH once from all parts of `drone` (model frame = body FRD). Throws
  /// std::invalid_argument for a model without usable triangles or with bad indices.
  explicit CollisionChecker(const Model& drone, const CollisionCheckerConfig& config = {});
  ~CollisionChecker();
  CollisionChecker(CollisionChecker&&) noexcept;
  CollisionChecker& operator=(CollisionChecker&&) noexcept;
  CollisionChecker(const CollisionChecker&) = delete;
  CollisionChecker& operator=(const CollisionChecker&) = delete;

  /// Registers a ball of `radius` metres. Throws std::invalid_argument for a duplicate id or a
  /// radius that is not finite and positive.
  void add_ball(BallId id, double radius);
  /// Forgets a ball: it is no longer checked and its BallClearance goes; its past events stay.
  /// Returns false when no such ball was registered.
  bool remove_ball(BallId id);
  bool has_ball(BallId id) const;

  /// Checks every ball in `balls` over the interval [t_prev, t] (s). Poses are world_T_body at the
  /// two step instants; in between, the drone is taken to move with constant linear and angular
  /// velocity and each ball in a straight line. Balls registered but not listed are not checked.
  /// Throws std::out_of_range for an unregistered id and std::invalid_argument if t < t_prev.
  void step(double t_prev, double t, const Eigen::Isometry3d& world_T_body_prev,
            const Eigen::Isometry3d& world_T_body, const std::vector<BallMotion>& balls);

  /// Contact episodes in the order they began.
  const std::vector<ContactEvent>& events() const { return events_; }
  /// Registered balls, in registration order.
  const std::vector<BallClearance>& balls() const { return balls_; }
  /// One registered ball; throws std::out_of_range for an unknown id.
  const BallClearance& ball(BallId id) const;

  /// m, smallest clearance of any ball since construction (+inf before any ball was checked).
  double min_clearance() const { return min_clearance_; }
  bool min_clearance_is_lower_bound() const { return min_clearance_is_lower_bound_; }
  double t_min_clearance() const { return t_min_clearance_; }
  BallId min_clearance_ball() const { return min_clearance_ball_; }

  /// Sphere around all mesh vertices, body frame (m); clearances beyond it are bounds from it.
  const Eigen::Vector3d& body_p_bounding_centre() const { return body_p_bounding_centre_; }
  double bounding_radius() const { return bounding_radius_; }
  std::size_t triangle_count() const { return triangle_count_; }

 private:
  struct Fcl;        // FCL objects, kept out of this header
  struct BallCache;  // per-ball state of the previous step (parallel to balls_)

  std::size_t index_of(BallId id) const;  // balls_.size() when absent
  // Distance from a body-frame point to the mesh surface (m) and the nearest surface point.
  double point_distance(const Eigen::Vector3d& body_p, Eigen::Vector3d* body_p_nearest);
  // Distance from the body-frame segment [a, b] to the mesh surface; negative when it crosses it.
  double segment_distance(const Eigen::Vector3d& body_a, const Eigen::Vector3d& body_b);
  void check_ball(std::size_t index, const BallMotion& motion, double t_prev, double t,
                  const Eigen::Isometry3d& world_T_body_prev, const Eigen::Isometry3d& world_T_body,
                  double rotation_angle);
  void fold_min(BallClearance& ball, double clearance, bool is_lower_bound, double t);

  CollisionCheckerConfig config_;
  std::unique_ptr<Fcl> fcl_;
  Eigen::Vector3d body_p_bounding_centre_ = Eigen::Vector3d::Zero();
  double bounding_radius_ = 0.0;
  std::size_t triangle_count_ = 0;

  std::vector<BallClearance> balls_;
  std::vector<BallCache> caches_;
  std::vector<ContactEvent> events_;

  double min_clearance_ = std::numeric_limits<double>::infinity();
  bool min_clearance_is_lower_bound_ = false;
  double t_min_clearance_ = 0.0;
  BallId min_clearance_ball_ = 0;
};

}  // namespace rvs::engine
