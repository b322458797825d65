// The physical world: a Bullet rigid-body world in NED (z down, gravity +z) with a ground plane, one
// quadrotor body, thrown balls and static hanging targets, stepped at a fixed 1 kHz without substeps.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <vector>

#include "engine/geometry/triangle_mesh.hpp"

// Bullet types stay out of this header: callers see Eigen only.
class btBroadphaseInterface;
class btCollisionDispatcher;
class btCollisionShape;
class btConstraintSolver;
class btDefaultCollisionConfiguration;
class btDiscreteDynamicsWorld;
class btRigidBody;

namespace rvs::engine {

/// Frame in which a disturbance vector is expressed.
enum class Frame { kWorld, kBody };

/// The world as a whole. Restitution and friction of a contact are Bullet's products of the two
/// bodies' coefficients, so the ground's restitution is 1: a ball's restitution is then its
/// coefficient of restitution on the ground.
struct WorldSpec {
  Eigen::Vector3d gravity{0.0, 0.0, 9.81};  ///< m/s², W (NED: down is +z)
  double dt = 1e-3;                         ///< fixed step (s); 1 kHz
  double ground_friction = 0.8;             ///< Coulomb coefficient, –
  double ground_restitution = 1.0;          ///< –
  int solver_iterations = 10;               ///< sequential-impulse iterations per step
  /// Skip the narrowphase of a body against the ground while its broadphase box is clear of it and
  /// their manifolds hold no contact (physics_world.cpp). Bit-identical either way; off only to
  /// show that.
  bool skip_ground_pairs_clear_of_it = true;
};

/// The quadrotor's rigid body. Mass properties come from the airframe parameters (or the asset
/// manifest); the collision hull from the mesh vertices.
struct QuadrotorBodySpec {
  double mass = 0.9;                                             ///< kg
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Identity() * 1e-2;  ///< kg·m², about the CoM, in B
  std::vector<Eigen::Vector3d> hull_points;  ///< m, in B (origin at the CoM); any number, any order
  int max_hull_points = 100;                 ///< the collision hull is reduced to at most this many
  /// When set, the collision shape is one convex hull per part (a Bullet compound) instead of the
  /// hull of all points: the gaps between arms and propellers stay open, as in the mesh that FCL
  /// judges contacts on, so a ball the checker sees pass also passes in the physics.
  std::vector<std::vector<Eigen::Vector3d>> hull_parts;  ///< m, in B
  double collision_margin = 0.004;  ///< m; the hull is shrunk by it first, so the surface stays put
  double friction = 0.6;            ///< –
  double restitution = 0.3;         ///< –
  Eigen::Isometry3d world_T_body = Eigen::Isometry3d::Identity();  ///< initial pose
  Eigen::Vector3d world_v = Eigen::Vector3d::Zero();               ///< initial CoM velocity (m/s, W)
  Eigen::Vector3d body_rate = Eigen::Vector3d::Zero();             ///< initial rate (rad/s, B)
};

/// A dynamic ball (a tennis ball by default).
struct BallSpec {
  double radius = 0.0335;        ///< m
  double mass = 0.057;           ///< kg
  double restitution = 0.75;     ///< –
  double friction = 0.6;         ///< –
  double rolling_friction = 1e-4;  ///< Bullet rolling-friction coefficient (m), so a ball stops
  bool air_drag = true;          ///< apply F = −½ ρ C_d A |v| v each step
  double drag_coefficient = 0.55;  ///< C_d, –
  double air_density = 1.225;      ///< ρ, kg/m³
  Eigen::Vector3d world_p = Eigen::Vector3d::Zero();      ///< initial centre (m, W)
  Eigen::Vector3d world_v = Eigen::Vector3d::Zero();      ///< initial velocity (m/s, W)
  Eigen::Vector3d world_omega = Eigen::Vector3d::Zero();  ///< initial spin (rad/s, W)
};

/// A static target ball hanging from a thin rod (the bracket) above it.
struct TargetSpec {
  Eigen::Vector3d world_p = Eigen::Vector3d::Zero();  ///< centre (m, W)
  double radius = 0.0335;                             ///< m
  double restitution = 0.5;                           ///< –
  double friction = 0.6;                              ///< –
  bool bracket = true;                                ///< add a static vertical rod above the ball
  double bracket_length = 0.3;                        ///< m, from the top of the ball upwards
  double bracket_radius = 0.004;                      ///< m
};

/// A force on the quadrotor held for a duration (a push).
struct ForceDisturbance {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();       ///< N, in `frame`
  Frame frame = Frame::kWorld;                           ///< kBody: turns with the drone
  Eigen::Vector3d body_point = Eigen::Vector3d::Zero();  ///< point of application (m, B, from CoM)
  double duration = 0.0;  ///< s, rounded to whole steps, starting with the next step
};

/// A torque on the quadrotor held for a duration.
struct TorqueDisturbance {
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();  ///< N·m, in `frame`
  Frame frame = Frame::kBody;                        ///< –
  double duration = 0.0;                             ///< s, rounded to whole steps
};

/// Rigid-body state of the quadrotor.
struct QuadrotorState {
  Eigen::Isometry3d world_T_body = Eigen::Isometry3d::Identity();  ///< pose of B (origin at CoM)
  Eigen::Vector3d world_v = Eigen::Vector3d::Zero();      ///< CoM velocity (m/s, W)
  Eigen::Vector3d world_omega = Eigen::Vector3d::Zero();  ///< angular velocity (rad/s, W)
  Eigen::Vector3d body_rate = Eigen::Vector3d::Zero();    ///< angular velocity (rad/s, B)
};

/// State of one dynamic ball.
struct BallState {
  int id = -1;
  double radius = 0.0;                                             ///< m
  Eigen::Isometry3d world_T_ball = Eigen::Isometry3d::Identity();  ///< pose (spin is visible)
  Eigen::Vector3d world_v = Eigen::Vector3d::Zero();               ///< m/s, W
  Eigen::Vector3d world_omega = Eigen::Vector3d::Zero();           ///< rad/s, W
};

/// A static target (never moves; reported so consumers need no second source).
struct TargetState {
  int id = -1;
  Eigen::Vector3d world_p = Eigen::Vector3d::Zero();  ///< centre (m, W)
  double radius = 0.0;                                ///< m
  bool bracket = false;
  double bracket_length = 0.0;  ///< m
  double bracket_radius = 0.0;  ///< m
};

/// Read-only copy of everything that moves, for telemetry, collision checks and rendering.
struct WorldSnapshot {
  double t = 0.0;          ///< s
  std::int64_t step = 0;   ///< physics steps taken
  bool has_quadrotor = false;
  QuadrotorState quadrotor;
  std::vector<BallState> balls;      ///< ascending id
  std::vector<TargetState> targets;  ///< ascending id
};

/// All vertices of a model's parts, as hull points for QuadrotorBodySpec.
std::vector<Eigen::Vector3d> hull_points_from_model(const Model& model);
/// Each part's vertices (for QuadrotorBodySpec::hull_parts).
std::vector<std::vector<Eigen::Vector3d>> hull_parts_from_model(const Model& model);

/// The Bullet world. Not copyable; deterministic: the same calls in the same order give
/// bit-identical states (single thread, ordered containers, no clock).
class PhysicsWorld {
 public:
  explicit PhysicsWorld(const WorldSpec& spec = WorldSpec{});
  ~PhysicsWorld();
  PhysicsWorld(const PhysicsWorld&) = delete;
  PhysicsWorld& operator=(const PhysicsWorld&) = delete;

