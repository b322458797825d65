// Who flies the avoid task (FlightComputerSettings::recovery = kHover): the hover iMPC whenever the
// drone is away from its hover point with no ball coming (the approach to a new goal, the return
// after a dodge, or after a ball's track was lost), the avoidance iMPC from the hover point on and
// through every dodge, so that a dodge starts from the avoidance iMPC's own hover. The hover tasks
// have one controller and no handover.
//
// Why the approach is the hover iMPC's: the avoidance weights (p: 80, 30, 30, heading 15, yaw-rate
// weight 0.4) make a 0.5 m step towards the targets cheaper to start by yawing — which trades the
// weighted forward error for the lighter sideways one — than by pitching, so the avoidance iMPC met
// the goal with the yaw rate at its bound and a 0.4 rad swing before any ball was thrown (README,
// "Why the defaults are what they are").
#pragma once

#include <algorithm>
#include <type_traits>

#include "control/impc.hpp"
#include "flight_computer/flight_computer.hpp"

namespace rvs {

template <class L>
class ControllerHandover {
 public:
  ControllerHandover(const FlightComputerSettings& s, const ImpcSettings& mpc)
      : mpc_(mpc, HoverGoal<L>{}), recovery_(make_recovery(s)) {}

  void set_goal(const HoverGoal<L>& goal) {
    mpc_.set_goal(goal);
    mpc_.reset();
    if constexpr (kHasRecovery) {
      recovery_.set_goal(hover_part(goal));
      recovery_.reset();
      phase_ = Phase::kApproach;
    }
  }

  /// Drops every warm start (the estimate they were planned from is gone).
  void reset() {
    mpc_.reset();
    if constexpr (kHasRecovery) recovery_.reset();
  }

  /// One solve by the controller in charge; status->avoidance_engaged says which flew. Each
  /// controller's warm start is dropped when it takes over: the other one flew meanwhile.
  ImpcResult solve(const ManifoldState<L>& x_init, bool obstacle_tracked, const FlightComputerSettings& settings,
                   FlightComputerStatus* status) {
    if constexpr (kHasRecovery) {
      const Phase next = settings.recovery == FlightComputerSettings::Recovery::kAvoid
                             ? Phase::kAvoid
                             : next_phase(x_init, obstacle_tracked);
      if (next != phase_) (next == Phase::kAvoid ? mpc_.reset() : recovery_.reset());
      phase_ = next;
      tracked_before_ = obstacle_tracked;
      status->avoidance_engaged = phase_ == Phase::kAvoid;
      status->approaching_goal = phase_ == Phase::kApproach;
      if (phase_ != Phase::kAvoid) return recovery_.solve(hover_part(x_init));
    }
    return mpc_.solve(x_init);
  }

 private:
  static constexpr bool kHasRecovery = L::has(Part::kPObs);
  struct NoRecovery {};
  using RecoveryMpc = std::conditional_t<kHasRecovery, Impc<HoverTwoTargetsLayout>, NoRecovery>;
  static RecoveryMpc make_recovery(const FlightComputerSettings& s) {
    if constexpr (kHasRecovery) return RecoveryMpc(recovery_mpc_settings(s), HoverGoal<HoverTwoTargetsLayout>{});
    else return NoRecovery{};
  }

  // The hover parts (p, v, g, r) of an avoidance state or goal.
  static ManifoldState<HoverTwoTargetsLayout> hover_part(const ManifoldState<L>& x) {
    ManifoldState<HoverTwoTargetsLayout> h;
    for (Part p : HoverTwoTargetsLayout::kOrder) h[p] = x[p];
    return h;
  }
  static HoverGoal<HoverTwoTargetsLayout> hover_part(const HoverGoal<L>& goal) { return {hover_part(goal.x_h), goal.u_h}; }

  enum class Phase {
    kApproach,  ///< a new goal: the hover iMPC flies to it
    kAvoid,     ///< the avoidance iMPC: at the hover point, and from a ball's approach until it passed
    kRecover,   ///< a ball has passed: the hover iMPC flies back
  };

  // The transitions, with a band between "passed" and "coming back": a ball judged passed hands the
  // drone back to the avoidance iMPC only when it closes in again at kRelativeSpeed, not as soon as
  // it stops receding (a slow ball beside a fast dodge does that), and each switch drops a warm
  // start. A ball first tracked during the approach or a return is a new threat and engages the
  // avoidance at once: its velocity estimate starts at zero, so it cannot yet be seen to close in.
  Phase next_phase(const ManifoldState<L>& x, bool obstacle_tracked) const {
    const bool new_track = obstacle_tracked && !tracked_before_;
    const bool lost = !obstacle_tracked && tracked_before_;
    switch (phase_) {
      case Phase::kApproach:
        if (obstacle_tracked) return ball_receding(x) ? Phase::kApproach : Phase::kAvoid;
        return at_goal(x) ? Phase::kAvoid : Phase::kApproach;
      case Phase::kAvoid:
        if (obstacle_tracked && ball_receding(x)) return Phase::kRecover;
        // The track ended before the ball was seen to pass (a dodge turned the camera away and it
        // timed out): the filter tracks nothing left to dodge, and away from the hover point the
        // return is the hover iMPC's. A ball seen again is a new track and engages the avoidance.
        if (lost && !at_goal(x)) return Phase::kRecover;
        return Phase::kAvoid;
      case Phase::kRecover:
        if (new_track || (obstacle_tracked && ball_closing(x))) return Phase::kAvoid;
        return !obstacle_tracked && at_goal(x) ? Phase::kAvoid : Phase::kRecover;
    }
    return phase_;
  }

  // A tracked ball has passed once it moves away from the drone faster than kRelativeSpeed along the
  // line of sight: d‖p_obs‖/dt = p̂_obsᵀ (v_obs − v) (the rotation term −ω × p_obs does not change
  // the distance). The margin keeps a ball whose velocity estimate is still settling (it starts at
  // zero) from counting as gone; a passing ball recedes at metres per second.
  static constexpr double kRelativeSpeed = 0.5;  // m/s
  static double range_rate(const ManifoldState<L>& x) {
    const Vec3 p_obs = x[Part::kPObs];
    return p_obs.dot(x[Part::kVObs] - x[Part::kV]) / std::max(p_obs.norm(), 1e-9);
  }
  static bool ball_receding(const ManifoldState<L>& x) { return range_rate(x) > kRelativeSpeed; }
  static bool ball_closing(const ManifoldState<L>& x) { return range_rate(x) < -kRelativeSpeed; }

  // At the hover point: where the avoidance iMPC takes over from an approach or a return.
  static constexpr double kAtGoalDistance = 0.1;  // m, the recovered-within figure of the summary
  static constexpr double kAtGoalSpeed = 0.2;     // m/s
  bool at_goal(const ManifoldState<L>& x) const {
    return (x[Part::kP] - mpc_.goal().x_h[Part::kP]).norm() < kAtGoalDistance &&
           Vec3(x[Part::kV]).norm() < kAtGoalSpeed;
  }

  Impc<L> mpc_;
  RecoveryMpc recovery_;
  Phase phase_ = Phase::kApproach;
  bool tracked_before_ = false;  // obstacle_tracked at the last solve
};

}  // namespace rvs
