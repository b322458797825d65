// Why a run ended as it did, in a few lines a person reads first: each failed expectation with
// its value and by how much it missed, then the key moments of each throw (thrown, first seen,
// tracked, hit or closest approach) with the lead time the drone had. `rvs run` prints them last;
// summary.json carries them as "explanation".
#pragma once

#include <string>
#include <vector>

#include "engine/sim/run_summary.hpp"

namespace rvs::engine {

/// The explanation of a finished run: empty when it passed with nothing thrown.
std::vector<std::string> explain_run(const RunSummary& s);

}  // namespace rvs::engine
