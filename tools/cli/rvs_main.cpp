// rvs: the command-line entry point — run, check and test Lua scenarios, and model-sim.
#include <CLI/CLI.hpp>
#include <pthread.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <thread>

#include "engine/assets/mesh_loader.hpp"
#include "engine/scenario/scenario_keys.hpp"
#include "engine/scenario/scenario_script.hpp"
#include "engine/sim/run_explanation.hpp"
#include "engine/sim/simulation.hpp"
#include "flight_computer/flight_computer.hpp"
#include "model_sim.hpp"
#include "child_pool.hpp"
#include "huge_page_malloc.hpp"
#include "scenario_tests.hpp"
#include "sweep.hpp"
#include "view_window.hpp"

namespace {

namespace fs = std::filesystem;
using rvs::engine::ScenarioScriptLua;

// Exit codes: distinct per failure class so CI scripts can tell them apart (README.md).
constexpr int kExitOk = 0;
constexpr int kExitFailedExpectation = 1;
constexpr int kExitBadScenario = 2;  // the script, its --set overrides or the command line
constexpr int kExitNoDisplay = 3;    // rvs view without a display
constexpr int kExitAsset = 4;
constexpr int kExitIo = 5;
constexpr int kExitInternal = 70;      // a failure of rvs itself (OpenCV, memory, …); the message says what
constexpr int kExitInterrupted = 130;  // SIGINT; SIGTERM gives 143 (128 + the signal)

std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};

int interrupted_exit_code() {
  const int sig = g_signal.load();
  return sig > 0 ? 128 + sig : kExitInterrupted;
}

// The run stops at its next tick, a running script at its next check. A second signal ends the
// process at once.
extern "C" void on_signal(int sig) {
  if (g_stop.load()) _exit(128 + sig);
  g_signal.store(sig);
  g_stop.store(true);
  rvs::engine::LuaSandbox::request_interrupt();
}

// A phase that looks at neither (loading assets, closing the video) is cut short: a signalled rvs
// exits within a second, with whatever it has written so far.
constexpr auto kStopGrace = std::chrono::milliseconds(900);

void start_stop_watchdog() {
  static std::once_flag once;
  std::call_once(once, [] {
    sigset_t all, previous;
    sigfillset(&all);
    pthread_sigmask(SIG_BLOCK, &all, &previous);  // the signals stay with the main thread
    std::thread([] {
      while (!g_stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
      std::this_thread::sleep_for(kStopGrace);
      static const char message[] = "rvs: interrupted; still busy a second later, so exiting now\n";
      [[maybe_unused]] const ssize_t written = write(STDERR_FILENO, message, sizeof message - 1);
      _exit(interrupted_exit_code());
    }).detach();
    pthread_sigmask(SIG_SETMASK, &previous, nullptr);
  });
}

void install_stop_handlers() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  start_stop_watchdog();
}

struct ScenarioArgs {
  std::string file;
  std::optional<std::uint64_t> seed;
  std::string perception;  // empty: the scenario's own (ScenarioSpec's default unless it sets one)
  std::vector<std::string> overrides;
};

std::string default_scenario() {
  const std::string local = "scripts/default.lua";
  return fs::exists(local) ? local : std::string(RVS_SOURCE_DIR) + "/" + local;
}

std::unique_ptr<ScenarioScriptLua> load(const ScenarioArgs& args) {
  rvs::engine::ScenarioLoadOptions options;
  options.overrides = args.overrides;
  options.seed = args.seed;
  auto script = ScenarioScriptLua::load_file(args.file.empty() ? default_scenario() : args.file, options);
  if (!args.perception.empty() && !rvs::engine::parse_perception(args.perception, &script->spec().perception)) {
    throw std::invalid_argument("--perception " + args.perception + ": expected camera or oracle");
  }
  return script;
}

// The controller's command times from the goal on: the iMPC's (split by controller in the avoid
// task) or the IBVS law's, and how many missed the control period.
void print_command_times(const rvs::engine::RunSummary& s) {
  using Stats = rvs::engine::RunSummary::SolveStats;
  auto line = [](const char* label, const Stats& st) {
    std::printf("%-10s %5d solves, median %.1f µs, p99 %.1f µs, max %.1f µs\n", label, st.solves, st.median, st.p99, st.max);
  };
  if (s.ibvs_us.solves > 0) line("IBVS", s.ibvs_us);
  if (s.solve_us.solves > 0 || s.ibvs_us.solves == 0) line("iMPC", s.solve_us);
  if (s.solve_us_avoidance.solves + s.solve_us_recovery.solves > 0) {
    std::printf("           avoidance iMPC %5d solves, median %.1f µs, p99 %.1f µs, max %.1f µs\n", s.solve_us_avoidance.solves,
                s.solve_us_avoidance.median, s.solve_us_avoidance.p99, s.solve_us_avoidance.max);
    std::printf("           hover recovery %5d solves, median %.1f µs, p99 %.1f µs, max %.1f µs\n", s.solve_us_recovery.solves,
                s.solve_us_recovery.median, s.solve_us_recovery.p99, s.solve_us_recovery.max);
  }
  std::printf("deadline   %d command%s longer than the %.0f ms control period\n", s.deadline_misses,
              s.deadline_misses == 1 ? "" : "s", s.control_period_ms);
}

// The verdict line repeats why (stderr may be cut off by `| tail`).
std::string verdict_reason(const rvs::engine::RunSummary& s) {
  if (!s.error.empty()) return ": " + s.error;
  if (!s.complete) return " (stopped at " + std::to_string(s.sim_time_s).substr(0, 5) + " s; telemetry kept)";
  if (s.checks_nothing) return " (no expect{}: add one, e.g. expect{ no_collision = true })";
  if (s.passed) return "";
  int failed = 0;
  for (const auto& e : s.expectations) failed += !e.passed;
  return " (" + std::to_string(failed) + " of " + std::to_string(s.expectations.size()) + " expectations failed)";
}

