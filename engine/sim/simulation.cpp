// A run (see simulation.hpp): the game loop (game_loop.hpp) stepped to the end of the scenario, the
// telemetry recorder writing rows at its rate, and at the end the verdict and summary.json.
#include "engine/sim/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "engine/core/statistics.hpp"
#include "engine/sim/game_loop.hpp"
#include "engine/sim/telemetry.hpp"

namespace rvs::engine {

namespace {

RunSummary::SolveStats solve_stats(const std::vector<double>& us) {
  RunSummary::SolveStats st;
  st.solves = static_cast<int>(us.size());
  st.median = percentile(us, 0.5);
  st.p99 = percentile(us, 0.99);
  st.max = us.empty() ? 0.0 : *std::max_element(us.begin(), us.end());
  return st;
}

// The mesh check's contacts, and the physics' contacts it did not see (within 10 ms, same ball).
std::vector<CollisionRecord> collision_records(const GameLoop& loop) {
  const CollisionChecker& checker = loop.collision();
  std::vector<CollisionRecord> out;
  for (const auto& e : checker.events()) out.push_back({e.t, loop.object_name(e.ball_id), e.world_p_contact, loop.throw_event_of(e.ball_id)});
  for (const PhysicsContact& c : loop.physics_contacts()) {
    const bool seen = std::any_of(checker.events().begin(), checker.events().end(),
                                  [&](const ContactEvent& e) { return e.ball_id == c.ball_id && std::abs(e.t - c.t) < 0.01; });
    if (seen) continue;
    std::ostringstream name;
    name << loop.object_name(c.ball_id) << ", a contact in the physics at a mesh clearance of " << std::lround(c.mesh_clearance * 1e3) << " mm";
    out.push_back({c.t, name.str(), c.world_p, loop.throw_event_of(c.ball_id)});
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.t < b.t; });
  return out;
}

}  // namespace

struct LiveRun::State {
  State(const ScenarioSpec& spec, const RunOptions& options) : spec(spec), options(options), sim(spec) {}
  ScenarioSpec spec;
  RunOptions options;
  GameLoop sim;
  RunSummary summary;
  std::unique_ptr<TelemetryWriter> telemetry;
  std::vector<double> row;
  std::int64_t total = 0;
  bool interrupted = false;  // ended before its duration: a scenario error or stop()
  bool stopped = false;      // stop(): from outside (Ctrl-C, the window closed)
  std::chrono::steady_clock::time_point wall_start;

  void write_row() {
    if (!telemetry) return;
    sim.telemetry_row(&row);
    telemetry->write_row(row.data(), row.size());
  }
};

LiveRun::LiveRun(const ScenarioSpec& spec, const RunOptions& options) {
  validate(spec);
  s_ = std::make_unique<State>(spec, options);
  GameLoop& sim = s_->sim;
  RunSummary& summary = s_->summary;
  sim.set_script(options.script);
  summary.scenario = spec.name;
  summary.source = spec.source;
  summary.seed = spec.seed;
  summary.task = to_string(spec.onboard.task);
  summary.controller = to_string(spec.onboard.control_law);
  summary.controller_preset = to_string(spec.onboard.preset);
  summary.task_mpc = spec.onboard.task_mpc();
  if (spec.onboard.task == Task::kAvoid) {
    const bool hover_recovers = spec.onboard.recovery == FlightComputerSettings::Recovery::kHover;
    summary.recovery = hover_recovers ? "hover" : "avoid";
    if (hover_recovers) summary.recovery_mpc = recovery_mpc_settings(spec.onboard);
  }
  if (options.script) summary.parameters = options.script->parameters();
  for (const auto& t : spec.targets) summary.targets.push_back(t.world_p);
  const ImpcSettings& mpc = spec.onboard.task_mpc();
  summary.u_min = mpc.u_min;
  summary.u_max = mpc.u_max;
  summary.safe_distance_m = spec.onboard.task == Task::kAvoid ? mpc.safe_distance : 0.0;
  if (options.write_files) {
    std::error_code ec;
    std::filesystem::create_directories(options.out_dir, ec);
    if (ec) throw std::runtime_error("cannot create output directory '" + options.out_dir + "': " + ec.message());
    summary.telemetry_path = options.out_dir + "/telemetry.csv";
    summary.summary_path = options.out_dir + "/summary.json";
    s_->telemetry = std::make_unique<TelemetryWriter>(summary.telemetry_path, telemetry_columns());
    if (options.video.enabled) {
      VideoSpec video = options.video;
      if (video.path.empty()) video.path = options.out_dir + "/episode.mp4";
      sim.enable_video(video);
      summary.video_path = video.path;
    }
  }
  s_->total = static_cast<std::int64_t>(std::llround(spec.duration / kPhysicsDt));
  s_->row.reserve(telemetry_columns().size());
  s_->wall_start = std::chrono::steady_clock::now();
  s_->write_row();
}

LiveRun::~LiveRun() = default;

