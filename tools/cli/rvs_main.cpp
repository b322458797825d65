// rvs: the command-line entry point. Subcommands are added as the parts they drive exist.
#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>

#include "engine/assets/mesh_loader.hpp"
#include "engine/sim/simulation.hpp"
#include "model_sim.hpp"

namespace {

// Exit codes: distinct per failure class so CI scripts can tell them apart.
constexpr int kExitOk = 0;
constexpr int kExitFailedExpectation = 1;
constexpr int kExitUsage = 2;
constexpr int kExitScenario = 3;
constexpr int kExitAsset = 4;
constexpr int kExitIo = 5;
constexpr int kExitInterrupted = 130;

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }

int run_command(rvs::engine::ScenarioSpec spec, rvs::engine::RunOptions options) {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  options.stop = &g_stop;
  const rvs::engine::RunSummary s = rvs::engine::run_scenario(spec, options);
  std::printf("scenario   %s (%s), seed %llu, task %s\n", s.scenario.c_str(), s.source.c_str(),
              static_cast<unsigned long long>(s.seed), rvs::to_string(spec.onboard.task));
  std::printf("simulated  %.2f s in %.2f s wall (%.0f× real time)%s\n", s.sim_time_s, s.wall_time_s,
              s.real_time_factor, s.complete ? "" : " — INTERRUPTED");
  std::printf("clearance  min %.3f m; collisions %zu\n", s.min_clearance_m, s.collisions.size());
  for (const auto& c : s.collisions) std::printf("           t = %.3f s with %s\n", c.t, c.object.c_str());
  std::printf("hover      max position error %.3f m, final %.3f m\n", s.max_position_error_m, s.final_position_error_m);
  std::printf("iMPC       solve median %.1f µs, p99 %.1f µs, max %.1f µs\n", s.solve_us_median, s.solve_us_p99, s.solve_us_max);
  for (const auto& e : s.expectations) {
    std::printf("expect     %-4s %s (value %.4g, limit %.4g)\n", e.passed ? "ok" : "FAIL", e.text.c_str(), e.value, e.limit);
  }
  std::printf("output     %s, %s\n", s.telemetry_path.c_str(), s.summary_path.c_str());
  std::printf("verdict    %s\n", s.passed ? "PASSED" : (s.complete ? "FAILED" : "INCOMPLETE"));
  if (!s.error.empty()) {
    std::fprintf(stderr, "rvs: scenario '%s' (%s) stopped %s\n", s.scenario.c_str(), s.source.c_str(), s.error.c_str());
    return kExitScenario;
  }
  if (!s.complete) return kExitInterrupted;
  return s.passed ? kExitOk : kExitFailedExpectation;
}

