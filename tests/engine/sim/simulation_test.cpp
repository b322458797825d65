// The game loop end to end with oracle perception (camera_loop_test.cpp flies on rendered frames): determinism, the first flights (hover in front
// of two targets; dodging a 7.4 m/s throw), and the telemetry/summary files.
#include "engine/sim/simulation.hpp"
#include "engine/sim/telemetry.hpp"
#include "flight_computer/flight_computer.hpp"
#include "dodge_stats.hpp"
#include "support/temp_files.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

namespace rvs::engine {
namespace {

std::string temp_dir(const std::string& name) { return testing::fresh_temp_dir("rvs_sim_test_", name); }
using testing::read_file;

ScenarioSpec short_avoid() {
  ScenarioSpec s;
  s.perception = PerceptionMode::kOracle;
  s.duration = 4.0;
  s.throws[0].t = 2.0;
  return s;
}

TEST(Simulation, SameSeedGivesByteIdenticalTelemetryAndADifferentSeedDoesNot) {
  RunOptions a, b, c;
  a.out_dir = temp_dir("det_a");
  b.out_dir = temp_dir("det_b");
  c.out_dir = temp_dir("det_c");
  ScenarioSpec spec = short_avoid();
  run_scenario(spec, a);
  run_scenario(spec, b);
  spec.seed += 1;
  run_scenario(spec, c);
  const std::string ta = read_file(a.out_dir + "/telemetry.csv");
  EXPECT_GT(ta.size(), 10000u);
  EXPECT_EQ(ta, read_file(b.out_dir + "/telemetry.csv"));
  EXPECT_NE(ta, read_file(c.out_dir + "/telemetry.csv"));
}

// rvs view steps a LiveRun a frame at a time: any chunking must write what run_scenario() writes.
TEST(Simulation, LiveRunSteppedInUnevenChunksWritesTheSameTelemetryAsRunScenario) {
  RunOptions a, b;
  a.out_dir = temp_dir("live_a");
  b.out_dir = temp_dir("live_b");
  const ScenarioSpec spec = short_avoid();
  const RunSummary whole = run_scenario(spec, a);
  LiveRun live(spec, b);
  EXPECT_EQ(live.total_ticks(), 4000);
  int chunk = 1;
  while (!live.done()) {
    const std::int64_t before = live.tick();
    EXPECT_EQ(live.step_ticks(chunk), std::min<std::int64_t>(chunk, 4000 - before));
    chunk = chunk % 37 + 3;
  }
  EXPECT_EQ(live.tick(), 4000);
  EXPECT_EQ(live.step_ticks(5), 0) << "nothing to step after the end";
  const RunSummary chunked = live.finish();
  EXPECT_TRUE(chunked.complete);
  EXPECT_EQ(chunked.collisions.size(), whole.collisions.size());
  EXPECT_EQ(chunked.min_clearance_m, whole.min_clearance_m);
  EXPECT_EQ(read_file(a.out_dir + "/telemetry.csv"), read_file(b.out_dir + "/telemetry.csv"));
}

// What a script asks for is a command: numbered and checked at once (an impossible one fails at
// the script's line), applied to the world by the next events stage, never by the script itself.
TEST(Simulation, ScriptActionsAreQueuedAndTheEventsStageAppliesThem) {
  RunOptions o;
  o.write_files = false;
  ScenarioSpec spec = short_avoid();
  spec.throws.clear();
  LiveRun live(spec, o);
  live.step_ticks(100);
  SimulationControl& sim = live.control();
  ThrowSpec th;
  EXPECT_EQ(sim.throw_ball(th, "queued"), 1);
  EXPECT_TRUE(live.view_state().balls.empty()) << "the action itself must not touch the world";
  live.step_ticks(1);
  EXPECT_EQ(live.view_state().balls.size(), 1u) << "the events stage applies it";

  ForceDisturbance f;
  f.force = Eigen::Vector3d(0.1, 0.0, 0.0);
  f.duration = 0.5;
  for (int i = 0; i < 16; ++i) EXPECT_EQ(sim.push(f, ""), 2 + i);
  // None of the 16 is in force yet, but each holds a slot: the 17th cannot be applied.
  EXPECT_THROW(sim.push(f, ""), std::invalid_argument);
  live.step_ticks(1);
  EXPECT_THROW(sim.push(f, ""), std::invalid_argument) << "all 16 are in force now";
  th.speed = 0.5;  // cannot reach the drone from 5 m: refused when asked, with the minimum speed
  EXPECT_THROW(sim.throw_ball(th, ""), std::invalid_argument);
  EXPECT_EQ(live.finish().events.size(), 17u);
}

TEST(Simulation, LiveRunStoppedEarlyIsIncomplete) {
  RunOptions o;
  o.out_dir = temp_dir("live_stop");
  LiveRun live(short_avoid(), o);
  EXPECT_EQ(live.step_ticks(500), 500);
  EXPECT_DOUBLE_EQ(live.time(), 0.5);
  EXPECT_GT(live.view_state().world_T_body.translation().norm(), 1.0) << "the drone starts 1.5 m up";
  live.stop();
  EXPECT_TRUE(live.done());
  const RunSummary s = live.finish();
  EXPECT_FALSE(s.complete);
  EXPECT_FALSE(s.passed);
  EXPECT_NEAR(s.sim_time_s, 0.5, 1e-12);
}

// A script whose tick fails at t = 0.2 s the way rvs itself can fail (OpenCV, memory), or asks the
// run to stop there.
class FailingScript : public ScenarioScript {
 public:
  explicit FailingScript(bool interrupt) : interrupt_(interrupt) {}
  void on_tick(double t, SimulationControl&) override {
    if (t < 0.2) return;
    if (interrupt_) throw RunInterrupted("a stop was requested");
    throw std::bad_alloc();
  }

