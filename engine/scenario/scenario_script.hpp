// Lua scenario files: the DSL that fills a ScenarioSpec (scenario{}, drone{}, targets{}, camera{},
// imu{}, airframe{}, controller{}, hover{}, expect{}) and schedules events on simulated time
// (at, every, when → throw, push, spin, dropout, wind). The language is described in README.md.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/scenario/lua_sandbox.hpp"
#include "engine/sim/scenario_spec.hpp"
#include "engine/sim/simulation.hpp"

namespace rvs::engine {

struct ScenarioLoadOptions {
  /// "section.key=value" overrides (--set), applied after the script with the same checks.
  std::vector<std::string> overrides;
  /// The run's seed when given on the command line: it wins over scenario{seed = …} and seeds
  /// `random` from the first draw.
  std::optional<std::uint64_t> seed;
  LuaLimits limits;
};

/// A random number the script drew while loading: where, which call, value (the named ones, and
/// those named inside events, are a sweep's parameters).
struct RandomDraw {
  std::string where;  ///< "file:line"
  std::string call;   ///< "random.uniform", "random.normal", "random.integer", "math.random"
  double value = 0.0;
  std::string name;   ///< the script's name for it (random.uniform(4, 12, "speed")), or empty
};

/// A loaded scenario: the spec its declarations describe, and its run-time events. Pass it as
/// RunOptions::script to run_scenario(spec(), …). Not copyable (it owns the Lua state).
class ScenarioScriptLua final : public ScenarioScript {
 public:
  /// Reads and runs the file's top level. Throws ScenarioError ("file:line: what; what would be
  /// right") for any mistake in the script or the overrides, std::runtime_error if unreadable.
  static std::unique_ptr<ScenarioScriptLua> load_file(const std::string& path, const ScenarioLoadOptions& options = {});
  /// The same for text; chunk_name stands for the file in messages.
  static std::unique_ptr<ScenarioScriptLua> load_string(const std::string& text, const std::string& chunk_name,
                                                        const ScenarioLoadOptions& options = {});
  ~ScenarioScriptLua() override;

  const ScenarioSpec& spec() const;
  ScenarioSpec& spec();
  /// The random numbers drawn at load time, in order (what a sweep reports per run).
  const std::vector<RandomDraw>& draws() const;
  /// The draws by name: the script's name for each, else "random.uniform@file:line".
  std::vector<std::pair<std::string, double>> parameters() const override;

  void on_tick(double t, SimulationControl& sim) override;

  struct Impl;

 private:
  ScenarioScriptLua();
  std::unique_ptr<Impl> impl_;
};

}  // namespace rvs::engine
