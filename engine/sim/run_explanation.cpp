#include "engine/sim/run_explanation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>
#include <vector>

namespace rvs::engine {
namespace {

template <class... Args>
std::string format(const char* fmt, Args... args) {
  char buf[512];
  std::snprintf(buf, sizeof buf, fmt, args...);
  return buf;
}

// "by how much": the distance between the value and the limit, in the expectation's own terms.
std::string miss_of(const ExpectationResult& e) {
  if (!std::isfinite(e.value)) return "never";
  return format("%.4g against a limit of %.4g (off by %.3g)", e.value, e.limit, std::fabs(e.value - e.limit));
}

bool with_ball_of(const CollisionRecord& c, const ThrowRecord& t) { return c.throw_event == t.event; }

const CollisionRecord* first_hit(const RunSummary& s, const ThrowRecord& t) {
  for (const auto& c : s.collisions) {
    if (with_ball_of(c, t)) return &c;
  }
  return nullptr;
}

// Where the throw came from as the camera saw its launch point: "38° left, 4° above the optical axis".
std::string launch_bearing(const ThrowRecord& t) {
  return format("launched %.0f° %s and %.0f° %s the optical axis", std::fabs(t.launch_azimuth_deg),
                t.launch_azimuth_deg < 0.0 ? "left" : "right", std::fabs(t.launch_elevation_deg),
                t.launch_elevation_deg < 0.0 ? "below" : "above");
}

// The throw's moments in the order they happened (a ball that hits before it is seen reads
// "hit, then seen", not the other way round).
std::string throw_moments(const RunSummary& s, const ThrowRecord& t) {
  std::string line = format("%.3f s thrown (event %d%s, %.1f m/s, %s)", t.t, t.event, t.name.empty() ? "" : (" '" + t.name + "'").c_str(),
                            t.speed_mps, t.undisturbed_miss_m <= 0.0 ? "would have hit a drone staying put" : "would have missed anyway");
  std::vector<std::pair<double, std::string>> moments;
  if (t.in_view_t >= 0.0) moments.emplace_back(t.in_view_t, format("%.3f s in the camera's view", t.in_view_t));
  if (t.first_seen_t >= 0.0) moments.emplace_back(t.first_seen_t, format("%.3f s seen %.2f m away", t.first_seen_t, t.first_seen_distance_m));
  if (t.tracked_t >= 0.0) moments.emplace_back(t.tracked_t, format("%.3f s tracked", t.tracked_t));
  if (const CollisionRecord* hit = first_hit(s, t)) moments.emplace_back(hit->t, format("%.3f s hit", hit->t));
  std::stable_sort(moments.begin(), moments.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& m : moments) line += " · " + m.second;
  if (t.first_seen_t < 0.0) line += " · never seen";
  return line;
}

// Why the drone could not dodge a ball it never measured before the hit (or at all): the ball was
// outside the camera's view or range, or in view but not detected.
std::string unseen_reading(const ThrowRecord& t, const CollisionRecord* hit) {
  const double until = hit ? hit->t : std::numeric_limits<double>::infinity();
  std::string line = hit ? "hit before any frame had measured the ball: " : "no frame ever measured the ball: ";
  if (t.in_view_t < 0.0 || t.in_view_t >= until) {
    line += "it was outside the camera's view or depth range " + std::string(hit ? "until the hit" : "all the way") + " (" +
            launch_bearing(t) + "), so there was nothing to dodge";
  } else {
    line += format("it was inside the camera's view from %.3f s (%.2f s %s) but no blob was detected", t.in_view_t,
                   until - t.in_view_t, hit ? "before the hit" : "after the throw");
  }
  if (hit && t.first_seen_t >= 0.0) line += format("; first seen %.2f s after the hit", t.first_seen_t - hit->t);
  return line;
}

std::string throw_reading(const RunSummary& s, const ThrowRecord& t) {
  const CollisionRecord* hit = first_hit(s, t);
  if (t.first_seen_t < 0.0 || (hit && t.first_seen_t > hit->t)) return unseen_reading(t, hit);
  std::string line;
  if (hit) line = format("seen %.2f s before it hit", hit->t - t.first_seen_t);
  else line = format("seen %.2f s after the throw", t.first_seen_t - t.t);
  if (t.tracked_t < 0.0) line += ", never tracked as the obstacle (the filter did not take it)";
  line += format("; the drone moved %.2f m %s within %.1f s", t.dodge_world_m.norm(), t.dodge_direction.c_str(), ThrowRecord::kDodgeWindow);
  return line;
}

}  // namespace

std::vector<std::string> explain_run(const RunSummary& s) {
  std::vector<std::string> lines;
  for (const auto& e : s.expectations) {
    if (e.passed) continue;
    lines.push_back("failed     " + e.text + ": " + miss_of(e) + (e.where.empty() ? "" : "  " + e.where));
  }
  for (const auto& c : s.collisions) {
    bool from_a_throw = false;
    for (const auto& t : s.throws) from_a_throw = from_a_throw || with_ball_of(c, t);
    if (!from_a_throw) lines.push_back(format("contact    %.3f s with %s", c.t, c.object.c_str()));
  }
  for (const auto& t : s.throws) {
    lines.push_back("moments    " + throw_moments(s, t));
    lines.push_back("           " + throw_reading(s, t));
  }
  if (!s.throws.empty()) lines.push_back(format("closest    %.3f m between the hull and a ball or target (negative: contact)", s.min_clearance_m));
  return lines;
}

}  // namespace rvs::engine
