// BM_DetectTargets: onboard perception (colour mask, SimpleBlobDetector, depth, tracking) on an
// EGL-rendered D455 frame (848 × 480) of the default layout — two targets 2.5 m ahead and a thrown
// ball 1.5 m out — with the camera's depth noise. The frame is rendered once; only perception is
// timed.
#include <benchmark/benchmark.h>

#include <array>

#include "engine/assets/asset_manifest.hpp"
#include "engine/core/random.hpp"
#include "engine/render/rgbd_renderer.hpp"
#include "engine/sensors/depth_noise.hpp"
#include "engine/sim/scenario_spec.hpp"
#include "perception/perception.hpp"

namespace {

// Frames of the default layout: [0] the targets alone (as at take-off), [1] with the thrown ball.
std::array<rvs::RgbdFrame, 2> default_frames(int width, int height) {
  using namespace rvs::engine;
  CameraSpec spec;
  spec.width = width;
  spec.height = height;
  RendererSettings rs;
  rs.intrinsics = spec.intrinsics();
  RgbdRenderer renderer(rs);
  const int ball = renderer.add_model(load_asset(std::string(RVS_SOURCE_DIR) + "/assets/ball/manifest.json").model);
  SceneSnapshot scene;
  // Camera at the drone's start looking along world x (body x = camera z; camera x = body y).
  Eigen::Matrix3d R;
  R << 0, 0, 1, 1, 0, 0, 0, 1, 0;
  scene.world_T_camera.linear() = R;
  scene.world_T_camera.translation() = Eigen::Vector3d(0.1, 0.0, -1.5);
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(2.5, -0.25, -1.5), Eigen::Vector3d(2.5, 0.25, -1.5),
                                   Eigen::Vector3d(1.6, 0.05, -1.55)}) {
    SceneItem item;
    item.model = ball;
    item.world_T_item.translation() = p;
    scene.items.push_back(item);
  }
  DepthNoiseSpec ns;
  ns.focal_px = rs.intrinsics.fx;
  DepthNoise noise(ns, Random(3));
  std::array<rvs::RgbdFrame, 2> frames;
  for (int i = 1; i >= 0; --i) {
    rvs::RgbdFrame& f = frames[i];
    f.intrinsics = rs.intrinsics;
    f.t_capture = 0.025 * i;
    renderer.render(scene, &f.bgr, &f.depth);
    noise.apply(&f.depth);
    scene.items.pop_back();
  }
  return frames;
}

void BM_DetectTargets(benchmark::State& state) {
  auto frames = default_frames(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  rvs::perception::Perception perception;
  rvs::TargetMeasurements z;
  perception.process(frames[0], &z);  // acquire the targets, then time frames with the ball
  rvs::RgbdFrame& frame = frames[1];
  int observations = 0;
  for (auto _ : state) {
    frame.t_capture += 0.025;
    perception.process(frame, &z);
    observations = z.count;
  }
  state.counters["blobs"] = static_cast<double>(perception.blobs().size());
  state.counters["observations"] = observations;
}
BENCHMARK(BM_DetectTargets)->Args({848, 480})->Args({640, 480})->Unit(benchmark::kMillisecond);

}  // namespace
