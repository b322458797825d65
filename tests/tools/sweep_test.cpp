// rvs sweep: the statistics (Wilson interval), shards that split a sweep exactly, JSON lines that
// merge across shards, and the command end to end: sharded and merged equals unsharded.
#include "sweep.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace rvs::tools {
namespace {
namespace fs = std::filesystem;

std::string temp_dir(const std::string& name) {
  const auto dir = fs::temp_directory_path() / ("rvs_sweep_test_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

TEST(Sweep, WilsonIntervalMatchesTheFormula) {
  // Reference values of the 95 % Wilson score interval.
  const Interval half = wilson_interval(50, 100);
  EXPECT_NEAR(half.lo, 0.4038, 1e-4);
  EXPECT_NEAR(half.hi, 0.5962, 1e-4);
  const Interval none = wilson_interval(0, 10);
  EXPECT_DOUBLE_EQ(none.lo, 0.0);
  EXPECT_NEAR(none.hi, 0.2775, 1e-4);
  const Interval all = wilson_interval(10, 10);
  EXPECT_NEAR(all.lo, 0.7225, 1e-4);
  EXPECT_DOUBLE_EQ(all.hi, 1.0);
  const Interval nine = wilson_interval(90, 100);
  EXPECT_NEAR(nine.lo, 0.8256, 1e-4);
  EXPECT_NEAR(nine.hi, 0.9448, 1e-4);
}

TEST(Sweep, ShardsSplitTheRunsExactlyOnce) {
  std::vector<int> seen(100, 0);
  for (int i = 1; i <= 7; ++i) {
    const Shard s = parse_shard(std::to_string(i) + "/7");
    for (int k = 0; k < 100; ++k) seen[k] += s.takes(k);
  }
  for (int k = 0; k < 100; ++k) EXPECT_EQ(seen[k], 1) << "run " << k;
  for (const char* bad : {"0/3", "4/3", "3", "a/b", "1/0", "1/2x", ""}) {
    EXPECT_THROW(parse_shard(bad), std::invalid_argument) << bad;
  }
}

TEST(Sweep, AnExpectationThatNeverHeldKeepsItsNullValue) {
  // summary.json writes an infinite recovery time ("never recovered") as null.
  nlohmann::json summary = {{"passed", false},
                            {"expectations", {{{"text", "recovered"}, {"passed", false}, {"value", nullptr}, {"limit", 2.68}}}}};
  const nlohmann::json r = sweep_record(0, 1, 1, summary);
  ASSERT_EQ(r["expectations"].size(), 1u);
  EXPECT_TRUE(r["expectations"][0]["value"].is_null());
  EXPECT_EQ(r["expectations"][0]["limit"], 2.68);
}

// A throw that would have missed a drone staying put says nothing about the dodge: the sweep
// counts the runs whose every throw would have hit apart, with their own rate.
TEST(Sweep, OnlyThrowsThatWouldHaveHitCountTowardsTheDodgeRate) {
  auto run = [](bool passed, double miss) {
    nlohmann::json summary = {{"passed", passed}, {"throws", {{{"undisturbed_miss_m", miss}, {"seen", {{"t", 3.2}, {"distance_m", 4.1}}}}}}};
    return sweep_record(0, 1, passed ? 0 : 1, summary);
  };
  const nlohmann::json hit_dodged = run(true, -0.05), hit_failed = run(false, -0.01), missed = run(true, 0.2);
  EXPECT_TRUE(hit_dodged["threat"].get<bool>());
  EXPECT_FALSE(missed["threat"].get<bool>());
  EXPECT_EQ(hit_dodged["seen_distance_m"], 4.1);
  EXPECT_TRUE(sweep_record(0, 1, 0, {{"passed", true}})["threat"].is_null()) << "nothing thrown: no threat either way";
  const nlohmann::json s = sweep_summary("x.lua", {hit_dodged, hit_failed, missed, missed});
  EXPECT_EQ(s["passed"], 3);  // the verdicts themselves are untouched
  EXPECT_EQ(s["threats"]["runs"], 2);
  EXPECT_EQ(s["threats"]["passed"], 1);
  EXPECT_EQ(s["threats"]["not_threats"], 2);
  EXPECT_DOUBLE_EQ(s["threats"]["success_rate"].get<double>(), 0.5);
}

// A ball the camera had in view for less than 0.3 s as it closed in could not be dodged by any
// controller: the threats whose ball was in view that long have their own rate too.
TEST(Sweep, TheThreatsInViewForLongEnoughHaveTheirOwnRate) {
  auto run = [](bool passed, double miss, double in_view_s) {
    nlohmann::json summary = {{"passed", passed}, {"throws", {{{"undisturbed_miss_m", miss}, {"in_view_closing_s", in_view_s}}}}};
    return sweep_record(0, 1, passed ? 0 : 1, summary);
  };
  const nlohmann::json seen_dodged = run(true, -0.05, 0.45), seen_hit = run(false, -0.01, 0.3), unseen_hit = run(false, -0.02, 0.02),
                       seen_missed = run(true, 0.2, 0.5);
  EXPECT_DOUBLE_EQ(seen_dodged["in_view_closing_s"].get<double>(), 0.45);
  const nlohmann::json s = sweep_summary("x.lua", {seen_dodged, seen_hit, unseen_hit, seen_missed});
  EXPECT_EQ(s["threats"]["runs"], 3);
  EXPECT_EQ(s["threats"]["passed"], 1);
  const nlohmann::json& v = s["threats"]["in_view_for_0_3_s"];
  EXPECT_EQ(v["runs"], 2) << "0.3 s counts; a throw that would have missed does not";
  EXPECT_EQ(v["passed"], 1);
  EXPECT_DOUBLE_EQ(v["success_rate"].get<double>(), 0.5);
  EXPECT_EQ(sweep_summary("x.lua", {unseen_hit})["threats"]["in_view_for_0_3_s"]["runs"], 0);
}

TEST(Sweep, RecordsMergeAcrossShardFilesAndACutLineIsSkipped) {
  const std::string dir = temp_dir("merge");
  nlohmann::json passed = {{"passed", true}, {"min_clearance_m", 0.3}, {"parameters", {{"speed_mps", 7.4}}}};
  nlohmann::json failed = {{"passed", false}, {"min_clearance_m", -0.01}};
  std::ofstream(dir + "/runs-1-of-2.jsonl") << sweep_record(0, 1, 0, passed).dump() << "\n"
                                            << sweep_record(2, 3, 1, failed).dump() << "\n";
  std::ofstream(dir + "/runs-2-of-2.jsonl") << sweep_record(1, 2, 0, passed).dump() << "\n"
                                            << sweep_record(3, 4, 2, nullptr).dump() << "\n{\"index\": 5, \"se";
  const auto records = read_sweep_records(dir);
  ASSERT_EQ(records.size(), 4u);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(records[k]["index"], k);
  EXPECT_EQ(records[0]["parameters"]["speed_mps"], 7.4);
  const nlohmann::json s = sweep_summary("x.lua", records);
  EXPECT_EQ(s["runs"], 4);
  EXPECT_EQ(s["passed"], 2);
  EXPECT_EQ(s["failed"], 1);
  EXPECT_EQ(s["errors"], 1) << "a run without a summary is an error, not a failure";
  EXPECT_NEAR(s["success_rate"].get<double>(), 2.0 / 3.0, 1e-12);
}

std::string lines_of(const std::string& dir) {
  std::multiset<std::string> lines;
  for (const auto& r : read_sweep_records(dir)) {
    nlohmann::json copy = r;
    copy.erase("impc_solve_us");  // wall-clock timings differ between runs
    lines.insert(copy.dump());
  }
  std::string all;
  for (const auto& l : lines) all += l + "\n";
  return all;
}

int rvs(const std::string& args) {
  return std::system((std::string(RVS_BINARY) + " " + args + " > /dev/null 2>&1").c_str());
}

TEST(SweepCommand, ShardedAndMergedEqualsOneSweep) {
  const std::string script = std::string(RVS_SOURCE_DIR) + "/scripts/sweeps/envelope.lua";
  const std::string whole = temp_dir("whole"), sharded = temp_dir("sharded");
  ASSERT_EQ(rvs("sweep " + script + " --runs 4 -j 2 --set scenario.duration=3.5 --out " + whole), 0);
  ASSERT_EQ(rvs("sweep " + script + " --runs 4 --shard 1/2 --set scenario.duration=3.5 --out " + sharded), 0);
  ASSERT_EQ(rvs("sweep " + script + " --runs 4 --shard 2/2 --set scenario.duration=3.5 --out " + sharded), 0);
  ASSERT_EQ(rvs("sweep " + script + " --merge --out " + sharded), 0);
  std::ifstream in(sharded + "/summary.json");
  const nlohmann::json s = nlohmann::json::parse(in);
  EXPECT_EQ(s["runs"], 4);
  EXPECT_EQ(s["errors"], 0);
  EXPECT_EQ(lines_of(whole), lines_of(sharded)) << "the same seeds give the same runs however they are split";
  const auto records = read_sweep_records(whole);
  std::set<double> speeds;
  for (const auto& r : records) speeds.insert(r["parameters"]["speed_mps"].get<double>());
  EXPECT_EQ(speeds.size(), 4u) << "each seed draws its own throw";
  EXPECT_FALSE(fs::exists(whole + "/runs/1")) << "per-run folders are removed unless --keep";
  EXPECT_EQ(rvs("sweep " + script + " --shard 3/2 --out " + whole), 2 << 8) << "a bad shard is a usage error";
}

}  // namespace
}  // namespace rvs::tools
