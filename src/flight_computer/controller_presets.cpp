// The two controller presets, and every way rvs's differs from the paper's, with the reason.
#include "flight_computer/flight_computer.hpp"

namespace rvs {

const char* to_string(ControllerPreset preset) { return preset == ControllerPreset::kPaper ? "paper" : "rvs"; }

namespace {

// The paper, Sec. IV-E (hover: N = 12, N_iter = 1, linearised at the hover point) and IV-F
// (avoidance: N = 4, N_iter = 3, d = 2 m, Q_obs = 600), both with P_N = Q, and one avoidance iMPC
// through the dodge and the return. The paper gives the target-direction weights as two numbers
// in an S² chart it does not define: hover (180, 10), avoidance (40, 15). The preset reads both
// the same way, first = heading (the rotation about gravity), second = tilt — the reading the
// hover push figures support (README, "Why the defaults are what they are").
void paper(FlightComputerSettings* s) {
  s->hover_mpc = ImpcSettings::paper_hover();
  s->hover_mpc.terminal = ImpcSettings::Terminal::kWeights;
  s->avoid_mpc = ImpcSettings::paper_avoid();
  s->avoid_mpc.Q.r = s->avoid_mpc.P_N.r = Vec2(40.0, 15.0);
  s->recovery = FlightComputerSettings::Recovery::kAvoid;
}

// rvs's controller, and each deviation from the paper's with its reason (the measurements are in
// the README, "Why the defaults are what they are"):
//   hover terminal: the LQR cost-to-go over 100 s instead of P_N = Q. With P_N = Q a 0.24 s horizon
//     sees too little of the future: the paper's weights give a ~5 s time constant for the 0.5 m
//     displacement instead of the reported 2.5 s.
//   avoidance horizon: N = 20 with the LQR terminal instead of N = 4 with P_N = Q. With 80 ms of
//     horizon the full simulation (30 ms motor lag, a real rate loop) saturates the rates for the
//     whole dodge and tumbles the drone into the ground.
//   avoidance tilt weight: Q_g = 640 instead of 10. The paper's weights let the dodge tilt the drone
//     70-80° within 0.2 s, and a dodge that flips ends near the ground.
//   avoidance direction weights read as (heading 15, tilt 40), as rvs's avoidance was tuned.
//   the approach to the goal and the return after a dodge: flown by a hover iMPC
//     (recovery_mpc_settings) instead of the avoidance iMPC, which turns a 1-2 m error into
//     bang-bang rate commands with N = 20 and meets the 0.5 m step to the goal by yawing at its
//     rate bound; the avoidance iMPC takes over at the hover point (controller_handover.hpp).
//   avoidance actuation delay: each solve starts from the estimate predicted 30 ms ahead (the motor
//     time constant) with the command in force; the paper's model assumes the command acts at
//     once, and that lag drives a yaw limit cycle in the hover before the first ball. The hover
//     tasks keep the paper's 0.
//   avoidance predicted-miss terminal cost (d_miss = 1 m, weight 10000, on the ball's own arc under
//     gravity past the terminal position): the paper's obstacle cost sees only the distance within
//     the horizon; this looks to where the ball will pass. Not in the paper (its preset keeps it off).
//   avoidance thrust bound 22 m/s² instead of 16: the airframe gives 27.5 (thrust-to-weight 2.8);
//     with 16 a dodge climbs at 6 m/s² net of gravity. The recovery takes the same range.
//   avoidance guards on the dodge's non-convex problem, none in the paper: a second start from a
//     full-thrust climb while a ball threatens (the cheaper plan is flown), Levenberg–Marquardt
//     damping of the rate steps (without it a fast ball's solves alternate between the rate
//     bounds), and a floor 0.8 m below the hover point in the plan's cost, which counts the drop
//     the drone would still fall braking at 10 m/s² from its downward speed.
//   avoidance tilt ceiling at 60° (weight 10⁵ on the cosine past it): the model gives the full
//     collective at any tilt and rate, the airframe does not, and a dodge planned past 70° falls.
void tuned(FlightComputerSettings* s) {
  const FlightComputerSettings defaults;
  s->hover_mpc = defaults.hover_mpc;
  s->avoid_mpc = defaults.avoid_mpc;
  s->recovery = defaults.recovery;
}

}  // namespace

void apply_controller_preset(ControllerPreset preset, FlightComputerSettings* s) {
  if (preset == ControllerPreset::kPaper) paper(s);
  else tuned(s);
  s->preset = preset;
}

}  // namespace rvs
