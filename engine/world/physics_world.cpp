// The Bullet world behind PhysicsWorld: construction of bodies, the fixed 1 kHz step, disturbances
// and snapshots. Bullet is single precision here (Debian's default `bullet` package).
#include "engine/world/physics_world.hpp"

#include <btBulletDynamicsCommon.h>
#include <LinearMath/btConvexHullComputer.h>

#include <Eigen/Eigenvalues>
#include <cassert>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace rvs::engine {
namespace {

// Collision-object tags (btCollisionObject user index); the user index 2 holds the id.
enum ObjectKind : int { kGround = 1, kQuadrotor = 2, kBall = 3, kTarget = 4, kBracket = 5 };

constexpr double kPi = 3.14159265358979323846;

btVector3 to_bt(const Eigen::Vector3d& v) {
  return btVector3(static_cast<btScalar>(v.x()), static_cast<btScalar>(v.y()),
                   static_cast<btScalar>(v.z()));
}
Eigen::Vector3d to_eigen(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }

btMatrix3x3 to_bt(const Eigen::Matrix3d& m) {
  return btMatrix3x3(static_cast<btScalar>(m(0, 0)), static_cast<btScalar>(m(0, 1)),
                     static_cast<btScalar>(m(0, 2)), static_cast<btScalar>(m(1, 0)),
                     static_cast<btScalar>(m(1, 1)), static_cast<btScalar>(m(1, 2)),
                     static_cast<btScalar>(m(2, 0)), static_cast<btScalar>(m(2, 1)),
                     static_cast<btScalar>(m(2, 2)));
}
Eigen::Matrix3d to_eigen(const btMatrix3x3& m) {
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = m[i][j];
  return r;
}
Eigen::Isometry3d to_eigen(const btTransform& t) {
  Eigen::Isometry3d r = Eigen::Isometry3d::Identity();
  r.linear() = to_eigen(t.getBasis());
  r.translation() = to_eigen(t.getOrigin());
  return r;
}

// The ground is an infinite plane, so the broadphase pairs it with every body for good and the
// narrowphase would test the drone's convex parts against it at every step, at any height: more
// than all the rest of a step's collision work. A body whose broadphase box (which Bullet widens by
// the contact breaking threshold) lies wholly above the ground cannot touch it within that
// threshold, so while its manifolds with the ground hold no point the test is skipped. The first
// pass always runs, so the pair's algorithm and manifolds are created in the same order as without
// the skip, and the solver meets the contacts in the same order: the step is bit for bit Bullet's.
bool clear_of_the_ground(btBroadphasePair& pair) {
  const btBroadphaseProxy* ground = pair.m_pProxy0;
  const btBroadphaseProxy* other = pair.m_pProxy1;
  if (static_cast<const btCollisionObject*>(ground->m_clientObject)->getUserIndex() != kGround) std::swap(ground, other);
  if (static_cast<const btCollisionObject*>(ground->m_clientObject)->getUserIndex() != kGround) return false;
  if (pair.m_algorithm == nullptr || !(other->m_aabbMax.z() < btScalar(0))) return false;  // NED: z < 0 is above
  thread_local btManifoldArray manifolds;  // keeps its capacity: no allocation after the first step
  manifolds.resize(0);
  pair.m_algorithm->getAllContactManifolds(manifolds);
  for (int i = 0; i < manifolds.size(); ++i)
    if (manifolds[i]->getNumContacts() > 0) return false;
  return true;
}

void near_callback(btBroadphasePair& pair, btCollisionDispatcher& dispatcher, const btDispatcherInfo& info) {
  if (clear_of_the_ground(pair)) return;
  btCollisionDispatcher::defaultNearCallback(pair, dispatcher, info);
}

// Hull vertices shrunk by `shrink` (Bullet adds the collision margin back around them, so the
// rounded surface stays where the mesh was), then reduced to at most max_points by keeping the
// support vertices of a fixed set of directions: the six axes first (so the extents, e.g. the skid
// bottoms that touch the ground, are exact), then a Fibonacci sphere. Deterministic.
std::vector<Eigen::Vector3d> reduced_hull(const std::vector<Eigen::Vector3d>& points, int max_points,
                                          double shrink) {
  if (points.size() < 4) throw std::invalid_argument("QuadrotorBodySpec: need at least 4 hull points");
  btConvexHullComputer hull;
  const btScalar applied =
      hull.compute(points.front().data(), static_cast<int>(sizeof(Eigen::Vector3d)),
                   static_cast<int>(points.size()), static_cast<btScalar>(shrink), btScalar(0.25));
  if (applied < 0 || hull.vertices.size() < 4)
    throw std::invalid_argument("QuadrotorBodySpec: hull points are degenerate (flat or collinear)");

  std::vector<Eigen::Vector3d> vertices;
  vertices.reserve(static_cast<std::size_t>(hull.vertices.size()));
  for (int i = 0; i < hull.vertices.size(); ++i) vertices.push_back(to_eigen(hull.vertices[i]));
  if (static_cast<int>(vertices.size()) <= max_points) return vertices;

  assert(max_points >= 6);
  std::vector<Eigen::Vector3d> directions = {Eigen::Vector3d::UnitX(),  -Eigen::Vector3d::UnitX(),
                                             Eigen::Vector3d::UnitY(),  -Eigen::Vector3d::UnitY(),
                                             Eigen::Vector3d::UnitZ(),  -Eigen::Vector3d::UnitZ()};
  const int n_fib = max_points - 6;
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  for (int k = 0; k < n_fib; ++k) {
    const double z = 1.0 - 2.0 * (k + 0.5) / n_fib;
    const double r = std::sqrt(1.0 - z * z);
    directions.emplace_back(r * std::cos(golden * k), r * std::sin(golden * k), z);
  }
  std::vector<bool> taken(vertices.size(), false);
  std::vector<Eigen::Vector3d> kept;
  for (const auto& d : directions) {
    std::size_t best = 0;
    for (std::size_t i = 1; i < vertices.size(); ++i)
      if (vertices[i].dot(d) > vertices[best].dot(d)) best = i;
    if (!taken[best]) {
      taken[best] = true;
      kept.push_back(vertices[best]);
    }
  }
  return kept;
}

void make_dynamic(btRigidBody* body) {
  body->setDamping(0, 0);  // drag is modelled explicitly; Bullet's damping would be a second one
  body->setActivationState(DISABLE_DEACTIVATION);  // a sleeping drone would ignore its motors
}

}  // namespace

