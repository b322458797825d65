// Who flies the avoid task (controller_handover.hpp): the hover iMPC flies the approach to a goal
// just set and the return after a ball has passed; the avoidance iMPC from the hover point on, and
// from a ball's approach until it has passed. A ball judged passed hands back only when it closes
// in again (or is a new track), not as soon as it stops receding.
#include "flight_computer/controller_handover.hpp"

#include <gtest/gtest.h>

namespace rvs {
namespace {

using L = AvoidLayout;

struct Handover {
  FlightComputerSettings settings;
  ControllerHandover<L> controllers{settings, settings.avoid_mpc};
  HoverGoal<L> goal = make_hover_goal<L>(Vec3(2.0, 0.0, 0.0), Vec3(0.0, 0.0, 9.81), Vec3(0.0, 1.0, 0.0));

  Handover() { controllers.set_goal(goal); }

  // One solve from x; what flew it.
  struct Who {
    bool avoidance = false, approach = false;
  };
  Who fly(const ManifoldState<L>& x, bool tracked) {
    FlightComputerStatus status;
    controllers.solve(x, tracked, settings, &status);
    return {status.avoidance_engaged, status.approaching_goal};
  }

  // At the hover point, a ball 3 m ahead closing in (or moving away) at `closing` m/s.
  ManifoldState<L> at_goal_with_ball(double closing) const {
    ManifoldState<L> x = goal.x_h;
    x[Part::kPObs] = Vec3(3.0, 0.0, 0.0);
    x[Part::kVObs] = Vec3(-closing, 0.0, 0.0);
    return x;
  }
};

TEST(ControllerHandover, TheHoverIMpcFliesTheApproachAndTheAvoidanceIMpcTakesOverAtTheHoverPoint) {
  Handover h;
  ManifoldState<L> away = h.goal.x_h;
  away[Part::kP] += Vec3(0.5, 0.0, 0.0);  // the 0.5 m step of a goal just set
  auto who = h.fly(away, false);
  EXPECT_FALSE(who.avoidance);
  EXPECT_TRUE(who.approach);
  ManifoldState<L> moving = h.goal.x_h;
  moving[Part::kV] = Vec3(0.5, 0.0, 0.0);  // at the point but still flying through it
  EXPECT_TRUE(h.fly(moving, false).approach);
  who = h.fly(h.goal.x_h, false);
  EXPECT_TRUE(who.avoidance) << "at rest on the hover point";
  EXPECT_FALSE(who.approach);
  EXPECT_TRUE(h.fly(away, false).avoidance) << "once engaged, the avoidance iMPC holds until a ball passes";
}

TEST(ControllerHandover, ABallThrownDuringTheApproachEngagesTheAvoidanceAtOnce) {
  Handover h;
  ManifoldState<L> x = h.at_goal_with_ball(0.0);  // a new track: its velocity estimate starts at zero
  x[Part::kP] += Vec3(0.5, 0.0, 0.0);
  EXPECT_TRUE(h.fly(x, true).avoidance);
}

TEST(ControllerHandover, APassedBallHandsBackOnlyWhenItClosesInAgain) {
  Handover h;
  ASSERT_TRUE(h.fly(h.goal.x_h, false).avoidance);
  EXPECT_TRUE(h.fly(h.at_goal_with_ball(7.0), true).avoidance) << "a ball coming in";
  EXPECT_FALSE(h.fly(h.at_goal_with_ball(-3.0), true).avoidance) << "passed: receding at 3 m/s";
  EXPECT_FALSE(h.fly(h.at_goal_with_ball(0.3), true).avoidance)
      << "no longer receding, but not closing in at 0.5 m/s: still the return";
  EXPECT_FALSE(h.fly(h.at_goal_with_ball(-0.2), true).avoidance);
  EXPECT_TRUE(h.fly(h.at_goal_with_ball(1.0), true).avoidance) << "closing in again at 1 m/s";
}

TEST(ControllerHandover, ANewTrackDuringTheReturnEngagesTheAvoidance) {
  Handover h;
  ASSERT_TRUE(h.fly(h.goal.x_h, false).avoidance);
  ASSERT_FALSE(h.fly(h.at_goal_with_ball(-3.0), true).avoidance);
  ManifoldState<L> returning = h.at_goal_with_ball(-3.0);
  returning[Part::kP] += Vec3(0.6, 0.0, 0.0);
  EXPECT_FALSE(h.fly(returning, false).avoidance) << "the ball's track is lost; the return goes on";
  EXPECT_TRUE(h.fly(h.at_goal_with_ball(0.0), true).avoidance) << "a ball tracked again is a new threat";
}

TEST(ControllerHandover, TheReturnEndsAtTheHoverPointOnceNoBallIsTracked) {
  Handover h;
  ASSERT_TRUE(h.fly(h.goal.x_h, false).avoidance);
  ASSERT_FALSE(h.fly(h.at_goal_with_ball(-3.0), true).avoidance);
  EXPECT_FALSE(h.fly(h.at_goal_with_ball(-3.0), true).avoidance) << "at the point, the ball still tracked";
  const auto who = h.fly(h.goal.x_h, false);
  EXPECT_TRUE(who.avoidance);
  EXPECT_FALSE(who.approach);
}

// A dodge can turn the camera away from a ball still on its way: its track times out before it is
// seen to pass. Away from the hover point the hover iMPC then flies the return (the avoidance
// iMPC's answer to a 2 m error is its rate bounds); at the hover point the avoidance iMPC stays.
TEST(ControllerHandover, ATrackLostBeforeTheBallPassedHandsTheReturnToTheHoverIMpc) {
  Handover h;
  ASSERT_TRUE(h.fly(h.goal.x_h, false).avoidance);
  ASSERT_TRUE(h.fly(h.at_goal_with_ball(6.5), true).avoidance);
  ManifoldState<L> dodged = h.at_goal_with_ball(6.5);
  dodged[Part::kP] += Vec3(0.3, 1.5, 0.8);  // 2 m from the hover point, the ball still closing in
  ASSERT_TRUE(h.fly(dodged, true).avoidance) << "tracked and closing in: the dodge goes on";
  const auto who = h.fly(dodged, false);
  EXPECT_FALSE(who.avoidance) << "the track is lost: the hover iMPC flies back";
  EXPECT_FALSE(who.approach);
  EXPECT_TRUE(h.fly(h.at_goal_with_ball(0.0), true).avoidance) << "a ball tracked again is a new threat";

  Handover still;
  ASSERT_TRUE(still.fly(still.goal.x_h, false).avoidance);
  ASSERT_TRUE(still.fly(still.at_goal_with_ball(6.5), true).avoidance);
  EXPECT_TRUE(still.fly(still.goal.x_h, false).avoidance) << "lost at the hover point: nothing to return from";
}

TEST(ControllerHandover, WithTheRecoveryOffTheAvoidanceIMpcFliesThroughout) {
  Handover h;
  h.settings.recovery = FlightComputerSettings::Recovery::kAvoid;
  ManifoldState<L> away = h.goal.x_h;
  away[Part::kP] += Vec3(0.5, 0.0, 0.0);
  EXPECT_TRUE(h.fly(away, false).avoidance);
  EXPECT_TRUE(h.fly(h.at_goal_with_ball(-3.0), true).avoidance);
}

}  // namespace
}  // namespace rvs