void print_summary(const ScenarioScriptLua& script, const rvs::engine::RunSummary& s) {
  const rvs::engine::ScenarioSpec& spec = script.spec();
  std::printf("scenario   %s (%s), seed %llu, task %s, perception %s\n", s.scenario.c_str(), s.source.c_str(),
              static_cast<unsigned long long>(s.seed), rvs::to_string(spec.onboard.task), rvs::engine::to_string(spec.perception));
  std::printf("simulated  %.2f s in %.2f s wall (%.1f× real time)%s\n", s.sim_time_s, s.wall_time_s, s.real_time_factor,
              s.complete ? "" : " — STOPPED EARLY");
  for (const auto& e : s.events) {
    std::printf("event %-4d %s%s at %.3f s\n", e.index, e.kind.c_str(), e.name.empty() ? "" : (" '" + e.name + "'").c_str(), e.t);
  }
  for (const auto& d : script.draws()) std::printf("drawn      %s = %.6g  %s\n", d.call.c_str(), d.value, d.where.c_str());
  std::printf("clearance  min %.3f m; %zu collision%s\n", s.min_clearance_m, s.collisions.size(), s.collisions.size() == 1 ? "" : "s");
  for (const auto& c : s.collisions) std::printf("           t = %.3f s with %s\n", c.t, c.object.c_str());
  for (const auto& t : s.throws) {
    std::printf("throw      event %d%s at %.3f s, %.1f m/s: undisturbed miss %.3f m (%s)\n", t.event,
                t.name.empty() ? "" : (" '" + t.name + "'").c_str(), t.t, t.speed_mps, t.undisturbed_miss_m,
                t.undisturbed_miss_m <= 0.0 ? "a drone that stayed put would have been hit" : "it would have missed a drone that stayed put");
    if (t.first_seen_t < 0.0) {
      std::printf("seen       never: no frame measured the ball, so there was nothing to dodge (out of the camera's view or range?)\n");
    } else {
      std::printf("seen       at %.3f s (%.2f s after the throw), %.2f m away; ", t.first_seen_t, t.first_seen_t - t.t, t.first_seen_distance_m);
      if (t.tracked_t < 0.0) std::printf("never tracked as the obstacle\n");
      else std::printf("tracked as the obstacle at %.3f s, %.2f m away\n", t.tracked_t, t.tracked_distance_m);
    }
    std::printf("dodge      %.2f m %s at most within %.1f s (body: %+.2f forward, %+.2f right, %+.2f down m)\n", t.dodge_world_m.norm(),
                t.dodge_direction.c_str(), rvs::engine::ThrowRecord::kDodgeWindow, t.dodge_body_m.x(), t.dodge_body_m.y(), t.dodge_body_m.z());
  }
  std::printf("hover      max position error %.3f m, final %.3f m\n", s.max_position_error_m, s.final_position_error_m);
  print_command_times(s);
  for (const auto& e : s.expectations) {
    std::printf("expect     %-4s %s (value %.4g, limit %.4g)%s%s\n", e.passed ? "ok" : "FAIL", e.text.c_str(), e.value, e.limit,
                e.where.empty() ? "" : "  ", e.where.c_str());
  }
  if (s.checks_nothing) std::printf("expect     none: the script has no expect{}, so this run checks nothing\n");
  if (!s.telemetry_path.empty()) std::printf("output     %s, %s\n", s.telemetry_path.c_str(), s.summary_path.c_str());
  if (!s.video_path.empty()) std::printf("video      %s (%d frames)\n", s.video_path.c_str(), s.video_frames);
  if (!s.passed) {
    for (const std::string& line : rvs::engine::explain_run(s)) std::printf("%s\n", line.c_str());
  }
  std::printf("verdict    %s%s\n", rvs::engine::verdict_word(s).c_str(), verdict_reason(s).c_str());
}

int run_command(const ScenarioArgs& args, rvs::engine::RunOptions options) {
  install_stop_handlers();
  options.stop = &g_stop;
  auto script = load(args);
  options.script = script.get();
  const rvs::engine::RunSummary s = rvs::engine::run_scenario(script->spec(), options);
  print_summary(*script, s);
  if (s.internal_error) {
    std::fprintf(stderr, "rvs: scenario '%s' (%s): %s\n", s.scenario.c_str(), s.source.c_str(), s.error.c_str());
    return kExitInternal;
  }
  if (!s.error.empty()) {
    std::fprintf(stderr, "rvs: scenario '%s' (%s): %s\n", s.scenario.c_str(), s.source.c_str(), s.error.c_str());
    return kExitBadScenario;
  }
  if (!s.complete) return interrupted_exit_code();
  return s.passed ? kExitOk : kExitFailedExpectation;
}

// The events of a loaded script, fired against a dry simulation to the scenario's end: oracle
// perception, no files, no video. What only shows at run time (a throw without `from`, a misspelt
// key or query, an event in the past, a throw that cannot reach) is found here. Returns the first
// error, or empty.
std::string dry_run_events(ScenarioArgs args) {
  args.perception = "oracle";
  auto script = load(args);
  rvs::engine::RunOptions options;
  options.write_files = false;
  options.script = script.get();
  return rvs::engine::run_scenario(script->spec(), options).error;
}

// What `rvs check` does besides validating: print each scenario as loaded, or the key table.
struct CheckOutput {
  bool print = false;            // --print: every declaration with its values, units and meanings
  bool schema_markdown = false;  // --schema-markdown: the README's table of keys, no files
};