std::vector<Eigen::Vector3d> hull_points_from_model(const Model& model) {
  std::vector<Eigen::Vector3d> points;
  points.reserve(model.vertex_count());
  for (const auto& part : model.parts) points.insert(points.end(), part.vertices.begin(), part.vertices.end());
  return points;
}

std::vector<std::vector<Eigen::Vector3d>> hull_parts_from_model(const Model& model) {
  std::vector<std::vector<Eigen::Vector3d>> parts;
  for (const auto& part : model.parts) parts.push_back(part.vertices);
  return parts;
}

PhysicsWorld::PhysicsWorld(const WorldSpec& spec) : spec_(spec) {
  if (!(spec_.dt > 0.0)) throw std::invalid_argument("WorldSpec.dt must be > 0 (s)");
  collision_config_ = std::make_unique<btDefaultCollisionConfiguration>();
  dispatcher_ = std::make_unique<btCollisionDispatcher>(collision_config_.get());
  if (spec_.skip_ground_pairs_clear_of_it) dispatcher_->setNearCallback(&near_callback);
  broadphase_ = std::make_unique<btDbvtBroadphase>();
  solver_ = std::make_unique<btSequentialImpulseConstraintSolver>();
  world_ = std::make_unique<btDiscreteDynamicsWorld>(dispatcher_.get(), broadphase_.get(),
                                                     solver_.get(), collision_config_.get());
  world_->setGravity(to_bt(spec_.gravity));
  world_->getSolverInfo().m_numIterations = spec_.solver_iterations;
  // Solver order randomisation would be seeded per world and still deterministic, but keep it off
  // so the contact order is simply the insertion order.
  world_->getSolverInfo().m_solverMode &= ~SOLVER_RANDMIZE_ORDER;
  // Correct every penetration with split impulses (position only). Bullet's default does that only
  // beyond 4 cm and otherwise feeds ERP·depth/dt into the contact velocity, which at 1 kHz is
  // 0.8 m/s per mm of depth: bounces come back faster than their restitution and a resting body
  // jitters (and the IMU sees it).
  world_->getSolverInfo().m_splitImpulse = 1;
  world_->getSolverInfo().m_splitImpulsePenetrationThreshold = 0;

  // z = 0 with the normal pointing up into the air (−z in NED): n·x = 0.
  ground_shape_ = std::make_unique<btStaticPlaneShape>(btVector3(0, 0, -1), btScalar(0));
  ground_ = make_static(ground_shape_.get(), Eigen::Vector3d::Zero(), spec_.ground_friction,
                        spec_.ground_restitution, kGround, 0);
}

