// Benchmarks of the onboard stack's per-cycle work: the iMPC solve (hover and avoidance) and the
// iterated EKF's two steps (one IMU sample, one camera update), each on states where the input
// bounds bind — the cases the 50 Hz / 400 Hz loops must still fit into.
//
// States come from `run_model_sim` closed loops: the first solves after a 30° roll (hover, ω_x
// saturated) and the solves while a 7.4 m/s ball is inside d = 2 m (avoidance, most inputs at their
// bounds). Each benchmark replays a window of consecutive solves with one controller, so every
// solve is warm-started from the plan of the state before it exactly as in the closed loop; at the
// end of the window the controller is re-primed (untimed) with the solves that led into it. The
// replay is checked against the closed loop's commands before timing.
//
// The EKF is fed the IMU and camera streams of the same roll (held at rest, rolled, for 0.5 s, then
// released), with the default noise. Everything is single-threaded and does no I/O, so CPU time is
// the right clock (no UseRealTime: on a shared machine it would add preemption to the figures).
#include <benchmark/benchmark.h>

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "control/impc.hpp"
#include "estimation/iterated_ekf.hpp"
#include "flight_computer/flight_computer.hpp"
#include "model_sim.hpp"

namespace {

using rvs::AvoidLayout;
using rvs::HoverTwoTargetsLayout;
using rvs::Part;
using rvs::Vec2;
using rvs::Vec3;
using rvs::Vec4;

constexpr double kControlDt = 0.02;  // s, the iMPC period of model-sim (50 Hz)

// ------------------------------------------------------------------------------------------------
// iMPC cases: a controller's settings and goal, the solves that lead into the window (primer) and
// the window's states, with the closed loop's command for each.

template <class L>
struct ImpcCase {
  std::string error;  // non-empty when the case could not be built as specified
  rvs::ImpcSettings settings;
  rvs::HoverGoal<L> goal;
  std::vector<rvs::ManifoldState<L>> primer, window;
  std::vector<Vec4> commands;  // closed-loop u_0 of each window state
  bool bounds_must_bind = true;  // the window is chosen where the input bounds are active
};

template <class L>
rvs::ManifoldState<L> restrict_to(const rvs::ManifoldState<AvoidLayout>& x) {
  rvs::ManifoldState<L> out;
  for (Part p : L::kOrder) out[p] = x[p];
  return out;
}

bool command_at_bound(const Vec4& u, const rvs::ImpcSettings& s) {
  for (int i = 0; i < 4; ++i) {
    if (std::abs(u[i] - s.u_min[i]) < 1e-9 || std::abs(u[i] - s.u_max[i]) < 1e-9) return true;
  }
  return false;
}

// The closed loop's solves (one per control period): the state the controller saw and its command.
struct Solve {
  rvs::ManifoldState<AvoidLayout> x;
  Vec4 u;
};

std::vector<Solve> solves_of(const rvs::tools::ModelSimResult& run) {
  const int per_control = static_cast<int>(std::lround(kControlDt / 0.001));
  std::vector<Solve> out;
  for (std::size_t k = 0; k < run.samples.size(); k += static_cast<std::size_t>(per_control)) {
    out.push_back({run.samples[k].x, run.samples[k].u});
  }
  return out;
}

// Hover, two targets, with the given settings (empty: paper_hover, N = 12, N_iter = 1): the roll
// case's warm-started solves while the first command is still saturated (solve 0, the cold start,
// primes the window).
ImpcCase<HoverTwoTargetsLayout> make_roll_case(std::optional<rvs::ImpcSettings> settings = std::nullopt) {
  ImpcCase<HoverTwoTargetsLayout> c;
  rvs::tools::ModelSimSpec spec;
  spec.scenario = rvs::tools::ModelSimCase::kHoverRoll;
  spec.duration = 0.5;
  spec.settings = settings;
  const auto run = rvs::tools::run_model_sim(spec);
  c.settings = run.settings;
  c.goal = run.goal;
  const auto solves = solves_of(run);
  c.primer.push_back(restrict_to<HoverTwoTargetsLayout>(solves[0].x));
  for (std::size_t k = 1; k < solves.size() && command_at_bound(solves[k].u, c.settings); ++k) {
    c.window.push_back(restrict_to<HoverTwoTargetsLayout>(solves[k].x));
    c.commands.push_back(solves[k].u);
  }
  if (c.window.empty()) c.error = "roll case: no warm-started solve with a saturated command";
  return c;
}

const ImpcCase<HoverTwoTargetsLayout>& hover_case() {
  static const ImpcCase<HoverTwoTargetsLayout> c = make_roll_case();
  return c;
}

// Avoidance with the given settings (empty: paper_avoid, N_iter = 3, with horizon N): every solve
// of the 7.4 m/s throw while the ball is inside d; the solves before it prime the window.
ImpcCase<AvoidLayout> make_avoid_case(int horizon, std::optional<rvs::ImpcSettings> settings = std::nullopt) {
  ImpcCase<AvoidLayout> c;
  rvs::tools::ModelSimSpec spec;
  spec.scenario = rvs::tools::ModelSimCase::kAvoidThrow;
  spec.duration = 1.0;
  spec.horizon = horizon;
  spec.settings = settings;
  const auto run = rvs::tools::run_model_sim(spec);
  c.settings = run.settings;
  c.goal.x_h[Part::kP] = run.goal.x_h[Part::kP];  // as model-sim builds the avoidance goal
  c.goal.x_h[Part::kG] = run.goal.x_h[Part::kG];
  c.goal.x_h[Part::kR] = run.goal.x_h[Part::kR];
  const double d = c.settings.safe_distance;
  bool entered = false;
  for (const Solve& s : solves_of(run)) {
    const bool inside = s.x[Part::kPObs].norm() < d;
    if (!inside && entered) break;  // the first pass of the ball only
    entered = entered || inside;
    if (inside) {
      c.window.push_back(s.x);
      c.commands.push_back(s.u);
    } else {
      c.primer.push_back(s.x);
    }
  }
  if (c.window.empty()) c.error = "avoid case: the ball never came inside d";
  return c;
}

const ImpcCase<AvoidLayout>& avoid_case() {
  static const ImpcCase<AvoidLayout> c = make_avoid_case(4);
  return c;
}

const ImpcCase<AvoidLayout>& avoid_long_case() {
  static const ImpcCase<AvoidLayout> c = make_avoid_case(25);
  return c;
}

// The avoidance iMPC rvs flies by default (rvs_avoid_settings: N = 20, N_iter = 3, LQR terminal).
const ImpcCase<AvoidLayout>& avoid_flown_case() {
  static const ImpcCase<AvoidLayout> c = make_avoid_case(0, rvs::rvs_avoid_settings());
  return c;
}

// The same avoidance iMPC before the first ball (the ball parked, as the filter reports it while
// none is tracked), recovering from the 30° roll: what it flies from the goal until a throw. The
// closed loop is flown by the hover-layout iMPC with the same settings; with the ball out of every
// cost term the two must command the same, which the replay checks.
ImpcCase<AvoidLayout> make_parked_case() {
  ImpcCase<AvoidLayout> c;
  rvs::tools::ModelSimSpec spec;
  spec.scenario = rvs::tools::ModelSimCase::kHoverRoll;
  spec.duration = 0.5;
  spec.settings = rvs::rvs_avoid_settings();
  const auto run = rvs::tools::run_model_sim(spec);
  c.settings = run.settings;
  c.goal.x_h[Part::kP] = run.goal.x_h[Part::kP];
  c.goal.x_h[Part::kG] = run.goal.x_h[Part::kG];
  c.goal.x_h[Part::kR] = run.goal.x_h[Part::kR];
  const auto solves = solves_of(run);
  c.primer.push_back(solves[0].x);
  for (std::size_t k = 1; k < solves.size(); ++k) {
    c.window.push_back(solves[k].x);
    c.commands.push_back(solves[k].u);
  }
  if (c.window.empty()) c.error = "parked case: no warm-started solve";
  // The avoidance iMPC's damped rate steps (ImpcSettings::step_damping) recover from the roll
  // without reaching a rate bound: this case times the solve as flown before a throw, bound or not.
  c.bounds_must_bind = false;
  return c;
}

const ImpcCase<AvoidLayout>& avoid_parked_case() {
  static const ImpcCase<AvoidLayout> c = make_parked_case();
  return c;
}

// The recovery iMPC that flies the return after a dodge (recovery_mpc_settings: N = 12, one
// iteration at the hover point, avoidance thrust range): the roll case, where the rate bounds bind.
const ImpcCase<HoverTwoTargetsLayout>& recovery_case() {
  static const ImpcCase<HoverTwoTargetsLayout> c = make_roll_case(rvs::recovery_mpc_settings(rvs::FlightComputerSettings{}));
  return c;
}

template <class L>
void prime(rvs::Impc<L>& impc, const ImpcCase<L>& c) {
  impc.reset();
  for (const auto& x : c.primer) impc.solve(x);
}

template <class L>
void run_impc(benchmark::State& state, const ImpcCase<L>& c, int expected_horizon, int expected_iterations) {
  if (!c.error.empty()) {
    state.SkipWithError(c.error.c_str());
    return;
  }
  if (c.settings.horizon != expected_horizon || c.settings.max_iterations != expected_iterations) {
    state.SkipWithError("settings differ from the benchmark's N / N_iter");
    return;
  }
  rvs::Impc<L> impc(c.settings, c.goal);

  // Replay once: the bench must reproduce the closed loop, and bounds must bind in the window.
  prime(impc, c);
  int states_with_bounds = 0;
  double active = 0.0, qp_iterations = 0.0, iterations = 0.0;
  for (std::size_t i = 0; i < c.window.size(); ++i) {
    const rvs::ImpcResult r = impc.solve(c.window[i]);
    if (r.status == rvs::ImpcStatus::kQpFailed || r.status == rvs::ImpcStatus::kRejectedNonFinite) {
      state.SkipWithError(rvs::to_string(r.status));
      return;
    }
    if ((r.command - c.commands[i]).cwiseAbs().maxCoeff() > 1e-9) {
      state.SkipWithError("the replay does not reproduce the closed loop's commands");
      return;
    }
    states_with_bounds += r.active_bounds > 0 ? 1 : 0;
    active += r.active_bounds;
    qp_iterations += r.qp_iterations;
    iterations += r.iterations;
  }
  if (states_with_bounds == 0 && c.bounds_must_bind) {
    state.SkipWithError("no input bound is active in the chosen states");
    return;
  }

  prime(impc, c);
  std::size_t i = 0;
  for (auto _ : state) {
    if (i == c.window.size()) {
      state.PauseTiming();
      prime(impc, c);
      i = 0;
      state.ResumeTiming();
    }
    rvs::ImpcResult r = impc.solve(c.window[i++]);
    benchmark::DoNotOptimize(r);
  }
  const double n = static_cast<double>(c.window.size());
  state.SetItemsProcessed(state.iterations());
  state.SetLabel("solves");
  state.counters["states"] = n;
  state.counters["bound_states"] = states_with_bounds;
  state.counters["active_bounds"] = active / n;
  state.counters["qp_iterations"] = qp_iterations / n;
  state.counters["iterations"] = iterations / n;
}

void BM_ImpcHover(benchmark::State& state) { run_impc(state, hover_case(), 12, 1); }
BENCHMARK(BM_ImpcHover);

void BM_ImpcAvoid(benchmark::State& state) { run_impc(state, avoid_case(), 4, 3); }
BENCHMARK(BM_ImpcAvoid);

void BM_ImpcAvoidLongHorizon(benchmark::State& state) { run_impc(state, avoid_long_case(), 25, 3); }
BENCHMARK(BM_ImpcAvoidLongHorizon);

// What flies: the default avoidance iMPC through the dodge and before the first ball, and the
// recovery iMPC after the dodge.
void BM_ImpcAvoidFlown(benchmark::State& state) { run_impc(state, avoid_flown_case(), 20, 3); }
BENCHMARK(BM_ImpcAvoidFlown);

void BM_ImpcAvoidFlownBeforeThrow(benchmark::State& state) { run_impc(state, avoid_parked_case(), 20, 3); }
BENCHMARK(BM_ImpcAvoidFlownBeforeThrow);

void BM_ImpcHoverRecovery(benchmark::State& state) { run_impc(state, recovery_case(), 12, 1); }
BENCHMARK(BM_ImpcHoverRecovery);

// ------------------------------------------------------------------------------------------------
// EKF streams from the roll case: held rolled at rest for kRest s (the filter initialises and
// settles), then released into the closed loop; IMU at 400 Hz, camera (p and r) at 40 Hz.

using Filter = rvs::IteratedEkf<HoverTwoTargetsLayout>;
constexpr double kImuRate = 400.0;
constexpr int kImuPerFrame = 10;
constexpr double kRest = 0.5;  // s

struct StreamSample {
  rvs::ImuSample imu;
  bool has_measurement = false;
  rvs::TaskMeasurement z;
};

struct EkfCase {
  std::string error;
  rvs::EkfSettings settings;
  Filter start;  // the filter at release, before the window's first IMU sample
  std::vector<StreamSample> window;  // from release while the roll's commands are saturated
  int updates = 0;
};

// A normal sample from the raw 64-bit stream (Box–Muller), the same on every platform.
class Noise {
 public:
  explicit Noise(std::uint64_t seed) : rng_(seed) {}
  double normal() {
    const double u1 = (static_cast<double>(rng_() >> 11) + 1.0) * 0x1.0p-53;  // (0, 1]
    const double u2 = static_cast<double>(rng_() >> 11) * 0x1.0p-53;
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }
  template <int N>
  Eigen::Matrix<double, N, 1> vec(double sigma) {
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) v[i] = sigma * normal();
    return v;
  }

