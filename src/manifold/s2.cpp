// S² charts. All formulas work on the unit direction; the radius only scales the point.
#include "manifold/s2.hpp"

#include <algorithm>
#include <cmath>

#include "manifold/so3.hpp"

namespace rvs::s2 {
namespace {

// Below this value of 1 + n3 the IKFoM basis loses digits to cancellation in 1/(1 + n3); switch to
// the Gram–Schmidt basis (≈ 8° around the south pole).
constexpr double kSouthPoleMargin = 1e-2;
// ‖y × x‖ below this counts as parallel.
constexpr double kParallel = 1e-12;

}  // namespace

Mat32 basis(const Vec3& x) {
  const Vec3 n = x.normalized();
  Mat32 B;
  if (1.0 + n.z() > kSouthPoleMargin) {
    const double k = 1.0 / (1.0 + n.z());
    B << 1.0 - n.x() * n.x() * k, -n.x() * n.y() * k,  //
        -n.x() * n.y() * k, 1.0 - n.y() * n.y() * k,     //
        -n.x(), -n.y();
  } else {
    // e1 is far from n here (|n1| < 0.15), so the projection never degenerates.
    const Vec3 b1 = (Vec3::UnitX() - n.x() * n).normalized();
    B.col(0) = b1;
    B.col(1) = n.cross(b1);
  }
  return B;
}

Vec3 boxplus(const Vec3& x, const Vec2& u) { return so3::Exp(basis(x) * u) * x; }

Vec3 oplus(const Vec3& x, const Vec3& w) { return so3::Exp(w) * x; }

Vec2 boxminus(const Vec3& x, const Vec3& y) {
  const Vec3 nx = x.normalized();
  const Vec3 ny = y.normalized();
  const Vec3 a = ny.cross(nx);
  const double s = a.norm();
  const double c = ny.dot(nx);
  if (s < kParallel) {
    if (c > 0.0) return basis(y).transpose() * a;  // θ/s -> 1
    return Vec2(M_PI, 0.0);
  }
  return (std::atan2(s, c) / s) * (basis(y).transpose() * a);
}

Mat32 boxplus_jacobian(const Vec3& x) { return -so3::hat(x) * basis(x); }

Mat2 boxminus_jacobian(const Vec3& x, const Vec3& y) {
  // w(n) = θ a/s with a = ny × n, s = ‖a‖, c = ny·n, θ = atan2(s, c):
  //   dw/dn = (θ/s) [ny]× + a [ (c/s - θ/s²)(aᵀ/s) [ny]× - nyᵀ ]
  // and dn/dδ = -[n]× B(x) (unit radius), so J = B(y)ᵀ (dw/dn) (-[n]× B(x)).
  const Vec3 nx = x.normalized();
  const Vec3 ny = y.normalized();
  const Vec3 a = ny.cross(nx);
  const double s = a.norm();
  const double c = ny.dot(nx);
  const Mat3 Y = so3::hat(ny);
  // Near x = y: (c/s - θ/s²)/s -> -2/3 as s -> 0 (c ≈ 1 - s²/2, θ ≈ s + s³/6); the closed form
  // cancels there. Near the antipode (c < 0) nothing cancels, and the Jacobian really grows as θ/s:
  // the closed form holds, with s kept off zero (exactly antipodal, the error's direction is a
  // choice, boxminus's (π, 0)).
  const double theta = std::atan2(s, c);
  const bool near_y = c > 0.0 && s < 1e-4;
  const double s_safe = std::max(s, kParallel);
  const double theta_over_s = near_y ? (s > 0.0 ? theta / s : 1.0) : theta / s_safe;
  const double k = near_y ? -2.0 / 3.0 : (c / s_safe - theta / (s_safe * s_safe)) / s_safe;
  const Mat3 dw_dn = theta_over_s * Y + a * (k * a.transpose() * Y - ny.transpose());
  return basis(y).transpose() * dw_dn * (-so3::hat(nx) * basis(x));
}

}  // namespace rvs::s2