PhysicsWorld::~PhysicsWorld() {
  // btCollisionWorld's destructor touches every object still registered: unregister them first.
  for (int i = world_->getNumCollisionObjects() - 1; i >= 0; --i) {
    btCollisionObject* object = world_->getCollisionObjectArray()[i];
    if (auto* body = btRigidBody::upcast(object)) {
      world_->removeRigidBody(body);
    } else {
      world_->removeCollisionObject(object);
    }
  }
}

std::unique_ptr<btRigidBody> PhysicsWorld::make_static(btCollisionShape* shape,
                                                       const Eigen::Vector3d& world_p,
                                                       double friction, double restitution,
                                                       int kind, int id) {
  btRigidBody::btRigidBodyConstructionInfo info(0, nullptr, shape, btVector3(0, 0, 0));
  info.m_startWorldTransform.setIdentity();
  info.m_startWorldTransform.setOrigin(to_bt(world_p));
  info.m_friction = static_cast<btScalar>(friction);
  info.m_restitution = static_cast<btScalar>(restitution);
  auto body = std::make_unique<btRigidBody>(info);
  body->setUserIndex(kind);
  body->setUserIndex2(id);
  world_->addRigidBody(body.get());
  return body;
}

void PhysicsWorld::add_quadrotor(const QuadrotorBodySpec& spec) {
  if (quadrotor_) throw std::logic_error("PhysicsWorld: the quadrotor was already added");
  if (!(spec.mass > 0.0)) throw std::invalid_argument("QuadrotorBodySpec.mass must be > 0 (kg)");
  if (spec.max_hull_points < 6)
    throw std::invalid_argument("QuadrotorBodySpec.max_hull_points must be >= 6");

  // Bullet integrates about principal axes. A diagonal tensor in FRD (the Q250 default: the
  // airframe is symmetric enough) keeps B as the principal frame; otherwise B is rotated onto the
  // eigenvectors and the body is tracked in that frame, converted back at the API.
  const Eigen::Matrix3d J = 0.5 * (spec.inertia + spec.inertia.transpose());
  assert((spec.inertia - spec.inertia.transpose()).norm() <= 1e-9 * spec.inertia.norm() &&
         "inertia must be symmetric");
  const double off_diagonal = std::abs(J(0, 1)) + std::abs(J(0, 2)) + std::abs(J(1, 2));
  Eigen::Vector3d principal = J.diagonal();
  body_R_principal_.setIdentity();
  if (off_diagonal > 1e-12 * J.trace()) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(J);
    body_R_principal_ = eig.eigenvectors();
    if (body_R_principal_.determinant() < 0) body_R_principal_.col(2) *= -1.0;
    principal = eig.eigenvalues();
  }
  if (!(principal.minCoeff() > 0.0))
    throw std::invalid_argument("QuadrotorBodySpec.inertia must be positive definite (kg m^2)");
  assert(principal.x() + principal.y() >= principal.z() * (1 - 1e-9) &&
         principal.y() + principal.z() >= principal.x() * (1 - 1e-9) &&
         principal.z() + principal.x() >= principal.y() * (1 - 1e-9) &&
         "inertia violates the triangle inequality: not a physical body");

  hull_points_B_ = reduced_hull(spec.hull_points, spec.max_hull_points, spec.collision_margin);
  auto hull = std::make_unique<btConvexHullShape>();
  const Eigen::Matrix3d principal_R_body = body_R_principal_.transpose();
  for (const auto& p : hull_points_B_) hull->addPoint(to_bt(Eigen::Vector3d(principal_R_body * p)), false);
  hull->recalcLocalAabb();
  hull->setMargin(static_cast<btScalar>(spec.collision_margin));
  quadrotor_shape_ = std::move(hull);
  if (!spec.hull_parts.empty()) {
    auto compound = std::make_unique<btCompoundShape>();
    for (const auto& part : spec.hull_parts) {
      if (part.size() < 4) continue;
      std::vector<Eigen::Vector3d> points;
      try {
        points = reduced_hull(part, spec.max_hull_points, spec.collision_margin);
      } catch (const std::invalid_argument&) {
        points = part;  // a flat part (a propeller disc): its points as they are, thickened by the margin
      }
      auto child = std::make_unique<btConvexHullShape>();
      for (const auto& p : points) child->addPoint(to_bt(Eigen::Vector3d(principal_R_body * p)), false);
      child->recalcLocalAabb();
      child->setMargin(static_cast<btScalar>(spec.collision_margin));
      btTransform identity;
      identity.setIdentity();
      compound->addChildShape(identity, child.get());
      quadrotor_part_shapes_.push_back(std::move(child));
    }
    if (compound->getNumChildShapes() > 0) quadrotor_shape_ = std::move(compound);
  }

  btRigidBody::btRigidBodyConstructionInfo info(static_cast<btScalar>(spec.mass), nullptr,
                                                quadrotor_shape_.get(), to_bt(principal));
  const Eigen::Matrix3d world_R_principal = spec.world_T_body.linear() * body_R_principal_;
  info.m_startWorldTransform.setBasis(to_bt(world_R_principal));
  info.m_startWorldTransform.setOrigin(to_bt(Eigen::Vector3d(spec.world_T_body.translation())));
  info.m_friction = static_cast<btScalar>(spec.friction);
  info.m_restitution = static_cast<btScalar>(spec.restitution);
  quadrotor_ = std::make_unique<btRigidBody>(info);
  make_dynamic(quadrotor_.get());
  quadrotor_->setLinearVelocity(to_bt(spec.world_v));
  quadrotor_->setAngularVelocity(to_bt(Eigen::Vector3d(spec.world_T_body.linear() * spec.body_rate)));
  quadrotor_->setUserIndex(kQuadrotor);
  quadrotor_->setUserIndex2(0);
  world_->addRigidBody(quadrotor_.get());
}

