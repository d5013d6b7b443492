#pragma once
// Order statistics of a metric over a sweep's variants (docs/sweeps.md, "Summary").

#include <cstddef>
#include <vector>

namespace daectl::sweep {

/// The p-quantile (0 <= p <= 1) of sorted values by linear interpolation between the closest
/// ranks, (n - 1) p (numpy's default, R's type 7); NaN for no value.
double quantile(const std::vector<double>& sorted, double p);

}  // namespace daectl::sweep