int check_command(const std::vector<std::string>& files, ScenarioArgs args, CheckOutput output) {
  if (output.schema_markdown) {
    std::fputs(rvs::engine::scenario_keys_markdown().c_str(), stdout);
    return kExitOk;
  }
  if (files.empty()) {
    std::fprintf(stderr, "rvs check: give the scenarios to check, e.g. rvs check scripts/*.lua (or --schema-markdown)\n");
    return kExitBadScenario;
  }
  install_stop_handlers();
  int bad = 0;
  for (const auto& file : files) {
    args.file = file;
    try {
      auto script = load(args);
      const auto& spec = script->spec();
      if (const std::string error = dry_run_events(args); !error.empty()) {
        std::printf("error %s: in a dry run of its events (oracle, to %.3g s): %s\n", file.c_str(), spec.duration, error.c_str());
        ++bad;
        continue;
      }
      if (output.print) std::printf("%s\n", rvs::engine::print_scenario(spec).c_str());
      std::printf("ok    %s: '%s', %.3g s, %zu target%s, task %s, %zu expectation%s; events fired to the end in a dry run\n",
                  file.c_str(), spec.name.c_str(), spec.duration, spec.targets.size(), spec.targets.size() == 1 ? "" : "s",
                  rvs::to_string(spec.onboard.task), spec.expect.clauses.size(), spec.expect.clauses.size() == 1 ? "" : "s");
    } catch (const rvs::engine::ScenarioInterrupted&) {
      throw;
    } catch (const std::exception& e) {
      std::printf("error %s\n", e.what());
      ++bad;
    }
  }
  return bad == 0 ? kExitOk : kExitBadScenario;
}

// ---- rvs test: one child process per scenario ------------------------------------------------------

using rvs::tools::TestCase;

// Whether a scenario file declares itself a sweep (scenario{ kind = "sweep" }); a file that does not
// load is no sweep (its own run reports the error).
bool is_sweep(const std::string& file, const ScenarioArgs& args) {
  ScenarioArgs a = args;
  a.file = file;
  try {
    return load(a)->spec().kind == rvs::engine::ScenarioKind::kSweep;
  } catch (const std::exception&) {
    return false;
  }
}

std::vector<std::string> collect_scenarios(const std::vector<std::string>& paths) {
  std::vector<std::string> files;
  for (const auto& p : paths) {
    if (fs::is_directory(p)) {
      std::vector<std::string> found;
      for (const auto& e : fs::recursive_directory_iterator(p)) {
        if (e.is_regular_file() && e.path().extension() == ".lua") found.push_back(e.path().string());
      }
      std::sort(found.begin(), found.end());
      files.insert(files.end(), found.begin(), found.end());
    } else if (fs::is_regular_file(p)) {
      files.push_back(p);
    } else {
      throw std::invalid_argument("rvs test: '" + p + "' is neither a scenario file nor a folder");
    }
  }
  return files;
}

// Runs one of the Python tools in tools/ with Debian's python3 (replacing this process), so that
// `rvs plot` and `rvs report` are rvs commands; their exit codes pass through.
int exec_python_tool(const std::string& relative_script, std::vector<std::string> args) {
  const std::string script = std::string(RVS_SOURCE_DIR) + "/" + relative_script;
  args.insert(args.begin(), {"/usr/bin/python3", script});
  std::vector<char*> cargv;
  for (auto& a : args) cargv.push_back(a.data());
  cargv.push_back(nullptr);
  std::fflush(stdout);
  execv(cargv[0], cargv.data());
  std::fprintf(stderr, "rvs: cannot run %s with /usr/bin/python3: %s (Debian: python3, python3-matplotlib)\n",
               script.c_str(), std::strerror(errno));
  return kExitIo;
}

// rvs plot: the figures are matplotlib's (Debian's python3-matplotlib), drawn by the script in
// tools/plot/; its exit codes pass through (0 ok, 2 a bad run directory, 3 no matplotlib).
int plot_command(const std::string& dir, const std::string& out, const std::string& only) {
  std::vector<std::string> args = {dir};
  if (!out.empty()) args.insert(args.end(), {"--out", out});
  if (!only.empty()) args.insert(args.end(), {"--only", only});
  return exec_python_tool("tools/plot/rvs_plot.py", args);
}

std::string self_path(const char* argv0) {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(argv0) : exe.string();
}

pid_t spawn(const std::string& exe, const TestCase& t, const ScenarioArgs& args) {
  std::vector<std::string> argv = {exe, "run", t.file, "--out", t.out_dir, "--no-video"};
  if (args.seed) argv.insert(argv.end(), {"--seed", std::to_string(*args.seed)});
  if (!args.perception.empty()) argv.insert(argv.end(), {"--perception", args.perception});
  for (const auto& o : args.overrides) argv.insert(argv.end(), {"--set", o});
  const pid_t pid = fork();
  if (pid != 0) return pid;
  // Child: output to the log, then become `rvs run`.
  std::FILE* log = std::fopen(t.log.c_str(), "w");
  if (log) {
    dup2(fileno(log), STDOUT_FILENO);
    dup2(fileno(log), STDERR_FILENO);
  }
  std::vector<char*> cargv;
  for (auto& a : argv) cargv.push_back(a.data());
  cargv.push_back(nullptr);
  execv(exe.c_str(), cargv.data());
  std::perror("rvs test: exec");
  _exit(127);
}

