// rvs: the command-line entry point. Subcommands are added as the parts they drive exist.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <iostream>

#include "model_sim.hpp"

namespace {

// Exit codes: distinct per failure class so CI scripts can tell them apart.
constexpr int kExitOk = 0;
constexpr int kExitUsage = 2;
constexpr int kExitIo = 5;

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
  } catch (const std::invalid_argument& e) {
    std::cerr << "rvs: " << e.what() << "\n";
    return kExitUsage;
  }
  return kExitOk;
}