int PhysicsWorld::spawn_ball(const BallSpec& spec) {
  if (!(spec.radius > 0.0) || !(spec.mass > 0.0))
    throw std::invalid_argument("BallSpec: radius (m) and mass (kg) must be > 0");
  const int id = next_ball_id_++;
  Ball ball;
  ball.spec = spec;
  ball.shape = std::make_unique<btSphereShape>(static_cast<btScalar>(spec.radius));
  btVector3 inertia(0, 0, 0);
  ball.shape->calculateLocalInertia(static_cast<btScalar>(spec.mass), inertia);
  btRigidBody::btRigidBodyConstructionInfo info(static_cast<btScalar>(spec.mass), nullptr,
                                                ball.shape.get(), inertia);
  info.m_startWorldTransform.setIdentity();
  info.m_startWorldTransform.setOrigin(to_bt(spec.world_p));
  info.m_friction = static_cast<btScalar>(spec.friction);
  info.m_restitution = static_cast<btScalar>(spec.restitution);
  info.m_rollingFriction = static_cast<btScalar>(spec.rolling_friction);
  ball.body = std::make_unique<btRigidBody>(info);
  make_dynamic(ball.body.get());
  ball.body->setLinearVelocity(to_bt(spec.world_v));
  ball.body->setAngularVelocity(to_bt(spec.world_omega));
  // A 30 m/s ball moves 3 cm per step, close to its radius: sweep it when it moves more than half.
  ball.body->setCcdMotionThreshold(static_cast<btScalar>(0.5 * spec.radius));
  ball.body->setCcdSweptSphereRadius(static_cast<btScalar>(0.9 * spec.radius));
  ball.body->setUserIndex(kBall);
  ball.body->setUserIndex2(id);
  world_->addRigidBody(ball.body.get());
  balls_.emplace(id, std::move(ball));
  return id;
}

bool PhysicsWorld::remove_ball(int id) {
  auto it = balls_.find(id);
  if (it == balls_.end()) return false;
  world_->removeRigidBody(it->second.body.get());
  balls_.erase(it);
  return true;
}

