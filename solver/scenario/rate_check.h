// bpmcal-sim rate-check: is a compaction rate-independent up to a speed-up factor?
// (docs/validation.md). Runs the scenario at factor x the experimental piston speed for each
// factor (WithSpeedFactor) and compares each force-displacement curve with the slowest one.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "bpmcal/v1/result.pb.h"
#include "bpmcal/v1/scenario.pb.h"

namespace bpmcal {

// R^2 = 1 - SS_res / SS_tot of curve (x, y) against the reference (ref_x, ref_y): residuals at
// the reference points inside the common x range, the other curve interpolated linearly;
// SS_tot about the mean of those reference values. x values ascending in both curves.
// NaN when fewer than 2 reference points fall in the common range or SS_tot = 0.
double RSquared(const std::vector<double>& ref_x, const std::vector<double>& ref_y,
                const std::vector<double>& x, const std::vector<double>& y);

struct RateCheckOptions {
  std::vector<double> factors = {1, 10, 100};  // each > 0; sorted ascending by the check
  // < 1: every run covers only this fraction of the stop rules (WithStopFraction), i.e. the
  // same prefix of the curve at every speed.
  double prefix_fraction = 1.0;
  double max_r2_loss = 1e-3;  // a factor passes when 1 - R^2 <= max_r2_loss
  int threads = 0;
  std::function<bool()> cancelled;
};

struct RateCheckRun {
  double factor = 0.0;
  double r2 = 0.0;  // against the slowest run (1 for the slowest itself)
  bool within = false;
  v1::SimulationResult result;
};

struct RateCheckReport {
  std::vector<RateCheckRun> runs;  // ascending factor
  double prefix_fraction = 1.0;
  double max_r2_loss = 0.0;
  double experimental_velocity_m_s = 0.0;
  // Largest factor such that it and every smaller factor pass; the slowest factor when none
  // of the faster ones does.
  double largest_factor = 0.0;
};

// Runs the check. Errors: INVALID_ARGUMENT for a spec that is not a compaction, no factor,
// a factor <= 0 or a fraction outside (0, 1]; otherwise RunSimulation's status of the first run
// that failed (CANCELLED when options.cancelled() returned true). The spec's own speed_up is
// ignored. Thread-safe as RunSimulation.
absl::StatusOr<RateCheckReport> RunRateCheck(const v1::SimulationSpec& spec,
                                             const RateCheckOptions& options);

// The report as text: one line per factor, then the verdict (says when a prefix was used).
std::string FormatRateCheck(const RateCheckReport& report);

}  // namespace bpmcal