int run_model_sim_command(const rvs::tools::ModelSimSpec& spec, const std::string& out_path, int stride) {
  const rvs::tools::ModelSimResult result = rvs::tools::run_model_sim(spec);
  if (out_path.empty() || out_path == "-") {
    rvs::tools::write_model_sim_csv(result, std::cout, stride);
  } else {
    std::ofstream file(out_path);
    if (!file) {
      std::cerr << "rvs model-sim: cannot write '" << out_path << "' (check the directory exists and is writable)\n";
      return kExitIo;
    }
    rvs::tools::write_model_sim_csv(result, file, stride);
  }
  const auto& last = result.samples.back();
  bool inside_bounds = true;
  for (const auto& s : result.samples) {
    inside_bounds &= ((s.u.array() >= result.settings.u_min.array() - 1e-12).all() &&
                      (s.u.array() <= result.settings.u_max.array() + 1e-12).all());
  }
  std::fprintf(stderr, "model-sim: %zu plant steps, N = %d, N_iter = %d; final |p - p_h| = %.4f m, |v| = %.4f m/s",
               result.samples.size(), result.settings.horizon, result.settings.max_iterations, last.position_error,
               last.x[rvs::Part::kV].norm());
  if (spec.scenario == rvs::tools::ModelSimCase::kAvoidThrow || spec.scenario == rvs::tools::ModelSimCase::kHoverThrow) {
    std::fprintf(stderr, "; closest ball %.3f m", result.min_obstacle_distance);
  }
  std::fprintf(stderr, "; inputs %s bounds\n", inside_bounds ? "within" : "OUTSIDE");
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rvs — robocentric visual servoing quadrotor simulator"};
  app.require_subcommand(1);

  rvs::tools::ModelSimSpec spec;
  std::string case_name = "hover", out_path;
  int stride = 10;
  CLI::App* model_sim = app.add_subcommand(
      "model-sim", "Fly the onboard iMPC on the robocentric model alone (no physics) and print the trajectory as CSV");
  model_sim->add_option("case", case_name, "hover | roll | avoid | hover-throw")->capture_default_str();
  model_sim->add_option("--duration", spec.duration, "Simulated time (s)")->capture_default_str()->check(CLI::PositiveNumber);
  model_sim->add_option("--horizon", spec.horizon, "MPC horizon N (0: the paper's)")->capture_default_str()->check(CLI::NonNegativeNumber);
  model_sim->add_option("--roll-deg", spec.roll_deg, "Initial roll for the roll case (deg)")->capture_default_str();
  model_sim->add_option("--ball-speed", spec.ball_speed, "Relative ball speed (m/s)")->capture_default_str()->check(CLI::PositiveNumber);
  model_sim->add_option("--out", out_path, "CSV file (default: standard output)");
  model_sim->add_option("--stride", stride, "Write every n-th 1 kHz step")->capture_default_str()->check(CLI::PositiveNumber);

  rvs::engine::ScenarioSpec scenario;
  rvs::engine::RunOptions run_options;
  std::string perception = "oracle", task_name = "avoid";
  CLI::App* run = app.add_subcommand("run", "Run a scenario headless: telemetry.csv + summary.json, verdict as exit code");
  run->add_option("--duration", scenario.duration, "Simulated time (s)")->capture_default_str()->check(CLI::PositiveNumber);
  run->add_option("--seed", scenario.seed, "Random seed")->capture_default_str();
  run->add_option("--out", run_options.out_dir, "Output directory")->capture_default_str();
  run->add_option("--task", task_name, "avoid | hover | hover-one")->capture_default_str();
  run->add_option("--perception", perception, "oracle (ground truth + noise); camera perception is not built yet")
      ->capture_default_str();
  int run_horizon = 0;
  std::string terminal_name;
  run->add_option("--horizon", run_horizon, "iMPC horizon N (0: the task's default)")->check(CLI::NonNegativeNumber);
  run->add_option("--terminal", terminal_name, "iMPC terminal cost: weights (P_N = Q) | lqr");
  run->add_flag("--realtime", run_options.realtime, "Pace to the wall clock");
  run->add_option("--speed", run_options.speed, "With --realtime: speed factor")->capture_default_str()->check(CLI::PositiveNumber);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitUsage;
  }
  try {
    if (*model_sim) {
      spec.scenario = rvs::tools::parse_model_sim_case(case_name);
      return run_model_sim_command(spec, out_path, stride);
    }
    if (*run) {
      if (perception != "oracle") {
        std::cerr << "rvs run: --perception " << perception << " is not available yet; use --perception oracle\n";
        return kExitUsage;
      }
      if (task_name == "avoid") scenario.onboard.task = rvs::Task::kAvoid;
      else if (task_name == "hover") scenario.onboard.task = rvs::Task::kHoverTwoTargets;
      else if (task_name == "hover-one") scenario.onboard.task = rvs::Task::kHoverOneTarget;
      else {
        std::cerr << "rvs run: unknown --task '" << task_name << "': expected avoid, hover or hover-one\n";
        return kExitUsage;
      }
      for (rvs::ImpcSettings* m : {&scenario.onboard.hover_mpc, &scenario.onboard.avoid_mpc}) {
        if (run_horizon > 0) m->horizon = run_horizon;
        if (terminal_name == "weights") m->terminal = rvs::ImpcSettings::Terminal::kWeights;
        else if (terminal_name == "lqr") m->terminal = rvs::ImpcSettings::Terminal::kLqr;
        else if (!terminal_name.empty()) {
          std::cerr << "rvs run: unknown --terminal '" << terminal_name << "': expected weights or lqr\n";
          return kExitUsage;
        }
      }
      if (scenario.onboard.task != rvs::Task::kAvoid) scenario.throws.clear();
      if (scenario.onboard.task == rvs::Task::kHoverOneTarget) scenario.targets.resize(1);
      return run_command(scenario, run_options);
    }
  } catch (const rvs::engine::AssetError& e) {
    std::cerr << "rvs: asset error: " << e.what() << "\n";
    return kExitAsset;
  } catch (const std::invalid_argument& e) {
    std::cerr << "rvs: " << e.what() << "\n";
    return *run ? kExitScenario : kExitUsage;
  } catch (const std::runtime_error& e) {
    std::cerr << "rvs: " << e.what() << "\n";
    return kExitIo;
  }
  return kExitOk;
}
