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
  // Small limits: an input that loops or allocates reaches one in milliseconds, not seconds.
  options.limits.load_instructions = 200'000;
  options.limits.callback_instructions = 200'000;
  options.limits.memory_bytes = 4u << 20;
  options.limits.load_seconds = 0.1;
  try {
    rvs::engine::ScenarioScriptLua::load_string(std::string(reinterpret_cast<const char*>(data), size), "fuzz.lua", options);
  } catch (const rvs::engine::ScenarioError&) {
  }
  return 0;
}
