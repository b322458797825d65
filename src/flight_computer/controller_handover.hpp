// Who flies the avoid task (FlightComputerSettings::recovery): the avoidance iMPC until a tracked
// ball has passed, then the hover iMPC flies the return, until a tracked ball approaches again.
// Before the first ball the avoidance iMPC hovers, as in the paper, so a dodge always starts from
// its own hover. The hover tasks have one controller and no handover.
#pragma once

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
      if (settings.recovery == FlightComputerSettings::Recovery::kAvoid) {
        recovering_ = false;
      } else if (obstacle_tracked) {
        const bool passed = ball_receding(x_init);
        if (recovering_ && !passed) mpc_.reset();
        if (!recovering_ && passed) recovery_.reset();
        recovering_ = passed;
      }
      status->avoidance_engaged = !recovering_;
      if (recovering_) return recovery_.solve(hover_part(x_init));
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

  // A tracked ball has passed once it moves away from the drone faster than kRecedingSpeed along the
  // line of sight: d‖p_obs‖/dt = p̂_obsᵀ (v_obs − v) (the rotation term −ω × p_obs does not change
  // the distance). The margin keeps a ball whose velocity estimate is still settling (it starts at
  // zero) from counting as gone; a passing ball recedes at metres per second.
  static constexpr double kRecedingSpeed = 0.5;  // m/s
  static bool ball_receding(const ManifoldState<L>& x) {
    const Vec3 p_obs = x[Part::kPObs];
    return p_obs.dot(x[Part::kVObs] - x[Part::kV]) > kRecedingSpeed * p_obs.norm();
  }

  Impc<L> mpc_;
  RecoveryMpc recovery_;
  bool recovering_ = false;  // the hover iMPC flies the return after a dodge
};

}  // namespace rvs
