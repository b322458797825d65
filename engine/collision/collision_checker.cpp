// FCL side of CollisionChecker: one OBBRSS BVH of the drone in the body frame, queried with a point
// (the ball's centre) for clearance and with a segment (the centre's path) for the sweep.
#include "engine/collision/collision_checker.hpp"

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/utility.h>
#include <fcl/narrowphase/detail/gjk_solver_indep.h>
#include <fcl/narrowphase/detail/traversal/collision_node.h>
#include <fcl/narrowphase/detail/traversal/distance/mesh_shape_distance_traversal_node.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace rvs::engine {

// Why point and segment queries, not fcl::continuousCollide or sphere distances (FCL 0.7.0 as
// packaged in Debian 12):
// - continuousCollide: CCDC_NAIVE only samples the motion at num_max_iterations instants (a thin arm
//   can still be tunnelled), and CCDC_CONSERVATIVE_ADVANCEMENT is known not to work for BVH models
//   other than RSS (fcl#120, fcl#555). Both allocate CollisionRequest/Result per sample.
// - fcl::distance(BVH, Sphere) leaves the leaf distance uninitialised when the sphere overlaps a
//   triangle (sphereTriangleDistance with nearest points returns false without writing it), so the
//   result is garbage exactly when it matters (python-fcl#54, fcl#491).
// So every query is mesh-versus-centre: a radius-0 sphere (FCL's exact sphere-triangle code; the
// oriented traversal runs with rel_err = abs_err = 0, so the result is the true point-to-surface
// distance to rounding) and a radius-0 capsule (a segment: GJK on two polytopes, which terminates
// exactly; the GST_INDEP solver allocates nothing, whereas GST_LIBCCD news two objects per leaf).
// The ball's radius is subtracted here. The sweep is then a capsule test expressed as "segment
// within radius of the surface", and the time of impact is found by conservative advancement along
// the segment with exact point distances, which never overshoots because distance is 1-Lipschitz.
// The one blind spot of the point query is a centre lying exactly on a face (the same FCL code path
// as an overlapping sphere); that needs an exact floating-point coincidence, and the centre can only
// get there by crossing the surface, which the segment query reports (GJK says "inside").
//
// fcl::distance itself would do the same traversal but fits the shape's bounding volume from a
// std::vector of its bound vertices: two heap allocations per query. So the traversal nodes are set
// up here exactly as fcl's setupMeshShapeDistanceOrientedNode does, once, and per query only the
// shape's pose and its bounding volume (fitted from one point or two end points, which allocates
// nothing) change. A test checks the results against the public fcl::distance.
using Solver = fcl::detail::GJKSolver_indep<double>;
using PointNode = fcl::detail::MeshShapeDistanceTraversalNodeOBBRSS<fcl::Sphered, Solver>;
using SegmentNode = fcl::detail::MeshShapeDistanceTraversalNodeOBBRSS<fcl::Capsuled, Solver>;

struct CollisionChecker::Fcl {
  fcl::BVHModel<fcl::OBBRSSd> mesh;
  fcl::Sphered point{0.0};
  fcl::Capsuled segment{0.0, 1.0};
  Solver solver;
  fcl::DistanceResultd result;
  PointNode point_node;
  SegmentNode segment_node;

  // Call once the mesh is built; `this` must not move afterwards (it lives behind a unique_ptr).
  void set_up_nodes() {
    solver.gjk_tolerance = 1e-9;  // segment-triangle GJK; the point query does not use it
    set_up(point_node, point);
    set_up(segment_node, segment);
  }

  template <class Node, class Shape>
  void set_up(Node& node, const Shape& shape) {
    node.request = fcl::DistanceRequestd(/*enable_nearest_points=*/true);
    node.result = &result;
    node.model1 = &mesh;
    node.tf1 = fcl::Transform3d::Identity();  // the mesh stays in the body frame
    node.model2 = &shape;
    node.nsolver = &solver;
    node.vertices = mesh.vertices;
    node.tri_indices = mesh.tri_indices;
  }

