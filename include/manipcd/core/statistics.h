// Order statistics for timing reports (manipcd check, run, bench and the GPU bench): one
// definition, so that a "p99" means the same in every table.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace manipcd {

/// The p-quantile (0 <= p <= 1) of v by the nearest rank on the sorted values: element
/// round(p * (n - 1)); p = 0.5 of an even count takes the upper middle. NaN for an empty v.
inline double percentile(std::vector<double> v, double p) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const double rank = std::clamp(p, 0.0, 1.0) * static_cast<double>(v.size() - 1);
  return v[static_cast<std::size_t>(std::lround(rank))];
}

}  // namespace manipcd
