#pragma once
#include <vector>

namespace proprio::stats {
/// Linear-interpolated quantile q in [0, 1]; NaN for an empty vector.
double quantile(std::vector<double> v, double q);
}  // namespace proprio::stats