  // Runs one query of `node` against its shape at body_T_shape, bounded by the hull of points.
  template <class Node>
  double query(Node& node, const fcl::Transform3d& body_T_shape, const fcl::Vector3d* points,
               int n) {
    result.clear();
    node.tf2 = body_T_shape;
    fcl::fit(points, n, node.model2_bv);
    fcl::detail::distance(&node);
    return result.min_distance;
  }
};

struct CollisionChecker::BallCache {
  bool valid = false;              // a previous step was checked
  bool exact = false;              // prev_centre_distance is exact (not a bound)
  Eigen::Vector3d body_p = Eigen::Vector3d::Zero();  // centre at the previous step instant
  double centre_distance = 0.0;    // m, centre to surface there
};

namespace {

std::string where(const Model& model) {
  return "CollisionChecker: drone model '" + model.name + "'";
}

Eigen::Vector3d body_from_world(const Eigen::Isometry3d& world_T_body,
                                const Eigen::Vector3d& world_p) {
  // One expression for both step instants, so the previous step's result is reproduced bit for
  // bit and its cached distance can be reused.
  return world_T_body.linear().transpose() * (world_p - world_T_body.translation());
}

double distance_to_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                           const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double s = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + s * ab - p).norm();
}

}  // namespace

CollisionChecker::CollisionChecker(const Model& drone, const CollisionCheckerConfig& config)
    : config_(config), fcl_(std::make_unique<Fcl>()) {
  if (!(config.exact_distance_range > 0.0) || !(config.time_of_impact_tolerance > 0.0) ||
      config.time_of_impact_max_iterations < 1)
    throw std::invalid_argument(
        "CollisionChecker: exact_distance_range and time_of_impact_tolerance must be > 0 and "
        "time_of_impact_max_iterations >= 1");

  std::vector<fcl::Vector3d> vertices;
  std::vector<fcl::Triangle> triangles;
  vertices.reserve(drone.vertex_count());
  triangles.reserve(drone.triangle_count());
  std::size_t degenerate = 0;
  for (const auto& part : drone.parts) {
    const int offset = static_cast<int>(vertices.size());
    const int n = static_cast<int>(part.vertices.size());
    for (const auto& v : part.vertices) {
      if (!v.allFinite())
        throw std::invalid_argument(where(drone) + ", part '" + part.name +
                                    "': a vertex is not finite");
      vertices.push_back(v);
    }
    for (std::size_t k = 0; k < part.triangles.size(); ++k) {
      const Eigen::Vector3i& tri = part.triangles[k];
      if (tri.minCoeff() < 0 || tri.maxCoeff() >= n) {
        std::ostringstream msg;
        msg << where(drone) << ", part '" << part.name << "': triangle " << k << " indexes vertex "
            << (tri.minCoeff() < 0 ? tri.minCoeff() : tri.maxCoeff()) << " but the part has " << n
            << " vertices (valid: 0.." << n - 1 << ")";
        throw std::invalid_argument(msg.str());
      }
      const Eigen::Vector3d& a = part.vertices[tri[0]];
      // Zero-area faces add no surface, and FCL's sphere-triangle code divides by their area.
      if ((part.vertices[tri[1]] - a).cross(part.vertices[tri[2]] - a).squaredNorm() <= 1e-30) {
        ++degenerate;
        continue;
      }
      triangles.emplace_back(tri[0] + offset, tri[1] + offset, tri[2] + offset);
    }
  }
  if (triangles.empty()) {
    std::ostringstream msg;
    msg << where(drone) << " has no usable triangles (" << drone.parts.size() << " parts, "
        << vertices.size() << " vertices, " << degenerate
        << " zero-area triangles); collision checking needs the drone's triangle mesh";
    throw std::invalid_argument(msg.str());
  }
  triangle_count_ = triangles.size();

  if (fcl_->mesh.beginModel(static_cast<int>(triangles.size()), static_cast<int>(vertices.size())) !=
          fcl::BVH_OK ||
      fcl_->mesh.addSubModel(vertices, triangles) != fcl::BVH_OK ||
      fcl_->mesh.endModel() != fcl::BVH_OK)
    throw std::invalid_argument(where(drone) + ": FCL could not build its BVH");
  fcl_->mesh.computeLocalAABB();
  fcl_->set_up_nodes();

  // Only vertices used by a face count: unused ones would only loosen the bound.
  Eigen::AlignedBox3d box;
  for (const auto& tri : triangles)
    for (int k = 0; k < 3; ++k) box.extend(vertices[tri[k]]);
  body_p_bounding_centre_ = box.center();
  for (const auto& tri : triangles)
    for (int k = 0; k < 3; ++k)
      bounding_radius_ =
          std::max(bounding_radius_, (vertices[tri[k]] - body_p_bounding_centre_).norm());

  balls_.reserve(config.ball_capacity);
  caches_.reserve(config.ball_capacity);
  events_.reserve(config.event_capacity);
}

