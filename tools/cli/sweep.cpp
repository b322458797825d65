// Monte-Carlo sweeps (see sweep.hpp).
#include "sweep.hpp"

#include "engine/core/statistics.hpp"
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace rvs::tools {
namespace fs = std::filesystem;

Interval wilson_interval(int successes, int runs, double z) {
  if (runs <= 0) return {0.0, 1.0};
  const double n = runs, p = successes / n, z2 = z * z;
  const double centre = (p + z2 / (2 * n)) / (1 + z2 / n);
  const double half = z * std::sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / (1 + z2 / n);
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

std::uint64_t sweep_seed(std::uint64_t base, int index) { return base + static_cast<std::uint64_t>(index); }

Shard parse_shard(const std::string& text) {
  Shard s;
  const auto slash = text.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("");
    std::size_t used_i = 0, used_n = 0;
    s.index = std::stoi(text.substr(0, slash), &used_i);
    s.count = std::stoi(text.substr(slash + 1), &used_n);
    if (used_i != slash || used_n != text.size() - slash - 1) throw std::invalid_argument("");
  } catch (const std::exception&) {
    throw std::invalid_argument("--shard '" + text + "': expected i/n, e.g. 3/8 (the 3rd of 8 shards)");
  }
  if (s.count < 1 || s.index < 1 || s.index > s.count) {
    throw std::invalid_argument("--shard " + text + ": need 1 <= i <= n");
  }
  return s;
}

nlohmann::json sweep_record(int index, std::uint64_t seed, int exit_code, const nlohmann::json& summary) {
  nlohmann::ordered_json r;
  r["index"] = index;
  r["seed"] = seed;
  r["exit_code"] = exit_code;
  const bool have = summary.is_object();
  r["passed"] = have && exit_code == 0 && summary.value("passed", false);
  r["error"] = !have || (exit_code != 0 && exit_code != 1);
  if (!have) return r;
  r["parameters"] = summary.value("parameters", nlohmann::json::object());
  r["min_clearance_m"] = summary.value("min_clearance_m", 0.0);
  r["collisions"] = summary.contains("collisions") ? summary["collisions"].size() : 0;
  r["expectations"] = nlohmann::json::array();
  if (summary.contains("expectations")) {
    for (const auto& e : summary["expectations"]) {
      // A value may be null: summary.json writes "never" (an infinite recovery time) as null.
      auto raw = [&](const char* key) { return e.contains(key) ? e[key] : nlohmann::json(nullptr); };
      r["expectations"].push_back({{"text", e.value("text", "")}, {"passed", e.value("passed", false)},
                                   {"value", raw("value")}, {"limit", raw("limit")}});
    }
  }
  r["impc_solve_us"] = summary.value("impc_solve_us", nlohmann::json::object());
  // A real threat: every throw would have hit the drone had it stayed put (null: nothing thrown).
  // A noisy aim can miss by itself; such a run says nothing about the dodge.
  if (summary.contains("throws") && !summary["throws"].empty()) {
    bool threat = true;
    for (const auto& t : summary["throws"]) threat = threat && t.value("undisturbed_miss_m", 1.0) <= 0.0;
    r["threat"] = threat;
    const auto& last = summary["throws"].back();
    r["seen_distance_m"] = last.contains("seen") && last["seen"].is_object() ? last["seen"]["distance_m"] : nlohmann::json(nullptr);
    r["in_view_closing_s"] = last.value("in_view_closing_s", 0.0);
  } else {
    r["threat"] = nullptr;
  }
  if (summary.contains("error")) r["message"] = summary["error"];
  return r;
}

std::vector<nlohmann::json> read_sweep_records(const std::string& dir) {
  std::vector<nlohmann::json> records;
  if (!fs::is_directory(dir)) return records;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && name.rfind("runs", 0) == 0 && e.path().extension() == ".jsonl") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    std::ifstream in(f);
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
      ++number;
      if (line.empty()) continue;
      try {
        records.push_back(nlohmann::json::parse(line));
      } catch (const nlohmann::json::exception& e) {
        // A shard killed mid-write leaves a cut last line: say so, keep the rest.
        std::fprintf(stderr, "rvs sweep: %s:%d: skipped a line that is not JSON (%s)\n", f.string().c_str(), number, e.what());
      }
    }
  }
  std::sort(records.begin(), records.end(), [](const auto& a, const auto& b) { return a.value("index", 0) < b.value("index", 0); });
  return records;
}

nlohmann::json sweep_summary(const std::string& scenario, const std::vector<nlohmann::json>& records) {
  int passed = 0, errors = 0, threats = 0, threats_passed = 0, not_threats = 0, visible = 0, visible_passed = 0;
  std::vector<double> clearance, solve;
  for (const auto& r : records) {
    passed += r.value("passed", false);
    errors += r.value("error", false);
    if (r.contains("threat") && r["threat"].is_boolean() && !r.value("error", false)) {
      const bool threat = r["threat"].get<bool>();
      threats += threat;
      not_threats += !threat;
      threats_passed += threat && r.value("passed", false);
      const bool long_in_view = r.value("in_view_closing_s", 0.0) >= kInViewForADodge - 1e-9;
      visible += threat && long_in_view;
      visible_passed += threat && long_in_view && r.value("passed", false);
    }
    if (r.contains("min_clearance_m")) clearance.push_back(r["min_clearance_m"].get<double>());
    if (r.contains("impc_solve_us") && r["impc_solve_us"].contains("median")) solve.push_back(r["impc_solve_us"]["median"].get<double>());
  }
  const int runs = static_cast<int>(records.size());
  const Interval w = wilson_interval(passed, runs - errors);
  nlohmann::ordered_json s;
  s["scenario"] = scenario;
  s["runs"] = runs;
  s["passed"] = passed;
  s["failed"] = runs - passed - errors;
  s["errors"] = errors;
  s["success_rate"] = runs - errors > 0 ? static_cast<double>(passed) / (runs - errors) : 0.0;
  s["wilson95"] = {w.lo, w.hi};
  s["min_clearance_m"] = {{"p5", engine::percentile(clearance, 0.05)}, {"median", engine::percentile(clearance, 0.5)}};
  s["impc_solve_us_median"] = engine::percentile(solve, 0.5);
  // The dodge's own rate: over the runs whose throws would all have hit a drone that stayed put.
  const Interval wt = wilson_interval(threats_passed, threats);
  s["threats"] = {{"runs", threats},
                  {"passed", threats_passed},
                  {"not_threats", not_threats},
                  {"success_rate", threats > 0 ? static_cast<double>(threats_passed) / threats : 0.0},
                  {"wilson95", {wt.lo, wt.hi}}};
  // Of those, the ones whose ball a drone that stayed put would have had in view for long enough
  // as it closed in (summary.json's in_view_closing_s): a ball that no frame could show for long
  // cannot be dodged by any controller.
  const Interval wv = wilson_interval(visible_passed, visible);
  s["threats"]["in_view_for_0_3_s"] = {{"runs", visible},
                                      {"passed", visible_passed},
                                      {"success_rate", visible > 0 ? static_cast<double>(visible_passed) / visible : 0.0},
                                      {"wilson95", {wv.lo, wv.hi}}};
  return s;
}

}  // namespace rvs::tools