int LiveRun::step_ticks(int n) {
  int stepped = 0;
  GameLoop& sim = s_->sim;
  while (stepped < n && !done()) {
    try {
      sim.step();
    } catch (const std::invalid_argument& e) {
      // A scenario error that shows only at run time (a throw that cannot reach the drone where it
      // now is): stop, keep the telemetry, and say when.
      std::ostringstream msg;
      msg << "at t = " << sim.time() << " s: " << e.what();
      s_->summary.error = msg.str();
      s_->interrupted = true;
      break;
    } catch (const RunInterrupted&) {
      s_->interrupted = s_->stopped = true;
      break;
    } catch (const std::exception& e) {
      // A failure of rvs itself (OpenCV, memory): the same, marked as internal, so that the
      // telemetry so far and an incomplete summary.json are still written.
      std::ostringstream msg;
      msg << "internal error at t = " << sim.time() << " s: " << e.what();
      s_->summary.error = msg.str();
      s_->summary.internal_error = true;
      s_->interrupted = true;
      break;
    }
    ++stepped;
    if (sim.tick() % sim.telemetry_every() == 0) s_->write_row();
  }
  return stepped;
}

void LiveRun::stop() {
  if (s_->sim.tick() < s_->total) s_->interrupted = s_->stopped = true;
}
bool LiveRun::done() const { return s_->interrupted || s_->sim.tick() >= s_->total; }
std::int64_t LiveRun::tick() const { return s_->sim.tick(); }
std::int64_t LiveRun::total_ticks() const { return s_->total; }
int LiveRun::control_period_ticks() const { return s_->sim.control_every(); }
double LiveRun::time() const { return s_->sim.time(); }
const ScenarioSpec& LiveRun::spec() const { return s_->spec; }
const std::string& LiveRun::error() const { return s_->summary.error; }
SimulationControl& LiveRun::control() { return s_->sim.control(); }
VideoState LiveRun::view_state() const { return s_->sim.view_state(); }
void LiveRun::keep_onboard_frames() { s_->sim.keep_onboard_frames(); }
const cv::Mat& LiveRun::onboard_image() const { return s_->sim.onboard_image(); }
const std::vector<VideoDetection>& LiveRun::onboard_detections() const { return s_->sim.onboard_detections(); }
double LiveRun::position_error() const { return s_->sim.position_error(); }
const Model& LiveRun::drone_model() const { return s_->sim.drone_model(); }
const std::vector<EventRecord>& LiveRun::events() const { return s_->sim.events(); }
std::size_t LiveRun::contact_episodes() const {
  return s_->sim.collision().events().size() + s_->sim.physics_contacts().size();
}
std::vector<CollisionRecord> LiveRun::collisions() const { return collision_records(s_->sim); }
double LiveRun::min_clearance() const { return s_->sim.collision().min_clearance(); }

RunSummary LiveRun::finish() {
  GameLoop& sim = s_->sim;
  RunSummary& summary = s_->summary;
  if (s_->telemetry) s_->telemetry->flush();
  if (EpisodeVideo* video = sim.video()) {
    try {
      video->close();
    } catch (const std::exception& e) {  // the telemetry and summary.json still get written
      summary.error = std::string("internal error closing the video: ") + e.what();
      summary.internal_error = true;
      s_->interrupted = true;
    }
    summary.video_frames = video->frames();
  }
  summary.complete = !s_->interrupted;
  if (s_->options.script) summary.parameters = s_->options.script->parameters();  // with the events' draws
  summary.sim_time_s = sim.time();
  summary.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - s_->wall_start).count();
  summary.real_time_factor = summary.wall_time_s > 0.0 ? summary.sim_time_s / summary.wall_time_s : 0.0;
  summary.perception = to_string(s_->spec.perception);
  summary.faults = sim.fault_report();
  summary.camera_platform = sim.camera_platform();
  summary.render_ms_median = percentile(sim.render_ms(), 0.5);
  summary.perception_ms_median = percentile(sim.perception_ms(), 0.5);
  summary.solve_us = solve_stats(sim.solve_us());
  summary.solve_us_avoidance = solve_stats(sim.avoidance_solve_us());
  summary.solve_us_recovery = solve_stats(sim.recovery_solve_us());
  summary.ibvs_us = solve_stats(sim.ibvs_us());
  summary.deadline_misses = sim.deadline_misses();
  summary.control_period_ms = sim.control_period_ms();
  summary.telemetry_rows = s_->telemetry ? s_->telemetry->rows() : 0;
  summary.max_position_error_m = sim.max_position_error();
  const ExpectationRecord& record = sim.record();
  summary.final_position_error_m = record.position_error.empty() ? 0.0 : record.position_error.back().second;
  summary.collisions = collision_records(sim);
  summary.min_clearance_m = sim.collision().min_clearance();
  summary.events = sim.events();
  summary.throws = sim.throw_records();
  ExpectationRecord ended = record;
  ended.end_time = sim.time();
  const std::string run_error = summary.error;
  evaluate_expectations(s_->spec.expect, ended, &summary);
  if (!summary.complete) {
    summary.passed = false;
    // Stopped early (Ctrl-C): an event the run never reached is no script error.
    if (s_->stopped) summary.error = run_error;
  }
  if (s_->options.write_files) write_summary_json(summary, summary.summary_path);
  return summary;
}

RunSummary run_scenario(const ScenarioSpec& spec, const RunOptions& options) {
  LiveRun run(spec, options);
  const auto wall_start = std::chrono::steady_clock::now();
  while (!run.done()) {
    if (options.stop && options.stop->load()) {
      run.stop();
      break;
    }
    run.step_ticks(1);
    if (options.realtime && options.speed > 0.0) {
      std::this_thread::sleep_until(wall_start + std::chrono::duration<double>(run.time() / options.speed));
    }
  }
  return run.finish();
}

void validate_scenario(const ScenarioSpec& spec) { validate(spec); }

}  // namespace rvs::engine
