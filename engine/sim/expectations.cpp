// Evaluation of expect{} clauses (see expectations.hpp).
#include "engine/sim/expectations.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace rvs::engine {
namespace {

using Kind = ExpectClause::Kind;
constexpr double kNotMeasured = std::numeric_limits<double>::quiet_NaN();
constexpr double kNever = std::numeric_limits<double>::infinity();

std::string describe(const EventRecord& e) {
  std::ostringstream s;
  s << "event " << e.index << " (" << e.kind;
  if (!e.name.empty()) s << " '" << e.name << "'";
  s << " at " << e.t << " s)";
  return s.str();
}

bool measures_against_goal(Kind k) {
  return k == Kind::kPositionError || k == Kind::kOrientationError || k == Kind::kRecovered || k == Kind::kReached ||
         k == Kind::kMaxEstimateError || k == Kind::kMaxSpeed || k == Kind::kMaxDrift;
}

/// Where a clause's window starts, and what it is called; or why it has none.
struct Reference {
  double t = 0.0;       ///< s
  double window_start = 0.0;  ///< s: t + the clause's `after`, and no earlier than the goal for errors
  std::string label;    ///< "event 2 (push 'shove' at 4 s)", "the goal being set", … or empty: time zero
  std::string script_error;   ///< the clause names an event that never happened: a script error
  std::string not_evaluated;  ///< nothing to measure (no goal, no ball, …): the clause fails
};

Reference never_happened(const std::string& which, const std::vector<EventRecord>& events) {
  std::ostringstream s;
  s << "expect{} refers to " << which << ", which never happened (" << events.size() << " event"
    << (events.size() == 1 ? "" : "s") << " fired";
  for (const auto& e : events) s << (e.index == 1 ? ": " : ", ") << describe(e);
  s << ")";
  Reference r;
  r.script_error = s.str();
  return r;
}

// The time a clause measures from (s): zero, the end of the event it names, the last event, or
// the goal being set.
Reference reference_of(const ExpectClause& c, const ExpectationRecord& record, const std::vector<EventRecord>& events) {
  Reference r;
  if (!c.after_event_name.empty()) {
    const auto it = std::find_if(events.begin(), events.end(), [&](const auto& e) { return e.name == c.after_event_name; });
    if (it == events.end()) return never_happened("event '" + c.after_event_name + "'", events);
    r.label = describe(*it);
    r.t = it->t_end;
  } else if (c.after_event > 0) {
    if (static_cast<std::size_t>(c.after_event) > events.size()) return never_happened("event " + std::to_string(c.after_event), events);
    r.label = describe(events[c.after_event - 1]);
    r.t = events[c.after_event - 1].t_end;
  } else if (c.kind == Kind::kReached) {
    r.label = "the goal being set";
    r.t = record.goal_time;
  } else if (c.kind == Kind::kRecovered) {
    if (events.empty()) return never_happened("the last event", events);
    r.label = "the last event";
    r.t = record.last_event_end;
  }
  if (measures_against_goal(c.kind) && record.goal_time < 0.0) {
    r.not_evaluated = "the goal was never set (targets never acquired)";
    return r;
  }
  // Errors are measured against the goal: a window opens no earlier than the goal being set.
  r.window_start = measures_against_goal(c.kind) ? std::max(r.t + c.after, record.goal_time) : r.t + c.after;
  if (r.window_start > record.end_time) {
    std::ostringstream s;
    s << "not evaluated: the window starts at " << r.window_start << " s but the run ended at " << record.end_time << " s";
    r.not_evaluated = s.str();
  }
  return r;
}

// Time from t0 until both errors are below their bounds for good (s; +inf: never).
double recovery_time(const ExpectationRecord& record, double t0, double position_bound, double orientation_bound) {
  const auto& track = record.position_error;
  const auto& dir = record.direction_error;
  double since = -1.0;
  for (std::size_t i = 0; i < track.size(); ++i) {
    const double t = track[i].first;
    if (t < t0) continue;
    const bool inside = (position_bound < 0.0 || track[i].second < position_bound) &&
                        (orientation_bound < 0.0 || (i < dir.size() && dir[i] < orientation_bound));
    if (!inside) since = -1.0;
    else if (since < 0.0) since = t;
  }
  return since < 0.0 ? kNever : since - t0;
}

// Time from t0 until the position error first falls below the bound (s; +inf: never).
double reach_time(const ExpectationRecord& record, double t0, double position_bound) {
  for (const auto& [t, e] : record.position_error) {
    if (t >= t0 && e < position_bound) return t - t0;
  }
  return kNever;
}

// The largest sample at or after t0 (NaN: none there).
double max_from(const std::vector<std::pair<double, double>>& track, double t0) {
  double worst = kNotMeasured;
  for (const auto& [t, v] : track) {
    if (t >= t0) worst = std::isnan(worst) ? v : std::max(worst, v);
  }
  return worst;
}

// The largest of a per-sample value at or after t0 (NaN: none there).
template <class Value>
double max_of_samples_from(const ExpectationRecord& record, double t0, Value value) {
  double worst = kNotMeasured;
  std::size_t first = record.position_error.size();
  for (std::size_t i = 0; i < record.position_error.size(); ++i) {
    if (record.position_error[i].first < t0) continue;
    if (first == record.position_error.size()) first = i;
    const double v = value(i, first);
    worst = std::isnan(worst) ? v : std::max(worst, v);
  }
  return worst;
}

double max_speed_from(const ExpectationRecord& record, double t0) {
  return max_of_samples_from(record, t0, [&](std::size_t i, std::size_t) { return record.speed[i]; });
}

// Horizontal distance (m, W) from the window's first position: how far a hover wanders.
double max_drift_from(const ExpectationRecord& record, double t0) {
  return max_of_samples_from(record, t0, [&](std::size_t i, std::size_t first) {
    return (record.world_position[i] - record.world_position[first]).head<2>().norm();
  });
}

double max_direction_from(const ExpectationRecord& record, double t0) {
  return max_of_samples_from(record, t0, [&](std::size_t i, std::size_t) { return record.direction_error[i]; });
}

std::string window_text(const ExpectClause& c, const Reference& ref) {
  std::ostringstream f;
  if (ref.label.empty()) f << "from t = " << c.after << " s";
  else if (c.after > 0.0) f << c.after << " s after " << ref.label;
  else f << "after " << ref.label;
  return f.str();
}

// The throws a would_hit clause speaks of: every throw, or the one of that name.
void evaluate_would_hit(const ExpectClause& c, const RunSummary& s, std::ostringstream* text, ExpectationResult* r, std::string* not_evaluated) {
  *text << "the " << (c.after_event_name.empty() ? "throws" : "throw '" + c.after_event_name + "'")
        << " would have hit a drone that stayed put (undisturbed miss <= 0 m)";
  r->limit = 0.0;
  r->value = kNotMeasured;
  int counted = 0;
  for (const ThrowRecord& t : s.throws) {
    if (!c.after_event_name.empty() && t.name != c.after_event_name) continue;
    r->value = counted++ == 0 ? t.undisturbed_miss_m : std::max(r->value, t.undisturbed_miss_m);
  }
  if (counted == 0) *not_evaluated = c.after_event_name.empty() ? "no ball was thrown" : "no throw named '" + c.after_event_name + "'";
  r->passed = counted > 0 && r->value <= 0.0;
}

void evaluate_fault_clause(const ExpectClause& c, const RunSummary& s, std::ostringstream* text, ExpectationResult* r) {
  const FaultReport& f = s.faults;
  switch (c.kind) {
    case Kind::kCommandsBounded:
      *text << "every command finite and inside [u_min, u_max] (" << f.commands << " commands)";
      r->value = f.commands_non_finite + f.commands_out_of_bounds;
      r->passed = r->value == 0.0 && f.commands > 0;
      break;
    case Kind::kMaxFilterResets:
      *text << "filter re-initialisations <= " << c.limit;
      r->value = f.filter_reset_count;
      r->passed = r->value <= c.limit;
      break;
    case Kind::kMinFilterResets:
      *text << "filter re-initialisations >= " << c.limit << " (the divergence was detected)";
      r->value = f.filter_reset_count;
      r->passed = r->value >= c.limit;
      break;
    case Kind::kMinCollisions:
      *text << "contacts >= " << c.limit;
      r->value = static_cast<double>(s.collisions.size());
      r->passed = r->value >= c.limit;
      break;
    case Kind::kMinImuRejected:
      *text << "IMU samples distrusted onboard (replaced or down-weighted) >= " << c.limit;
      r->value = f.imu_rejected.total();
      r->passed = r->value >= c.limit;
      break;
    default: break;
  }
}

ExpectationResult evaluate_clause(const ExpectClause& c, const ExpectationRecord& record, RunSummary* out) {
  const Reference ref = reference_of(c, record, out->events);
  std::string not_evaluated = ref.not_evaluated;
  const double t0 = ref.window_start;
  std::ostringstream text;
  ExpectationResult r;
  r.where = c.where;
  r.limit = c.limit;
  switch (c.kind) {
    case Kind::kNoCollision:
      text << "no collision";
      r.value = static_cast<double>(out->collisions.size());
      r.passed = out->collisions.empty();
      break;
    case Kind::kMinClearance:
      text << "minimum clearance >= " << c.limit << " m";
      r.value = out->min_clearance_m;
      r.passed = r.value >= c.limit;
      break;
    case Kind::kMinAltitude:
      text << "altitude >= " << c.limit << " m all run";
      r.value = record.min_altitude;
      r.passed = r.value >= c.limit;
      break;
    case Kind::kPositionError:
      text << "position error < " << c.limit << " m " << window_text(c, ref);
      r.value = max_from(record.position_error, t0);
      r.passed = r.value < c.limit;
      break;
    case Kind::kOrientationError:
      text << "orientation error < " << c.limit << " rad " << window_text(c, ref);
      r.value = max_direction_from(record, t0);
      r.passed = r.value < c.limit;
      break;
    case Kind::kMaxSpeed:
      text << "speed < " << c.limit << " m/s " << window_text(c, ref);
      r.value = max_speed_from(record, t0);
      r.passed = r.value < c.limit;
      break;
    case Kind::kMaxDrift:
      text << "horizontal drift < " << c.limit << " m " << window_text(c, ref);
      r.value = max_drift_from(record, t0);
      r.passed = r.value < c.limit;
      break;
    case Kind::kRecovered:
      text << "recovered (";
      if (c.position_bound >= 0.0) text << "position error < " << c.position_bound << " m";
      if (c.position_bound >= 0.0 && c.orientation_bound >= 0.0) text << ", ";
      if (c.orientation_bound >= 0.0) text << "orientation error < " << c.orientation_bound << " rad";
      text << ") within " << c.limit << " s of " << (ref.label.empty() ? "the last event" : ref.label);
      r.value = recovery_time(record, ref.t, c.position_bound, c.orientation_bound);
      r.passed = r.value <= c.limit;
      break;
    case Kind::kReached:
      text << "position error < " << c.position_bound << " m within " << c.limit << " s of " << ref.label;
      r.value = reach_time(record, ref.t, c.position_bound);
      r.passed = r.value <= c.limit;
      break;
    case Kind::kMaxSolveTime:
      text << "slowest iMPC solve <= " << c.limit << " ms";
      if (out->solve_us.solves == 0) not_evaluated = "no iMPC solve was made";
      r.value = out->solve_us.max * 1e-3;
      r.passed = r.value <= c.limit;
      break;
    case Kind::kMaxEstimateError:
      text << "estimate error ||p^ - p|| < " << c.limit << " m " << window_text(c, ref);
      r.value = max_from(record.estimate_error, t0);
      if (std::isnan(r.value) && not_evaluated.empty()) not_evaluated = "not evaluated: the filter was never initialised in the window";
      r.passed = r.value < c.limit;
      break;
    case Kind::kWouldHit:
      evaluate_would_hit(c, *out, &text, &r, &not_evaluated);
      break;
    case Kind::kCommandsBounded:
    case Kind::kMaxFilterResets:
    case Kind::kMinFilterResets:
    case Kind::kMinCollisions:
    case Kind::kMinImuRejected:
      evaluate_fault_clause(c, *out, &text, &r);
      break;
  }
  if (!ref.script_error.empty()) {
    text << " — " << ref.script_error;
    if (out->error.empty()) out->error = (c.where.empty() ? "" : c.where + ": ") + ref.script_error;
    r.passed = false;
  } else if (!not_evaluated.empty()) {
    text << " — " << not_evaluated;
    r.value = kNotMeasured;
    r.passed = false;
  }
  r.text = text.str();
  return r;
}

// The built-in default's expectations (no script): no collision and a minimum altitude.
void evaluate_builtin(const ExpectationSpec& ex, const ExpectationRecord& record, RunSummary* out) {
  if (ex.no_collision) {
    out->expectations.push_back({"no collision", out->collisions.empty(), static_cast<double>(out->collisions.size()), 0.0, ""});
  }
  if (ex.min_altitude >= 0.0) {
    std::ostringstream text;
    text << "altitude >= " << ex.min_altitude << " m all run";
    out->expectations.push_back({text.str(), record.min_altitude >= ex.min_altitude, record.min_altitude, ex.min_altitude, ""});
  }
  if (ex.min_clearance >= 0.0) {
    std::ostringstream text;
    text << "minimum clearance >= " << ex.min_clearance << " m";
    out->expectations.push_back({text.str(), out->min_clearance_m >= ex.min_clearance, out->min_clearance_m, ex.min_clearance, ""});
  }
}

}  // namespace

void evaluate_expectations(const ExpectationSpec& spec, const ExpectationRecord& record, RunSummary* summary) {
  evaluate_builtin(spec, record, summary);
  for (const auto& c : spec.clauses) summary->expectations.push_back(evaluate_clause(c, record, summary));
  summary->checks_nothing = summary->expectations.empty();
  summary->passed = !summary->checks_nothing &&
                    std::all_of(summary->expectations.begin(), summary->expectations.end(), [](const auto& e) { return e.passed; });
}

}  // namespace rvs::engine
