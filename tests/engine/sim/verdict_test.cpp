// A verdict must be able to fail: every kind of expectation, given nothing to measure, fails and
// says why (the goal never set, a window past the run's end, no throw, a throw that could not hit,
// no expectation at all); the counterfactual of a throw tells a real threat from a miss.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>

#include "engine/scenario/scenario_script.hpp"
#include "engine/sim/run_explanation.hpp"
#include "engine/sim/simulation.hpp"

namespace rvs::engine {
namespace {

RunSummary fly(const std::string& text) {
  auto script = ScenarioScriptLua::load_string(text, "verdict.lua");
  RunOptions o;
  o.write_files = false;
  o.script = script.get();
  return run_scenario(script->spec(), o);
}

const ExpectationResult& only(const RunSummary& s) {
  EXPECT_EQ(s.expectations.size(), 1u);
  return s.expectations.front();
}

bool says(const ExpectationResult& e, const std::string& why) { return e.text.find(why) != std::string::npos; }

// The targets are 2.5 m ahead in world x but the drone faces the other way: it never sees them,
// never sets its goal, and no error against a goal can be measured.
const char* kTargetsBehind = R"(
scenario{ name = "behind", duration = 2, perception = "oracle" }
drone{ position = {0, 0, -1.5}, yaw_deg = 180 }
targets{ {position = {2.5, -0.25, -1.5}}, {position = {2.5, 0.25, -1.5}} }
controller{ task = "hover" }
)";

TEST(Verdict, ErrorsAgainstAGoalThatWasNeverSetFail) {
  for (const std::string clause : {"expect{ position_error = 0.2 }", "expect{ orientation_error = 0.2 }",
                                   "expect{ position_error = {below = 0.2, after = 1} }",
                                   "expect{ max_estimate_error = 0.5 }",
                                   "expect{ reached = {position_error = 0.2, within = 1.5} }"}) {
    const RunSummary s = fly(kTargetsBehind + clause);
    const ExpectationResult& e = only(s);
    EXPECT_FALSE(e.passed) << clause << ": " << e.text;
    EXPECT_TRUE(says(e, "the goal was never set (targets never acquired)")) << e.text;
    EXPECT_TRUE(std::isnan(e.value)) << "nothing measured: no value";
    EXPECT_FALSE(s.passed);
  }
}

TEST(Verdict, ARecoveryFromAnEventBeforeAGoalThatNeverCameFails) {
  const RunSummary s = fly(std::string(kTargetsBehind) +
                           "at(0.5, function() push{ force = {0, 1, 0}, duration = 0.1, name = \"p\" } end)\n"
                           "expect{ recovered = {position_error = 0.3, within = 1, after_event = \"p\"} }");
  EXPECT_FALSE(only(s).passed);
  EXPECT_TRUE(says(only(s), "the goal was never set")) << only(s).text;
}

const char* kHover = R"(
scenario{ name = "hover", duration = 3, perception = "oracle" }
controller{ task = "hover" }
)";

// A hover at the point where the drone starts: no excitation to fly out.
const char* kStillHover = R"(
scenario{ name = "still hover", duration = 3, perception = "oracle" }
controller{ task = "hover" }
hover{ offset = {0, 0, 0} }
)";

TEST(Verdict, AWindowThatStartsAfterTheRunEndedIsNotEvaluated) {
  const RunSummary s = fly(std::string(kHover) + "expect{ position_error = {below = 10, after = 5} }");
  EXPECT_FALSE(only(s).passed) << "a bound of 10 m would hold; but nothing was measured";
  EXPECT_TRUE(says(only(s), "not evaluated")) << only(s).text;
  EXPECT_TRUE(says(only(s), "the run ended at 3 s")) << only(s).text;
}

TEST(Verdict, TheSameBoundInsideTheRunPasses) {
  const RunSummary s = fly(std::string(kHover) + "expect{ position_error = {below = 10, after = 2} }");
  EXPECT_TRUE(only(s).passed) << only(s).text;
  EXPECT_TRUE(s.passed);
}

