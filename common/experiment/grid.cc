#include "common/experiment/grid.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"

namespace bpmcal::experiment {

double Interpolate(const Series& s, double g) {
  if (g <= s.x.front()) return s.y.front();
  if (g >= s.x.back()) return s.y.back();
  const size_t j = std::upper_bound(s.x.begin(), s.x.end(), g) - s.x.begin();  // x[j-1] <= g < x[j]
  const double x0 = s.x[j - 1], x1 = s.x[j];
  const double t = (g - x0) / (x1 - x0);
  return s.y[j - 1] + t * (s.y[j] - s.y[j - 1]);
}

absl::StatusOr<v1::ExperimentCurve> AverageOnGrid(const std::vector<Series>& series,
                                                  size_t points) {
  if (series.empty()) return absl::InvalidArgumentError("no repetitions to average");
  if (points < 2) return absl::InvalidArgumentError("grid_points must be at least 2");
  double lo = -INFINITY, hi = INFINITY;
  for (size_t r = 0; r < series.size(); ++r) {
    const Series& s = series[r];
    if (s.x.empty() || s.x.size() != s.y.size()) {
      return absl::InvalidArgumentError(absl::StrCat("repetition ", r + 1, " has no points"));
    }
    if (!std::is_sorted(s.x.begin(), s.x.end())) {
      return absl::InvalidArgumentError(absl::StrCat("repetition ", r + 1, ": x decreases"));
    }
    lo = std::max(lo, s.x.front());
    hi = std::min(hi, s.x.back());
  }
  if (!(hi > lo)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "the repetitions share no range to average over (common range [", lo, ", ", hi, "])"));
  }
  v1::ExperimentCurve curve;
  const double n = static_cast<double>(series.size());
  for (size_t k = 0; k < points; ++k) {
    const double g =
        k + 1 == points ? hi
                        : lo + (hi - lo) * static_cast<double>(k) / static_cast<double>(points - 1);
    double sum = 0.0;
    std::vector<double> y(series.size());
    for (size_t r = 0; r < series.size(); ++r) sum += y[r] = Interpolate(series[r], g);
    const double mean = sum / n;
    double ss = 0.0;
    for (double v : y) ss += (v - mean) * (v - mean);
    curve.add_x(g);
    curve.add_mean(mean);
    curve.add_std(series.size() > 1 ? std::sqrt(ss / (n - 1.0)) : 0.0);
  }
  return curve;
}

}  // namespace bpmcal::experiment
