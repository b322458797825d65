// Fixed-size Eigen aliases shared by the onboard stack and its settings (onboard_settings.hpp).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace rvs {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Vec4 = Eigen::Vector4d;
using Mat2 = Eigen::Matrix2d;
using Mat3 = Eigen::Matrix3d;
using Mat32 = Eigen::Matrix<double, 3, 2>;

}  // namespace rvs
