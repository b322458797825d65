// Controller presets: the paper's controller as published (Sec. IV-E, IV-F), or rvs's tuned one.
// controller{ preset = "paper" | "rvs" } in a scenario; keys given alongside a preset override it.
#pragma once

namespace rvs {

struct FlightComputerSettings;

enum class ControllerPreset {
  kRvs,    ///< rvs's tuned controller: the defaults of FlightComputerSettings
  kPaper,  ///< the paper's numbers for both tasks, one controller throughout
};
const char* to_string(ControllerPreset preset);

/// Sets the controller part of s (hover_mpc, avoid_mpc, recovery) to the preset's and records it in
/// s->preset; the task, filter, perception and goal settings are not the preset's.
void apply_controller_preset(ControllerPreset preset, FlightComputerSettings* s);

}  // namespace rvs