CollisionChecker::~CollisionChecker() = default;
CollisionChecker::CollisionChecker(CollisionChecker&&) noexcept = default;
CollisionChecker& CollisionChecker::operator=(CollisionChecker&&) noexcept = default;

std::size_t CollisionChecker::index_of(BallId id) const {
  for (std::size_t i = 0; i < balls_.size(); ++i)
    if (balls_[i].id == id) return i;
  return balls_.size();
}

bool CollisionChecker::has_ball(BallId id) const { return index_of(id) < balls_.size(); }

void CollisionChecker::add_ball(BallId id, double radius) {
  if (!(std::isfinite(radius) && radius > 0.0))
    throw std::invalid_argument("CollisionChecker::add_ball: ball " + std::to_string(id) +
                                " has radius " + std::to_string(radius) +
                                " m; it must be finite and > 0");
  if (has_ball(id))
    throw std::invalid_argument("CollisionChecker::add_ball: ball " + std::to_string(id) +
                                " is already registered; remove it first or use another id");
  BallClearance ball;
  ball.id = id;
  ball.radius = radius;
  balls_.push_back(ball);
  caches_.emplace_back();
}

bool CollisionChecker::remove_ball(BallId id) {
  const std::size_t i = index_of(id);
  if (i == balls_.size()) return false;
  balls_.erase(balls_.begin() + static_cast<std::ptrdiff_t>(i));
  caches_.erase(caches_.begin() + static_cast<std::ptrdiff_t>(i));
  return true;
}

const BallClearance& CollisionChecker::ball(BallId id) const {
  const std::size_t i = index_of(id);
  if (i == balls_.size())
    throw std::out_of_range("CollisionChecker::ball: ball " + std::to_string(id) +
                            " is not registered");
  return balls_[i];
}

double CollisionChecker::point_distance(const Eigen::Vector3d& body_p,
                                        Eigen::Vector3d* body_p_nearest) {
  Fcl& f = *fcl_;
  const fcl::Transform3d body_T_point(Eigen::Translation3d{body_p});
  const double d = f.query(f.point_node, body_T_point, &body_p, 1);
  // The mesh is object 1 at identity, so its nearest point is already in the body frame.
  if (body_p_nearest) *body_p_nearest = f.result.nearest_points[0];
  return d;
}

double CollisionChecker::segment_distance(const Eigen::Vector3d& body_a,
                                          const Eigen::Vector3d& body_b) {
  Fcl& f = *fcl_;
  const Eigen::Vector3d ab = body_b - body_a;
  const double length = ab.norm();
  f.segment.lz = length;  // radius stays 0: the support mapping is then exact (see above)
  fcl::Transform3d body_T_segment = fcl::Transform3d::Identity();
  body_T_segment.linear() =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), ab / length).toRotationMatrix();
  body_T_segment.translation() = 0.5 * (body_a + body_b);
  const fcl::Vector3d ends[2] = {body_a, body_b};
  // GJK reports a segment that pierces a face as "inside", and the leaf distance as -1.
  return f.query(f.segment_node, body_T_segment, ends, 2);
}

