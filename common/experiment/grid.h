// Averaging repetitions onto a common grid (physics.md §4, the paper's Fig. 4d: mean ± std).
#pragma once

#include <cstddef>
#include <vector>

#include "absl/status/statusor.h"
#include "bpmcal/v1/experiment.pb.h"

namespace bpmcal::experiment {

// One repetition as y(x), x non-decreasing (equal neighbours allowed).
struct Series {
  std::vector<double> x;
  std::vector<double> y;
};

// y(g) by linear interpolation between the neighbours of g; g outside [x.front(), x.back()]
// takes the end value. Where x repeats, the last point of the repeated x is used on its right.
// Precondition: x non-decreasing, x.size() == y.size() >= 1.
double Interpolate(const Series& s, double g);

// The common grid is `points` evenly spaced values over the range every series covers,
// [max of x.front(), min of x.back()] (ends included exactly). On it: mean over the series and
// the sample standard deviation sqrt(Σ(y - mean)² / (n - 1)) (0 for a single series).
// INVALID_ARGUMENT when there is no series, points < 2, a series is empty or its x is not
// non-decreasing, or the common range has no length.
absl::StatusOr<v1::ExperimentCurve> AverageOnGrid(const std::vector<Series>& series, size_t points);

}  // namespace bpmcal::experiment
