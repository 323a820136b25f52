#include "common/experiment/start_detection.h"

#include <algorithm>

#include "absl/strings/str_cat.h"

namespace bpmcal::experiment {

std::vector<double> RunningAverage(const std::vector<double>& force, size_t window) {
  window = std::max<size_t>(window, 1);
  std::vector<double> mean(force.size());
  // Each mean summed afresh (not a running sum), so the value does not depend on rounding
  // carried from earlier points.
  for (size_t i = 0; i < force.size(); ++i) {
    const size_t first = i + 1 >= window ? i + 1 - window : 0;
    double sum = 0.0;
    for (size_t j = first; j <= i; ++j) sum += force[j];
    mean[i] = sum / static_cast<double>(i - first + 1);
  }
  return mean;
}

absl::StatusOr<size_t> DetectStart(const std::vector<double>& force, size_t window, size_t rise) {
  rise = std::max<size_t>(rise, 1);
  const std::vector<double> m = RunningAverage(force, window);
  size_t run = 0;  // consecutive increases ending at i
  for (size_t i = 1; i < m.size(); ++i) {
    run = m[i] > m[i - 1] ? run + 1 : 0;
    if (run == rise) return i - rise;
  }
  return absl::NotFoundError(absl::StrCat(
      "no start found: the running average of force (window ", std::max<size_t>(window, 1),
      ") never increases over ", rise, " consecutive points in ", force.size(), " points"));
}

}  // namespace bpmcal::experiment