void CollisionChecker::fold_min(BallClearance& ball, double clearance, bool is_lower_bound,
                                double t) {
  if (clearance < ball.min_clearance) {
    ball.min_clearance = clearance;
    ball.min_clearance_is_lower_bound = is_lower_bound;
    ball.t_min_clearance = t;
  }
  if (clearance < min_clearance_) {
    min_clearance_ = clearance;
    min_clearance_is_lower_bound_ = is_lower_bound;
    t_min_clearance_ = t;
    min_clearance_ball_ = ball.id;
  }
}

void CollisionChecker::step(double t_prev, double t, const Eigen::Isometry3d& world_T_body_prev,
                            const Eigen::Isometry3d& world_T_body,
                            const std::vector<BallMotion>& balls) {
  if (!(t >= t_prev))
    throw std::invalid_argument("CollisionChecker::step: t = " + std::to_string(t) +
                                " s is before t_prev = " + std::to_string(t_prev) + " s");
  // Validate first so that a bad id leaves every ball as it was.
  for (const auto& m : balls)
    if (!has_ball(m.id))
      throw std::out_of_range("CollisionChecker::step: ball " + std::to_string(m.id) +
                              " is not registered (add_ball it, or leave it out of the step)");

  const double rotation_angle =
      Eigen::AngleAxisd(world_T_body_prev.linear().transpose() * world_T_body.linear()).angle();
  for (const auto& m : balls)
    check_ball(index_of(m.id), m, t_prev, t, world_T_body_prev, world_T_body, rotation_angle);
}

