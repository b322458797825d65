// The rvs command line, run as a process: exit codes (0 passed, 1 failed, 2 bad script or
// arguments), `rvs check`, and `rvs test --junit` with its XML.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "support/temp_files.hpp"

namespace {

namespace fs = std::filesystem;
const std::string kGood = std::string(RVS_SOURCE_DIR) + "/tests/engine/scenario/good/";
const std::string kBad = std::string(RVS_SOURCE_DIR) + "/tests/engine/scenario/bad/";

using rvs::testing::read_file;

std::string temp_dir(const std::string& name) {
  const std::string dir = rvs::testing::fresh_temp_dir("rvs_cli_test_", name);
  fs::create_directories(dir);
  return dir;
}

struct Result {
  int code = -1;
  std::string output;  // stdout and stderr
};

Result rvs(const std::string& args, const std::string& name) {
  const std::string log = temp_dir("log_" + name) + "/out.txt";
  const int status = std::system((std::string(RVS_BINARY) + " " + args + " > " + log + " 2>&1").c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_file(log)};
}

TEST(RvsCli, RunExitCodesAreTheVerdict) {
  const Result pass = rvs("run --no-video " + kGood + "hover_push_passes.lua --out " + temp_dir("pass"), "pass");
  EXPECT_EQ(pass.code, 0) << pass.output;
  EXPECT_NE(pass.output.find("verdict    PASSED"), std::string::npos) << pass.output;
  EXPECT_NE(pass.output.find("hover_push_passes.lua:14"), std::string::npos) << "expectations name their line";
  EXPECT_NE(pass.output.find("real time"), std::string::npos);

  const Result fail = rvs("run --no-video " + kGood + "clearance_fails.lua --out " + temp_dir("fail"), "fail");
  EXPECT_EQ(fail.code, 1) << fail.output;
  EXPECT_NE(fail.output.find("FAIL minimum clearance >= 100 m"), std::string::npos) << fail.output;

  const Result bad = rvs("run --no-video " + kBad + "misspelt_key.lua --out " + temp_dir("bad"), "bad");
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("misspelt_key.lua:4: drone{}: unknown key 'postion' (did you mean 'position'?)"), std::string::npos)
      << bad.output;

  const Result runtime = rvs("run --no-video " + kGood + "script_error_at_run_time.lua --out " + temp_dir("rt"), "rt");
  EXPECT_EQ(runtime.code, 2) << runtime.output;
  EXPECT_NE(runtime.output.find("script_error_at_run_time.lua:6:"), std::string::npos) << runtime.output;
}

TEST(RvsCli, BadArgumentsExitWithTwo) {
  EXPECT_EQ(rvs("run --no-such-flag", "flag").code, 2);
  EXPECT_EQ(rvs("run /no/such/file.lua", "nofile").code, 2);
  const Result set = rvs("run --no-video " + kGood + "clearance_fails.lua --set controller.horizn=3", "set");
  EXPECT_EQ(set.code, 2) << set.output;
  EXPECT_NE(set.output.find("did you mean 'horizon'?"), std::string::npos) << set.output;
  const Result perception = rvs("run --no-video " + kGood + "clearance_fails.lua --perception lidar", "perception");
  EXPECT_EQ(perception.code, 2) << perception.output;
}

TEST(RvsCli, SetOverridesAndSeedReachTheRun) {
  const std::string out = temp_dir("override");
  const Result r = rvs("run --no-video " + kGood + "clearance_fails.lua --out " + out +
                           " --set scenario.duration=0.5 --set scenario.name=renamed --seed 9 --no-video",
                       "override");
  EXPECT_EQ(r.code, 1) << r.output;
  const std::string summary = read_file(out + "/summary.json");
  EXPECT_NE(summary.find("\"scenario\": \"renamed\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"seed\": 9"), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"sim_time_s\": 0.5"), std::string::npos) << summary;
}

TEST(RvsCli, CheckValidatesWithoutRunning) {
  const Result ok = rvs("check " + kGood + "hover_push_passes.lua " + kGood + "clearance_fails.lua", "check_ok");
  EXPECT_EQ(ok.code, 0) << ok.output;
  EXPECT_NE(ok.output.find("ok    "), std::string::npos);
  const Result bad = rvs("check " + kGood + "hover_push_passes.lua " + kBad + "negative_radius.lua", "check_bad");
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("negative_radius.lua:3: targets{} entry 2: radius = -0.1 m: must be positive"), std::string::npos)
      << bad.output;
}

