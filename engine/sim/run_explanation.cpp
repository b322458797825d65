#include "engine/sim/run_explanation.hpp"

#include <cmath>
#include <cstdio>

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

std::string throw_moments(const RunSummary& s, const ThrowRecord& t) {
  std::string line = format("%.3f s thrown (event %d%s, %.1f m/s, %s)", t.t, t.event, t.name.empty() ? "" : (" '" + t.name + "'").c_str(),
                            t.speed_mps, t.undisturbed_miss_m <= 0.0 ? "would have hit a drone staying put" : "would have missed anyway");
  if (t.first_seen_t >= 0.0) line += format(" · %.3f s seen %.2f m away", t.first_seen_t, t.first_seen_distance_m);
  else line += " · never seen";
  if (t.tracked_t >= 0.0) line += format(" · %.3f s tracked", t.tracked_t);
  const CollisionRecord* hit = first_hit(s, t);
  if (hit) line += format(" · %.3f s hit", hit->t);
  return line;
}

std::string throw_reading(const RunSummary& s, const ThrowRecord& t) {
  const CollisionRecord* hit = first_hit(s, t);
  if (t.first_seen_t < 0.0) {
    return "no frame ever measured the ball: it was outside the camera's view or range, so there was nothing to dodge";
  }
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