TEST(Verdict, SpeedAndDriftBoundsHoldInAHoverAndFailUnderAPush) {
  const std::string push = "at(2, function() push{ force = {0, 3, 0}, duration = 0.4 } end)\n";
  const RunSummary still = fly(std::string(kStillHover) + "expect{ max_speed = {below = 0.5, after = 1}, max_drift = {below = 0.3, after = 1} }");
  ASSERT_EQ(still.expectations.size(), 2u);
  EXPECT_TRUE(still.passed) << still.expectations[0].text << " " << still.expectations[1].text;
  const RunSummary pushed = fly(std::string(kStillHover) + push + "expect{ max_speed = {below = 0.1, after = 1}, max_drift = {below = 0.05, after = 1} }");
  ASSERT_EQ(pushed.expectations.size(), 2u);
  EXPECT_FALSE(pushed.expectations[0].passed) << pushed.expectations[0].text;
  EXPECT_FALSE(pushed.expectations[1].passed) << pushed.expectations[1].text;
  const RunSummary behind = fly(std::string(kTargetsBehind) + "expect{ max_speed = 10 }");
  EXPECT_FALSE(only(behind).passed) << "no goal: nothing measured";
}

TEST(Verdict, AScriptWithoutExpectationsChecksNothingAndDoesNotPass) {
  const RunSummary s = fly(kHover);
  EXPECT_TRUE(s.checks_nothing);
  EXPECT_FALSE(s.passed);
  EXPECT_EQ(verdict_word(s), "CHECKS NOTHING");
}

TEST(Verdict, WouldHitWithoutAThrowFails) {
  const RunSummary s = fly(std::string(kHover) + "expect{ would_hit = true }");
  EXPECT_FALSE(only(s).passed);
  EXPECT_TRUE(says(only(s), "no ball was thrown")) << only(s).text;
}

// A drone that does not dodge (hover task) and two throws: one aimed at it, one 1 m beside it.
const char* kTwoThrows = R"(
scenario{ name = "two-throws", duration = 3, perception = "oracle" }
controller{ task = "hover" }
at(1.5, function() local p = drone.position(); throw{ from = {p[1] + 4, p[2], p[3]}, at = "drone", speed = 8, name = "aimed" } end)
at(1.5, function() local p = drone.position(); throw{ from = {p[1] + 4, p[2] + 1, p[3]}, at = {p[1], p[2] + 1, p[3]}, speed = 8, name = "wide" } end)
)";

TEST(Verdict, TheCounterfactualTellsAThrowThatWouldHitFromOneThatMisses) {
  const RunSummary s = fly(std::string(kTwoThrows) + "expect{ no_collision = true }");
  ASSERT_EQ(s.throws.size(), 2u);
  EXPECT_EQ(s.throws[0].name, "aimed");
  EXPECT_LE(s.throws[0].undisturbed_miss_m, 0.0) << "aimed at the drone: it would hit";
  EXPECT_NEAR(s.throws[1].undisturbed_miss_m, 1.0 - 0.0335 - 0.15, 0.05) << "1 m beside the centre: about 0.8 m from the hull";
  EXPECT_NEAR(s.throws[0].speed_mps, 8.0, 1e-9);
  EXPECT_FALSE(s.collisions.empty()) << "the hover controller does not dodge: the aimed ball hits, as the counterfactual said";
  EXPECT_FALSE(s.throws[0].dodge_direction.empty());
  ASSERT_FALSE(s.collisions.empty());
  EXPECT_EQ(s.collisions[0].object.rfind("ball 'aimed' (event 1)", 0), 0u) << "named by its throw: " << s.collisions[0].object;
}

// preview_throw{} is the same counterfactual, taken before the throw: what it says of a throw is
// what the throw's record then says, to the bit (the script writes it into the throw's name).
TEST(Verdict, APreviewSaysWhatTheThrowsRecordThenSays) {
  const RunSummary s = fly(R"(
scenario{ name = "previews", duration = 3, perception = "oracle" }
controller{ task = "hover" }
local function previewed(from, at, name)
  local p = preview_throw{ from = from, at = at, speed = 8 }
  throw{ from = from, at = at, speed = 8, name = string.format("%s %.17g %.17g %s", name, p.miss, p.in_view, tostring(p.hits)) }
end
at(1.5, function()
  local p = drone.position()
  previewed({p[1] + 4, p[2], p[3]}, "drone", "aimed")
  previewed({p[1] + 4, p[2] + 1, p[3]}, {p[1], p[2] + 1, p[3]}, "wide")
end)
expect{ no_collision = true }
)");
  ASSERT_EQ(s.throws.size(), 2u);
  for (const ThrowRecord& th : s.throws) {
    std::istringstream name(th.name);
    std::string label, hits;
    double miss = 0.0, in_view = 0.0;
    name >> label >> miss >> in_view >> hits;
    EXPECT_EQ(miss, th.undisturbed_miss_m) << th.name;
    EXPECT_EQ(in_view, th.in_view_closing_s) << th.name;
    EXPECT_EQ(hits, th.undisturbed_miss_m <= 0.0 ? "true" : "false") << th.name;
  }
  EXPECT_LE(s.throws[0].undisturbed_miss_m, 0.0);
  EXPECT_GT(s.throws[0].in_view_closing_s, 0.4);
  EXPECT_GT(s.throws[1].undisturbed_miss_m, 0.5);

  // A throw that cannot reach is an error in the preview as in the throw, with the line.
  const RunSummary far = fly(R"(
scenario{ name = "preview-too-far", duration = 2, perception = "oracle" }
controller{ task = "hover" }
at(1, function()
  local p = drone.position()
  preview_throw{ from = {p[1] + 20, p[2], p[3]}, at = "drone", speed = 3 }
end)
expect{ no_collision = true }
)");
  EXPECT_NE(far.error.find("verdict.lua:6"), std::string::npos) << far.error;
  EXPECT_NE(far.error.find("cannot reach"), std::string::npos) << far.error;
  EXPECT_TRUE(far.throws.empty());
}