int test_command(const std::string& exe, const std::vector<std::string>& paths, int jobs, const std::string& junit,
                 const std::string& out_root, const ScenarioArgs& args) {
  const std::string scripts = fs::is_directory("scripts") ? "scripts" : std::string(RVS_SOURCE_DIR) + "/scripts";
  const std::vector<std::string> files = collect_scenarios(paths.empty() ? std::vector<std::string>{scripts} : paths);
  if (files.empty()) throw std::invalid_argument("rvs test: no .lua scenarios found");
  std::vector<TestCase> cases;
  std::map<std::string, int> seen;
  for (const auto& f : files) {
    TestCase t;
    t.file = f;
    t.name = fs::path(f).stem().string();
    t.folder = fs::path(f).parent_path().filename().string();
    t.skipped = is_sweep(f, args);
    t.known_failing = rvs::tools::known_failing_reason(f);
    if (seen[t.name]++) t.name += "_" + std::to_string(seen[t.name]);
    t.out_dir = out_root + "/" + t.name;
    fs::create_directories(t.out_dir);
    t.log = t.out_dir + "/log.txt";
    cases.push_back(t);
  }
  const auto start = std::chrono::steady_clock::now();
  std::size_t done = 0;
  for (const auto& t : cases) {
    if (t.skipped) std::fprintf(stderr, "[%zu/%zu] SKIP  %s (a sweep: rvs sweep %s --runs N)\n", ++done, cases.size(), t.name.c_str(), t.file.c_str());
  }
  rvs::tools::run_children(
      cases.size(), jobs, [&](std::size_t k) { return cases[k].skipped ? pid_t(-1) : spawn(exe, cases[k], args); },
      [&](std::size_t k, int code, double seconds) {
        TestCase& t = cases[k];
        t.exit_code = code;
        t.seconds = seconds;
        t.outcome = rvs::tools::read_outcome(t);
        std::fprintf(stderr, "[%zu/%zu] %-5s %s (%.1f s)%s%s\n", ++done, cases.size(), t.outcome.result.c_str(), t.name.c_str(),
                     t.seconds, t.outcome.headline.empty() ? "" : ": ", t.outcome.headline.c_str());
      });
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const rvs::tools::TestCounts n = rvs::tools::print_test_table(cases, total);
  if (!junit.empty()) {
    rvs::tools::write_junit(junit, cases, total);
    std::printf("junit      %s\n", junit.c_str());
  }
  return n.errors ? kExitBadScenario : n.failed ? kExitFailedExpectation : kExitOk;
}

// ---- rvs sweep: N seeded runs of one scenario --------------------------------------------------

// A progress bar with the success count and an ETA, redrawn in place on stderr.
void sweep_progress(int done, int total, int passed, double elapsed) {
  const int width = 30, filled = total ? width * done / total : width;
  const double eta = done ? elapsed * (total - done) / done : 0.0;
  std::fprintf(stderr, "\r[%s%s] %d/%d  passed %d  elapsed %.0f s  ETA %.0f s ", std::string(filled, '#').c_str(),
               std::string(width - filled, '.').c_str(), done, total, passed, elapsed, eta);
  if (done == total) std::fprintf(stderr, "\n");
}

void print_sweep_summary(const nlohmann::json& s, const std::string& path) {
  std::printf("sweep      %s: %d runs, %d passed, %d failed, %d errors\n", s["scenario"].get<std::string>().c_str(),
              s["runs"].get<int>(), s["passed"].get<int>(), s["failed"].get<int>(), s["errors"].get<int>());
  std::printf("success    %.1f %%  (95 %% Wilson interval %.1f – %.1f %%)\n", 100 * s["success_rate"].get<double>(),
              100 * s["wilson95"][0].get<double>(), 100 * s["wilson95"][1].get<double>());
  const nlohmann::json& t = s["threats"];
  if (t["not_threats"].get<int>() > 0) {
    std::printf("threats    %d of the runs threw balls that would have hit a drone staying put: %.1f %% dodged "
                "(95 %% Wilson %.1f – %.1f %%); %d would have missed anyway\n",
                t["runs"].get<int>(), 100 * t["success_rate"].get<double>(), 100 * t["wilson95"][0].get<double>(),
                100 * t["wilson95"][1].get<double>(), t["not_threats"].get<int>());
  }
  const nlohmann::json& v = t["in_view_for_0_3_s"];
  if (t["runs"].get<int>() > 0 && v["runs"].get<int>() < t["runs"].get<int>()) {
    std::printf("in view    %d of the threats would have been in view of a drone staying put for 0.3 s as they closed in: %.1f %% dodged "
                "(95 %% Wilson %.1f – %.1f %%); the other %d were in view for less\n",
                v["runs"].get<int>(), 100 * v["success_rate"].get<double>(), 100 * v["wilson95"][0].get<double>(),
                100 * v["wilson95"][1].get<double>(), t["runs"].get<int>() - v["runs"].get<int>());
  }
  std::printf("clearance  median %.3f m, 5th percentile %.3f m\n", s["min_clearance_m"]["median"].get<double>(),
              s["min_clearance_m"]["p5"].get<double>());
  std::printf("output     %s\n", path.c_str());
}