 private:
  std::mt19937_64 rng_;
};

const EkfCase& ekf_case() {
  static const EkfCase c = [] {
    EkfCase c;
    rvs::tools::ModelSimSpec spec;
    spec.scenario = rvs::tools::ModelSimCase::kHoverRoll;
    spec.duration = 0.5;
    const auto run = rvs::tools::run_model_sim(spec);
    const rvs::ImuNoise imu_noise = c.settings.imu;
    const double dt = 1.0 / kImuRate;
    const double sg = imu_noise.gyro_noise_density / std::sqrt(dt);
    const double sa = imu_noise.accel_noise_density / std::sqrt(dt);
    Noise noise(2024);

    // Saturated phase: while the closed loop's command sits at a bound.
    double saturated_until = 0.0;
    for (const Solve& s : solves_of(run)) {
      if (!command_at_bound(s.u, run.settings)) break;
      saturated_until += kControlDt;
    }

    Filter filter(c.settings);
    bool released = false;
    const int steps = static_cast<int>(std::lround((kRest + saturated_until) * kImuRate));
    for (int i = 0; i < steps; ++i) {
      const double t = i * dt;
      const double tau = t - kRest;  // time since release
      const std::size_t j = tau < 0.0 ? 0 : static_cast<std::size_t>(std::floor(tau / spec.plant_dt + 1e-9));
      const auto& truth = run.samples.at(j).x;
      StreamSample smp;
      smp.imu.t = t;
      if (tau < 0.0) {  // held: no rotation, the accelerometer reads -g
        smp.imu.gyro = noise.vec<3>(sg);
        smp.imu.accel = -Vec3(truth[Part::kG]) + noise.vec<3>(sa);
      } else {  // the command in force (model-sim holds it for one control period)
        const Vec4& u = run.samples[j].u;
        smp.imu.gyro = u.head<3>() + noise.vec<3>(sg);
        smp.imu.accel = Vec3(0.0, 0.0, -u[3]) + noise.vec<3>(sa);
      }
      if (i % kImuPerFrame == 0) {
        smp.has_measurement = true;
        smp.z.t_capture = t;
        smp.z.has_target = true;
        smp.z.body_p = Vec3(truth[Part::kP]) + noise.vec<3>(c.settings.target_sigma);
        smp.z.has_direction = true;
        smp.z.body_r = rvs::s2::boxplus(truth[Part::kR], noise.vec<2>(c.settings.direction_sigma));
      }
      if (tau >= -1e-12 && !released) {
        released = true;
        c.start = filter;
      }
      if (released) {
        c.window.push_back(smp);
        c.updates += smp.has_measurement ? 1 : 0;
      } else {
        filter.add_imu(smp.imu);
        if (smp.has_measurement) filter.add_measurement(smp.z);
      }
    }
    if (!c.start.initialised()) c.error = "the filter did not initialise during the rest phase";
    else if (c.updates == 0) c.error = "no camera frame in the saturated phase";
    return c;
  }();
  return c;
}

