// Summary statistics of a run's samples (solve times, clearances): linear-interpolated percentiles.
#pragma once

#include <algorithm>
#include <vector>

namespace rvs::engine {

/// The q-quantile (0 ≤ q ≤ 1) of v, interpolated between order statistics; 0 for no samples.
inline double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(pos);
  const double f = pos - static_cast<double>(i);
  return i + 1 < v.size() ? v[i] * (1.0 - f) + v[i + 1] * f : v[i];
}

}  // namespace rvs::engine
