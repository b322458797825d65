// What the renderer reads each frame: poses, model handles and colours. It is filled from the game
// loop's state; the renderer never touches Bullet.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace rvs::engine {

/// One model instance in the scene.
struct SceneItem {
  int model = -1;  ///< handle from RgbdRenderer::add_model
  Eigen::Isometry3d world_T_item = Eigen::Isometry3d::Identity();  ///< metres, W (NED)
  Eigen::Vector3f colour = Eigen::Vector3f::Constant(-1.f);  ///< linear RGB; < 0: the parts' own colours
  bool visible = true;
};

/// A frame's scene as the camera sees it.
struct SceneSnapshot {
  /// Camera frame = OpenCV optical (x right, y down, z forward).
  Eigen::Isometry3d world_T_camera = Eigen::Isometry3d::Identity();
  std::vector<SceneItem> items;
  bool ground = true;    ///< the z = 0 plane of the NED world, a muted grey checker
  bool backdrop = true;  ///< a sky at infinity behind everything (depth 0); else black
};

}  // namespace rvs::engine
