// Compound states on R³ × … × S² × …: each component (Part) has a name, a geometry and offsets into
// the ambient vector and the tangent space, all computed in one place at compile time. The filter
// and the MPC address blocks only through Layout::ambient(Part) / Layout::tangent(Part).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cassert>

#include "interface/onboard_io.hpp"
#include "manifold/s2.hpp"

namespace rvs {

/// Every component a robocentric state may hold (paper Sec. II–III), all expressed in the body frame.
enum class Part : int {
  kP,     ///< target position p (m); with two targets, target i
  kV,     ///< drone velocity v (m/s)
  kPObs,  ///< obstacle position p_obs (m)
  kVObs,  ///< obstacle velocity v_obs (m/s)
  kG,     ///< gravity g on S²(9.81) (m/s²)
  kR,     ///< unit direction r from target i to target j, on S²(1)
  kBg,    ///< gyro bias b_g (rad/s)
  kBa,    ///< accelerometer bias b_a (m/s²)
};

enum class Geometry { kVector3, kSphere };

constexpr Geometry geometry_of(Part p) {
  return (p == Part::kG || p == Part::kR) ? Geometry::kSphere : Geometry::kVector3;
}
constexpr int tangent_size(Part p) { return geometry_of(p) == Geometry::kSphere ? 2 : 3; }
constexpr const char* name_of(Part p) {
  switch (p) {
    case Part::kP: return "p";
    case Part::kV: return "v";
    case Part::kPObs: return "p_obs";
    case Part::kVObs: return "v_obs";
    case Part::kG: return "g";
    case Part::kR: return "r";
    case Part::kBg: return "b_g";
    case Part::kBa: return "b_a";
  }
  return "?";
}

/// The ordered list of parts of one state manifold, e.g. StateLayout<kP, kV, kG, kR> for Eq. (2).
template <Part... Ps>
struct StateLayout {
  static constexpr int kParts = sizeof...(Ps);
  static constexpr std::array<Part, kParts> kOrder{Ps...};
  static constexpr int kAmbientDim = 3 * kParts;
  static constexpr int kTangentDim = (tangent_size(Ps) + ...);

  static constexpr bool has(Part p) {
    for (Part q : kOrder) if (q == p) return true;
    return false;
  }
  /// Offset of part p in the ambient vector (every part is stored as a 3-vector). Only for parts
  /// the layout has (check has()); others map to 0 so that no offset can ever index out of range.
  static constexpr int ambient(Part p) {
    for (int i = 0; i < kParts; ++i) if (kOrder[i] == p) return 3 * i;
    return 0;
  }
  /// Offset of part p in the tangent space (3 for vectors, 2 for spheres); same rule as ambient().
  static constexpr int tangent(Part p) {
    int offset = 0;
    for (Part q : kOrder) {
      if (q == p) return offset;
      offset += tangent_size(q);
    }
    return 0;
  }
};

/// Layout L with parts appended (the filter's state = the task state plus IMU biases).
template <class L, Part... More>
struct Append;
template <Part... Ps, Part... More>
struct Append<StateLayout<Ps...>, More...> {
  using type = StateLayout<Ps..., More...>;
};

/// A point on the manifold of layout L, stored as its ambient vector.
template <class L>
struct ManifoldState {
  using Layout = L;
  using Ambient = Eigen::Matrix<double, L::kAmbientDim, 1>;
  using Tangent = Eigen::Matrix<double, L::kTangentDim, 1>;

  Ambient x = Ambient::Zero();

  auto operator[](Part p) { assert(L::has(p)); return x.template segment<3>(L::ambient(p)); }
  auto operator[](Part p) const { assert(L::has(p)); return x.template segment<3>(L::ambient(p)); }

  /// this ⊞ d: vector parts add, sphere parts rotate (Eq. (17)).
  ManifoldState boxplus(const Tangent& d) const {
    ManifoldState out;
    for (Part p : L::kOrder) {
      const int a = L::ambient(p), t = L::tangent(p);
      if (geometry_of(p) == Geometry::kSphere) {
        out.x.template segment<3>(a) = s2::boxplus(x.template segment<3>(a), d.template segment<2>(t));
      } else {
        out.x.template segment<3>(a) = x.template segment<3>(a) + d.template segment<3>(t);
      }
    }
    return out;
  }

  /// this ⊟ y (Eqs. (15), (16)).
  Tangent boxminus(const ManifoldState& y) const {
    Tangent d;
    for (Part p : L::kOrder) {
      const int a = L::ambient(p), t = L::tangent(p);
      if (geometry_of(p) == Geometry::kSphere) {
        d.template segment<2>(t) = s2::boxminus(x.template segment<3>(a), y.x.template segment<3>(a));
      } else {
        d.template segment<3>(t) = x.template segment<3>(a) - y.x.template segment<3>(a);
      }
    }
    return d;
  }

  /// d((this ⊞ δ) ⊟ y)/dδ at δ = 0: identity blocks for vectors, the S² chart change for spheres.
  Eigen::Matrix<double, L::kTangentDim, L::kTangentDim> boxminus_jacobian(const ManifoldState& y) const {
    Eigen::Matrix<double, L::kTangentDim, L::kTangentDim> J;
    J.setZero();
    for (Part p : L::kOrder) {
      const int a = L::ambient(p), t = L::tangent(p);
      if (geometry_of(p) == Geometry::kSphere) {
        J.template block<2, 2>(t, t) =
            s2::boxminus_jacobian(x.template segment<3>(a), y.x.template segment<3>(a));
      } else {
        J.template block<3, 3>(t, t).setIdentity();
      }
    }
    return J;
  }

  bool all_finite() const { return x.allFinite(); }
};

/// The task manifolds of the paper.
using HoverOneTargetLayout = StateLayout<Part::kP, Part::kV, Part::kG>;              // Eq. (1), dim 8
using HoverTwoTargetsLayout = StateLayout<Part::kP, Part::kV, Part::kG, Part::kR>;   // Eq. (2), dim 10
using AvoidLayout =
    StateLayout<Part::kP, Part::kV, Part::kPObs, Part::kVObs, Part::kG, Part::kR>;  // Eq. (5), dim 16

}  // namespace rvs
