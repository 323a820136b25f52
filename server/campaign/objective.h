// The calibration objective (physics.md §4, docs/campaigns.md "Objective").
// Pure functions; thread-safe.
#pragma once

#include <vector>

#include "absl/status/statusor.h"
#include "bpmcal/v1/campaign.pb.h"
#include "bpmcal/v1/experiment.pb.h"
#include "bpmcal/v1/result.pb.h"

namespace bpmcal::server::campaign {

// Default failure penalty of one experiment's term (Objective.failure_penalty = 0). Far above
// 1 - R² of any useful fit (a flat line at the experimental mean scores 1), so Nelder–Mead
// rejects a failed vertex, yet finite so sums and plots stay readable.
inline constexpr double kDefaultFailurePenalty = 1000.0;

struct Curve {
  std::vector<double> x;  // strictly increasing is not required; must be non-decreasing
  std::vector<double> y;
};

// y(x) by linear interpolation of `c` (x non-decreasing, at least one point). Before the first
// point: the first y; past the last point: the last y (a curve that ended early, e.g. at its
// stop force, is held at its end value, so it is penalised, never excused).
double Interpolate(const Curve& c, double x);

// The simulated curve of an experiment kind: displacement [m] vs piston force [N] for a single
// bead, strain vs stress [Pa] for a bed.
Curve SimulatedCurve(const v1::SimulationResult& result, v1::ExperimentKind kind);

// Mean and (population) standard deviation of the replicate curves, each interpolated at `x`.
// `replicates` must not be empty and each must have at least one point.
v1::SimulatedCurve AverageOnGrid(const std::vector<Curve>& replicates,
                                 const std::vector<double>& x);

// R² = 1 - sum_k (y_k - s_k)² / sum_k (y_k - ȳ)² over the experimental points (x, y) with
// s_k = the simulated mean at x_k (same length as y). INVALID_ARGUMENT for empty or mismatched
// input or experimental points without variance.
absl::StatusOr<double> RSquared(const std::vector<double>& y, const std::vector<double>& s);

// Root-mean-square of y_k - s_k. INVALID_ARGUMENT for empty or mismatched input.
absl::StatusOr<double> Rmse(const std::vector<double>& y, const std::vector<double>& s);

// One experiment's contribution.
struct Term {
  double r2 = 0;     // NaN when penalised
  double value = 0;  // 1 - R², RMSE, or the penalty
  bool penalised = false;
};

// The term of one experiment from its simulated mean curve (on the experiment's grid), or the
// penalty when `simulated` is null (its jobs failed) or R²/RMSE cannot be computed.
Term ExperimentTerm(const v1::Objective& objective, const v1::ExperimentCurve& experiment,
                    const v1::SimulatedCurve* simulated);

// sum_e w_e term_e, with w_e = weights[e] (0 taken as 1).
double WeightedSum(const std::vector<Term>& terms, const std::vector<double>& weights);

}  // namespace bpmcal::server::campaign
