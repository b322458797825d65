// SO(3) exponential and logarithm (Rodrigues), with the small-angle branches the filter and the
// MPC need when body rates are near zero. Rotation vectors are in radians.
#pragma once

#include "interface/eigen_types.hpp"

namespace rvs::so3 {

/// Skew-symmetric matrix: hat(a) * b == a.cross(b).
inline Mat3 hat(const Vec3& a) {
  Mat3 m;
  m << 0.0, -a.z(), a.y(),  //
      a.z(), 0.0, -a.x(),   //
      -a.y(), a.x(), 0.0;
  return m;
}

/// Exp: rotation vector (rad) -> rotation matrix, paper Eq. (8).
Mat3 Exp(const Vec3& w);

/// Log: rotation matrix -> rotation vector (rad), ||w|| <= pi. Robust near 0 and near pi.
Vec3 Log(const Mat3& R);

/// Right Jacobian J_r(w): Exp(w + d) ~= Exp(w) Exp(J_r(w) d) for small d.
Mat3 right_jacobian(const Vec3& w);

}  // namespace rvs::so3
