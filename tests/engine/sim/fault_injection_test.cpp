// Faults end to end, oracle perception: nominal flights raise no false alarms, a faulty
// run replays byte for byte, and summary.json / telemetry report what was injected and how the
// stack responded. The scenarios under scripts/faults/ fly each fault against its expectations.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/scenario/scenario_script.hpp"
#include "engine/sim/simulation.hpp"
#include "dodge_stats.hpp"
#include "support/temp_files.hpp"

namespace rvs::engine {
namespace {

std::string temp_dir(const std::string& name) { return testing::fresh_temp_dir("rvs_fault_test_", name); }
using testing::read_file;

// Nominal flights must not trip the fault handling: no re-initialisation, every command bounded.
// Over six seeds of the default dodge (the hardest nominal flight: 7 rad/s, 16 m/s², a ball that
// may graze the drone) and of the hover.
TEST(FaultInjection, NominalFlightsRaiseNoFalseAlarms) {
  for (Task task : {Task::kAvoid, Task::kHoverTwoTargets}) {
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
      const RunSummary s = dodge::fly_oracle(task, seed, task == Task::kAvoid);
      const FaultReport& f = s.faults;
      EXPECT_EQ(f.filter_reset_count, 0) << to_string(task) << " seed " << seed;
      EXPECT_EQ(f.commands_non_finite + f.commands_out_of_bounds, 0) << to_string(task) << " seed " << seed;
      EXPECT_EQ(f.commands_repaired, 0);
      EXPECT_EQ(f.imu_rejected.non_finite + f.imu_rejected.saturated + f.imu_rejected.frozen, 0);
      // A dodge's contact can step the rate: held back one sample, then accepted, never more.
      if (task != Task::kAvoid) {
        EXPECT_EQ(f.imu_rejected.spikes, 0) << "seed " << seed;
      }
      EXPECT_LT(f.max_mean_nis, 8.0);
      EXPECT_EQ(f.commands, 300);  // 6 s at 50 Hz
    }
  }
}

const char* kFaultyHover = R"(
  scenario{ name = "faulty", duration = 6, seed = 3, perception = "oracle" }
  controller{ task = "hover" }
  imu{ spike_rate = 5, spike_gyro = 25, spike_accel = 150 }
  camera{ frame_drop = 0.2 }
  at(3.0, function() imu_freeze{ duration = 1.0, name = "frozen" } end)
  at(4.5, function() depth_holes{ duration = 1.0, fraction = 0.5 } end)
)";

RunSummary run_script(const std::string& text, const std::string& out_dir) {
  auto script = ScenarioScriptLua::load_string(text, "faulty.lua");
  RunOptions options;
  options.out_dir = out_dir;
  options.script = script.get();
  return run_scenario(script->spec(), options);
}

TEST(FaultInjection, AFaultyRunReplaysByteForByteAndReportsItsFaults) {
  const std::string a = temp_dir("replay_a"), b = temp_dir("replay_b");
  const RunSummary s = run_script(kFaultyHover, a);
  run_script(kFaultyHover, b);
  const std::string ta = read_file(a + "/telemetry.csv");
  EXPECT_GT(ta.size(), 10000u);
  EXPECT_EQ(ta, read_file(b + "/telemetry.csv"));

  ASSERT_TRUE(s.complete) << s.error;
  const FaultReport& f = s.faults;
  EXPECT_GT(f.imu_spikes, 10);
  // The freeze starts at the 3.000 s tick, after the sample due then was taken: 3.0025 … 3.9975 s.
  EXPECT_EQ(f.imu_frozen, 399);
  // 1 s of frames at the default 60 Hz, less the 20 % dropped: binomial(60, 0.8) = 48 ± 3.1.
  EXPECT_NEAR(f.depth_hole_frames, 48, 10);
  EXPECT_GT(f.frames_dropped, 20);
  // Every spike was caught, and every frozen sample from the eighth identical one on (the last
  // live sample and six frozen repeats pass before the run is long enough to tell).
  EXPECT_EQ(f.imu_rejected.spikes, f.imu_spikes);
  EXPECT_EQ(f.imu_rejected.frozen, 399 - (ImuSanitySettings{}.frozen_after - 2));
  EXPECT_GT(f.degraded_imu_s, 0.99);
  EXPECT_EQ(f.commands_non_finite + f.commands_out_of_bounds, 0);

  // summary.json and the telemetry columns say the same.
  const auto j = nlohmann::json::parse(read_file(a + "/summary.json"));
  const auto& jf = j.at("faults");
  EXPECT_EQ(jf.at("injected").at("imu_frozen_samples"), 399);
  EXPECT_EQ(jf.at("imu_rejected").at("spikes"), f.imu_spikes);
  EXPECT_EQ(jf.at("filter_resets"), f.filter_reset_count);
  EXPECT_EQ(jf.at("commands").at("out_of_bounds"), 0);
  EXPECT_TRUE(jf.at("time_in_mode_s").contains("prediction_only"));
  std::istringstream csv(ta);
  std::string header, row;
  std::getline(csv, header);
  for (const char* column : {",onboard_mode,", ",filter_resets,", ",imu_rejected,", ",mean_nis,", ",imu_frozen,", ",depth_holes"}) {
    EXPECT_NE(header.find(column), std::string::npos) << column;
  }
  std::vector<std::string> names;
  std::istringstream header_cells(header);
  for (std::string name; std::getline(header_cells, name, ',');) names.push_back(name);
  auto column = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(names.begin(), names.end(), name) - names.begin());
  };
  const std::size_t frozen_column = column("imu_frozen"), mode_column = column("onboard_mode");
  ASSERT_LT(frozen_column, names.size());
  ASSERT_LT(mode_column, names.size());
  int frozen_rows = 0, degraded_rows = 0;
  while (std::getline(csv, row)) {
    std::vector<double> v;
    std::istringstream cells(row);
    // An empty cell has no value at that instant (no ball yet): NaN here.
    for (std::string cell; std::getline(cells, cell, ',');) v.push_back(cell.empty() ? std::nan("") : std::stod(cell));
    frozen_rows += v.at(frozen_column) == 1.0;
    degraded_rows += v.at(mode_column) == 2.0;  // OnboardMode::kDegradedImu
  }
  EXPECT_EQ(frozen_rows, 99);  // rows at 3.01 … 3.99 s (the 3.00 s row is written before the event)
  EXPECT_GE(degraded_rows, 95);
}

}  // namespace
}  // namespace rvs::engine
