// Start detection on an instrument force record (physics.md §4): the probe travels in air
// before it touches the sample, so the first points carry only noise around zero.
#pragma once

#include <cstddef>
#include <vector>

#include "absl/status/statusor.h"

namespace bpmcal::experiment {

// Trailing running average m_i = mean(F_j, j = max(0, i - window + 1) .. i) [unit of F].
// Same length as `force`; window >= 1 (0 is treated as 1).
std::vector<double> RunningAverage(const std::vector<double>& force, size_t window);

// The start: the smallest index s with m_s < m_{s+1} < ... < m_{s+rise} (the averaged force
// increases over `rise` consecutive steps from s on), with m = RunningAverage(force, window).
// For a record flat up to index k and rising after it, s = k: the trailing average first rises
// at k + 1, because F_{k+1} > F_{k+1-window}. rise >= 1 (0 is treated as 1).
// NOT_FOUND when no such index exists (record too short, or never rising steadily).
// Pure function; thread-safe.
absl::StatusOr<size_t> DetectStart(const std::vector<double>& force, size_t window, size_t rise);

}  // namespace bpmcal::experiment