// Why a dodge failed starts with whether the ball was seen: each throw records when a frame first
// measured it and when the filter first tracked it, with the distance then; a ball thrown from
// behind the camera is never seen, and the record says so.
const char* kSighting = R"(
scenario{ name = "sighting", duration = 3, perception = "oracle" }
controller{ task = "avoid" }
)";

TEST(Verdict, EachThrowSaysWhenAndHowFarAwayItsBallWasFirstSeenOrThatItNeverWas) {
  const RunSummary front = fly(std::string(kSighting) +
                               "at(1.5, function() local p = drone.position(); throw{ from = {p[1] + 4, p[2], p[3]}, at = \"drone\", speed = 8 } end)\n"
                               "expect{ no_collision = true }");
  ASSERT_EQ(front.throws.size(), 1u);
  const ThrowRecord& f = front.throws[0];
  EXPECT_GE(f.first_seen_t, 1.5);
  EXPECT_LT(f.first_seen_t, 1.6);
  EXPECT_GT(f.first_seen_distance_m, 3.0);
  EXPECT_LT(f.first_seen_distance_m, 4.1);
  EXPECT_GE(f.tracked_t, f.first_seen_t);
  EXPECT_LE(f.tracked_distance_m, f.first_seen_distance_m);
  EXPECT_GE(f.in_view_t, 1.5);
  EXPECT_LE(f.in_view_t, f.first_seen_t) << "in the view no later than a frame measured it";
  // 4 m at 8 m/s, straight ahead, past a drone that stays put: in view for its half second of
  // approach but the last third of a metre, inside the depth range's minimum.
  EXPECT_GT(f.in_view_closing_s, 0.4);
  EXPECT_LT(f.in_view_closing_s, 0.55);
  EXPECT_LT(std::fabs(f.launch_azimuth_deg), 43.5) << "thrown from ahead: inside the 87° view (the drone yaws as it takes its goal)";

  const RunSummary behind = fly(std::string(kSighting) +
                                "at(1.5, function() local p = drone.position(); throw{ from = {p[1] - 4, p[2], p[3]}, at = \"drone\", speed = 8 } end)\n"
                                "expect{ no_collision = true }");
  ASSERT_EQ(behind.throws.size(), 1u);
  EXPECT_LT(behind.throws[0].first_seen_t, 0.0) << "thrown from behind the camera: never seen";
  EXPECT_LT(behind.throws[0].tracked_t, 0.0);
  EXPECT_EQ(behind.throws[0].in_view_closing_s, 0.0) << "never in the view as it closed in";
}

bool has_line(const std::vector<std::string>& lines, const std::string& start, const std::string& part) {
  for (const auto& l : lines) {
    if (l.rfind(start, 0) == 0 && l.find(part) != std::string::npos) return true;
  }
  return false;
}

