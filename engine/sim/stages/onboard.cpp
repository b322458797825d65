// Stage 3, onboard: at the control rate the flight computer turns what it sensed into a command;
// the CPU time it took is recorded and the command checked (finite, inside the bounds).
#include "engine/sim/game_loop.hpp"

#include <time.h>

namespace rvs::engine {
namespace {

// The calling thread's CPU time in µs. A command's cost is what the onboard computer spends on it:
// the host's wall clock would also count the time the scheduler gives to the render thread, to a
// sweep's other runs or to anything else on the machine, none of which an onboard computer shares.
double thread_cpu_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}

}  // namespace

void GameLoop::onboard_stage(double t) {
  command_due_ = tick_ % control_every_ == 0;
  if (!command_due_) return;
  const double start_us = thread_cpu_us();
  pending_command_ = onboard_->compute_command(t);
  record_command_time(thread_cpu_us() - start_us);
  monitor_command(pending_command_);
}

// What the flight controller receives must be finite and inside the task's bounds.
void GameLoop::monitor_command(const RateThrustCommand& cmd) {
  const ImpcSettings& mpc = spec_.onboard.task_mpc();
  const Vec4 u(cmd.body_rate.x(), cmd.body_rate.y(), cmd.body_rate.z(), cmd.thrust_acc);
  ++faults_.commands;
  if (!u.allFinite()) {
    ++faults_.commands_non_finite;
    return;
  }
  constexpr double kSlack = 1e-9;  // bounds are compared in doubles
  faults_.commands_out_of_bounds += ((u - mpc.u_min).array() < -kSlack).any() || ((u - mpc.u_max).array() > kSlack).any();
  faults_.max_abs_command = faults_.max_abs_command.cwiseMax(u.cwiseAbs());
  track_estimate_error();
}

// One command's CPU time, counted from the goal on (before it nothing is solved), by the
// law and the controller that produced it; a command slower than the control period is a miss.
void GameLoop::record_command_time(double us) {
  const OnboardView& st = onboard_->view();
  if (!st.goal_set) return;
  if (us > control_period_ms() * 1e3) ++deadline_misses_;
  if (spec_.onboard.control_law == ControlLaw::kIbvs) {
    ibvs_us_.push_back(us);
    return;
  }
  solve_us_.push_back(us);
  if (spec_.onboard.task == Task::kAvoid) (st.avoidance_engaged ? avoidance_solve_us_ : recovery_solve_us_).push_back(us);
}

}  // namespace rvs::engine
