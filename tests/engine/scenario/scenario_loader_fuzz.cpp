// libFuzzer harness for the scenario loader: any bytes must load or fail with a ScenarioError —
// never crash, hang or run out of memory (small limits keep each input quick). Built and run by
// tools/fuzz (clang, AddressSanitizer + UndefinedBehaviorSanitizer), from the scripts in bad/,
// good/ and hostile/.
#include <cstddef>
#include <cstdint>
#include <string>

#include "engine/scenario/scenario_script.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  rvs::engine::ScenarioLoadOptions options;
  options.limits.load_instructions = 1'000'000;
  options.limits.memory_bytes = 16u << 20;
  options.limits.load_seconds = 1.0;
  try {
    rvs::engine::ScenarioScriptLua::load_string(std::string(reinterpret_cast<const char*>(data), size), "fuzz.lua", options);
  } catch (const rvs::engine::ScenarioError&) {
  }
  return 0;
}