TEST(RvsCli, CheckPrintShowsTheScenarioAsLoadedAndTheHoverOffsetInWords) {
  const Result r = rvs("check --print " + kGood + "hover_push_passes.lua --set camera.rate_hz=30", "check_print");
  EXPECT_EQ(r.code, 0) << r.output;
  for (const char* text : {"camera{\n", "  rate_hz = 30,", "-- Hz: frames per second", "  width = 848,", "hover{\n",
                           "offset in words: it hovers ", "p is target i as seen from the drone", "ok    ",
                           "-- expect{}: the verdict, each clause as loaded", "expect{ recovered = {\n",
                           "are the file's own: see "}) {
    EXPECT_NE(r.output.find(text), std::string::npos) << text << "\n" << r.output;
  }
  const Result table = rvs("check --schema-markdown", "check_schema");
  EXPECT_EQ(table.code, 0) << table.output;
  EXPECT_EQ(table.output.rfind("| declaration | key | default | unit | meaning |\n", 0), 0u) << table.output;
  const Result none = rvs("check", "check_none");
  EXPECT_EQ(none.code, 2) << none.output;
  EXPECT_NE(none.output.find("give the scenarios to check"), std::string::npos) << none.output;
}

TEST(RvsCli, TestRunsEachScenarioAndWritesJUnit) {
  const std::string dir = temp_dir("suite"), out = temp_dir("suite_out");
  fs::copy_file(kGood + "hover_push_passes.lua", dir + "/a_pass.lua");
  fs::copy_file(kGood + "clearance_fails.lua", dir + "/b_fail.lua");
  fs::copy_file(kBad + "wrong_type.lua", dir + "/c_error.lua");
  const std::string junit = out + "/junit.xml";
  const Result r = rvs("test " + dir + " -j 2 --junit " + junit + " --out " + out, "suite");
  EXPECT_EQ(r.code, 2) << "an erroring scenario makes the suite an error\n" << r.output;
  EXPECT_NE(r.output.find("1 passed, 1 failed, 1 errors, 0 skipped of 3"), std::string::npos) << r.output;
  const std::string xml = read_file(junit);
  EXPECT_NE(xml.find("<testsuite name=\"rvs scenarios\" tests=\"3\" failures=\"1\" errors=\"1\""), std::string::npos) << xml;
  EXPECT_NE(xml.find("name=\"a_pass\""), std::string::npos);
  EXPECT_NE(xml.find("minimum clearance &gt;= 100 m"), std::string::npos) << xml;
  // A CI page shows the message: the failed expectation with its value, limit and script line.
  EXPECT_NE(xml.find("<failure message=\"minimum clearance &gt;= 100 m (value "), std::string::npos) << xml;
  EXPECT_NE(xml.find("b_fail.lua:4\""), std::string::npos) << xml;
  EXPECT_NE(xml.find("classname=\"rvs_cli_test_suite\""), std::string::npos) << "the folder names the class\n" << xml;
  EXPECT_NE(xml.find("<error message=\"rvs: "), std::string::npos) << "the error's own message\n" << xml;
  // Well-formed XML (xmllint ships with libxml2-utils; skip the check where it is missing).
  if (std::system("command -v xmllint > /dev/null 2>&1") == 0) {
    EXPECT_EQ(std::system(("xmllint --noout " + junit).c_str()), 0) << xml;
  }
}