// The explanation names the failed expectation with its value, and each throw's key moments: a
// ball thrown from behind the camera is never seen, and the reading says so.
TEST(Verdict, AFailedRunExplainsItselfWithTheThrowsKeyMoments) {
  const RunSummary behind = fly(std::string(kSighting) +
                                "at(1.5, function() local p = drone.position(); throw{ from = {p[1] - 4, p[2], p[3]}, at = \"drone\", speed = 8, name = \"sneaky\" } end)\n"
                                "expect{ min_clearance = 0.5 }");
  ASSERT_FALSE(behind.passed);
  const std::vector<std::string> why = explain_run(behind);
  EXPECT_TRUE(has_line(why, "failed     minimum clearance >= 0.5 m", "off by")) << ::testing::PrintToString(why);
  EXPECT_TRUE(has_line(why, "moments    1.500 s thrown (event 1 'sneaky', 8.0 m/s", "never seen")) << ::testing::PrintToString(why);
  EXPECT_TRUE(has_line(why, "           hit before any frame had measured the ball: it was outside the camera's view", "nothing to dodge"))
      << ::testing::PrintToString(why);

  // Synthetic: a ball seen 0.44 s before it hit, and a dodge too small.
  RunSummary s;
  s.expectations.push_back({"no collision", false, 1.0, 0.0, "x.lua:9"});
  ThrowRecord t;
  t.event = 2, t.name = "ball", t.t = 3.0, t.speed_mps = 7.4, t.undisturbed_miss_m = -0.1;
  t.first_seen_t = 3.12, t.first_seen_distance_m = 4.4, t.tracked_t = 3.15, t.tracked_distance_m = 4.2;
  t.dodge_world_m = Eigen::Vector3d(0.0, 0.0, -0.12), t.dodge_direction = "up";
  s.throws.push_back(t);
  s.collisions.push_back({3.56, "ball 'ball' (event 2)", Eigen::Vector3d::Zero(), 2});
  s.collisions.push_back({3.561, "ball 'ball' (event 2), a contact in the physics at a mesh clearance of 4 mm", Eigen::Vector3d::Zero(), 2});
  s.collisions.push_back({5.0, "target 1", Eigen::Vector3d::Zero()});
  s.min_clearance_m = -0.003;
  const std::vector<std::string> hit = explain_run(s);
  EXPECT_TRUE(has_line(hit, "failed     no collision: 1 against a limit of 0", "x.lua:9")) << ::testing::PrintToString(hit);
  EXPECT_TRUE(has_line(hit, "moments    3.000 s thrown", "3.120 s seen 4.40 m away · 3.150 s tracked · 3.560 s hit"))
      << ::testing::PrintToString(hit);
  EXPECT_TRUE(has_line(hit, "           seen 0.44 s before it hit", "moved 0.12 m up")) << ::testing::PrintToString(hit);
  EXPECT_TRUE(has_line(hit, "closest    -0.003 m", ""));
  EXPECT_FALSE(has_line(hit, "contact    3.56", "")) << "the throw's own hits are in its moments, not separate contacts";
  EXPECT_TRUE(has_line(hit, "contact    5.000 s with target 1", "")) << ::testing::PrintToString(hit);
  EXPECT_TRUE(explain_run(RunSummary{}).empty()) << "nothing failed, nothing thrown: nothing to explain";
}

// A ball from the side hits before the camera ever has it in view, then bounces into view and is
// seen: the moments read in the order they happened and the reading says why there was nothing
// to dodge; a ball in view that no frame detected reads differently.
TEST(Verdict, ABallThatHitsBeforeItIsSeenIsExplainedAsUnseenWithWhy) {
  RunSummary s;
  ThrowRecord t;
  t.event = 1, t.name = "from-left", t.t = 3.0, t.speed_mps = 9.0, t.undisturbed_miss_m = -0.003;
  t.first_seen_t = 4.401, t.first_seen_distance_m = 2.75, t.tracked_t = 4.401, t.in_view_t = 4.347;
  t.launch_azimuth_deg = -92.0, t.launch_elevation_deg = 3.0;
  s.throws.push_back(t);
  s.collisions.push_back({3.455, "ball 'from-left' (event 1)", Eigen::Vector3d::Zero(), 1});
  const std::vector<std::string> why = explain_run(s);
  EXPECT_TRUE(has_line(why, "moments    3.000 s thrown", "· 3.455 s hit · 4.347 s in the camera's view · 4.401 s seen 2.75 m away"))
      << ::testing::PrintToString(why);
  EXPECT_TRUE(has_line(why, "           hit before any frame had measured the ball: it was outside the camera's view or depth range "
                            "until the hit (launched 92° left and 3° above the optical axis)", "first seen 0.95 s after the hit"))
      << ::testing::PrintToString(why);
  EXPECT_FALSE(has_line(why, "           seen", "before it hit")) << "never 'seen -0.95 s before it hit'";

  s.throws[0].in_view_t = 3.255;  // in view 0.2 s before the hit, yet no frame measured it
  EXPECT_TRUE(has_line(explain_run(s), "           hit before any frame had measured the ball: it was inside the camera's view from 3.255 s "
                                       "(0.20 s before the hit) but no blob was detected", ""))
      << ::testing::PrintToString(explain_run(s));
}

