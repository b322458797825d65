// BM_RenderRgbd: one RGB-D frame of the onboard camera's scene (2 targets, 1 thrown ball, ground,
// backdrop; the drone is not in its own camera), colour and depth read back, at the D455's
// 848 × 480 and at 640 × 480. BM_DepthNoise: the stereo noise model on a rendered 848 × 480 depth.
#include <benchmark/benchmark.h>

#include <memory>
#include <string>

#include "engine/assets/asset_manifest.hpp"
#include "engine/render/rgbd_renderer.hpp"
#include "engine/sensors/depth_noise.hpp"
#include "engine/sim/scenario_spec.hpp"

namespace {

using rvs::engine::SceneItem;
using rvs::engine::SceneSnapshot;

// The default scenario seen from the hovering drone: targets 2.5 m ahead, a ball on its way in.
SceneSnapshot avoidance_scene(int ball_model) {
  SceneSnapshot scene;
  scene.world_T_camera.linear() << 0, 0, 1, 1, 0, 0, 0, 1, 0;  // looking north, level
  scene.world_T_camera.translation() = Eigen::Vector3d(0.1, 0.0, -1.5);
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(2.5, -0.25, -1.5), Eigen::Vector3d(2.5, 0.25, -1.5),
                                   Eigen::Vector3d(1.6, 0.1, -1.55)}) {
    SceneItem item;
    item.model = ball_model;
    item.world_T_item.translation() = p;
    scene.items.push_back(item);
  }
  return scene;
}

struct Fixture {
  explicit Fixture(int width, int height) {
    rvs::engine::CameraSpec camera;
    camera.width = width;
    camera.height = height;
    settings.intrinsics = camera.intrinsics();
    renderer = std::make_unique<rvs::engine::RgbdRenderer>(settings);
    ball = renderer->add_model(
        rvs::engine::load_asset(std::string(RVS_SOURCE_DIR) + "/assets/ball/manifest.json").model);
  }
  rvs::engine::RendererSettings settings;
  std::unique_ptr<rvs::engine::RgbdRenderer> renderer;
  int ball = -1;
};

void BM_RenderRgbd(benchmark::State& state) {
  Fixture f(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const SceneSnapshot scene = avoidance_scene(f.ball);
  cv::Mat bgr, depth;
  for (auto _ : state) {
    f.renderer->render(scene, &bgr, &depth);
    benchmark::DoNotOptimize(bgr.data);
    benchmark::DoNotOptimize(depth.data);
  }
  state.SetLabel(f.renderer->platform_description());
}
BENCHMARK(BM_RenderRgbd)->Args({848, 480})->Args({640, 480})->Unit(benchmark::kMillisecond)->UseRealTime();

// Arg: speckle in per mille. The worst case: every one of the 848 × 480 pixels has depth.
void BM_DepthNoise(benchmark::State& state) {
  rvs::engine::DepthNoiseSpec spec;
  spec.focal_px = rvs::engine::CameraSpec{}.intrinsics().fx;
  spec.speckle = state.range(0) / 1000.0;
  rvs::engine::DepthNoise noise(spec, rvs::engine::Random(1));
  const cv::Mat clean(480, 848, CV_32F, cv::Scalar(2.0f));
  cv::Mat depth = clean.clone();
  for (auto _ : state) {
    state.PauseTiming();
    clean.copyTo(depth);
    state.ResumeTiming();
    noise.apply(&depth);
    benchmark::DoNotOptimize(depth.data);
  }
}
BENCHMARK(BM_DepthNoise)->Arg(0)->Arg(20)->Unit(benchmark::kMillisecond)->UseRealTime();

// On the benchmark scene's rendered depth (ground within range and the balls).
void BM_DepthNoiseRendered(benchmark::State& state) {
  Fixture f(848, 480);
  cv::Mat bgr, rendered;
  f.renderer->render(avoidance_scene(f.ball), &bgr, &rendered);
  rvs::engine::DepthNoiseSpec spec;
  spec.focal_px = f.settings.intrinsics.fx;
  rvs::engine::DepthNoise noise(spec, rvs::engine::Random(1));
  cv::Mat depth = rendered.clone();
  for (auto _ : state) {
    state.PauseTiming();
    rendered.copyTo(depth);
    state.ResumeTiming();
    noise.apply(&depth);
    benchmark::DoNotOptimize(depth.data);
  }
  state.counters["valid_px"] = cv::countNonZero(rendered);
}
BENCHMARK(BM_DepthNoiseRendered)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