// Runs `runs` seeds (base + k) of one scenario, `jobs` at a time, those of this shard only; appends
// one JSON line per run to OUT/runs-<i>-of-<n>.jsonl and rewrites OUT/summary.json from every
// shard's lines found in OUT. With merge, only the summary is rebuilt.
int sweep_command(const std::string& exe, ScenarioArgs args, int runs, int jobs, const std::string& shard_text,
                  const std::string& out, bool merge, bool keep, bool repeat) {
  const rvs::tools::Shard shard = rvs::tools::parse_shard(shard_text);
  if (args.file.empty()) args.file = default_scenario();
  fs::create_directories(out);
  const std::string summary_path = out + "/summary.json";
  if (!merge) {
    // A broken script is reported once, here, not by every child.
    if (load(args)->spec().kind != rvs::engine::ScenarioKind::kSweep && !repeat) {
      throw std::invalid_argument("rvs sweep " + args.file + ": not a sweep scenario: mark one with scenario{ kind = \"sweep\" }, "
                                  "or pass --repeat to fly this test scenario over the seeds");
    }
    const std::uint64_t base = args.seed.value_or(1);
    const std::string lines_path =
        out + "/runs-" + std::to_string(shard.index) + "-of-" + std::to_string(shard.count) + ".jsonl";
    std::ofstream lines(lines_path, std::ios::trunc);
    if (!lines) throw std::runtime_error("cannot write '" + lines_path + "'");
    std::vector<int> todo;
    for (int k = 0; k < runs; ++k)
      if (shard.takes(k)) todo.push_back(k);
    std::vector<TestCase> runs_of_shard(todo.size());
    int done = 0, passed = 0;
    const auto start = std::chrono::steady_clock::now();
    std::signal(SIGINT, on_signal);
    rvs::tools::run_children(
        todo.size(), jobs,
        [&](std::size_t i) {
          TestCase& t = runs_of_shard[i];
          t.file = args.file;
          t.out_dir = out + "/runs/" + std::to_string(rvs::tools::sweep_seed(base, todo[i]));
          fs::create_directories(t.out_dir);
          t.log = t.out_dir + "/log.txt";
          ScenarioArgs child = args;
          child.seed = rvs::tools::sweep_seed(base, todo[i]);
          return spawn(exe, t, child);
        },
        [&](std::size_t i, int code, double) {
          const TestCase& t = runs_of_shard[i];
          nlohmann::json summary;
          std::ifstream in(t.out_dir + "/summary.json");
          if (in) summary = nlohmann::json::parse(in, nullptr, false);
          if (summary.is_discarded()) summary = nullptr;
          const nlohmann::json record = rvs::tools::sweep_record(todo[i], rvs::tools::sweep_seed(base, todo[i]), code, summary);
          lines << record.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << "\n" << std::flush;
          passed += record["passed"].get<bool>();
          ++done;
          if (!keep) fs::remove_all(t.out_dir);  // telemetry of 1000 runs would be gigabytes
          sweep_progress(done, static_cast<int>(todo.size()), passed,
                         std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
        },
        &g_stop);
    if (g_stop.load()) std::fprintf(stderr, "\nrvs sweep: interrupted after %d runs; their lines are kept\n", done);
  }
  const nlohmann::json s = rvs::tools::sweep_summary(args.file, rvs::tools::read_sweep_records(out));
  std::ofstream(summary_path) << s.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
  print_sweep_summary(s, summary_path);
  return g_stop.load() ? kExitInterrupted : kExitOk;
}

// The controller model-sim flies: a preset's settings for the case's task (the avoidance iMPC for
// the avoid case, the hover iMPC otherwise) or the paper's per-case defaults, then the options.
std::optional<rvs::ImpcSettings> model_sim_settings(rvs::tools::ModelSimCase c, const std::string& preset,
                                                    const std::string& terminal, double dt) {
  if (preset.empty() && terminal.empty() && dt <= 0.0) return std::nullopt;
  const bool avoid = c == rvs::tools::ModelSimCase::kAvoidThrow;
  rvs::ImpcSettings s = avoid ? rvs::ImpcSettings::paper_avoid() : rvs::ImpcSettings::paper_hover();
  if (!preset.empty()) {
    rvs::FlightComputerSettings fc;
    rvs::apply_controller_preset(preset == "paper" ? rvs::ControllerPreset::kPaper : rvs::ControllerPreset::kRvs, &fc);
    s = avoid ? fc.avoid_mpc : fc.hover_mpc;
  }
  if (!terminal.empty()) s.terminal = terminal == "lqr" ? rvs::ImpcSettings::Terminal::kLqr : rvs::ImpcSettings::Terminal::kWeights;
  if (dt > 0.0) s.dt = dt;
  const std::string problem = s.validate();
  if (!problem.empty()) throw std::invalid_argument("model-sim: " + problem);
  return s;
}

int run_model_sim_command(const rvs::tools::ModelSimSpec& spec, const std::string& out_path, int stride) {
  const rvs::tools::ModelSimResult result = rvs::tools::run_model_sim(spec);
  if (out_path.empty() || out_path == "-") {
    rvs::tools::write_model_sim_csv(result, std::cout, stride);
  } else {
    std::ofstream file(out_path);
    if (!file) {
      std::cerr << "rvs model-sim: cannot write '" << out_path << "' (check the directory exists and is writable)\n";
      return kExitIo;
    }
    rvs::tools::write_model_sim_csv(result, file, stride);
  }
  const auto& last = result.samples.back();
  bool inside_bounds = true;
  for (const auto& s : result.samples) {
    inside_bounds &= ((s.u.array() >= result.settings.u_min.array() - 1e-12).all() &&
                      (s.u.array() <= result.settings.u_max.array() + 1e-12).all());
  }
  std::fprintf(stderr, "model-sim: %zu plant steps, N = %d, N_iter = %d; final |p - p_h| = %.4f m, |v| = %.4f m/s",
               result.samples.size(), result.settings.horizon, result.settings.max_iterations, last.position_error,
               last.x[rvs::Part::kV].norm());
  if (spec.scenario == rvs::tools::ModelSimCase::kAvoidThrow || spec.scenario == rvs::tools::ModelSimCase::kHoverThrow) {
    std::fprintf(stderr, "; closest ball %.3f m", result.min_obstacle_distance);
  }
  std::fprintf(stderr, "; inputs %s bounds\n", inside_bounds ? "within" : "OUTSIDE");
  return kExitOk;
}

// rvs view: the operator window; the verdict of its last session is the exit code, as for `run`.
int view_command(rvs::view::ViewOptions options) {
  install_stop_handlers();
  options.stop = &g_stop;  // Ctrl-C closes the window as its close button does: summary written
  const rvs::view::ViewResult r = rvs::view::run_view(options);
  print_summary(*r.script, r.summary);
  std::printf("window     %d frames in %.2f s (%.1f frames/s): %.2f s simulated, %.2f× real time\n", r.frames, r.wall_s,
              r.wall_s > 0.0 ? r.frames / r.wall_s : 0.0, r.sim_s, r.wall_s > 0.0 ? r.sim_s / r.wall_s : 0.0);
  if (r.frames > 0) {
    const rvs::view::FrameSplit& f = r.split;
    const double ms = 1e3 / r.frames;
    std::printf("frame      %.1f ms: simulation %.1f, 3D view %.1f, onboard panel %.1f, upload %.1f, ImGui and swap %.1f ms\n",
                r.wall_s * ms, f.simulation_s * ms, f.scene_s * ms, f.onboard_s * ms, f.upload_s * ms, f.ui_s * ms);
  }
  if (!options.screenshot_path.empty()) std::printf("screenshot %s\n", options.screenshot_path.c_str());
  if (!options.save_scenario_path.empty()) std::printf("scenario   %s\n", options.save_scenario_path.c_str());
  const rvs::engine::RunSummary& s = r.summary;
  if (!s.error.empty()) {
    std::fprintf(stderr, "rvs: scenario '%s' (%s): %s\n", s.scenario.c_str(), s.source.c_str(), s.error.c_str());
    return kExitBadScenario;
  }
  if (!s.complete) return interrupted_exit_code();
  return s.passed ? kExitOk : kExitFailedExpectation;
}

// The options `run`, `check` and `test` share.
void add_scenario_options(CLI::App* app, ScenarioArgs* args, std::uint64_t* seed) {
  app->add_option("--seed", *seed, "Random seed (wins over scenario{seed = …})");
  app->add_option("--perception", args->perception, "camera | oracle (default: the scenario's)");
  app->add_option("--set", args->overrides, "Override a scenario value, e.g. --set controller.horizon=15 (repeatable)")
      ->allow_extra_args(false);
}

}  // namespace