// The loop records where a throw came from as the camera saw it: a ball thrown from behind (the
// drone yawing as it takes its goal) is launched far outside the 87° view, and is never seen.
TEST(Verdict, EachThrowRecordsWhenItEnteredTheViewAndItsLaunchBearing) {
  const RunSummary behind = fly(std::string(kSighting) +
                                "at(1.5, function() local p = drone.position(); throw{ from = {p[1] - 4, p[2], p[3]}, at = \"drone\", speed = 8, name = \"sneaky\" } end)\n"
                                "expect{ min_clearance = 0.5 }");
  ASSERT_EQ(behind.throws.size(), 1u);
  EXPECT_GT(std::fabs(behind.throws[0].launch_azimuth_deg), 120.0) << behind.throws[0].launch_azimuth_deg;
  EXPECT_LT(behind.throws[0].first_seen_t, 0.0);
}

TEST(Verdict, WouldHitFailsForAThrowThatCouldNotHit) {
  const RunSummary all = fly(std::string(kTwoThrows) + "expect{ would_hit = true }");
  EXPECT_FALSE(only(all).passed) << "one of the two throws misses a drone that stays put";
  EXPECT_GT(only(all).value, 0.5);
  const RunSummary aimed = fly(std::string(kTwoThrows) + "expect{ would_hit = \"aimed\" }");
  EXPECT_TRUE(only(aimed).passed) << only(aimed).text;
  const RunSummary wide = fly(std::string(kTwoThrows) + "expect{ would_hit = \"wide\" }");
  EXPECT_FALSE(only(wide).passed);
  const RunSummary unknown = fly(std::string(kTwoThrows) + "expect{ would_hit = \"nobody\" }");
  EXPECT_FALSE(only(unknown).passed);
  EXPECT_TRUE(says(only(unknown), "refers to event 'nobody', which never happened")) << only(unknown).text;
  EXPECT_FALSE(unknown.error.empty()) << "naming an event that never happened is a script error (exit 2)";
}

// The re-aimed lob of avoid_forward: the dodge leaves a few millimetres on the mesh, but Bullet's
// fuller hulls touch the ball and bounce it off. That is a collision, not a near miss. The graze
// depends on the dodge, so the controller and the camera rate are pinned to those the aim was
// found with (the miss measured at the horizon's end, none of the dodge's later guards, 40 Hz).
TEST(Verdict, AContactInThePhysicsIsACollisionEvenWhereTheMeshCheckSawAGap) {
  const RunSummary s = fly(R"(
scenario{ name = "graze", duration = 6, seed = 7, perception = "oracle" }
camera{ rate_hz = 40 }
controller{ task = "avoid", safe_distance = 2.0, obstacle_weight = 600, miss_at = "horizon-end",
            climb_start = false, step_damping = {0, 0, 0, 0}, dive_weight = 0 }
hover{ offset = {-0.5, 0, 0} }
at(4.0, function()
  local p = drone.position()
  throw{ from = {p[1] + 2.5, p[2] + 0.5, p[3] - 1.0}, at = {p[1] - 0.20, p[2], p[3]}, speed = 7.4, name = "ball" }
end)
expect{ no_collision = true }
)");
  EXPECT_GT(s.min_clearance_m, 0.0) << "the mesh check alone saw no contact";
  ASSERT_EQ(s.collisions.size(), 1u);
  EXPECT_NE(s.collisions[0].object.find("a contact in the physics"), std::string::npos) << s.collisions[0].object;
  EXPECT_FALSE(only(s).passed);
}

TEST(Verdict, SolveTimesCountOnlyTheIMpcFromTheGoalOn) {
  const RunSummary s = fly(std::string(kHover) + "expect{ max_solve_ms = 1000 }");
  EXPECT_TRUE(only(s).passed) << only(s).text;
  EXPECT_GT(s.solve_us.solves, 0);
  EXPECT_LT(s.solve_us.solves, 150) << "3 s at 50 Hz, less the acquisition before the goal";
  EXPECT_EQ(s.ibvs_us.solves, 0);
  EXPECT_DOUBLE_EQ(s.control_period_ms, 20.0);
  const RunSummary behind = fly(std::string(kTargetsBehind) + "expect{ max_solve_ms = 1000 }");
  EXPECT_EQ(behind.solve_us.solves, 0) << "no goal, nothing solved";
  EXPECT_FALSE(only(behind).passed);
  EXPECT_TRUE(says(only(behind), "no iMPC solve was made")) << only(behind).text;
}

}  // namespace
}  // namespace rvs::engine
