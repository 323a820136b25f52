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
