// The pinhole projection matrix (see pinhole_projection.hpp for the conventions).
#include "engine/render/pinhole_projection.hpp"

namespace rvs::engine {

Eigen::Matrix4d clip_from_camera(const CameraIntrinsics& k, double near, double far) {
  // x_ndc = 2 (u + ½) / W − 1 with u = fx x/z + cx, so x_clip = (2 fx / W) x + ((2 cx + 1 − W) / W) z.
  const double w = k.width, h = k.height;
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m(0, 0) = 2.0 * k.fx / w;
  m(0, 2) = (2.0 * k.cx + 1.0 - w) / w;
  m(1, 1) = 2.0 * k.fy / h;
  m(1, 2) = (2.0 * k.cy + 1.0 - h) / h;
  // z_ndc = −1 at near and +1 at far (GL's default depth range).
  m(2, 2) = (far + near) / (far - near);
  m(2, 3) = -2.0 * far * near / (far - near);
  m(3, 2) = 1.0;
  return m;
}

}  // namespace rvs::engine