  /// Creates the quadrotor body (once per world).
  void add_quadrotor(const QuadrotorBodySpec& spec);
  bool has_quadrotor() const { return quadrotor_ != nullptr; }

  /// Spawns a ball; returns its id (ids are never reused).
  int spawn_ball(const BallSpec& spec);
  /// Removes a ball; false if there is no ball with that id.
  bool remove_ball(int id);
  /// Adds a static target; returns its id.
  int add_target(const TargetSpec& spec);

  /// Starts a force disturbance on the quadrotor; false if kMaxDisturbances are already active.
  bool apply_force(const ForceDisturbance& disturbance);
  /// Starts a torque disturbance on the quadrotor; false if kMaxDisturbances are already active.
  bool apply_torque(const TorqueDisturbance& disturbance);
  /// Force and torque disturbances in force now; one lasting `duration` s would take a slot.
  int active_forces() const { return force_count_; }
  int active_torques() const { return torque_count_; }
  bool takes_a_slot(double duration) const { return std::llround(duration / spec_.dt) > 0; }
  /// The paper's "sudden rotation": adds Δω (rad/s, B) to the quadrotor's angular velocity now.
  void apply_rate_impulse(const Eigen::Vector3d& body_delta_omega);

  /// Adds a force (N, B) at a point (m, B, from CoM) to the quadrotor for the next step only.
  /// This is how the plant applies motor thrust and drag.
  void add_quadrotor_force(const Eigen::Vector3d& body_force, const Eigen::Vector3d& body_point);
  /// Adds a torque (N·m, B) to the quadrotor for the next step only.
  void add_quadrotor_torque(const Eigen::Vector3d& body_torque);