 private:
  bool interrupt_;
};

TEST(Simulation, AnInternalErrorEndsTheRunWithItsTelemetryAndAnIncompleteSummary) {
  RunOptions o;
  o.out_dir = temp_dir("internal");
  FailingScript script(false);
  o.script = &script;
  const RunSummary s = run_scenario(short_avoid(), o);
  EXPECT_TRUE(s.internal_error);
  EXPECT_FALSE(s.complete);
  EXPECT_FALSE(s.passed);
  EXPECT_NE(s.error.find("internal error at t = 0.2 s"), std::string::npos) << s.error;
  const auto summary = nlohmann::json::parse(read_file(o.out_dir + "/summary.json"));
  EXPECT_EQ(summary["complete"], false);
  EXPECT_EQ(summary["internal_error"], true);
  EXPECT_GT(s.telemetry_rows, 10u);

  o.out_dir = temp_dir("interrupted");
  FailingScript stop(true);
  o.script = &stop;
  const RunSummary i = run_scenario(short_avoid(), o);
  EXPECT_FALSE(i.complete);
  EXPECT_FALSE(i.internal_error);
  EXPECT_TRUE(i.error.empty()) << "a stop is not an error: " << i.error;
}

TEST(Simulation, NamesThatAreNotUtf8AreReplacedInSummaryJson) {
  RunSummary s;
  s.scenario = "bad \xff name";
  s.source = "dir/\xc3(.lua";
  const std::string dir = temp_dir("utf8");
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/summary.json";
  write_summary_json(s, path);
  const auto j = nlohmann::json::parse(read_file(path));
  EXPECT_EQ(j["scenario"], "bad \xef\xbf\xbd name");
}

TEST(Simulation, HoversInFrontOfTwoTargetsWithOraclePerception) {
  ScenarioSpec spec;
  spec.perception = PerceptionMode::kOracle;
  spec.name = "hover-two-targets";
  spec.onboard.task = Task::kHoverTwoTargets;
  spec.throws.clear();
  spec.duration = 8.0;
  RunOptions options;
  options.out_dir = temp_dir("hover");
  const RunSummary s = run_scenario(spec, options);
  EXPECT_TRUE(s.complete);
  EXPECT_TRUE(s.collisions.empty());
  // Holds position in front of the targets within the paper's 0.07 m (measured ~0.025 m; it was a
  // 0.12 m offset and a pitch limit cycle while the LQR terminal cost was the placeholder goal's).
  EXPECT_GT(s.max_position_error_m, 0.4) << "the 0.5 m excitation must show";
  EXPECT_LT(s.final_position_error_m, 0.07);
  EXPECT_LT(s.max_position_error_m, 1.2);
}

// Episode 1 (oracle, tuning seeds 1-6, the same aimed throws): the avoid task dodges at least five
// without any contact, the physics' own included, and stays airborne.
TEST(Simulation, TheAvoidTaskDodgesTheThrowsTheHoverControllerIsHitBy) {
  const dodge::DodgeStats avoid = dodge::fly_seeds(Task::kAvoid);
  std::printf("avoid over 6 seeds: %d without contact, %d stayed airborne, worst clearance %.3f m\n", avoid.no_contact,
              avoid.airborne, avoid.worst_clearance);
  EXPECT_GE(avoid.no_contact, 5);
  EXPECT_GE(avoid.airborne, 5);
}

TEST(Simulation, TheHoverControllerAloneIsHitByTheSameThrows) {
  const dodge::DodgeStats hover = dodge::fly_seeds(Task::kHoverTwoTargets);
  std::printf("hover-only over 6 seeds: %d without contact\n", hover.no_contact);
  // Measured 0/6: every aimed throw hits a drone that holds its hover.
  EXPECT_LE(hover.no_contact, 1) << "the throws must be aimed well enough to hit a drone that does not dodge";
}

// The avoid task's handover (controller_handover.hpp): the hover iMPC flies the approach to the
// goal, the avoidance iMPC takes over at the hover point and flies until the ball has passed, the
// hover iMPC flies the return, and the avoidance iMPC takes over again at the hover point. The
// summary counts each controller's solves apart. With recovery = kAvoid the avoidance iMPC flies
// every solve.
TEST(Simulation, AfterTheDodgeTheHoverRecoveryFliesAndItsSolvesAreCountedApart) {
  ScenarioSpec spec;  // scripts/default.lua: one 7.4 m/s throw at t = 3 s, 8 s
  spec.perception = PerceptionMode::kOracle;
  spec.seed = 1;
  const double duration = spec.duration;
  RunOptions options;
  options.out_dir = temp_dir("recovery");
  const RunSummary s = run_scenario(spec, options);
  // Every 50 Hz command from the goal on (t ≈ 0.33 s) is one controller's solve.
  const int solves = s.solve_us_avoidance.solves + s.solve_us_recovery.solves;
  EXPECT_GT(solves, (duration - 0.4) * 50);
  EXPECT_LE(solves, duration * 50 + 1);
  EXPECT_GE(s.solve_us_avoidance.solves, 50) << "the avoidance iMPC hovers from the hover point until the throw";
  EXPECT_GT(s.solve_us_recovery.solves, 2 * 50) << "the hover iMPC flies the approach and the return";
  // In the telemetry, from the goal on: the approach (0), the avoidance iMPC from the hover point
  // through the dodge (1), the return (0), the avoidance iMPC at the hover point again (1).
  std::istringstream csv(read_file(options.out_dir + "/telemetry.csv"));
  std::string line;
  std::getline(csv, line);
  ASSERT_EQ(line.substr(line.rfind(',') + 1), "avoidance_engaged");
  const std::string before_p_h = line.substr(0, line.find(",p_h_x_m,"));  // zero until the goal is set
  const auto p_h_column = static_cast<std::size_t>(std::count(before_p_h.begin(), before_p_h.end(), ',') + 1);
  std::vector<double> switch_t;
  double last = 0.0;
  bool goal_seen = false;
  while (std::getline(csv, line)) {
    std::vector<std::string> cells;
    std::istringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    ASSERT_GT(cells.size(), p_h_column);
    const double t = std::stod(cells[0]);
    const double engaged = std::stod(cells.back());
    if (!goal_seen) {
      goal_seen = std::stod(cells[p_h_column]) != 0.0;
      EXPECT_EQ(engaged, 0.0) << "t = " << t;
      continue;
    }
    if (engaged != last) switch_t.push_back(t);
    last = engaged;
  }
  ASSERT_EQ(switch_t.size(), 3u) << "approach, avoid, return, avoid";
  EXPECT_LT(switch_t[0], 2.5) << "the approach reaches the hover point before the throw";
  EXPECT_GT(switch_t[1], 3.0) << "the avoidance iMPC flies until the ball has passed";
  EXPECT_LT(switch_t[2], duration);

  spec.onboard.recovery = FlightComputerSettings::Recovery::kAvoid;
  options.write_files = false;
  const RunSummary paper = run_scenario(spec, options);
  EXPECT_EQ(paper.solve_us_recovery.solves, 0);
  EXPECT_EQ(paper.solve_us_avoidance.solves, solves);

  spec.onboard.task = Task::kHoverTwoTargets;
  spec.throws.clear();
  const RunSummary hover = run_scenario(spec, options);
  EXPECT_EQ(hover.solve_us_avoidance.solves + hover.solve_us_recovery.solves, 0) << "only the avoid task splits";
}

TEST(Simulation, SummaryHasTheDocumentedFields) {
  RunOptions options;
  options.out_dir = temp_dir("summary");
  ScenarioSpec spec = short_avoid();
  spec.duration = 1.0;
  run_scenario(spec, options);
  const auto j = nlohmann::json::parse(read_file(options.out_dir + "/summary.json"));
  for (const char* key : {"scenario", "seed", "passed", "complete", "sim_time_s", "wall_time_s", "real_time_factor",
                          "collisions", "min_clearance_m", "expectations", "impc_solve_us"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_TRUE(j["impc_solve_us"].contains("median") && j["impc_solve_us"].contains("p99") && j["impc_solve_us"].contains("max"));
  EXPECT_EQ(j["complete"], true);
  EXPECT_NEAR(j["sim_time_s"].get<double>(), 1.0, 1e-9);
  // 100 Hz rows plus the header.
  const std::string csv = read_file(options.out_dir + "/telemetry.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 101);
}

// summary.json's controller_settings are the controller as flown, each iMPC's own settings in its
// block: rvs's avoidance (N = 20, the LQR terminal, the 30 ms delay, the predicted miss) with the
// hover recovery, and the paper's (N = 4, P_N = Q, no delay, no miss, one iMPC throughout).
TEST(Simulation, SummaryRecordsTheControllerAsFlown) {
  auto flown = [](ControllerPreset preset, const char* name) {
    RunOptions options;
    options.out_dir = temp_dir(name);
    ScenarioSpec spec = short_avoid();
    spec.duration = 0.5;
    apply_controller_preset(preset, &spec.onboard);
    run_scenario(spec, options);
    return nlohmann::json::parse(read_file(options.out_dir + "/summary.json"))["controller_settings"];
  };
  const auto rvs = flown(ControllerPreset::kRvs, "settings_rvs");
  EXPECT_EQ(rvs["preset"], "rvs");
  EXPECT_EQ(rvs["task_mpc"]["N"], 20);
  EXPECT_EQ(rvs["task_mpc"]["terminal"], "lqr");
  EXPECT_DOUBLE_EQ(rvs["task_mpc"]["actuation_delay_s"].get<double>(), 0.03);
  EXPECT_EQ(rvs["task_mpc"]["miss_model"], "ballistic");
  EXPECT_EQ(rvs["task_mpc"]["miss_at"], "crossing");
  EXPECT_GT(rvs["task_mpc"]["miss_weight"].get<double>(), 0.0);
  EXPECT_EQ(rvs["recovery"], "hover");
  EXPECT_DOUBLE_EQ(rvs["recovery_mpc"]["actuation_delay_s"].get<double>(), 0.0) << "the hover recovery's own delay";
  EXPECT_FALSE(rvs.contains("actuation_delay_s")) << "one place for a controller's settings: its block";

  const auto paper = flown(ControllerPreset::kPaper, "settings_paper");
  EXPECT_EQ(paper["preset"], "paper");
  EXPECT_EQ(paper["task_mpc"]["N"], 4);
  EXPECT_EQ(paper["task_mpc"]["N_iter"], 3);
  EXPECT_EQ(paper["task_mpc"]["terminal"], "weights");
  EXPECT_TRUE(paper["task_mpc"].contains("P_N"));
  EXPECT_DOUBLE_EQ(paper["task_mpc"]["actuation_delay_s"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(paper["task_mpc"]["miss_weight"].get<double>(), 0.0);
  EXPECT_EQ(paper["recovery"], "avoid");
  EXPECT_FALSE(paper.contains("recovery_mpc"));
}

// The cells of one CSV line, empty ones included.
std::vector<std::string> cells(const std::string& line) {
  std::vector<std::string> out(1);
  for (const char c : line) {
    if (c == ',') out.emplace_back();
    else out.back() += c;
  }
  return out;
}

// A value that does not exist at a row's instant is an empty cell, not a stand-in number that
// reads like a measurement: no clearance before the first collision check, no ball before the
// throw, no ball estimate while the filter tracks none.
TEST(Simulation, TelemetryLeavesACellEmptyWhereThereIsNoValueYet) {
  RunOptions options;
  options.out_dir = temp_dir("empty_cells");
  ScenarioSpec spec = short_avoid();
  spec.duration = 2.5;
  run_scenario(spec, options);
  std::istringstream csv(read_file(options.out_dir + "/telemetry.csv"));
  std::string line;
  std::getline(csv, line);
  const std::vector<std::string> names = cells(line);
  auto at = [&](const std::vector<std::string>& row, const char* name) {
    const auto i = static_cast<std::size_t>(std::find(names.begin(), names.end(), name) - names.begin());
    return i < row.size() ? row[i] : std::string("(no such column)");
  };
  std::vector<std::vector<std::string>> rows;
  while (std::getline(csv, line)) rows.push_back(cells(line));
  ASSERT_GT(rows.size(), 240u);
  const auto& first = rows.front();
  for (const char* name : {"clearance_m", "min_clearance_m", "true_p_obs_x_m", "true_p_obs_y_m", "true_p_obs_z_m", "est_p_obs_x_m",
                           "est_p_obs_z_m"}) {
    EXPECT_EQ(at(first, name), "") << name << " at t = 0";
  }
  int tracked = 0;
  for (const auto& row : rows) {
    ASSERT_EQ(row.size(), names.size());
    const double t = std::stod(row.front());
    for (const auto& cell : row) EXPECT_TRUE(cell != "1e+09" && cell != "inf" && cell != "nan") << cell << " at t = " << t;
    EXPECT_NE(at(row, "true_p_obs_x_m"), "100") << "the parked obstacle at t = " << t;
    EXPECT_EQ(at(row, "true_p_obs_x_m").empty(), t <= 2.0) << "a ball from the throw at 2 s on, t = " << t;
    EXPECT_EQ(at(row, "est_p_obs_x_m").empty(), at(row, "obstacle_tracked") == "0") << "t = " << t;
    if (t > 0.5) {
      EXPECT_FALSE(at(row, "clearance_m").empty()) << "the targets are measured from the first check on, t = " << t;
    }
    tracked += at(row, "obstacle_tracked") == "1";
  }
  EXPECT_GT(tracked, 0) << "the filter tracked the ball: its estimate has cells";
}

// Only "no value" is an empty cell: a NaN that arithmetic produced still shows, as the bug it is.
TEST(Telemetry, NoValueIsAnEmptyCellAndAComputedNanIsNot) {
  const std::string dir = temp_dir("writer");
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/t.csv";
  {
    TelemetryWriter w(path, {"a", "b", "c", "d"});
    const double zero = 0.0;
    const double row[] = {1.5, no_value(), zero / zero, no_value()};
    w.write_row(row, 4);
  }
  const std::string text = read_file(path);
  const std::string row = text.substr(text.find('\n') + 1);
  EXPECT_EQ(row.substr(0, 5), "1.5,,") << row;
  EXPECT_NE(row.find("nan,\n"), std::string::npos) << row;
  EXPECT_FALSE(is_no_value(std::nan("")));
  EXPECT_TRUE(is_no_value(no_value()));
}

TEST(Simulation, AnInterruptedRunKeepsItsTelemetryAndIsMarkedIncomplete) {
  std::atomic<bool> stop{true};
  RunOptions options;
  options.out_dir = temp_dir("stop");
  options.stop = &stop;
  const RunSummary s = run_scenario(short_avoid(), options);
  EXPECT_FALSE(s.complete);
  EXPECT_FALSE(s.passed);
  const auto j = nlohmann::json::parse(read_file(options.out_dir + "/summary.json"));
  EXPECT_EQ(j["complete"], false);
  EXPECT_NE(read_file(options.out_dir + "/telemetry.csv").find("t_s,"), std::string::npos);
}

TEST(Simulation, BadSpecsAreRejectedWithTheParameterNamed) {
  RunOptions options;
  options.write_files = false;
  ScenarioSpec s;
  s.duration = -1.0;
  try {
    run_scenario(s, options);
    ADD_FAILURE() << "accepted a negative duration";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("duration"), std::string::npos) << e.what();
  }
  s = ScenarioSpec{};
  s.perception = PerceptionMode::kOracle;
  s.throws[0].speed = 1.0;  // cannot reach the drone 5 m away: found when the throw happens
  const RunSummary r = run_scenario(s, options);
  EXPECT_FALSE(r.complete);
  EXPECT_FALSE(r.passed);
  EXPECT_NE(r.error.find("need at least"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("t = 3"), std::string::npos) << r.error;
  s = ScenarioSpec{};
  s.onboard.avoid_mpc.horizon = 0;
  EXPECT_THROW(run_scenario(s, options), std::invalid_argument);
}

}  // namespace
}  // namespace rvs::engine
