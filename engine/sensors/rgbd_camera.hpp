// The onboard RGB-D camera (Intel D455): renders what the camera sees at the capture time through
// the EGL renderer, adds stereo-like depth noise, and delivers the frame after the camera latency,
// stamped with its capture time — as a driver hands frames to the flight computer.
//
// Rendering runs on the camera's own thread, as on the real drone the camera works while the
// flight computer computes: capture() queues the scene and returns at once; the camera thread
// renders the queued frames in capture order; deliver() waits only if its frame is not rendered
// yet, which is one camera latency after its capture. The loop can thus run ahead of the
// renderer by up to the frames in flight, and the camera thread never waits for a capture while
// a frame is queued. The camera thread only draws and reads frames back; deliver() finishes each
// (packs the colour to BGR, adds the depth noise and holes) on the caller's thread. Frames depend
// only on their scene snapshot and the noise generators, which deliver() uses in capture order
// (frames are delivered in that order), so runs stay byte-identical.
#pragma once

#include <Eigen/Geometry>
#include <condition_variable>
#include <exception>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "engine/core/random.hpp"
#include "engine/render/rgbd_renderer.hpp"
#include "engine/sensors/depth_noise.hpp"
#include "engine/sim/scenario_spec.hpp"
#include "interface/rgbd_frame.hpp"

namespace rvs::engine {

class RgbdCamera {
 public:
  /// Throws RenderError when no EGL platform works, std::invalid_argument for impossible specs.
  RgbdCamera(const CameraSpec& spec, const Eigen::Isometry3d& body_T_camera, Random rng,
             RenderPlatform platform = RenderPlatform::kAuto);
  ~RgbdCamera();
  RgbdCamera(const RgbdCamera&) = delete;
  RgbdCamera& operator=(const RgbdCamera&) = delete;

  /// Uploads a model to the renderer (on the camera thread; waits); the handle goes into
  /// SceneItem::model.
  int add_model(const Model& model);

  /// Captures a frame at time t from the drone pose: scene->world_T_camera is set here, the items
  /// are the caller's. The frame waits `latency` before deliver() hands it out. `holes`: a fault,
  /// blocks of its depth image lost (drawn from the fault stream at delivery, in capture order).
  void capture(double t, const Eigen::Isometry3d& world_T_body, SceneSnapshot* scene, const DepthHoles& holes = {});

  /// The fault stream (depth holes); set before the first capture. Default: a fixed seed.
  void set_fault_stream(Random rng) { hole_rng_ = rng; }

  /// The oldest captured frame whose delivery time has come, or null. Valid until the next capture.
  const RgbdFrame* deliver(double t);

  std::string platform_description() const { return platform_; }
  const CameraIntrinsics& intrinsics() const { return intrinsics_; }
  /// Render time of the last delivered frame (ms): drawing and read-back on the camera thread plus
  /// the packing and noise at delivery.
  double last_render_ms() const { return last_render_ms_; }

 private:
  void run();
  void wait_idle();             // until every queued frame is rendered; rethrows what the thread threw
  void release_delivered();
  void finish(int slot);        // BGR packing, noise and holes of a rendered frame (caller's thread)

  CameraSpec spec_;
  CameraIntrinsics intrinsics_;
  Eigen::Isometry3d body_T_camera_;
  RgbdRenderer renderer_;
  DepthNoise noise_;
  Random hole_rng_{0x6d3b9e2c41a5f087ULL};
  std::string platform_;
  // Frames in flight: at most ⌈latency · rate⌉ + 1; their pixel buffers are allocated once.
  std::vector<RgbdFrame> queue_;
  std::vector<SceneSnapshot> scenes_;  // per queue slot: what its frame shows (items' capacity kept)
  std::vector<cv::Mat> rgba_;       // per queue slot: the colour as read back, before packing
  std::vector<DepthHoles> holes_;   // per queue slot: the holes to punch at delivery
  std::vector<double> render_ms_;   // per queue slot
  std::vector<char> rendered_;      // per queue slot: the camera thread has finished it (guarded)
  int head_ = 0, size_ = 0;
  bool delivered_pending_ = false;  // the head was handed out and is released on the next call
  double last_render_ms_ = 0.0;

  // The camera thread and what it is handed (guarded by mutex_): the queued frames are the
  // `pending_` slots from `render_slot_` on.
  std::mutex mutex_;
  std::condition_variable changed_;
  int pending_ = 0;
  int render_slot_ = 0;
  bool stop_ = false;
  const Model* job_model_ = nullptr;  // a model to upload (add_model), null when none
  int job_handle_ = -1;
  std::exception_ptr error_;
  std::thread thread_;
};

}  // namespace rvs::engine
