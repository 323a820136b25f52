#include "common/experiment/start_detection.h"

#include <algorithm>
#include <cmath>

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
  if (m.size() < 2) return absl::NotFoundError("no start found: fewer than 2 points");
  const size_t peak = std::max_element(m.begin(), m.end()) - m.begin();  // first maximum
  // after_min[i] = min(m_{i+1} .. m_peak): the lowest the average comes back to after i.
  std::vector<double> after_min(m.size(), INFINITY);
  for (size_t i = peak; i-- > 0;) after_min[i] = std::min(m[i + 1], after_min[i + 1]);
  size_t run = 0;  // consecutive increases ending at i
  for (size_t i = 1; i < m.size(); ++i) {
    run = m[i] > m[i - 1] ? run + 1 : 0;
    if (run >= rise && i - rise < peak && after_min[i - rise] > m[i - rise]) return i - rise;
  }
  return absl::NotFoundError(absl::StrCat("no start found: the running average of force (window ",
                                          std::max<size_t>(window, 1), ") never rises over ", rise,
                                          " consecutive points without falling back later, in ",
                                          force.size(), " points"));
}

}  // namespace bpmcal::experiment
