// Lua scenarios: DSL → spec mapping, events on simulated time, the sandbox, the corpus of broken
// scripts with their messages, and runs end to end with oracle perception.
#include "engine/scenario/scenario_script.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

namespace rvs::engine {
namespace {

namespace fs = std::filesystem;
const std::string kHere = std::string(RVS_SOURCE_DIR) + "/tests/engine/scenario";

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::unique_ptr<ScenarioScriptLua> load(const std::string& text, ScenarioLoadOptions options = {}) {
  return ScenarioScriptLua::load_string(text, "test.lua", options);
}

// The message of the ScenarioError that loading throws ("" if it loads).
std::string load_error(const std::string& text, ScenarioLoadOptions options = {}) {
  try {
    load(text, options);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

// Records what a script does to the simulation; time advances by tick().
class FakeSim final : public SimulationControl {
 public:
  double t = 0.0;
  std::vector<std::pair<std::string, double>> calls;
  std::vector<ThrowSpec> throws;
  std::vector<ForceDisturbance> pushes;
  double time() const override { return t; }
  Eigen::Vector3d drone_position() const override { return Eigen::Vector3d(0.0, 0.0, -1.5 - t); }
  Eigen::Vector3d drone_velocity() const override { return Eigen::Vector3d(0.0, 0.0, -1.0); }
  double clearance() const override { return 2.0 - t; }
  int throw_ball(const ThrowSpec& s, const std::string& name) override {
    throws.push_back(s);
    return record("throw " + name);
  }
  // A throw from ahead of the drone (x > 0) at it hits and is in view for 0.5 s; any other misses.
  mutable std::vector<ThrowSpec> previews;
  std::chrono::milliseconds preview_cost{0};  // how long the simulation takes over each preview
  ThrowPreview preview_throw(const ThrowSpec& s) const override {
    previews.push_back(s);
    std::this_thread::sleep_for(preview_cost);
    return s.at_drone && s.world_from.x() > 0.0 ? ThrowPreview{-0.01, 0.5} : ThrowPreview{1.2, 0.0};
  }
  int push(const ForceDisturbance& f, const std::string& name) override {
    pushes.push_back(f);
    return record("push " + name);
  }
  int spin(const Eigen::Vector3d&, const std::string& name) override { return record("spin " + name); }
  int torque(const TorqueDisturbance&, const std::string& name) override { return record("torque " + name); }
  int dropout(int index, double duration, const std::string&) override {
    return record("dropout " + std::to_string(index) + " " + std::to_string(duration).substr(0, 3));
  }
  int wind(const Eigen::Vector3d&, double duration, const std::string&) override {
    return record("wind " + std::to_string(duration).substr(0, 3));
  }
  int imu_freeze(double duration, const std::string&) override {
    return record("imu_freeze " + std::to_string(duration).substr(0, 3));
  }
  DepthHoles last_holes;
  int depth_holes(const DepthHoles& holes, double duration, const std::string&) override {
    last_holes = holes;
    return record("depth_holes " + std::to_string(duration).substr(0, 3));
  }
  int record(const std::string& what) {
    calls.emplace_back(what, t);
    return static_cast<int>(calls.size());
  }
  // Drives the script tick by tick up to `until` seconds, as the Simulation does.
  void run(ScenarioScriptLua& script, double until) {
    for (std::int64_t tick = 0; tick * 1e-3 <= until + 1e-9; ++tick) {
      t = static_cast<double>(tick) * 1e-3;
      script.on_tick(t, *this);
    }
  }
};

// The error a script stops with when its events run to `until` s ("" when none).
std::string run_error(const std::string& text, double until = 0.0) {
  try {
    auto script = load(text);
    FakeSim sim;
    sim.run(*script, until);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

TEST(ScenarioDsl, DeclarationsFillTheSpec) {
  const auto s = load(R"(
    scenario{ name = "mapped", duration = 12, seed = 42, perception = "oracle", telemetry_rate_hz = 50 }
    drone{ position = {0.5, -0.2, -2}, yaw_deg = 30 }
    targets{ {position = {3, -0.25, -1.5}, radius = 0.05}, {position = {3, 0.25, -1.5}} }
    controller{ task = "avoid", horizon = 4, iterations = 2, safe_distance = 1.5, obstacle_weight = 300,
                terminal = "weights", Q = {80, 30, 30, 30, 5, 5, 10, 10, 40, 15}, R = {0.6, 0.6, 0.4, 0.1},
                u_min = {-7, -7, -5, 2}, u_max = {7, 7, 5, 16} }
    hover{ offset = {-0.4, 0.1, 0} }
    camera{ rate_hz = 30, latency = 0.04, hfov_deg = 90 }
    imu{ rate_hz = 200 }
    airframe{ motor_time_constant = 0.02 }
  )")->spec();
  EXPECT_EQ(s.name, "mapped");
  EXPECT_EQ(s.source, "test.lua");
  EXPECT_DOUBLE_EQ(s.duration, 12.0);
  EXPECT_EQ(s.seed, 42u);
  EXPECT_EQ(s.perception, PerceptionMode::kOracle);
  EXPECT_DOUBLE_EQ(s.telemetry_rate_hz, 50.0);
  EXPECT_TRUE(s.drone_world_p.isApprox(Eigen::Vector3d(0.5, -0.2, -2.0)));
  EXPECT_DOUBLE_EQ(s.drone_yaw_deg, 30.0);
  ASSERT_EQ(s.targets.size(), 2u);
  EXPECT_DOUBLE_EQ(s.targets[0].radius, 0.05);
  EXPECT_DOUBLE_EQ(s.targets[1].world_p.y(), 0.25);
  EXPECT_EQ(s.onboard.task, Task::kAvoid);
  const ImpcSettings& m = s.onboard.avoid_mpc;
  EXPECT_EQ(m.horizon, 4);
  EXPECT_EQ(m.max_iterations, 2);
  EXPECT_DOUBLE_EQ(m.safe_distance, 1.5);
  EXPECT_DOUBLE_EQ(m.obstacle_weight, 300.0);
  EXPECT_EQ(m.terminal, ImpcSettings::Terminal::kWeights);
  EXPECT_TRUE(m.Q.p.isApprox(Vec3(80, 30, 30)));
  EXPECT_TRUE(m.Q.r.isApprox(Vec2(40, 15)));
  EXPECT_TRUE(m.R.isApprox(Vec4(0.6, 0.6, 0.4, 0.1)));
  EXPECT_TRUE(m.u_max.isApprox(Vec4(7, 7, 5, 16)));
  EXPECT_TRUE(s.onboard.hover_offset.isApprox(Vec3(-0.4, 0.1, 0.0)));
  EXPECT_DOUBLE_EQ(s.camera.rate_hz, 30.0);
  EXPECT_DOUBLE_EQ(s.camera.latency, 0.04);
  EXPECT_DOUBLE_EQ(s.imu.rate_hz, 200.0);
  EXPECT_DOUBLE_EQ(s.airframe.motor.time_constant, 0.02);
  EXPECT_TRUE(s.throws.empty()) << "a script's events are its own";
}

// The flight controller's rate loop is part of the plant a scenario can vary (the rate loop's
// bandwidth is one of the causes scripts/sweeps/paper_plant.lua sweeps).
TEST(ScenarioDsl, AirframeSetsTheRateLoopsGainsAndRefusesImpossibleOnes) {
  const auto s = load(R"(airframe{ rate_kp = {70, 70, 20}, rate_ki = {12, 12, 5}, rate_kd = {0.3, 0.3, 0} })")->spec();
  EXPECT_TRUE(s.airframe.rate.kp.isApprox(Eigen::Vector3d(70, 70, 20)));
  EXPECT_TRUE(s.airframe.rate.ki.isApprox(Eigen::Vector3d(12, 12, 5)));
  EXPECT_TRUE(s.airframe.rate.kd.isApprox(Eigen::Vector3d(0.3, 0.3, 0)));
  EXPECT_NE(load_error("airframe{ rate_kp = {35, 0, 20} }").find("rate_kp must be positive on every axis"), std::string::npos)
      << load_error("airframe{ rate_kp = {35, 0, 20} }");
  EXPECT_NE(load_error("airframe{ rate_ki = {-1, 6, 5} }").find("rate_ki must not be negative"), std::string::npos);
  EXPECT_NE(load_error("airframe{ rate_kd = {0.6, 0.6} }").find("rate_kd"), std::string::npos);
}

TEST(ScenarioDsl, ControllerParametersGoToTheTasksOwnSettings) {
  const auto s = load(R"(controller{ task = "hover", horizon = 20, Q = { p = {1, 2, 3} } })")->spec();
  EXPECT_EQ(s.onboard.task, Task::kHoverTwoTargets);
  EXPECT_EQ(s.onboard.hover_mpc.horizon, 20);
  EXPECT_TRUE(s.onboard.hover_mpc.Q.p.isApprox(Vec3(1, 2, 3)));
  EXPECT_EQ(s.onboard.avoid_mpc.horizon, ScenarioSpec{}.onboard.avoid_mpc.horizon);
}

TEST(ScenarioDsl, ThePaperPresetIsSectionFoursControllerAndKeysGivenWithItOverrideIt) {
  const auto paper = load(R"(controller{ preset = "paper" })")->spec().onboard;
  EXPECT_EQ(paper.preset, ControllerPreset::kPaper);
  EXPECT_EQ(paper.avoid_mpc.horizon, 4);
  EXPECT_EQ(paper.avoid_mpc.max_iterations, 3);
  EXPECT_EQ(paper.avoid_mpc.terminal, ImpcSettings::Terminal::kWeights);
  EXPECT_TRUE(paper.avoid_mpc.Q.g.isApprox(Vec2(10, 10)));
  EXPECT_TRUE(paper.avoid_mpc.Q.r.isApprox(Vec2(40, 15))) << "one reading of the direction weights: (heading, tilt)";
  EXPECT_EQ(paper.hover_mpc.horizon, 12);
  EXPECT_EQ(paper.hover_mpc.terminal, ImpcSettings::Terminal::kWeights);
  EXPECT_TRUE(paper.hover_mpc.Q.r.isApprox(Vec2(180, 10)));
  EXPECT_EQ(paper.recovery, FlightComputerSettings::Recovery::kAvoid);

  const auto tuned = load(R"(controller{ preset = "paper", horizon = 9, recovery = "hover" })")->spec().onboard;
  EXPECT_EQ(tuned.avoid_mpc.horizon, 9);
  EXPECT_EQ(tuned.recovery, FlightComputerSettings::Recovery::kHover);
  EXPECT_EQ(tuned.avoid_mpc.terminal, ImpcSettings::Terminal::kWeights);

  const auto rvs = load(R"(controller{ preset = "rvs" })")->spec().onboard;
  const FlightComputerSettings defaults;
  EXPECT_EQ(rvs.preset, ControllerPreset::kRvs);
  EXPECT_EQ(rvs.avoid_mpc.horizon, defaults.avoid_mpc.horizon);
  EXPECT_EQ(rvs.hover_mpc.terminal, ImpcSettings::Terminal::kLqr);
  EXPECT_NE(load_error(R"(controller{ preset = "published" })").find("preset"), std::string::npos);
}

TEST(ScenarioDsl, ExpectClausesKeepTheirLineAndBounds) {
  const auto s = load("expect{ no_collision = true }\n"
                      "expect{ recovered = {position_error = 0.3, orientation_error = 0.05, within = 5, after_event = 1} }\n"
                      "expect{ position_error = {below = 0.07, after = 2.5}, max_solve_ms = 25 }\n"
                      "expect{ orientation_error = {below = 0.1, after_event = \"shove\"} }\n")
                     ->spec();
  const auto& c = s.expect.clauses;
  ASSERT_EQ(c.size(), 5u);
  EXPECT_EQ(c[0].kind, ExpectClause::Kind::kNoCollision);
  EXPECT_EQ(c[0].where, "test.lua:1");
  EXPECT_EQ(c[1].kind, ExpectClause::Kind::kRecovered);
  EXPECT_DOUBLE_EQ(c[1].limit, 5.0);
  EXPECT_DOUBLE_EQ(c[1].position_bound, 0.3);
  EXPECT_DOUBLE_EQ(c[1].orientation_bound, 0.05);
  EXPECT_EQ(c[1].after_event, 1);
  EXPECT_EQ(c[1].where, "test.lua:2");
  EXPECT_EQ(c[2].kind, ExpectClause::Kind::kMaxSolveTime);  // single keys first, then the error bounds
  EXPECT_EQ(c[3].kind, ExpectClause::Kind::kPositionError);
  EXPECT_DOUBLE_EQ(c[3].after, 2.5);
  EXPECT_EQ(c[4].after_event_name, "shove");
  EXPECT_FALSE(s.expect.no_collision) << "a script's verdict is its own expect{} clauses";
}

TEST(ScenarioDsl, DefaultScriptMatchesTheBuiltInSpec) {
  const auto script = ScenarioScriptLua::load_file(std::string(RVS_SOURCE_DIR) + "/scripts/default.lua");
  const ScenarioSpec& s = script->spec();
  const ScenarioSpec d;
  EXPECT_EQ(s.name, d.name);
  EXPECT_EQ(s.seed, d.seed);
  EXPECT_DOUBLE_EQ(s.duration, d.duration);
  EXPECT_EQ(s.perception, d.perception);
  EXPECT_TRUE(s.drone_world_p.isApprox(d.drone_world_p));
  ASSERT_EQ(s.targets.size(), d.targets.size());
  for (std::size_t i = 0; i < d.targets.size(); ++i) EXPECT_TRUE(s.targets[i].world_p.isApprox(d.targets[i].world_p));
  EXPECT_EQ(s.onboard.task, d.onboard.task);
  EXPECT_EQ(s.onboard.avoid_mpc.horizon, d.onboard.avoid_mpc.horizon);
  EXPECT_EQ(s.onboard.avoid_mpc.max_iterations, d.onboard.avoid_mpc.max_iterations);
  EXPECT_TRUE(s.onboard.hover_offset.isApprox(d.onboard.hover_offset));
  // Its one event is the spec's default throw.
  FakeSim sim;
  sim.run(*const_cast<ScenarioScriptLua*>(script.get()), 4.0);
  ASSERT_EQ(sim.throws.size(), 1u);
  EXPECT_DOUBLE_EQ(sim.calls[0].second, d.throws[0].t);
  EXPECT_TRUE(sim.throws[0].world_from.isApprox(d.throws[0].world_from));
  EXPECT_DOUBLE_EQ(sim.throws[0].speed, d.throws[0].speed);
  EXPECT_TRUE(sim.throws[0].at_drone);
}

TEST(ScenarioEvents, AtEveryAndWhenFireOnTheirTicks) {
  auto script = load(R"(
    at(0.5, function() push{ force = {0, 3, 0}, duration = 1.5, name = "a" } end)
    local n = 0
    every(0.25, function()
      n = n + 1
      spin{ rate = {0, 0, 1} }
      return n < 3          -- false stops it
    end)
    when(function() return sim.time() >= 0.7 end, function()
      dropout{ target = 2, duration = 2 }
      at(sim.time() + 0.1, function() wind{ force = {1, 0, 0} } end)
    end)
    at(0, function() throw{ from = {5, 0, -1.6}, velocity = {-7, 0, 0}, name = "early" } end)
  )");
  FakeSim sim;
  sim.run(*script, 2.0);
  const std::vector<std::pair<std::string, double>> expected = {
      {"throw early", 0.0}, {"spin ", 0.25}, {"push a", 0.5}, {"spin ", 0.5}, {"dropout 1 2.0", 0.7},
      {"spin ", 0.75},      {"wind 0.0", 0.8}};
  ASSERT_EQ(sim.calls.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(sim.calls[i].first, expected[i].first) << i;
    EXPECT_NEAR(sim.calls[i].second, expected[i].second, 1e-12) << i;
  }
  EXPECT_EQ(sim.pushes[0].frame, Frame::kWorld);
  EXPECT_DOUBLE_EQ(sim.pushes[0].duration, 1.5);
  EXPECT_FALSE(sim.throws[0].at_drone);
}

TEST(ScenarioFaults, ImuSpikesFreezeDepthHolesAndFaultExpectationsReachTheSpec) {
  auto script = load(R"(
    imu{ spike_rate = 2, spike_gyro = 30, spike_accel = 150, gyro_range = 20, accel_range = 100 }
    at(1.0, function() imu_freeze{ duration = 0.5, name = "stuck" } end)
    at(1.5, function() depth_holes{ duration = 2, fraction = 0.4, size = 24 } end)
    expect{ commands_bounded = true, max_filter_resets = 2, min_filter_resets = 1, min_collisions = 1, min_imu_rejected = 5,
            max_estimate_error = {below = 0.2, after = 1} }
  )");
  const ScenarioSpec& s = script->spec();
  EXPECT_DOUBLE_EQ(s.imu.spike_rate, 2.0);
  EXPECT_DOUBLE_EQ(s.imu.spike_gyro, 30.0);
  EXPECT_DOUBLE_EQ(s.imu.spike_accel, 150.0);
  EXPECT_DOUBLE_EQ(s.imu.gyro_range, 20.0);
  EXPECT_DOUBLE_EQ(s.imu.accel_range, 100.0);
  using Kind = ExpectClause::Kind;
  const auto& c = s.expect.clauses;
  ASSERT_EQ(c.size(), 6u);
  EXPECT_EQ(c[0].kind, Kind::kMaxEstimateError);  // with the error bounds, before the fault counts
  EXPECT_DOUBLE_EQ(c[0].limit, 0.2);
  EXPECT_DOUBLE_EQ(c[0].after, 1.0);
  EXPECT_EQ(c[1].kind, Kind::kCommandsBounded);
  EXPECT_EQ(c[2].kind, Kind::kMaxFilterResets);
  EXPECT_DOUBLE_EQ(c[2].limit, 2.0);
  EXPECT_EQ(c[3].kind, Kind::kMinFilterResets);
  EXPECT_EQ(c[4].kind, Kind::kMinCollisions);
  EXPECT_EQ(c[5].kind, Kind::kMinImuRejected);
  EXPECT_DOUBLE_EQ(c[5].limit, 5.0);
  FakeSim sim;
  sim.run(*script, 2.0);
  ASSERT_EQ(sim.calls.size(), 2u);
  EXPECT_EQ(sim.calls[0].first, "imu_freeze 0.5");
  EXPECT_NEAR(sim.calls[0].second, 1.0, 1e-12);
  EXPECT_EQ(sim.calls[1].first, "depth_holes 2.0");
  EXPECT_DOUBLE_EQ(sim.last_holes.fraction, 0.4);
  EXPECT_EQ(sim.last_holes.size_px, 24);
}

TEST(ScenarioFaults, FaultActionsSayWhatIsWrongAndWhatWouldBeRight) {
  auto run_error = [](const std::string& text) {
    auto script = load(text + "\nexpect{ no_collision = true }");
    FakeSim sim;
    try {
      sim.run(*script, 0.2);
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string missing = run_error("at(0.1, function()\n  imu_freeze{}\nend)");
  EXPECT_NE(missing.find("test.lua:2: imu_freeze{}: duration is missing"), std::string::npos) << missing;
  const std::string typo = run_error("at(0.1, function()\n  depth_holes{ duration = 1, fracton = 0.3 }\nend)");
  EXPECT_NE(typo.find("test.lua:2: depth_holes{}: unknown key 'fracton' (did you mean 'fraction'?)"), std::string::npos) << typo;
  const std::string range = run_error("at(0.1, function()\n  depth_holes{ duration = 1, fraction = 3 }\nend)");
  EXPECT_NE(range.find("fraction = 3: a probability, from 0 to 1"), std::string::npos) << range;
  EXPECT_NE(load_error("imu_freeze{ duration = 1 }").find("acts on the running simulation: call it inside an event"), std::string::npos);
}

TEST(ScenarioEvents, QueriesSeeTheRunningSimulation) {
  auto script = load(R"(
    at(0.2, function()
      local p, v = drone.position(), drone.velocity()
      if p[3] < -1.6 and v[3] == -1 and clearance() < 1.9 and math.abs(sim.time() - 0.2) < 1e-12 then
        spin{ rate_deg = {0, 0, 90} }
      end
    end)
    expect{ no_collision = true }
  )");
  FakeSim sim;
  sim.run(*script, 0.3);
  ASSERT_EQ(sim.calls.size(), 1u);
}

TEST(ScenarioEvents, AnEventInThePastFromACallbackStopsTheRunWithItsLine) {
  auto script = load("at(1, function()\n  at(0.5, function() end)\nend)\n");
  FakeSim sim;
  try {
    sim.run(*script, 1.5);
    ADD_FAILURE() << "accepted an event in the past";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("test.lua:2: at(0.5, …) is in the past (now t = 1 s)"), std::string::npos) << e.what();
  }
}

// preview_throw{} reads the same fields as throw{} and says what the throw would do, throwing
// nothing; a script can redraw until a throw suits it, and the draws it named inside the event are
// the run's parameters with the values of the throw it made.
TEST(ScenarioEvents, APreviewedThrowIsNotThrownAndItsNamedDrawsAreTheRunsParameters) {
  auto script = load(R"(
    local tries = 0
    at(1, function()
      repeat
        tries = tries + 1
        local x = random.uniform(-5, 5, "launch_x_m")
        local p = preview_throw{ from = {x, 0, -1.5}, at = "drone", speed = 7 }
        if p.hits and p.in_view >= 0.3 then
          throw{ from = {x, 0, -1.5}, at = "drone", speed = 7, name = "seen" }
          return
        end
        assert(not p.hits and p.miss > 0 and p.in_view == 0)
      until tries >= 100
      error("no throw from ahead in 100 draws")
    end))");
  FakeSim sim;
  sim.run(*script, 1.0);
  ASSERT_EQ(sim.throws.size(), 1u);
  ASSERT_GE(sim.previews.size(), 1u);
  EXPECT_EQ(sim.calls.size(), 1u) << "a preview is no event";
  const double x = sim.throws[0].world_from.x();
  EXPECT_GT(x, 0.0);
  EXPECT_DOUBLE_EQ(sim.previews.back().world_from.x(), x);
  EXPECT_DOUBLE_EQ(sim.previews.back().speed, 7.0);
  const auto parameters = script->parameters();
  ASSERT_EQ(parameters.size(), 1u) << "one name, however often it was drawn";
  EXPECT_EQ(parameters[0].first, "launch_x_m");
  EXPECT_DOUBLE_EQ(parameters[0].second, x);
  EXPECT_TRUE(script->draws().empty()) << "draws() are the load-time draws";
  const std::string named = run_error("at(0, function()\n  preview_throw{ from = {1, 0, -1}, at = \"drone\", speed = 5, name = \"x\" }\nend)");
  EXPECT_NE(named.find("test.lua:2"), std::string::npos) << named;
  EXPECT_NE(named.find("unknown key 'name'"), std::string::npos) << named;
  const std::string greedy = run_error("at(0, function() for i = 1, 33 do preview_throw{ from = {-1, 0, -1}, at = \"drone\", speed = 5 } end end)");
  EXPECT_NE(greedy.find("preview_throw{}: more than 32 previews in one run"), std::string::npos) << greedy;
  EXPECT_NE(load_error("local p = preview_throw{ from = {1, 0, -1}, at = \"drone\", speed = 5 }").find(
                "preview_throw{…} acts on the running simulation: call it inside an event"),
            std::string::npos)
      << load_error("local p = preview_throw{ from = {1, 0, -1}, at = \"drone\", speed = 5 }");
}

// The previews' time is the simulation's: a tick's events may take longer than the event time
// limit when that time is spent in preview_throw{}, but not in the script's own Lua.
TEST(ScenarioEvents, ThePreviewsTimeCountsAgainstNoEventTimeLimit) {
  ScenarioLoadOptions o;
  o.limits.tick_event_seconds = 0.05;
  const char* text = "at(0, function() for i = 1, 10 do preview_throw{ from = {4, 0, -1.5}, at = \"drone\", speed = 8 } end end)";
  auto script = load(text, o);
  FakeSim sim;
  sim.preview_cost = std::chrono::milliseconds(10);
  EXPECT_NO_THROW(sim.run(*script, 0.0)) << "0.1 s of previews against a 0.05 s limit";
  EXPECT_EQ(sim.previews.size(), 10u);
  o.limits.callback_instructions = 1'000'000'000'000;
  auto spinning = load("at(0, function() local t = 0 for i = 1, 1e12 do t = t + i end end)", o);
  try {
    FakeSim other;
    other.run(*spinning, 0.0);
    ADD_FAILURE() << "the script's own time was not limited";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("time limit exceeded"), std::string::npos) << e.what();
  }
}

// A draw inside an event is checked as at load time, and a run names at most 256 draws in events.
TEST(ScenarioRandom, DrawsNamedInsideEventsAreCheckedAndBounded) {
  EXPECT_NE(run_error("at(0, function()\n  random.uniform(0, 1, 5)\nend)").find("test.lua:2: random.uniform: argument 3 names the draw and must be a string"),
            std::string::npos)
      << run_error("at(0, function()\n  random.uniform(0, 1, 5)\nend)");
  EXPECT_EQ(run_error("at(0, function() for i = 1, 256 do random.uniform(0, 1, 'p' .. i) end end)"), "");
  EXPECT_NE(run_error("at(0, function() for i = 1, 257 do random.uniform(0, 1, 'p' .. i) end end)").find("more than 256 names drawn inside events"),
            std::string::npos);
}

TEST(ScenarioRandom, SeededFromTheRunAndDeterministic) {
  const std::string text = R"(
    scenario{ seed = 5 }
    local a, b, c = random.uniform(4, 12), random.normal(0, 1), math.random(1, 6)
    scenario{ name = string.format("%.17g %.17g %d", a, b, c) })";
  const std::string first = load(text)->spec().name;
  EXPECT_EQ(first, load(text)->spec().name);
  ScenarioLoadOptions other;
  other.seed = 6;  // --seed wins over scenario{seed}
  EXPECT_NE(first, load(text, other)->spec().name);
  EXPECT_EQ(load(text, other)->spec().seed, 6u);
  const double speed = std::stod(first);
  EXPECT_GE(speed, 4.0);
  EXPECT_LT(speed, 12.0);
  // The draws are kept for sweeps to report: where, which call, what came out.
  const auto script = load(text);
  ASSERT_EQ(script->draws().size(), 3u);
  EXPECT_EQ(script->draws()[0].where, "test.lua:3");
  EXPECT_EQ(script->draws()[0].call, "random.uniform");
  EXPECT_DOUBLE_EQ(script->draws()[0].value, speed);
  EXPECT_EQ(script->draws()[2].call, "math.random");
}

TEST(ScenarioOverrides, SetChangesValuesWithTheSameChecks) {
  ScenarioLoadOptions o;
  o.overrides = {"controller.horizon=7", "drone.position={0, 0, -2}", "scenario.name=swept", "controller.terminal=weights"};
  const auto s = load("controller{ task = \"avoid\", horizon = 15 }", o)->spec();
  EXPECT_EQ(s.onboard.avoid_mpc.horizon, 7);
  EXPECT_DOUBLE_EQ(s.drone_world_p.z(), -2.0);
  EXPECT_EQ(s.name, "swept");
  EXPECT_EQ(s.onboard.avoid_mpc.terminal, ImpcSettings::Terminal::kWeights);

  o.overrides = {"controller.horizn=7"};
  EXPECT_NE(load_error("", o).find("--set controller.horizn=7: controller{}: unknown key 'horizn' (did you mean 'horizon'?)"),
            std::string::npos)
      << load_error("", o);
  o.overrides = {"contoller.horizon=7"};
  EXPECT_NE(load_error("", o).find("unknown section 'contoller' (did you mean 'controller'?)"), std::string::npos);
  o.overrides = {"scenario.duration=-3"};
  EXPECT_NE(load_error("", o).find("--set scenario.duration=-3: scenario{}: duration = -3 s: must be positive"), std::string::npos)
      << load_error("", o);
  o.overrides = {"horizon"};
  EXPECT_NE(load_error("", o).find("expected section.key=value"), std::string::npos);
  o.overrides = {"scenario.seed=11"};
  EXPECT_EQ(load("", o)->spec().seed, 11u);
}

// Each bad script says what its message must contain and on which line (its first two lines).
TEST(ScenarioErrors, EveryBadScriptGivesItsMessageWithFileAndLine) {
  int checked = 0;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(kHere + "/bad")) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& path : files) {
    const std::string text = read_file(path.string());
    std::istringstream lines(text);
    std::string error_line, line_line;
    std::getline(lines, error_line);
    std::getline(lines, line_line);
    ASSERT_EQ(error_line.rfind("-- error: ", 0), 0u) << path;
    ASSERT_EQ(line_line.rfind("-- line: ", 0), 0u) << path;
    const std::string fragment = error_line.substr(10), where = path.filename().string() + ":" + line_line.substr(9) + ":";
    std::string message;
    try {
      ScenarioScriptLua::load_string(text, path.filename().string());
    } catch (const ScenarioError& e) {
      message = e.what();
    }
    EXPECT_NE(message.find(fragment), std::string::npos) << path.filename() << "\n  got: " << message;
    EXPECT_EQ(message.rfind(where, 0), 0u) << path.filename() << " must start with " << where << "\n  got: " << message;
    ++checked;
  }
  EXPECT_GE(checked, 20);
}

TEST(ScenarioSandbox, NothingOutsideTheFourLibrariesIsReachable) {
  for (const char* name : {"io", "os", "package", "debug", "require", "dofile", "loadfile", "collectgarbage", "coroutine"}) {
    EXPECT_NE(load_error(std::string("local x = ") + name).find("not available in scenarios"), std::string::npos) << name;
  }
  EXPECT_EQ(load_error("assert(string.format and math.sqrt and table.insert and pairs and load)"), "");
  // load takes text chunks from the scenario itself and runs them in the sandbox.
  EXPECT_EQ(load_error("local f = assert(load('return 1 + 1')); assert(f() == 2)"), "");
  EXPECT_NE(load_error("local f = assert(load('return os'))\nf()").find("'os' is not available"), std::string::npos);
  EXPECT_NE(load_error("local f = load(string.dump(print))").find("string.dump is not available"), std::string::npos);
  EXPECT_FALSE(fs::exists("/tmp/rvs_sandbox_escaped"));
  // pcall still catches ordinary errors; only the limits go through it.
  EXPECT_EQ(load_error("local ok, err = pcall(error, 'expected')\nassert(not ok and err == 'expected')"), "");
}

TEST(ScenarioSandbox, CappedLibraryCallsBehaveAsLuaWithinTheirCaps) {
  EXPECT_EQ(load_error("local n = 0\n"
                       "for k, v in string.gmatch('a=1, b=2, c=3', '(%w+)=(%w+)') do n = n + 1 end\n"
                       "assert(n == 3)\n"
                       "assert(('x-y'):find('[a-z]%-[a-z]') == 1 and string.find('a.b', '.', 1, true) == 2)\n"
                       "assert(string.rep('ab', 3, ',') == 'ab,ab,ab' and string.rep('', 5) == '' and string.rep('x', 0) == '')\n"
                       "assert(select(2, string.gsub('hello world', 'o', '0')) == 2 and string.match('key = 7', '^(%w+)') == 'key')\n"
                       "local t = table.move({1, 2, 3}, 1, 3, 2)\n"
                       "assert(t[1] == 1 and t[4] == 3)\n"),
            "");
  // An error the library function raises itself still names the script's line.
  EXPECT_EQ(load_error("\nstring.find('x', '[')"), "test.lua:2: malformed pattern (missing ']')");
  EXPECT_NE(load_error("string.rep('x', {})").find("test.lua:1: bad argument #2 to 'rep'"), std::string::npos)
      << load_error("string.rep('x', {})");
  // The globals' metatable is there to read, not to replace.
  EXPECT_EQ(load_error("assert(type(getmetatable(_G)) == 'string')"), "");
}

// Found by the fuzzer: the hook was installed before the libraries were opened, outside any
// protected call, so a deadline already past (a stalled start) or a stop request then reached
// Lua's panic handler. Now either is reported by the first protected call.
TEST(ScenarioSandbox, ALimitAlreadyHitWhenTheStateIsBuiltIsReportedNotFatal) {
  ScenarioLoadOptions o;
  o.limits.load_seconds = 0.0;
  EXPECT_NE(load_error("local x = 1", o).find("time limit exceeded"), std::string::npos) << load_error("local x = 1", o);
  LuaSandbox::request_interrupt();
  EXPECT_THROW(load("local x = 1"), ScenarioInterrupted);
  LuaSandbox::clear_interrupt();
  EXPECT_EQ(load_error("local x = 1"), "");
}

TEST(ScenarioSandbox, GarbageNearTheMemoryCapIsCollectedNotFatal) {
  ScenarioLoadOptions o;
  o.limits.memory_bytes = 8u << 20;
  o.limits.load_seconds = 60.0;  // this is about memory: on a busy machine, or sanitized, it takes seconds
  // 200 MiB allocated in 1 MiB strings that die at once: emergency collections keep it under 8 MiB.
  EXPECT_EQ(load_error("for i = 1, 200 do local s = string.rep('x', 1 << 20) .. i end\n"
                       "local ok = pcall(function() return 1 end)\nassert(ok)", o),
            "");
}

TEST(ScenarioSandbox, BudgetAndMemoryCapApplyToEachEventCall) {
  ScenarioLoadOptions o;
  o.limits.callback_instructions = 100'000;
  auto script = load("at(0.1, function() while true do end end)", o);
  FakeSim sim;
  try {
    sim.run(*script, 0.2);
    ADD_FAILURE() << "a runaway event was not stopped";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("test.lua:1: instruction budget exceeded"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("in the event scheduled at test.lua:1"), std::string::npos) << e.what();
  }
  o.limits.memory_bytes = 8u << 20;
  auto hungry = load("local keep = {}\nevery(0.01, function()\n  keep[#keep + 1] = string.rep('x', 1 << 20)\nend)", o);
  try {
    sim.run(*hungry, 1.0);
    ADD_FAILURE() << "the memory cap did not hold";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("test.lua:3: memory cap of 8 MiB exceeded"), std::string::npos) << e.what();
  }
}

// ---- whole runs, oracle perception ----------------------------------------------------------------

RunSummary run_file(const std::string& file, const std::string& out_dir) {
  auto script = ScenarioScriptLua::load_file(file);
  RunOptions options;
  options.out_dir = out_dir;
  options.script = script.get();
  return run_scenario(script->spec(), options);
}

std::string temp_dir(const std::string& name) {
  const auto dir = fs::temp_directory_path() / ("rvs_scenario_test_" + name);
  fs::remove_all(dir);
  return dir.string();
}

TEST(ScenarioRun, APassingScenarioPassesAndAFailingOneFails) {
  const RunSummary ok = run_file(kHere + "/good/hover_push_passes.lua", temp_dir("pass"));
  EXPECT_TRUE(ok.complete);
  EXPECT_TRUE(ok.error.empty()) << ok.error;
  ASSERT_EQ(ok.events.size(), 1u);
  EXPECT_EQ(ok.events[0].kind, "push");
  EXPECT_EQ(ok.events[0].name, "shove");
  EXPECT_NEAR(ok.events[0].t, 2.0, 1e-12);
  EXPECT_NEAR(ok.events[0].t_end, 2.5, 1e-12);
  ASSERT_EQ(ok.expectations.size(), 3u);
  for (const auto& e : ok.expectations) EXPECT_TRUE(e.passed) << e.text << " value " << e.value;
  EXPECT_TRUE(ok.passed);
  EXPECT_NE(ok.expectations[2].where.find("hover_push_passes.lua:14"), std::string::npos);

  const RunSummary bad = run_file(kHere + "/good/clearance_fails.lua", temp_dir("fail"));
  EXPECT_TRUE(bad.complete);
  EXPECT_FALSE(bad.passed);
  ASSERT_EQ(bad.expectations.size(), 1u);
  EXPECT_DOUBLE_EQ(bad.expectations[0].limit, 100.0);
  EXPECT_LT(bad.expectations[0].value, 100.0);
}

TEST(ScenarioRun, ErrorsFoundWhileRunningNameTheLineAndKeepTheTelemetry) {
  const std::string out = temp_dir("runtime");
  const RunSummary s = run_file(kHere + "/good/script_error_at_run_time.lua", out);
  EXPECT_FALSE(s.complete);
  EXPECT_FALSE(s.passed);
  EXPECT_NE(s.error.find("script_error_at_run_time.lua:6: attempt to index"), std::string::npos) << s.error;
  EXPECT_NE(s.error.find("t = 0.5"), std::string::npos) << s.error;
  EXPECT_NE(read_file(out + "/telemetry.csv").find("t_s,"), std::string::npos);

  // A throw too slow to reach the drone: the message names the throw{} line.
  auto script = load("scenario{ duration = 1, perception = \"oracle\" }\ncontroller{ task = \"hover\" }\n"
                     "at(0.2, function()\n  throw{ from = {5, 0, -1.6}, at = \"drone\", speed = 1 }\nend)");
  RunOptions options;
  options.write_files = false;
  options.script = script.get();
  const RunSummary slow = run_scenario(script->spec(), options);
  EXPECT_NE(slow.error.find("test.lua:4: "), std::string::npos) << slow.error;
  EXPECT_NE(slow.error.find("need at least"), std::string::npos) << slow.error;
}

TEST(ScenarioRun, AnExpectationOnAnEventThatNeverHappensIsAnError) {
  auto script = load("scenario{ duration = 1, perception = \"oracle\" }\ncontroller{ task = \"hover\" }\n"
                     "at(0.5, function() spin{ rate = {0, 0, 0.1} } end)\n"
                     "expect{ recovered = {position_error = 0.5, within = 1, after_event = 2} }\n");
  RunOptions options;
  options.write_files = false;
  options.script = script.get();
  const RunSummary s = run_scenario(script->spec(), options);
  EXPECT_FALSE(s.passed);
  EXPECT_NE(s.error.find("test.lua:4: expect{} refers to event 2, which never happened (1 event fired: event 1 (spin at 0.5 s))"),
            std::string::npos)
      << s.error;
}

TEST(ScenarioRun, DropoutHidesTargetsFromTheOracle) {
  // Both targets hidden from t = 1 s to the end: compared with the same run without the dropout,
  // the telemetry is identical up to t = 1 s and differs after (the filter predicts without
  // measurements). The dropout uses no random numbers, so nothing else can make them differ.
  auto hidden = load("scenario{ duration = 2, perception = \"oracle\" }\ncontroller{ task = \"hover\" }\n"
                     "at(1, function() dropout{ duration = 5 } end)\n");
  auto seen = load("scenario{ duration = 2, perception = \"oracle\" }\ncontroller{ task = \"hover\" }\n");
  RunOptions a, b;
  a.out_dir = temp_dir("dropout_a");
  b.out_dir = temp_dir("dropout_b");
  a.script = hidden.get();
  b.script = seen.get();
  const RunSummary ha = run_scenario(hidden->spec(), a), hb = run_scenario(seen->spec(), b);
  ASSERT_TRUE(ha.complete && hb.complete);
  ASSERT_EQ(ha.events.size(), 1u);
  EXPECT_EQ(ha.events[0].kind, "dropout");
  // Up to t = 1 s (+ camera latency) the two runs are the same; after it they differ.
  const std::string ta = read_file(a.out_dir + "/telemetry.csv"), tb = read_file(b.out_dir + "/telemetry.csv");
  const auto row_at = [](const std::string& csv, const std::string& t) { return csv.find("\n" + t + ","); };
  ASSERT_NE(row_at(ta, "1"), std::string::npos);
  EXPECT_EQ(ta.substr(0, row_at(ta, "1")), tb.substr(0, row_at(tb, "1")));
  EXPECT_NE(ta, tb);
}

TEST(ScenarioRun, EveryActionReachesTheSimulationAndIsRecorded) {
  auto script = load(R"(
    scenario{ duration = 2, perception = "oracle" }
    controller{ task = "hover" }
    at(0.5, function() spin{ rate_deg = {0, 0, 20}, name = "twist" } end)
    at(0.6, function() spin{ torque = {0, 0, 0.01}, duration = 0.2 } end)
    at(0.7, function() wind{ force = {0.2, 0, 0} } end)
    at(0.8, function() dropout{ target = 1, duration = 0.3 } end)
    at(0.9, function() push{ force = {0, 0.5, 0}, frame = "body", point = {0, 0, -0.02}, duration = 0.1 } end)
    at(1.0, function() throw{ from = {3, 3, -1.5}, velocity = {0, -1, 0}, drag = false } end)
  )");
  RunOptions options;
  options.write_files = false;
  options.script = script.get();
  const RunSummary s = run_scenario(script->spec(), options);
  ASSERT_TRUE(s.complete) << s.error;
  const std::vector<std::string> kinds = {"spin", "torque", "wind", "dropout", "push", "throw"};
  ASSERT_EQ(s.events.size(), kinds.size());
  for (std::size_t i = 0; i < kinds.size(); ++i) {
    EXPECT_EQ(s.events[i].kind, kinds[i]);
    EXPECT_EQ(s.events[i].index, static_cast<int>(i) + 1);
    EXPECT_NEAR(s.events[i].t, 0.5 + 0.1 * static_cast<double>(i), 1e-12);
  }
  EXPECT_EQ(s.events[0].name, "twist");
  EXPECT_NEAR(s.events[1].t_end, 0.8, 1e-12);
  EXPECT_NEAR(s.events[2].t_end, 2.0, 1e-12) << "a steady wind lasts to the end of the run";
  EXPECT_NEAR(s.events[3].t_end, 1.1, 1e-12) << "a dropout ends when the target shows again";
  EXPECT_NEAR(s.events[4].t_end, 1.0, 1e-12);
}

TEST(ScenarioRun, SameScriptAndSeedGiveByteIdenticalTelemetry) {
  const std::string text = R"(
    scenario{ name = "determinism", duration = 3, seed = 11, perception = "oracle" }
    local push_t = random.uniform(0.8, 1.2)
    at(push_t, function() push{ force = {0, random.normal(1.0, 0.2), 0}, duration = 0.3 } end)
    every(0.5, function() if clearance() < 0.5 then wind{ force = {0.1, 0, 0}, duration = 0.1 } end end)
    at(1.5, function() throw{ from = {5, 0, -1.6}, at = "drone", speed = 8 } end)
  )";
  std::string csv[3];
  for (int i = 0; i < 3; ++i) {
    ScenarioLoadOptions o;
    if (i == 2) o.seed = 12;
    auto script = load(text, o);
    RunOptions options;
    options.out_dir = temp_dir("det" + std::to_string(i));
    options.script = script.get();
    run_scenario(script->spec(), options);
    csv[i] = read_file(options.out_dir + "/telemetry.csv");
  }
  EXPECT_GT(csv[0].size(), 10000u);
  EXPECT_EQ(csv[0], csv[1]);
  EXPECT_NE(csv[0], csv[2]);
}

TEST(ScenarioRun, DefaultScriptFliesExactlyTheBuiltInDefault) {
  auto script = ScenarioScriptLua::load_file(std::string(RVS_SOURCE_DIR) + "/scripts/default.lua");
  script->spec().duration = 4.0;  // enough to include the throw at 3 s
  script->spec().perception = PerceptionMode::kOracle;  // fast; the comparison holds for either
  RunOptions a, b;
  a.out_dir = temp_dir("default_script");
  a.script = script.get();
  b.out_dir = temp_dir("default_spec");
  ScenarioSpec spec;
  spec.duration = 4.0;
  spec.perception = PerceptionMode::kOracle;
  run_scenario(script->spec(), a);
  run_scenario(spec, b);
  EXPECT_EQ(read_file(a.out_dir + "/telemetry.csv"), read_file(b.out_dir + "/telemetry.csv"));
}

}  // namespace
}  // namespace rvs::engine