// One IMU sample: add_imu propagates over the held sample's interval (2.5 ms, one step) and keeps
// the replay snapshot. The window's frames are not applied (their cost is BM_EkfUpdate's). The
// window is played through kPropagateFilters copies of the filter in turn before all are reset, so
// the (expensive, ~1.4 µs counted) PauseTiming/ResumeTiming pair is amortised over 8 windows.
constexpr int kPropagateFilters = 8;

void BM_EkfPropagate(benchmark::State& state) {
  const EkfCase& c = ekf_case();
  if (!c.error.empty()) {
    state.SkipWithError(c.error.c_str());
    return;
  }
  std::vector<Filter> filters(kPropagateFilters, c.start);
  for (const StreamSample& s : c.window) {
    if (filters[0].add_imu(s.imu) != rvs::EkfStatus::kOk) {
      state.SkipWithError("IMU sample rejected");
      return;
    }
  }
  filters[0] = c.start;
  std::size_t i = 0, f = 0;
  for (auto _ : state) {
    if (i == c.window.size()) {
      i = 0;
      if (++f == filters.size()) {
        state.PauseTiming();
        for (Filter& filter : filters) filter = c.start;  // same sizes: no allocation
        f = 0;
        state.ResumeTiming();
      }
    }
    benchmark::DoNotOptimize(filters[f].add_imu(c.window[i++].imu));
  }
  benchmark::DoNotOptimize(filters[f].state().x.data());
  state.SetItemsProcessed(state.iterations());
  state.SetLabel("IMU samples");
  state.counters["samples"] = static_cast<double>(c.window.size());
}
BENCHMARK(BM_EkfPropagate);