  /// Advances one fixed step: disturbances and ball drag, then one Bullet step of dt.
  void step();

  double dt() const { return spec_.dt; }                               ///< s
  double time() const { return static_cast<double>(step_) * spec_.dt; }  ///< s
  std::int64_t step_count() const { return step_; }
  const WorldSpec& spec() const { return spec_; }

  /// The quadrotor's state; asserts has_quadrotor().
  QuadrotorState quadrotor_state() const;
  /// One ball's state; false if there is no ball with that id.
  bool ball_state(int id, BallState* out) const;
  std::size_t ball_count() const { return balls_.size(); }

  /// Fills `out`, reusing its storage (no allocation once it has seen as many balls).
  void snapshot(WorldSnapshot* out) const;
  WorldSnapshot snapshot() const;

  /// True if Bullet has a touching contact between the quadrotor and this ball after the last step.
  bool ball_touches_quadrotor(int ball_id) const;

  /// The reduced collision hull actually used (m, B); its margin is QuadrotorBodySpec's.
  const std::vector<Eigen::Vector3d>& quadrotor_hull_points() const { return hull_points_B_; }
  /// Rotation from the principal-inertia frame Bullet integrates in to B (identity if diagonal).
  const Eigen::Matrix3d& body_R_principal() const { return body_R_principal_; }

  static constexpr int kMaxDisturbances = 16;

 private:
  struct Ball {
    BallSpec spec;
    std::unique_ptr<btCollisionShape> shape;
    std::unique_ptr<btRigidBody> body;
  };
  struct Target {
    TargetSpec spec;
    std::unique_ptr<btCollisionShape> shape;
    std::unique_ptr<btRigidBody> body;
    std::unique_ptr<btCollisionShape> bracket_shape;
    std::unique_ptr<btRigidBody> bracket_body;
  };
  struct ActiveForce {
    ForceDisturbance d;
    std::int64_t steps_left = 0;
  };
  struct ActiveTorque {
    TorqueDisturbance d;
    std::int64_t steps_left = 0;
  };

  Eigen::Matrix3d world_R_body() const;
  std::unique_ptr<btRigidBody> make_static(btCollisionShape* shape, const Eigen::Vector3d& world_p,
                                           double friction, double restitution, int kind, int id);
  void apply_disturbances();
  void apply_ball_drag();

  WorldSpec spec_;
  std::int64_t step_ = 0;

  // Declaration order is destruction order in reverse: the world goes before what it points to.
  std::unique_ptr<btDefaultCollisionConfiguration> collision_config_;
  std::unique_ptr<btCollisionDispatcher> dispatcher_;
  std::unique_ptr<btBroadphaseInterface> broadphase_;
  std::unique_ptr<btConstraintSolver> solver_;
  std::unique_ptr<btDiscreteDynamicsWorld> world_;

  std::unique_ptr<btCollisionShape> ground_shape_;
  std::unique_ptr<btRigidBody> ground_;

  std::unique_ptr<btCollisionShape> quadrotor_shape_;
  std::vector<std::unique_ptr<btCollisionShape>> quadrotor_part_shapes_;  // children of a compound
  std::unique_ptr<btRigidBody> quadrotor_;
  std::vector<Eigen::Vector3d> hull_points_B_;
  Eigen::Matrix3d body_R_principal_ = Eigen::Matrix3d::Identity();

  std::map<int, Ball> balls_;  // ordered: stepping and snapshots visit balls by id
  std::map<int, Target> targets_;
  int next_ball_id_ = 0;
  int next_target_id_ = 0;

  std::array<ActiveForce, kMaxDisturbances> forces_{};
  int force_count_ = 0;
  std::array<ActiveTorque, kMaxDisturbances> torques_{};
  int torque_count_ = 0;
};

}  // namespace rvs::engine
