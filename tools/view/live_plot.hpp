// The operator window's live plots, the parts that need no window: the last 10 s of a value as a
// ring (preallocated), the axes it is drawn on (y ticks with units on a 1-2-5 scale, seconds of
// simulated time along x), the marks of throws, pushes and collisions inside that window, and the
// short texts the window writes numbers with. Everything here is allocation-free, so a frame
// costs no heap traffic however long the session runs.
//
// Why the y axis grows with the data: a 3 m position error after a dodge is seen as 3 m instead of
// clipping flat at the top of a fixed 1 m scale, and it never falls below the scale a calm hover
// reads well on.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

#include "engine/sim/run_summary.hpp"

namespace rvs::view {

constexpr int kPlotSamples = 1000;     ///< 10 s at 100 Hz
constexpr double kPlotSampleDt = 0.01; ///< s between samples (the telemetry's rate)
constexpr double kPlotSpan = kPlotSamples * kPlotSampleDt;  ///< s, the window a plot shows

/// A short text kept by value: a label or a number for ImGui, without a heap string.
struct ShortText {
  std::array<char, 32> chars{};
  const char* c_str() const { return chars.data(); }
};

struct RingPlot {
  std::array<float, kPlotSamples> values{};
  int next = 0, count = 0;
  double newest_t = 0.0;  ///< s, the simulated time of the newest sample

