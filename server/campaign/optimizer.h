// The optimizer driver: runs one of the campaign algorithms over an objective callback, in the
// calling thread, deterministically (same objective values -> same sequence of points, which
// is what resume-by-replay relies on, architecture.md principle 5).
// Thread safety: RunOptimizer may run concurrently for different campaigns.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "bpmcal/v1/campaign.pb.h"

namespace bpmcal::server::campaign {

// Objective of point u (optimizer coordinates), or nullopt to stop the optimizer at once
// (budget reached, cancelled, shutting down). Must not throw.
using ObjectiveFn = std::function<std::optional<double>(const std::vector<double>& u)>;

// Objectives of a round of points that may be evaluated concurrently, answered in the same
// order (nullopt: stop the run that asked for that point). Called from RunOptimizer's calling
// thread only, one round at a time. Must not throw.
using BatchObjectiveFn = std::function<std::vector<std::optional<double>>(
    const std::vector<std::vector<double>>& points)>;

// The most trials one round may hold (spec_check refuses a larger `concurrency`); MULTI_START
// runs one thread per concurrent start.
inline constexpr uint32_t kMaxConcurrency = 256;
inline constexpr uint32_t kDefaultMultiStartConcurrency = 64;

struct Box {
  std::vector<double> start, lower, upper;  // optimizer coordinates, same size
};

// Runs `optimizer` from box.start. Returns why it ended: "xtol", "ftol", "converged" (NLopt
// success), "design_done" (GRID, LHS and MULTI_START after their last point/run) or "stopped"
// (the callback returned nullopt). INTERNAL for an NLopt failure.
//
// Nelder–Mead's initial simplex is fminsearch's (FminsearchInitialStep of box.start); the
// other NLopt algorithms get the same initial step. Tolerances: xtol_rel = tol_x, ftol_abs =
// tol_fun (0 -> 1e-4, negative -> off). No NLopt evaluation or time limits: the callback owns
// the budget, so a replay stops exactly where the original run did.
//
// Rounds (docs/campaigns.md "Parallel trials"): NELDER_MEAD, SBPLX, BOBYQA and COBYLA ask one
// point per round. GRID and LHS ask `concurrency` points per round (0 -> 8), in design order.
// MULTI_START runs up to `concurrency` (0 -> min(samples, 64)) Nelder–Mead runs at once, each on
// its own thread; a round holds the next point of every run still going, in the order of
// their starts, and a finished run's place goes to the next start before the next round. The
// rounds depend only on the objective values, never on timing, so the sequence of points is
// deterministic. After a run is stopped (nullopt) or fails, no new start begins and every
// later request is answered nullopt without calling `objective`.
absl::StatusOr<std::string> RunOptimizer(const v1::Optimizer& optimizer, const Box& box,
                                         const BatchObjectiveFn& objective);
// The same with a one-point objective, called for each point of a round in order (after a
// nullopt, the rest of that round is nullopt without a call).
absl::StatusOr<std::string> RunOptimizer(const v1::Optimizer& optimizer, const Box& box,
                                         const ObjectiveFn& objective);

// Full factorial grid, `points` per coordinate including both bounds, the last coordinate
// varying fastest.
std::vector<std::vector<double>> GridDesign(const std::vector<double>& lower,
                                            const std::vector<double>& upper, uint32_t points);

// Latin hypercube of n points in the box: each coordinate's range cut into n equal strata,
// one point per stratum at a uniform position inside it, strata shuffled per coordinate.
// Deterministic in `seed` (std::mt19937_64 and its raw 64-bit output only).
std::vector<std::vector<double>> LatinHypercube(const std::vector<double>& lower,
                                                const std::vector<double>& upper, uint32_t n,
                                                uint64_t seed);

}  // namespace bpmcal::server::campaign