TEST(RvsCli, CheckFiresTheEventsInADryRunAndReportsTheirMistakesWithTheirLine) {
  const std::string dir = temp_dir("check_events");
  const std::string head = "scenario{ name = \"ev\", duration = 3, perception = \"oracle\" }\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"at(1, function() throw{ at = \"drone\", speed = 7 } end)", "from is missing"},
      {"at(1, function() push{ force = {0, 1, 0}, frame = \"bdy\", duration = 0.1 } end)", "did you mean 'body'?"},
      {"at(1, function() local p = drone.positon() end)", "drone.positon: no such query (did you mean 'position'?)"},
      {"at(1, function() at(0.5, function() end) end)", "is in the past"},
      {"at(1, function() throw{ from = {30, 0, -1.5}, at = \"drone\", speed = 3 } end)", "cannot reach"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const std::string file = dir + "/case" + std::to_string(i) + ".lua";
    std::ofstream(file) << head << cases[i].first << "\nexpect{ no_collision = true }\n";
    const Result r = rvs("check " + file, "check_events");
    EXPECT_EQ(r.code, 2) << cases[i].first << "\n" << r.output;
    EXPECT_NE(r.output.find("case" + std::to_string(i) + ".lua:2:"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(cases[i].second), std::string::npos) << r.output;
  }
}

TEST(RvsCli, AnythingThatIsNotAScenarioIsRefused) {
  const std::string dir = temp_dir("not_a_scenario");
  std::ofstream(dir + "/empty.lua").close();
  std::ofstream(dir + "/comments.lua") << "-- a scenario, one day\n";
  for (const std::string& path : {dir + "/empty.lua", dir + "/comments.lua", dir}) {
    const Result run = rvs("run --no-video " + path + " --out " + temp_dir("nas_run"), "nas_run");
    EXPECT_EQ(run.code, 2) << path << "\n" << run.output;
    EXPECT_NE(run.output.find("not a scenario"), std::string::npos) << run.output;
    EXPECT_EQ(rvs("check " + path, "nas_check").code, 2) << path;
  }
}

TEST(RvsCli, AScriptWithoutExpectationsSaysItChecksNothing) {
  const std::string dir = temp_dir("nothing");
  std::ofstream(dir + "/nothing.lua") << "scenario{ name = \"nothing\", duration = 0.5, perception = \"oracle\" }\n";
  const Result r = rvs("run --no-video " + dir + "/nothing.lua --out " + dir + "/out", "nothing");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_NE(r.output.find("verdict    CHECKS NOTHING"), std::string::npos) << r.output;
  EXPECT_NE(read_file(dir + "/out/summary.json").find("\"checks_nothing\": true"), std::string::npos);
  const Result t = rvs("test " + dir + " --out " + dir + "/test", "nothing_test");
  EXPECT_NE(t.output.find("NONE"), std::string::npos) << t.output;
  EXPECT_NE(t.output.find("checks nothing"), std::string::npos) << t.output;
}

TEST(RvsCli, SweepsAreSkippedByTestAndOnlySweepsAreSwept) {
  const std::string dir = temp_dir("sweeps");
  std::ofstream(dir + "/a_sweep.lua") << "scenario{ name = \"s\", kind = \"sweep\", duration = 0.3, perception = \"oracle\" }\n"
                                         "expect{ no_collision = true }\n";
  std::ofstream(dir + "/b_test.lua") << "scenario{ name = \"t\", duration = 0.3, perception = \"oracle\" }\n"
                                        "expect{ no_collision = true }\n";
  const std::string junit = dir + "/junit.xml";
  const Result t = rvs("test " + dir + " --out " + dir + "/out --junit " + junit, "sweeps_test");
  EXPECT_EQ(t.code, 0) << t.output;
  EXPECT_NE(t.output.find("1 passed, 0 failed, 0 errors, 1 skipped of 2"), std::string::npos) << t.output;
  EXPECT_NE(t.output.find("a sweep (kind = \"sweep\")"), std::string::npos) << t.output;
  EXPECT_NE(read_file(junit).find("<skipped message="), std::string::npos);
  const Result not_a_sweep = rvs("sweep " + dir + "/b_test.lua --runs 1 --out " + dir + "/sw", "sweeps_sweep");
  EXPECT_EQ(not_a_sweep.code, 2) << not_a_sweep.output;
  EXPECT_NE(not_a_sweep.output.find("not a sweep scenario"), std::string::npos) << not_a_sweep.output;
  EXPECT_EQ(rvs("sweep " + dir + "/b_test.lua --repeat --runs 1 --out " + dir + "/sw2", "sweeps_repeat").code, 0);
}

TEST(RvsCli, AnInterruptedRunExitsWith130AndKeepsItsTelemetry) {
  // An expect{} naming an event the run never reaches: interrupted first, so no script error.
  const std::string dir = temp_dir("interrupt");
  std::ofstream(dir + "/long.lua") << "scenario{ name = \"long\", duration = 600, perception = \"oracle\" }\n"
                                      "at(599, function() push{ force = {0, 1, 0}, duration = 0.1, name = \"late\" } end)\n"
                                      "expect{ recovered = {position_error = 0.3, within = 1, after_event = \"late\"} }\n";
  const std::string log = dir + "/log.txt";
  const std::string cmd = std::string(RVS_BINARY) + " run --no-video " + dir + "/long.lua --out " + dir + "/out > " + log +
                          " 2>&1 & pid=$!; sleep 2; kill -INT $pid; wait $pid";
  const int status = std::system(("bash -c '" + cmd + "'").c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130) << read_file(log);
  EXPECT_NE(read_file(log).find("verdict    INTERRUPTED"), std::string::npos) << read_file(log);
  EXPECT_GT(read_file(dir + "/out/telemetry.csv").size(), 1000u);
  EXPECT_NE(read_file(dir + "/out/summary.json").find("\"complete\": false"), std::string::npos);
}

}  // namespace