int PhysicsWorld::add_target(const TargetSpec& spec) {
  if (!(spec.radius > 0.0)) throw std::invalid_argument("TargetSpec.radius must be > 0 (m)");
  const int id = next_target_id_++;
  Target target;
  target.spec = spec;
  target.shape = std::make_unique<btSphereShape>(static_cast<btScalar>(spec.radius));
  target.body = make_static(target.shape.get(), spec.world_p, spec.friction, spec.restitution,
                            kTarget, id);
  if (spec.bracket && spec.bracket_length > 0.0 && spec.bracket_radius > 0.0) {
    const double half = 0.5 * spec.bracket_length;
    target.bracket_shape = std::make_unique<btCylinderShapeZ>(
        btVector3(static_cast<btScalar>(spec.bracket_radius),
                  static_cast<btScalar>(spec.bracket_radius), static_cast<btScalar>(half)));
    // Up is −z: the rod rises from the top of the ball.
    const Eigen::Vector3d centre = spec.world_p - (spec.radius + half) * Eigen::Vector3d::UnitZ();
    target.bracket_body = make_static(target.bracket_shape.get(), centre, spec.friction,
                                      spec.restitution, kBracket, id);
  }
  targets_.emplace(id, std::move(target));
  return id;
}

bool PhysicsWorld::apply_force(const ForceDisturbance& disturbance) {
  assert(quadrotor_ && "apply_force needs the quadrotor");
  if (force_count_ == kMaxDisturbances) return false;
  const auto steps = static_cast<std::int64_t>(std::llround(disturbance.duration / spec_.dt));
  if (steps <= 0) return true;
  forces_[force_count_++] = ActiveForce{disturbance, steps};
  return true;
}

bool PhysicsWorld::apply_torque(const TorqueDisturbance& disturbance) {
  assert(quadrotor_ && "apply_torque needs the quadrotor");
  if (torque_count_ == kMaxDisturbances) return false;
  const auto steps = static_cast<std::int64_t>(std::llround(disturbance.duration / spec_.dt));
  if (steps <= 0) return true;
  torques_[torque_count_++] = ActiveTorque{disturbance, steps};
  return true;
}

void PhysicsWorld::apply_rate_impulse(const Eigen::Vector3d& body_delta_omega) {
  assert(quadrotor_ && "apply_rate_impulse needs the quadrotor");
  const Eigen::Vector3d world_omega =
      to_eigen(quadrotor_->getAngularVelocity()) + world_R_body() * body_delta_omega;
  quadrotor_->setAngularVelocity(to_bt(world_omega));
}

Eigen::Matrix3d PhysicsWorld::world_R_body() const {
  return to_eigen(quadrotor_->getCenterOfMassTransform().getBasis()) * body_R_principal_.transpose();
}

void PhysicsWorld::add_quadrotor_force(const Eigen::Vector3d& body_force,
                                       const Eigen::Vector3d& body_point) {
  assert(quadrotor_);
  const Eigen::Matrix3d R = world_R_body();
  quadrotor_->applyForce(to_bt(Eigen::Vector3d(R * body_force)), to_bt(Eigen::Vector3d(R * body_point)));
}

void PhysicsWorld::add_quadrotor_torque(const Eigen::Vector3d& body_torque) {
  assert(quadrotor_);
  quadrotor_->applyTorque(to_bt(Eigen::Vector3d(world_R_body() * body_torque)));
}

void PhysicsWorld::apply_disturbances() {
  if (!quadrotor_ || (force_count_ == 0 && torque_count_ == 0)) return;
  const Eigen::Matrix3d R = world_R_body();
  int kept = 0;
  for (int i = 0; i < force_count_; ++i) {
    ActiveForce& f = forces_[i];
    const Eigen::Vector3d world_F = f.d.frame == Frame::kBody ? Eigen::Vector3d(R * f.d.force) : f.d.force;
    quadrotor_->applyForce(to_bt(world_F), to_bt(Eigen::Vector3d(R * f.d.body_point)));
    if (--f.steps_left > 0) forces_[kept++] = f;  // keep the order: it fixes the float sums
  }
  force_count_ = kept;
  kept = 0;
  for (int i = 0; i < torque_count_; ++i) {
    ActiveTorque& t = torques_[i];
    const Eigen::Vector3d world_tau = t.d.frame == Frame::kBody ? Eigen::Vector3d(R * t.d.torque) : t.d.torque;
    quadrotor_->applyTorque(to_bt(world_tau));
    if (--t.steps_left > 0) torques_[kept++] = t;
  }
  torque_count_ = kept;
}

