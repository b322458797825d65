// The sphere S²(ρ) as used for gravity (ρ = g) and the target direction (ρ = 1), with the IKFoM
// charts of paper Eq. (15): tangent coordinates are rotation angles in radians, whatever ρ is.
#pragma once

#include "interface/eigen_types.hpp"

namespace rvs {

/// Free functions on a point x of S²(‖x‖) held as a plain 3-vector, so compound states can store
/// sphere components inline. The radius is always the norm of the point operated on.
namespace s2 {

/// B(x): orthonormal basis of the tangent plane at x (columns b1, b2 with b1 × b2 = x/‖x‖).
/// The IKFoM minimal-rotation basis away from -ρe3; a Gram–Schmidt basis from e1 near it, which
/// stays exactly tangent (the IKFoM fallback [e1, -e2] is tangent only at -ρe3 itself).
Mat32 basis(const Vec3& x);

/// x ⊞ u = Exp(B(x) u) x, u in radians.
Vec3 boxplus(const Vec3& x, const Vec2& u);

/// x ⊟ y = θ B(y)ᵀ (y × x)/‖y × x‖, θ the angle from y to x (paper Eq. (15)). 0 for x = y;
/// (π, 0) for antipodal points, where the direction is undefined.
Vec2 boxminus(const Vec3& x, const Vec3& y);

/// x ⊕ w = Exp(w) x for a rotation vector w (rad).
Vec3 oplus(const Vec3& x, const Vec3& w);

/// d((x ⊞ δ) ⊟ y)/dδ at δ = 0: how chart coordinates about y move when x moves in its own chart.
/// The identity when x = y. Used to re-express errors between charts (MPC cost, iterated update).
Mat2 boxminus_jacobian(const Vec3& x, const Vec3& y);

/// d(x ⊞ δ)/dδ at δ = 0 in ambient coordinates: -hat(x) B(x).
Mat32 boxplus_jacobian(const Vec3& x);

}  // namespace s2

/// A point of S²(ρ) as a value type, for code that handles one sphere quantity on its own.
class S2 {
 public:
  /// A point with radius ‖x‖ (> 0).
  explicit S2(const Vec3& x) : x_(x) {}
  /// The point radius · direction/‖direction‖.
  S2(const Vec3& direction, double radius) : x_(direction.normalized() * radius) {}

  const Vec3& vec() const { return x_; }
  double radius() const { return x_.norm(); }

  Mat32 basis() const { return s2::basis(x_); }
  S2 boxplus(const Vec2& u) const { return S2(s2::boxplus(x_, u)); }
  Vec2 boxminus(const S2& y) const { return s2::boxminus(x_, y.x_); }
  S2 oplus(const Vec3& w) const { return S2(s2::oplus(x_, w)); }

 private:
  Vec3 x_;
};

}  // namespace rvs
