// Monte-Carlo sweeps (rvs sweep): the seeds of a sweep, one JSON line per run, and the summary with
// the success rate's Wilson interval. The runs themselves are `rvs run` child processes.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace rvs::tools {

/// The 95 % Wilson score interval of a success rate (well behaved at 0 and n successes).
struct Interval {
  double lo = 0.0, hi = 0.0;
};
Interval wilson_interval(int successes, int runs, double z = 1.959963985);

/// Run `index` (0-based) of a sweep from base seed `base`: base + index. Documented so that any run
/// can be replayed alone with `rvs run FILE --seed S`.
std::uint64_t sweep_seed(std::uint64_t base, int index);

/// Which runs a shard "i/n" (1 ≤ i ≤ n) takes: index % n == i - 1. Throws std::invalid_argument for
/// a malformed shard.
struct Shard {
  int index = 1, count = 1;
  bool takes(int run) const { return run % count == index - 1; }
};
Shard parse_shard(const std::string& text);

/// One run's JSON line from its summary.json and exit code: seed, drawn parameters, verdict,
/// closest approach, the expectations' values (recovery times), solve-time statistics.
nlohmann::json sweep_record(int index, std::uint64_t seed, int exit_code, const nlohmann::json& summary);

/// Every record of every runs*.jsonl file in dir (shards merge by sharing a folder).
std::vector<nlohmann::json> read_sweep_records(const std::string& dir);

/// A ball that a drone staying put would have had in view for less than this while it closed in
/// (s) gave perception too little to dodge: threats.in_view_for_0_3_s counts the others apart.
inline constexpr double kInViewForADodge = 0.3;

/// The sweep summary: runs, passed, failed, errors, success rate and its Wilson interval, closest
/// approach percentiles, solve-time medians; over the real threats, and over those whose ball was
/// in view for kInViewForADodge while it closed in.
nlohmann::json sweep_summary(const std::string& scenario, const std::vector<nlohmann::json>& records);

}  // namespace rvs::tools
