// The whole loop on rendered pixels: EGL RGB-D frames → onboard blob detection → filter → iMPC →
// flight controller. Same claims as the oracle runs in simulation_test.cpp, now with real
// perception in the loop, plus byte-identical replays (rendering included).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/sim/simulation.hpp"
#include "support/temp_files.hpp"

namespace rvs::engine {
namespace {

std::string temp_dir(const std::string& name) { return testing::fresh_temp_dir("rvs_camera_loop_", name); }
using testing::read_file;

TEST(CameraLoop, HoversInFrontOfTwoTargetsOnRenderedFrames) {
  ScenarioSpec spec;
  ASSERT_EQ(spec.perception, PerceptionMode::kCamera) << "camera perception is the default";
  spec.name = "hover-two-targets-camera";
  spec.onboard.task = Task::kHoverTwoTargets;
  spec.throws.clear();
  spec.duration = 8.0;
  RunOptions options;
  options.write_files = false;
  const RunSummary s = run_scenario(spec, options);
  EXPECT_TRUE(s.complete) << s.error;
  EXPECT_TRUE(s.collisions.empty());
  EXPECT_NE(s.camera_platform.find("EGL"), std::string::npos) << s.camera_platform;
  // The 0.5 m excitation shows, then the paper's hover bound holds (measured: 0.03 m at the end).
  EXPECT_GT(s.max_position_error_m, 0.4);
  EXPECT_LT(s.final_position_error_m, 0.07);
  EXPECT_LT(s.max_position_error_m, 1.2);
}

TEST(CameraLoop, DodgesThe74MetrePerSecondThrowOnRenderedFrames) {
  // Six seeds of the paper's episode 1, as in simulation_test.cpp; rvs_avoid_settings() has the
  // sweep numbers behind these counts.
  int no_contact = 0, airborne = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    ScenarioSpec spec;
    spec.seed = seed;
    RunOptions options;
    options.write_files = false;
    const RunSummary s = run_scenario(spec, options);
    ASSERT_TRUE(s.complete) << s.error;
    no_contact += s.collisions.empty();
    bool high = true;
    for (const auto& e : s.expectations)
      if (e.text.find("altitude") != std::string::npos) high = e.passed;
    airborne += high;
  }
  std::printf("camera dodges over 6 seeds: %d without contact, %d stayed airborne\n", no_contact, airborne);
  EXPECT_GE(no_contact, 5);
  EXPECT_GE(airborne, 5);
}

TEST(CameraLoop, HoldsTheHoverWhenAFifthOfTheFramesAreLost) {
  // A fault: 20 % of the camera frames never arrive. The filter predicts through the
  // gaps on the IMU; the hover must still meet the paper's bound.
  ScenarioSpec spec;
  spec.onboard.task = Task::kHoverTwoTargets;
  spec.throws.clear();
  spec.duration = 8.0;
  spec.camera.frame_drop = 0.2;
  RunOptions options;
  options.write_files = false;
  const RunSummary s = run_scenario(spec, options);
  ASSERT_TRUE(s.complete) << s.error;
  const int frames = static_cast<int>(spec.duration * spec.camera.rate_hz);  // 480
  EXPECT_NEAR(s.faults.frames_dropped, 0.2 * frames, 3.0 * std::sqrt(frames * 0.2 * 0.8)) << "binomial, ±3σ";
  // Every frame is either processed or dropped; the last one may still be in flight at the end.
  EXPECT_LE(s.faults.frames_processed + s.faults.frames_dropped, frames);
  EXPECT_GE(s.faults.frames_processed + s.faults.frames_dropped, frames - 1);
  EXPECT_LT(s.final_position_error_m, 0.07);
}

TEST(CameraLoop, RenderedRunsReplayByteForByte) {
  ScenarioSpec spec;
  spec.duration = 3.5;  // through the throw at 3 s: the ball is rendered too
  RunOptions a, b;
  a.out_dir = temp_dir("a");
  b.out_dir = temp_dir("b");
  run_scenario(spec, a);
  run_scenario(spec, b);
  const std::string ta = read_file(a.out_dir + "/telemetry.csv");
  EXPECT_GT(ta.size(), 10000u);
  EXPECT_EQ(ta, read_file(b.out_dir + "/telemetry.csv"));
}

}  // namespace
}  // namespace rvs::engine
