// rvs view's recording without a window: operator throws and pushes applied through a LiveRun,
// saved as a scenario, replayed by run_scenario() to byte-identical telemetry; the click geometry
// and the keyboard push direction.
#include "operator_session.hpp"

#include <gtest/gtest.h>

#include "engine/scenario/scenario_script.hpp"
#include "manifold/so3.hpp"
#include "support/allocation_counter.hpp"
#include "support/temp_files.hpp"

namespace rvs::view {
namespace {

using engine::LiveRun;
using engine::RunOptions;
using engine::RunSummary;
using engine::ScenarioScriptLua;
using rvs::testing::read_file;

std::string temp_dir(const std::string& name) { return rvs::testing::fresh_temp_dir("rvs_operator_test_", name); }

// Hovering in front of the targets with its own push at 1 s, and an `every` event, so that the
// script's events and the operator's share the run (and one tick: 2.0 s).
const char* kScript = R"(scenario{ name = "operator-test", duration = 4, seed = 3, perception = "oracle" }
controller{ task = "avoid", horizon = 20, iterations = 3, safe_distance = 2.0, obstacle_weight = 600 }
hover{ offset = {-0.5, 0, 0} }
at(1.0, function() push{ force = {0, 1, 0}, duration = 0.2, name = "script push" } end)
every(1.0, function() push{ force = {0.5, 0, 0}, duration = 0.05 } end)
expect{ no_collision = true }
)";

struct Session {
  RunSummary summary;
  std::vector<OperatorAction> actions;
  std::string rejection;
};

// Runs kScript live, acting at the given ticks as the window does (request, then step).
Session run_live(const std::string& out_dir, bool act) {
  auto script = ScenarioScriptLua::load_string(kScript, "operator_test.lua");
  OperatorScript op(script.get());
  RunOptions o;
  o.out_dir = out_dir;
  o.script = &op;
  LiveRun live(script->spec(), o);
  Session s;
  live.step_ticks(700);
  if (act) op.request_push(Eigen::Vector3d(0.0, -2.5, 0.0), 0.1);
  live.step_ticks(1300);  // now at 2.0 s, the tick of the script's `every`
  if (act) {
    op.request_throw(Eigen::Vector3d(3.0, 1.5, -1.8), 8.0);
    op.request_push(Eigen::Vector3d(1.0, 0.0, 0.0), 0.3);
  }
  live.step_ticks(500);
  if (act) op.request_throw(Eigen::Vector3d(3.0, 0.0, -1.5), 0.5);  // too slow to reach: refused
  while (!live.done()) live.step_ticks(13);
  s.summary = live.finish();
  s.actions = op.recorded();
  s.rejection = op.last_rejection();
  return s;
}

TEST(OperatorSession, SavedSessionReplaysToByteIdenticalTelemetry) {
  const std::string live_dir = temp_dir("live"), replay_dir = temp_dir("replay"), plain_dir = temp_dir("plain");
  const Session live = run_live(live_dir, true);
  ASSERT_EQ(live.actions.size(), 3u);
  EXPECT_EQ(live.actions[0].tick, 700);
  EXPECT_EQ(live.actions[1].kind, OperatorAction::Kind::kThrow);
  EXPECT_EQ(live.actions[1].tick, 2000);
  EXPECT_NEAR(live.actions[1].world_velocity.norm(), 8.0, 1e-9) << "aimed at the slider's speed";
  EXPECT_NE(live.rejection.find("cannot reach"), std::string::npos) << live.rejection;
  // The script's own events and the operator's, in firing order: at 2.0 s the operator's first.
  std::vector<std::string> names;
  for (const auto& e : live.summary.events) names.push_back(e.name);
  const std::vector<std::string> expected = {"operator push", "script push", "", "operator throw", "operator push", "", ""};
  EXPECT_EQ(names, expected);

  const std::string saved = session_scenario(kScript, "operator_test.lua", live.actions);
  EXPECT_NE(saved.find("at(0.700, function() push{"), std::string::npos) << saved;
  EXPECT_NE(saved.find("at(2.000, function() throw{ from = {3, 1.5, -1.8}, velocity = {"), std::string::npos) << saved;
  auto replay_script = ScenarioScriptLua::load_string(saved, "saved.lua");
  RunOptions o;
  o.out_dir = replay_dir;
  o.script = replay_script.get();
  const RunSummary replay = engine::run_scenario(replay_script->spec(), o);
  EXPECT_EQ(replay.passed, live.summary.passed);
  EXPECT_EQ(replay.collisions.size(), live.summary.collisions.size());
  EXPECT_EQ(replay.events.size(), live.summary.events.size());
  EXPECT_EQ(replay.min_clearance_m, live.summary.min_clearance_m);
  const std::string telemetry = read_file(live_dir + "/telemetry.csv");
  EXPECT_GT(telemetry.size(), 10000u);
  EXPECT_EQ(read_file(replay_dir + "/telemetry.csv"), telemetry);

  // And the actions matter: the same script without them flies differently.
  run_live(plain_dir, false);
  EXPECT_NE(read_file(plain_dir + "/telemetry.csv"), telemetry);
}

// The window wraps every run's script: on a tick without operator actions it must cost nothing.
TEST(OperatorSession, TicksWithoutActionsAllocateNothing) {
  auto script = ScenarioScriptLua::load_string(kScript, "operator_test.lua");
  OperatorScript op(script.get());
  RunOptions o;
  o.write_files = false;
  o.script = &op;
  LiveRun live(script->spec(), o);
  live.step_ticks(10);
  const rvs::testing::AllocationScope scope;
  for (int i = 0; i < 100; ++i) op.on_tick(0.5, live.control());  // no script event at 0.5 s either
  EXPECT_EQ(scope.allocations(), 0u);
}

TEST(OperatorSession, ClicksThrowFromTheFarSideOfTheSphereAroundTheDrone) {
  const Eigen::Vector3d drone(0.0, 0.0, -1.5), eye(-5.0, 0.0, -1.5);
  // Straight at the drone: the sphere's far side, beyond the drone as the viewer sees it.
  const Eigen::Vector3d hit = throw_origin(eye, drone - eye, drone, 3.0);
  EXPECT_TRUE(hit.isApprox(Eigen::Vector3d(3.0, 0.0, -1.5), 1e-12)) << hit.transpose();
  // Past it: the sphere's point nearest the ray.
  const Eigen::Vector3d miss = throw_origin(eye, Eigen::Vector3d(1.0, 1.0, 0.0), drone, 1.0);
  EXPECT_NEAR((miss - drone).norm(), 1.0, 1e-12);
  EXPECT_GT(miss.y(), 0.5);
  // From inside: where the ray leaves it.
  const Eigen::Vector3d out = throw_origin(drone, Eigen::Vector3d(0.0, 2.0, 0.0), drone, 3.0);
  EXPECT_TRUE(out.isApprox(Eigen::Vector3d(0.0, 3.0, -1.5), 1e-12)) << out.transpose();
  // Never from under the ground.
  EXPECT_LE(throw_origin(eye, Eigen::Vector3d(1.0, 0.0, 1.0), drone, 3.0).z(), -0.1);
}

TEST(OperatorSession, KeysPushInTheDronesHorizontalFrame) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  // Yawed 90° and rolled 0.3 rad: the roll is ignored.
  T.linear() = so3::Exp(Eigen::Vector3d(0.0, 0.0, M_PI / 2)) * so3::Exp(Eigen::Vector3d(0.3, 0.0, 0.0));
  const Eigen::Vector3d forward = horizontal_push(T, 1, 0, 3.0);
  EXPECT_TRUE(forward.isApprox(Eigen::Vector3d(0.0, 3.0, 0.0), 1e-9)) << forward.transpose();
  const Eigen::Vector3d right = horizontal_push(T, 0, 1, 3.0);
  EXPECT_TRUE(right.isApprox(Eigen::Vector3d(-3.0, 0.0, 0.0), 1e-9)) << right.transpose();
  EXPECT_NEAR(horizontal_push(T, 1, 1, 3.0).norm(), 3.0, 1e-12) << "diagonal keys: the same force";
  EXPECT_EQ(horizontal_push(T, 0, 0, 3.0), Eigen::Vector3d::Zero());
}

}  // namespace
}  // namespace rvs::view