void CollisionChecker::check_ball(std::size_t index, const BallMotion& motion, double t_prev,
                                  double t, const Eigen::Isometry3d& world_T_body_prev,
                                  const Eigen::Isometry3d& world_T_body, double rotation_angle) {
  BallClearance& ball = balls_[index];
  BallCache& cache = caches_[index];
  const double r = ball.radius;
  const Eigen::Vector3d& o = body_p_bounding_centre_;
  const double R = bounding_radius_;

  // The sweep is done in the body frame, where the drone is still and the ball's centre moves from
  // c0 to c1. With the drone rotating, the true relative path bows away from that chord by at most
  // |c''|/8 (c'' bounded by θ²|c| + 2θ|Δq| for a rotation θ over the step and relative displacement
  // Δq); the chord is fattened by that much so the sweep stays conservative. At 1 kHz it is
  // micrometres.
  const Eigen::Vector3d c0 = body_from_world(world_T_body_prev, motion.world_p_prev);
  const Eigen::Vector3d c1 = body_from_world(world_T_body, motion.world_p);
  const double length = (c1 - c0).norm();
  const Eigen::Vector3d world_dq = (motion.world_p - world_T_body.translation()) -
                                   (motion.world_p_prev - world_T_body_prev.translation());
  const double bow = (rotation_angle * rotation_angle * std::max(c0.norm(), c1.norm()) +
                      2.0 * rotation_angle * world_dq.norm()) /
                     8.0;
  const double reach = r + bow;  // centre-to-surface distance at which the sweep counts a contact

  // Clearance at the step instant: exact near the drone, a bounding-sphere bound far from it.
  const double bound1 = (c1 - o).norm() - R;  // lower bound on centre-to-surface distance
  double d1 = bound1;
  bool exact1 = false;
  if (bound1 - r <= config_.exact_distance_range) {
    d1 = point_distance(c1, nullptr);
    exact1 = true;
  }
  ball.clearance = d1 - r;
  ball.clearance_is_lower_bound = !exact1;
  fold_min(ball, ball.clearance, !exact1, t);
  const bool overlap1 = exact1 && ball.clearance <= 0.0;

  // Sweep: is the centre's path ever within `reach` of the surface during (t_prev, t)?
  bool contact_in_step = overlap1;
  const bool moved = length > 1e-12;
  if (moved) {
    // Lower bounds on the path's clearance: the bounding sphere, and (when the previous instant
    // was this step's start, exactly) the two Lipschitz cones from the end points.
    double path_bound = distance_to_segment(o, c0, c1) - R - reach;
    if (cache.valid && cache.exact && exact1 && cache.body_p == c0)
      path_bound = std::max(path_bound, 0.5 * (cache.centre_distance + d1 - length) - reach);
    const bool cannot_touch = path_bound > 0.0;
    if (cannot_touch && path_bound >= ball.min_clearance) {
      // Nothing in this interval can touch or lower the minimum: skip the exact sweep.
    } else if (cannot_touch && path_bound > config_.exact_distance_range) {
      fold_min(ball, path_bound, true, t);
    } else {
      const double ds = segment_distance(c0, c1);
      if (ds >= 0.0) {
        // Conservative by at most 2·bow (micrometres); not worth a lower-bound flag.
        fold_min(ball, ds - reach, false, t);
        contact_in_step = contact_in_step || ds <= reach;
      } else {
        // The centre's path pierces a face (or GJK gave up): a contact unless the time-of-impact
        // search below finds none; the minimum is folded there, once the touch is confirmed.
        contact_in_step = true;
      }
    }
  }

  if (contact_in_step && !ball.in_contact) {
    // A new episode: find the first touch along the chord by conservative advancement (each step
    // advances by the gap over the speed, so it cannot jump past the first contact).
    double s = 1.0;
    Eigen::Vector3d body_p_contact = Eigen::Vector3d::Zero();
    double gap_at_s = 0.0;
    bool found = false;
    if (moved) {
      double s_try = 0.0;
      for (int k = 0; k < config_.time_of_impact_max_iterations; ++k) {
        const double d = point_distance(c0 + s_try * (c1 - c0), &body_p_contact);
        gap_at_s = d - reach;
        // Out of iterations (a grazing path): the first touch is still at or after s_try.
        if (gap_at_s <= config_.time_of_impact_tolerance ||
            k + 1 == config_.time_of_impact_max_iterations) {
          found = true;
          s = s_try;
          break;
        }
        s_try += gap_at_s / length;
        if (s_try > 1.0) break;  // the segment test was a false alarm (fattening, rounding)
      }
    }
    if (!found && overlap1) {
      // Static relative to the drone, or the search missed: report the overlap at the instant.
      s = 1.0;
      gap_at_s = point_distance(c1, &body_p_contact) - reach;
      found = true;
    }
    if (found) {
      const Eigen::Quaterniond q0(world_T_body_prev.linear());
      const Eigen::Quaterniond q1(world_T_body.linear());
      const Eigen::Vector3d world_p_body = (1.0 - s) * world_T_body_prev.translation() +
                                           s * world_T_body.translation();
      ContactEvent event;
      event.t = t_prev + s * (t - t_prev);
      event.ball_id = ball.id;
      event.world_p_contact = world_p_body + q0.slerp(s, q1) * body_p_contact;
      // A converged first touch is a touch (its gap is within the tolerance, either sign).
      event.penetration =
          gap_at_s < -config_.time_of_impact_tolerance ? std::max(0.0, -(gap_at_s + bow)) : 0.0;
      event.between_steps = !overlap1;
      events_.push_back(event);
      ++ball.contact_count;
      fold_min(ball, std::min(0.0, -event.penetration), false, event.t);
    }
    contact_in_step = found;
  }
  ball.in_contact = contact_in_step;

  cache.valid = true;
  cache.exact = exact1;
  cache.body_p = c1;
  cache.centre_distance = d1;
}

}  // namespace rvs::engine