// One camera frame with p and r: the iterated update (up to 3 Gauss–Newton steps) at the newest
// IMU sample's time, plus its replay snapshot. Each update needs the filter propagated to its frame
// first (untimed). A PauseTiming/ResumeTiming pair costs ~1.4 µs of counted time on this VM (two
// CPU-clock system calls), a fifth of an update, so kUpdateFilters filters, staggered over the
// window's frames, are brought to their next frame under one pause and then updated in turn: the
// pause adds ~0.1 µs per update. (UseManualTime would time each update exactly, but with the wall
// clock, which on a shared machine counts preemption, and it renames the benchmark .../manual_time.)
// 16 filters keep what the updates touch (state, covariance, fresh snapshots) inside L2.
constexpr int kUpdateFilters = 16;

void BM_EkfUpdate(benchmark::State& state) {
  const EkfCase& c = ekf_case();
  if (!c.error.empty()) {
    state.SkipWithError(c.error.c_str());
    return;
  }
  // Check the stream once: every update must be accepted (a gated frame would be much cheaper).
  double iterations = 0.0;
  {
    Filter filter = c.start;
    for (const StreamSample& s : c.window) {
      filter.add_imu(s.imu);
      if (!s.has_measurement) continue;
      if (filter.add_measurement(s.z) != rvs::EkfStatus::kOk) {
        state.SkipWithError("camera frame rejected");
        return;
      }
      iterations += filter.last_iterations();
    }
  }

  std::vector<Filter> filters(kUpdateFilters, c.start);
  std::vector<std::size_t> next(kUpdateFilters, 0);  // each filter's position in the window
  // Propagates filter f up to (and including) the IMU sample of its next frame.
  auto advance = [&](std::size_t f) {
    std::size_t& i = next[f];
    for (;;) {
      if (i == c.window.size()) {
        filters[f] = c.start;  // same sizes: no allocation
        i = 0;
      }
      filters[f].add_imu(c.window[i].imu);
      if (c.window[i].has_measurement) return;
      ++i;
    }
  };
  for (std::size_t f = 0; f < filters.size(); ++f) {
    for (std::size_t k = 0; k < f % static_cast<std::size_t>(c.updates); ++k) {
      advance(f);
      filters[f].add_measurement(c.window[next[f]++].z);
    }
    advance(f);
  }
  std::size_t f = 0;
  for (auto _ : state) {
    if (f == filters.size()) {
      state.PauseTiming();
      for (std::size_t g = 0; g < filters.size(); ++g) advance(g);
      f = 0;
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(filters[f].add_measurement(c.window[next[f]].z));
    ++next[f];
    ++f;
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel("updates (p, r)");
  state.counters["frames"] = c.updates;
  state.counters["gn_iterations"] = iterations / c.updates;
}
BENCHMARK(BM_EkfUpdate);

}  // namespace
