// Hostile and absurd input through the real binary: every script in hostile/ (and the command
// lines below) must end by itself, well within a time limit, with its expected exit code — never
// by a signal — and refusals must say what was wrong, with file:line where there is one. Each
// hostile/*.lua starts with
//   -- exit: CODE
//   -- output: text the output must contain
//   -- line: N          (optional: the output names FILE.lua:N)
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "support/temp_files.hpp"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

const std::string kHostile = std::string(RVS_SOURCE_DIR) + "/tests/engine/scenario/hostile/";
constexpr double kLimitSeconds = 15.0;  // the most any hostile input may take to be refused

using rvs::testing::read_file;

std::string temp_dir(const std::string& name) {
  const std::string dir = rvs::testing::fresh_temp_dir("rvs_hostile_test_", name);
  fs::create_directories(dir);
  return dir;
}

struct Outcome {
  bool exited = false;  // by itself, not by a signal
  int code = -1;        // exit status, or the signal
  double seconds = 0.0;
  std::string output;
};

// Runs rvs with `args`; once its output contains `signal_when` (if not empty) sends it `sig`. Kills
// it only past the limit, which then fails the test. With a signal, `seconds` counts from it.
Outcome run_rvs(const std::vector<std::string>& args, const std::string& name, const std::string& signal_when = "",
                int sig = SIGINT) {
  const std::string log = temp_dir("log_" + name) + "/out.txt";
  std::vector<std::string> argv = {RVS_BINARY};
  argv.insert(argv.end(), args.begin(), args.end());
  const auto start = Clock::now();
  const pid_t pid = fork();
  if (pid == 0) {
    std::FILE* out = std::fopen(log.c_str(), "w");
    if (out) {
      dup2(fileno(out), STDOUT_FILENO);
      dup2(fileno(out), STDERR_FILENO);
    }
    std::vector<char*> cargv;
    for (auto& a : argv) cargv.push_back(a.data());
    cargv.push_back(nullptr);
    execv(cargv[0], cargv.data());
    _exit(127);
  }
  Outcome o;
  int status = 0;
  bool signalled = false;
  auto signalled_at = start;
  for (;;) {
    const pid_t r = waitpid(pid, &status, WNOHANG);
    const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    if (r == pid) break;
    if (!signal_when.empty() && !signalled && read_file(log).find(signal_when) != std::string::npos) {
      kill(pid, sig);
      signalled = true;
      signalled_at = Clock::now();
    }
    if (elapsed > kLimitSeconds + 10.0) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  o.seconds = std::chrono::duration<double>(Clock::now() - (signalled ? signalled_at : start)).count();
  o.exited = WIFEXITED(status);
  o.code = o.exited ? WEXITSTATUS(status) : WTERMSIG(status);
  o.output = read_file(log);
  return o;
}

std::string header(const std::string& text, const std::string& field) {
  const std::string tag = "-- " + field + ": ";
  const auto at = text.find(tag);
  if (at == std::string::npos) return "";
  const auto end = text.find('\n', at);
  return text.substr(at + tag.size(), end - at - tag.size());
}

void expect_refused(const Outcome& o, int code, const std::string& text, const std::string& what) {
  EXPECT_TRUE(o.exited) << what << ": ended by signal " << o.code << "\n" << o.output;
  EXPECT_EQ(o.code, code) << what << "\n" << o.output;
  EXPECT_LT(o.seconds, kLimitSeconds) << what;
  EXPECT_NE(o.output.find(text), std::string::npos) << what << ": the output lacks \"" << text << "\"\n" << o.output;
}

TEST(RvsHostile, EveryScriptOfTheCorpusIsRefusedInTime) {
  std::vector<fs::path> scripts;
  for (const auto& e : fs::directory_iterator(kHostile)) {
    if (e.path().extension() == ".lua") scripts.push_back(e.path());
  }
  std::sort(scripts.begin(), scripts.end());
  ASSERT_GE(scripts.size(), 20u);
  for (const auto& path : scripts) {
    const std::string text = read_file(path.string()), name = path.stem().string();
    const std::string code = header(text, "exit"), output = header(text, "output"), line = header(text, "line");
    ASSERT_FALSE(code.empty()) << path << " needs an '-- exit: CODE' line";
    const Outcome o = run_rvs({"run", "--no-video", "--out", temp_dir(name), path.string()}, name);
    expect_refused(o, std::stoi(code), output, name);
    if (!line.empty()) {
      const std::string where = path.filename().string() + ":" + line + ":";
      EXPECT_NE(o.output.find(where), std::string::npos) << name << ": the output does not name " << where << "\n" << o.output;
    }
  }
}

TEST(RvsHostile, OnlyRegularFilesOfModestSizeAreRead) {
  const std::string dir = temp_dir("not_a_script");
  expect_refused(run_rvs({"run", "--no-video", "--out", dir + "/out", dir}, "directory"), 2, "not a scenario file (a directory)",
                 "a directory");
  expect_refused(run_rvs({"check", "/dev/zero"}, "dev_zero"), 2, "not a scenario file (a device", "/dev/zero");
  const std::string big = dir + "/big.lua";
  std::ofstream(big) << "-- " << std::string(2u << 20, 'x') << "\n";
  expect_refused(run_rvs({"check", big}, "big"), 2, "larger than 1 MiB", "a 2 MiB file");
}

TEST(RvsHostile, ALongLineNextToATypeErrorIsLocatedWithoutAPattern) {
  const std::string dir = temp_dir("long_line");
  const std::string path = dir + "/long_line.lua";
  std::ofstream(path) << "scenario{\n  duration = \"x\", -- " << std::string(300000, '(') << "\n}\n";
  const Outcome o = run_rvs({"check", path}, "long_line");
  expect_refused(o, 2, "long_line.lua:2: scenario{}: duration must be a number", "a long line");
}

TEST(RvsHostile, TextThatIsNotUtf8NeverReachesTheJsonWriterRaw) {
  const std::string dir = temp_dir("utf8");
  const std::string script = dir + "/\xff\xfe.lua";  // the path goes into summary.json
  std::ofstream(script) << "scenario{ name = \"utf8 path\", duration = 0.05 }\n";
  const Outcome ran = run_rvs({"run", "--no-video", "--out", dir + "/out", script}, "utf8_path");
  EXPECT_TRUE(ran.exited && (ran.code == 0 || ran.code == 1)) << ran.code << "\n" << ran.output;
  const std::string summary = read_file(dir + "/out/summary.json");
  EXPECT_NE(summary.find("\xef\xbf\xbd"), std::string::npos) << "the bad bytes are replaced by U+FFFD\n" << summary;

  expect_refused(run_rvs({"check", kHostile + "../good/hover_push_passes.lua", "--set", "scenario.name=\xff"}, "utf8_set"), 2,
                 "name must be text", "--set with invalid UTF-8");
}

TEST(RvsHostile, SetValuesGetTheSandboxToo) {
  expect_refused(run_rvs({"check", kHostile + "../good/hover_push_passes.lua", "--set",
                          "scenario.name={setmetatable({}, {__gc = function() while true do end end})}"},
                         "set_gc"),
                 2, "__gc is not available", "--set with a finalizer");
  expect_refused(run_rvs({"check", kHostile + "../good/hover_push_passes.lua", "--set",
                          "scenario.name={string.find(string.rep('a', 3000), '.-.-.-.-b')}"},
                         "set_pattern"),
                 2, "string.find: matching this pattern", "--set with a costly pattern");
}

TEST(RvsHostile, SignalsStopLoadingWithinASecond) {
  const std::string dir = temp_dir("signal_load");
  const std::string path = dir + "/busy_load.lua";
  std::ofstream(path) << "local s = string.rep('a', 150)\nprint('busy')\nwhile true do string.find(s, 'a*a*b') end\n";
  const Outcome o = run_rvs({"run", "--no-video", "--out", dir + "/out", path}, "signal_load", "[scenario] busy", SIGINT);
  EXPECT_TRUE(o.exited) << o.output;
  EXPECT_EQ(o.code, 130) << o.output;
  EXPECT_LT(o.seconds, 1.0) << o.output;
}

TEST(RvsHostile, SigtermStopsARunWithItsTelemetryKept) {
  const std::string dir = temp_dir("signal_run");
  const std::string path = dir + "/long_run.lua";
  std::ofstream(path) << "scenario{ name = \"long\", duration = 600 }\nat(1, function() print('flying') end)\n";
  const Outcome o = run_rvs({"run", "--no-video", "--out", dir + "/out", path}, "signal_run", "[scenario] flying", SIGTERM);
  EXPECT_TRUE(o.exited) << o.output;
  EXPECT_EQ(o.code, 143) << o.output;
  EXPECT_LT(o.seconds, 1.0) << o.output;
  const std::string summary = read_file(dir + "/out/summary.json");
  EXPECT_NE(summary.find("\"complete\": false"), std::string::npos) << summary;
  EXPECT_GT(read_file(dir + "/out/telemetry.csv").size(), 1000u);
}

}  // namespace