// Whatever escapes every handler still ends with a message and the internal-error status.
[[noreturn]] void on_terminate() {
  std::fputs("rvs: internal error: an unexpected exception or failure; this is a bug in rvs\n", stderr);
  std::fflush(nullptr);
  _exit(kExitInternal);
}

int main(int argc, char** argv) {
  rvs::tools::reexec_with_huge_page_malloc(argv);
  std::set_terminate(on_terminate);
  CLI::App app{"rvs — robocentric visual servoing quadrotor simulator"};
  app.require_subcommand(1);
  app.footer("Exit codes: 0 passed, 1 an expectation failed, 2 bad script or arguments, 3 no display (view),\n"
             "4 bad asset, 5 an output could not be written, 70 internal error, 130 interrupted (143 by SIGTERM).");

  rvs::tools::ModelSimSpec spec;
  std::string case_name = "hover", out_path;
  int stride = 10;
  CLI::App* model_sim = app.add_subcommand(
      "model-sim", "Fly the onboard iMPC on the robocentric model alone (no physics) and print the trajectory as CSV");
  model_sim->add_option("case", case_name, "hover | roll | avoid | hover-throw")->capture_default_str();
  model_sim->add_option("--duration", spec.duration, "Simulated time (s)")->capture_default_str()->check(CLI::PositiveNumber);
  model_sim->add_option("--horizon", spec.horizon, "MPC horizon N (0: the paper's)")->capture_default_str()->check(CLI::NonNegativeNumber);
  model_sim->add_option("--roll-deg", spec.roll_deg, "Initial roll for the roll case (deg)")->capture_default_str();
  model_sim->add_option("--ball-speed", spec.ball_speed, "Relative ball speed (m/s)")->capture_default_str()->check(CLI::PositiveNumber);
  model_sim->add_option("--ball-start", spec.ball_start, "How far ahead the ball is launched (m)")->capture_default_str()->check(CLI::PositiveNumber);
  std::string model_preset, model_terminal;
  double model_dt = 0.0;
  model_sim->add_option("--preset", model_preset, "The controller preset's settings for the case's task: paper | rvs (default: "
                                                  "ImpcSettings::paper_hover / paper_avoid)")
      ->check(CLI::IsMember({"paper", "rvs"}));
  model_sim->add_option("--terminal", model_terminal, "Terminal cost: weights (P_N) | lqr")->check(CLI::IsMember({"weights", "lqr"}));
  model_sim->add_option("--dt", model_dt, "MPC sampling interval (s, whole ms; default: the settings')")->check(CLI::PositiveNumber);
  model_sim->add_option("--out", out_path, "CSV file (default: standard output)");
  model_sim->add_option("--stride", stride, "Write every n-th 1 kHz step")->capture_default_str()->check(CLI::PositiveNumber);

  ScenarioArgs run_args;
  std::uint64_t run_seed = 0;
  double run_duration = 0.0;
  bool video = false, no_video = false;
  rvs::engine::RunOptions run_options;
  CLI::App* run = app.add_subcommand("run", "Run a scenario headless: telemetry.csv + summary.json, verdict as exit code");
  run->footer("Examples:\n  rvs run                                   # scripts/default.lua\n"
              "  rvs run scripts/default.lua --seed 3 --out runs/seed3\n"
              "  rvs run my.lua --set controller.horizon=4 --set scenario.duration=12\n"
              "  rvs run --realtime --speed 0.25           # paced to the wall clock, slow motion");
  run->add_option("file", run_args.file, "Scenario (.lua); default scripts/default.lua");
  run->add_option("--out", run_options.out_dir, "Output directory")->capture_default_str();
  add_scenario_options(run, &run_args, &run_seed);
  run->add_option("--duration", run_duration, "Simulated time (s); the same as --set scenario.duration=…")->check(CLI::PositiveNumber);
  run->add_flag("--realtime", run_options.realtime, "Pace to the wall clock");
  run->add_option("--speed", run_options.speed, "With --realtime: speed factor")->capture_default_str()->check(CLI::PositiveNumber);
  run->add_flag("--video", video, "Write OUT/episode.mp4: third-person view + onboard image with detections (the default)");
  run->add_flag("--no-video", no_video, "Do not write the video (faster)");
  run->add_option("--slowmo", run_options.video.slowmo, "Play the 1.5 s after each throw K times slower in the video")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 50.0));

  ScenarioArgs check_args;
  std::uint64_t check_seed = 0;
  std::vector<std::string> check_files;
  CLI::App* check = app.add_subcommand("check", "Validate scenarios without running them (exit 0 all good, 2 otherwise)");
  CheckOutput check_output;
  check->footer("Examples:\n  rvs check scripts/*.lua\n  rvs check --print scripts/default.lua   # every key as loaded, defaults filled in");
  check->add_option("files", check_files, "Scenarios (.lua)");
  check->add_flag("--print", check_output.print,
                  "Print each scenario as loaded: every declaration's keys with their values (defaults filled in), units and meanings");
  check->add_flag("--schema-markdown", check_output.schema_markdown,
                  "Print the table of declarations, keys, defaults and units that README.md holds, and exit");
  add_scenario_options(check, &check_args, &check_seed);

  ScenarioArgs test_args;
  std::uint64_t test_seed = 0;
  std::vector<std::string> test_paths;
  int jobs = 1;
  std::string junit, test_out = "runs/test";
  CLI::App* test = app.add_subcommand("test", "Run many scenarios, one process each: progress, table, JUnit XML");
  test->footer("Examples:\n  rvs test                       # every scripts/*.lua\n"
               "  rvs test scripts tests/more.lua -j 2 --junit results.xml");
  test->add_option("paths", test_paths, "Folders (every .lua inside) and files; default scripts/");
  test->add_option("-j,--jobs", jobs, "Scenarios run at once")->capture_default_str()->check(CLI::PositiveNumber);
  test->add_option("--junit", junit, "Write JUnit XML here");
  test->add_option("--out", test_out, "Outputs go to OUT/<scenario>/")->capture_default_str();
  add_scenario_options(test, &test_args, &test_seed);

  std::string plot_dir, plot_out, plot_only;
  CLI::App* plot = app.add_subcommand("plot", "PNG figures of a run like the paper's (tools/plot/rvs_plot.py, matplotlib)");
  plot->footer("Example:\n  rvs run --out runs/a && rvs plot runs/a      # runs/a/plots/*.png");
  plot->add_option("dir", plot_dir, "A run's output directory (telemetry.csv, summary.json)")->required();
  plot->add_option("--out", plot_out, "Where the PNGs go (default DIR/plots)");
  plot->add_option("--only", plot_only, "Comma-separated figure names (see rvs_plot.py --list)");

  CLI::App* report = app.add_subcommand(
      "report", "Run the paper's experiments (scripts/paper) and write report.md: the paper's figures beside rvs's");
  report->footer("Examples:\n  rvs report -j 2                # runs/report/report.md\n"
                 "  rvs report --sweep 1-6 --plots  # every experiment over six seeds, with figures\n"
                 "Options (tools/report/rvs_report.py): --out DIR, -j N, --only NAMES, --seed N, --perception, "
                 "--sweep SEEDS, --plots, --no-run");
  report->allow_extras();
  report->prefix_command();

  ScenarioArgs sweep_args;
  std::uint64_t sweep_base = 1;
  int sweep_runs = 100, sweep_jobs = 1;
  std::string sweep_shard = "1/1", sweep_out = "runs/sweep";
  bool sweep_merge = false, sweep_keep = false, sweep_repeat = false;
  CLI::App* sweep = app.add_subcommand("sweep", "Run a scenario N times with seeds base, base+1, …: JSON lines and a success rate");
  sweep->footer("Examples:\n  rvs sweep scripts/envelope.lua --runs 1000 -j 2 --out runs/envelope\n"
                "  parallel rvs sweep scripts/envelope.lua --runs 1000 --shard {}/8 --out /shared/env ::: 1 2 3 4 5 6 7 8\n"
                "  rvs sweep scripts/envelope.lua --merge --out /shared/env      # one summary from every shard");
  sweep->add_option("file", sweep_args.file, "Scenario (.lua); default scripts/default.lua");
  sweep->add_option("--runs", sweep_runs, "Runs in the whole sweep (all shards)")->capture_default_str()->check(CLI::PositiveNumber);
  sweep->add_option("-j,--jobs", sweep_jobs, "Runs at once")->capture_default_str()->check(CLI::PositiveNumber);
  sweep->add_option("--shard", sweep_shard, "i/n: run only the runs k with k % n == i - 1")->capture_default_str();
  sweep->add_option("--out", sweep_out, "runs-<i>-of-<n>.jsonl and summary.json go here")->capture_default_str();
  sweep->add_option("--base-seed", sweep_base, "Run k uses seed base + k")->capture_default_str();
  sweep->add_option("--perception", sweep_args.perception, "camera | oracle (default: the scenario's)");
  sweep->add_option("--set", sweep_args.overrides, "section.key=value, as for rvs run");
  sweep->add_flag("--merge", sweep_merge, "Only rebuild summary.json from the JSON lines in --out");
  sweep->add_flag("--keep", sweep_keep, "Keep every run's telemetry under OUT/runs/<seed>/");
  sweep->add_flag("--repeat", sweep_repeat, "Sweep a test scenario (one without scenario{ kind = \"sweep\" }) over the seeds");

  rvs::view::ViewOptions view_options;
  CLI::App* view = app.add_subcommand(
      "view", "Open the operator window: the scene, the onboard image, live plots; throw, push, record, save as scenario");
  view->footer("Controls: left click the 3D view throws a ball at the drone (speed slider), right drag orbits and the\n"
               "wheel zooms from the chase view (C: the chase view again), WASD / arrow keys push the drone; pause, step,\n"
               "speed 0.1-1x, reset, reload, Save as scenario.\n"
               "Examples:\n  rvs view scripts/default.lua\n"
               "  xvfb-run -a -s \"-screen 0 1280x800x24\" rvs view --actions a.json --exit-after 8 \\\n"
               "      --screenshot shot.png --save-scenario session.lua   # no screen: a virtual X server\n"
               "Exit codes as for run (the last session's verdict); 3: no display.");
  view->add_option("file", view_options.file, "Scenario (.lua); default scripts/default.lua");
  view->add_option("--out", view_options.out_dir, "The session's telemetry.csv and summary.json")->capture_default_str();
  view->add_option("--speed", view_options.speed, "Simulated seconds per wall second")->capture_default_str()->check(CLI::Range(0.1, 1.0));
  view->add_option("--throw-speed", view_options.throw_speed, "Throw speed (m/s) to start with")->capture_default_str()->check(CLI::Range(2.0, 15.0));
  view->add_option("--actions", view_options.actions_path,
                   "JSON list of timed operator actions to make, e.g. [{\"t\": 3, \"click\": [0.5, 0.45]}, "
                   "{\"t\": 1, \"key\": \"right\", \"hold\": 0.3}]");
  view->add_option("--exit-after", view_options.exit_after, "Close after this much simulated time (s) or at the run's end");
  view->add_option("--screenshot", view_options.screenshot_path, "Write the last frame of the window here (PNG)");
  view->add_option("--save-scenario", view_options.save_scenario_path, "On exit, save the session as a scenario (.lua)");
  view->add_option("--size", view_options.width, "Window width (px; the layout needs 1280); the height follows at 16:10")
      ->check(CLI::Range(1280, 4096));

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitBadScenario;
  }
  try {
    if (*model_sim) {
      spec.scenario = rvs::tools::parse_model_sim_case(case_name);
      spec.settings = model_sim_settings(spec.scenario, model_preset, model_terminal, model_dt);
      return run_model_sim_command(spec, out_path, stride);
    }
    if (*run) {
      if (run->count("--seed")) run_args.seed = run_seed;
      if (run_duration > 0.0) {
        char value[64];  // %.17g gives the same double back, in a few characters
        std::snprintf(value, sizeof value, "%.17g", run_duration);
        run_args.overrides.push_back(std::string("scenario.duration=") + value);
      }
      run_options.video.enabled = !no_video;
      return run_command(run_args, run_options);
    }
    if (*check) {
      if (check->count("--seed")) check_args.seed = check_seed;
      return check_command(check_files, check_args, check_output);
    }
    if (*test) {
      if (test->count("--seed")) test_args.seed = test_seed;
      return test_command(self_path(argv[0]), test_paths, jobs, junit, test_out, test_args);
    }
    if (*view) {
      if (view_options.file.empty()) view_options.file = default_scenario();
      view_options.height = view_options.width * 800 / 1280;
      return view_command(view_options);
    }
    if (*plot) return plot_command(plot_dir, plot_out, plot_only);
    if (*report) {
      std::vector<std::string> args = {"--rvs", self_path(argv[0])};
      for (const auto& a : report->remaining()) args.push_back(a);
      return exec_python_tool("tools/report/rvs_report.py", args);
    }
    if (*sweep) {
      sweep_args.seed = sweep_base;
      return sweep_command(self_path(argv[0]), sweep_args, sweep_runs, sweep_jobs, sweep_shard, sweep_out, sweep_merge,
                           sweep_keep, sweep_repeat);
    }
  } catch (const rvs::view::NoDisplayError& e) {
    std::cerr << "rvs: " << e.what() << "\n";
    return kExitNoDisplay;
  } catch (const rvs::engine::AssetError& e) {
    std::cerr << "rvs: asset error: " << e.what() << "\n";
    return kExitAsset;
  } catch (const std::invalid_argument& e) {
    std::cerr << "rvs: " << e.what() << "\n";
    return kExitBadScenario;
  } catch (const rvs::engine::ScenarioInterrupted&) {
    std::cerr << "rvs: interrupted\n";
    return interrupted_exit_code();
  } catch (const std::runtime_error& e) {
    std::cerr << "rvs: " << e.what() << "\n";
    // An unreadable scenario is a wrong argument; anything else here is an output problem.
    return std::string(e.what()).rfind("cannot read scenario", 0) == 0 ? kExitBadScenario : kExitIo;
  } catch (const std::exception& e) {
    std::cerr << "rvs: internal error: " << e.what() << "\n";
    return kExitInternal;
  } catch (...) {
    std::cerr << "rvs: internal error: an exception of unknown type\n";
    return kExitInternal;
  }
  return kExitOk;
}