void PhysicsWorld::apply_ball_drag() {
  for (auto& [id, ball] : balls_) {
    if (!ball.spec.air_drag) continue;
    const Eigen::Vector3d v = to_eigen(ball.body->getLinearVelocity());
    const double area = kPi * ball.spec.radius * ball.spec.radius;
    const double k = 0.5 * ball.spec.air_density * ball.spec.drag_coefficient * area;  // kg/m
    ball.body->applyCentralForce(to_bt(Eigen::Vector3d(-k * v.norm() * v)));
  }
}

void PhysicsWorld::step() {
  apply_disturbances();
  apply_ball_drag();
  // maxSubSteps = 0: exactly one internal step of dt, no accumulator and no interpolation (§7).
  const auto dt = static_cast<btScalar>(spec_.dt);
  world_->stepSimulation(dt, 0, dt);
  ++step_;
}

QuadrotorState PhysicsWorld::quadrotor_state() const {
  assert(quadrotor_ && "quadrotor_state needs the quadrotor");
  QuadrotorState s;
  const btTransform& world_T_principal = quadrotor_->getCenterOfMassTransform();
  s.world_T_body.linear() = to_eigen(world_T_principal.getBasis()) * body_R_principal_.transpose();
  s.world_T_body.translation() = to_eigen(world_T_principal.getOrigin());
  s.world_v = to_eigen(quadrotor_->getLinearVelocity());
  s.world_omega = to_eigen(quadrotor_->getAngularVelocity());
  s.body_rate = s.world_T_body.linear().transpose() * s.world_omega;
  return s;
}

bool PhysicsWorld::ball_state(int id, BallState* out) const {
  auto it = balls_.find(id);
  if (it == balls_.end()) return false;
  const btRigidBody& body = *it->second.body;
  out->id = id;
  out->radius = it->second.spec.radius;
  out->world_T_ball = to_eigen(body.getCenterOfMassTransform());
  out->world_v = to_eigen(body.getLinearVelocity());
  out->world_omega = to_eigen(body.getAngularVelocity());
  return true;
}

void PhysicsWorld::snapshot(WorldSnapshot* out) const {
  out->t = time();
  out->step = step_;
  out->has_quadrotor = quadrotor_ != nullptr;
  if (quadrotor_) out->quadrotor = quadrotor_state();
  out->balls.resize(balls_.size());
  std::size_t i = 0;
  for (const auto& entry : balls_) ball_state(entry.first, &out->balls[i++]);
  out->targets.resize(targets_.size());
  i = 0;
  for (const auto& [id, target] : targets_) {
    TargetState& t = out->targets[i++];
    t.id = id;
    t.world_p = target.spec.world_p;
    t.radius = target.spec.radius;
    t.bracket = target.bracket_body != nullptr;
    t.bracket_length = target.spec.bracket_length;
    t.bracket_radius = target.spec.bracket_radius;
  }
}

WorldSnapshot PhysicsWorld::snapshot() const {
  WorldSnapshot s;
  snapshot(&s);
  return s;
}

bool PhysicsWorld::ball_touches_quadrotor(int ball_id) const {
  if (!quadrotor_) return false;
  for (int m = 0; m < dispatcher_->getNumManifolds(); ++m) {
    const btPersistentManifold* manifold = dispatcher_->getManifoldByIndexInternal(m);
    const btCollisionObject* a = manifold->getBody0();
    const btCollisionObject* b = manifold->getBody1();
    const btCollisionObject* other = a == quadrotor_.get() ? b : (b == quadrotor_.get() ? a : nullptr);
    if (!other || other->getUserIndex() != kBall || other->getUserIndex2() != ball_id) continue;
    for (int c = 0; c < manifold->getNumContacts(); ++c)
      if (manifold->getContactPoint(c).getDistance() <= btScalar(1e-3)) return true;
  }
  return false;
}

}  // namespace rvs::engine
