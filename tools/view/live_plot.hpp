// The operator window's live plots: the last ~10 s of a value as a ring (preallocated; ImGui's
// PlotLines reads it with values_offset), and the axis it is drawn on. The axis grows with the data
// to the next 1-2-5 step above it, so a 3 m position error after a dodge is seen as 3 m instead of
// clipping flat at the top of a fixed 1 m scale, and never falls below the scale a calm hover
// reads well on.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

namespace rvs::view {

constexpr int kPlotSamples = 1000;  // 10 s at 100 Hz

struct RingPlot {
  std::array<float, kPlotSamples> values{};
  int next = 0, count = 0;
  void add(double v) {
    values[next] = static_cast<float>(v);
    next = (next + 1) % kPlotSamples;
    count = std::min(count + 1, kPlotSamples);
  }
  void clear() { next = count = 0; }
  /// The oldest sample's index when full, else 0 (PlotLines' values_offset).
  int offset() const { return count == kPlotSamples ? next : 0; }
  float last() const { return count ? values[(next + kPlotSamples - 1) % kPlotSamples] : 0.f; }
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

}  // namespace rvs::view