  void add(double t, double v) {
    values[next] = static_cast<float>(v);
    next = (next + 1) % kPlotSamples;
    count = std::min(count + 1, kPlotSamples);
    newest_t = t;
  }
  void clear() {
    next = count = 0;
    newest_t = 0.0;
  }
  /// The i-th sample held, oldest first (0 … count - 1).
  float at(int i) const { return values[(next - count + i + kPlotSamples) % kPlotSamples]; }
  /// s, when the i-th sample held was taken (samples are kPlotSampleDt apart).
  double time_at(int i) const { return newest_t - (count - 1 - i) * kPlotSampleDt; }
  float last() const { return count ? at(count - 1) : 0.f; }
  /// The largest finite sample held (0 when none).
  float largest() const {
    float m = 0.f;
    for (int i = 0; i < count; ++i) {
      if (std::isfinite(values[i])) m = std::max(m, values[i]);
    }
    return m;
  }
};

/// The top of the axis for samples up to `largest`: the smallest 1, 2 or 5 × 10^k at or above it,
/// and never below `floor`.
inline float axis_top(float largest, float floor) {
  if (!(largest > floor)) return floor;
  const float decade = std::pow(10.f, std::floor(std::log10(largest)));
  for (const float step : {1.f, 2.f, 5.f, 10.f}) {
    if (largest <= step * decade * 1.0001f) return step * decade;
  }
  return 10.f * decade;
}

// ---- axes -------------------------------------------------------------------------------------

/// One tick of an axis: where it sits (0 at the axis' start, 1 at its end) and its label.
struct AxisTick {
  double value = 0.0;
  double fraction = 0.0;
  ShortText label;
};

constexpr int kMaxTicks = 12;
struct AxisTicks {
  std::array<AxisTick, kMaxTicks> items{};
  int count = 0;
};

/// The y axis of [0, top]: a tick at every multiple of the 1-2-5 step that splits it into 3 to 6
/// intervals (1 m: every 0.2 m; 2 m: every 0.5 m; 3 m: every 1 m), each labelled with its value,
/// written with as many decimals as the step needs, and the unit ("0.4 m").
inline AxisTicks value_ticks(double top, const char* unit) {
  AxisTicks out;
  if (!(top > 0.0)) return out;
  const double step = axis_top(static_cast<float>(top / 5.0), 0.f);
  const int decimals = std::max(0, -static_cast<int>(std::floor(std::log10(step) + 1e-6)));
  for (int k = 0; out.count < kMaxTicks; ++k) {
    const double value = k * step;
    if (value > top * (1.0 + 1e-6)) break;
    AxisTick& tick = out.items[out.count++];
    tick.value = value;
    tick.fraction = value / top;
    std::snprintf(tick.label.chars.data(), tick.label.chars.size(), "%.*f %s", decimals, value, unit);
  }
  return out;
}

/// The stretch of simulated time a plot shows: the last `span` s up to now, or [0, span] while the
/// run is younger than that (the trace then grows from the left edge instead of being stretched).
struct TimeWindow {
  double start = 0.0, end = kPlotSpan;  ///< s
};

inline TimeWindow time_window(double now, double span = kPlotSpan) {
  const double start = std::max(0.0, now - span);
  return {start, start + span};
}

/// Where simulated time t falls in the window: 0 at its start, 1 at its end; outside [0, 1] when t
/// is outside the window.
inline double window_fraction(double t, const TimeWindow& w) { return (t - w.start) / (w.end - w.start); }

/// The time axis: a tick at every whole `every` s of simulated time inside the window, labelled
/// with that time ("12 s"), so a mark on the plot reads as the same time as the status line's.
inline AxisTicks time_ticks(const TimeWindow& w, double every = 1.0) {
  AxisTicks out;
  // + 0.0: a window starting at 0 would otherwise label its first tick "-0 s" (ceil of -1e-9).
  for (double t = std::ceil(w.start / every - 1e-9) * every + 0.0; t <= w.end + 1e-9 && out.count < kMaxTicks; t += every) {
    AxisTick& tick = out.items[out.count++];
    tick.value = t;
    tick.fraction = window_fraction(t, w);
    std::snprintf(tick.label.chars.data(), tick.label.chars.size(), "%.0f s", t);
  }
  return out;
}

// ---- marks: what happened, on the time axis -----------------------------------------------------

enum class MarkKind { kThrow, kPush, kCollision, kOther };

/// An event or a collision on the plot: an instant (t_end == t), or a push's span while its force
/// acts.
struct PlotMark {
  MarkKind kind = MarkKind::kOther;
  double t = 0.0, t_end = 0.0;  ///< s
};

constexpr int kMaxMarks = 32;
struct PlotMarks {
  std::array<PlotMark, kMaxMarks> items{};
  int count = 0;
};

inline MarkKind mark_kind(const engine::EventRecord& e) {
  if (e.kind == "throw") return MarkKind::kThrow;
  if (e.kind == "push") return MarkKind::kPush;
  return MarkKind::kOther;
}

/// The marks inside window w: every collision, then every event (the script's and the operator's),
/// each newest first, at most kMaxMarks (then the oldest events are dropped: they are the first to
/// scroll out). Pushes that follow one another within a tick (a held key pushes in 0.1 s chunks)
/// become one span, so a long push is one band and does not fill the marks.
inline void collect_marks(const std::vector<engine::EventRecord>& events, const std::vector<engine::CollisionRecord>& collisions,
                          const TimeWindow& w, PlotMarks* out) {
  out->count = 0;
  auto add = [&](const PlotMark& m) {
    if (m.t_end < w.start || m.t > w.end || out->count == kMaxMarks) return;
    out->items[out->count++] = m;
  };
  for (auto c = collisions.rbegin(); c != collisions.rend(); ++c) add({MarkKind::kCollision, c->t, c->t});
  constexpr double kTickGap = 1e-3 + 1e-9;  // s: one 1 ms tick
  int open_push = -1;  // the span the next older push may extend
  for (auto e = events.rbegin(); e != events.rend(); ++e) {
    const MarkKind kind = mark_kind(*e);
    if (kind != MarkKind::kPush) {
      add({kind, e->t, e->t});
      continue;
    }
    if (open_push >= 0 && std::abs(out->items[open_push].t - e->t_end) < kTickGap) {
      out->items[open_push].t = e->t;
      continue;
    }
    const int before = out->count;
    add({kind, e->t, std::max(e->t, e->t_end)});
    open_push = out->count > before ? before : -1;
  }
}

// ---- numbers ------------------------------------------------------------------------------------

/// A length for a person: 3 significant digits, in mm below 1 m ("-3.04 mm", "412 mm", "1.76 m");
/// "none" when not finite (no ball or target to be near).
inline ShortText format_length(double metres) {
  ShortText out;
  if (!std::isfinite(metres)) {
    std::snprintf(out.chars.data(), out.chars.size(), "none");
    return out;
  }
  if (metres == 0.0) {
    std::snprintf(out.chars.data(), out.chars.size(), "0 mm");
    return out;
  }
  // Rounded to 3 significant digits first, so 0.9996 m reads "1.00 m", not "1000 mm".
  const int exponent = static_cast<int>(std::floor(std::log10(std::abs(metres))));
  const double scale = std::pow(10.0, 2 - exponent);
  const double rounded = std::round(metres * scale) / scale;
  const bool in_mm = std::abs(rounded) < 1.0;
  const double value = in_mm ? rounded * 1e3 : rounded;
  const int digits = static_cast<int>(std::floor(std::log10(std::abs(value)) + 1e-9)) + 1;
  std::snprintf(out.chars.data(), out.chars.size(), "%.*f %s", std::max(0, 3 - digits), value, in_mm ? "mm" : "m");
  return out;
}

}  // namespace rvs::view
