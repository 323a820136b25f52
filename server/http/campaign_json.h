// The campaign JSON the dashboard pages read (docs/dashboard.md "Endpoints"). Built from the
// campaign engine (server/campaign/engine.h), so the numbers are the ones `bpmcal campaign`
// shows. Every function is thread-safe (the engine is) and returns the engine's error
// (NOT_FOUND for an unknown campaign id, INTERNAL/UNAVAILABLE for a store failure).
#pragma once

#include <cstdint>
#include <string>

#include "absl/status/statusor.h"
#include "bpmcal/v1/campaign.pb.h"
#include "server/campaign/engine.h"

namespace bpmcal::server::http {

// "CAMPAIGN_STATE_RUNNING" -> "running": a proto enum value name without its prefix, lower
// case (the words the CLI and the database use). Pure.
std::string EnumWord(const std::string& value_name, const std::string& prefix);

// Jobs one trial of `spec` submits: one per experiment and replicate (ReplicateCount,
// server/campaign/spec_check.h: seeds, or a bed experiment's configurations).
int JobsPerTrial(const v1::CampaignSpec& spec);

// Trials the campaign will make at most: the design's size for ALGORITHM_GRID (grid_points to
// the power of the free parameters) and ALGORITHM_LHS (samples), capped by the evaluation
// budget `max_trials`; the budget for the iterative algorithms (they may stop earlier). Pure.
uint32_t PlannedTrials(const v1::CampaignSpec& spec, uint32_t max_trials);

// Seconds until the planned trials are done, as an upper bound: the trials left
// (planned - trials), each taking ceil(jobs per trial / workers) job wall times (a trial's
// jobs run in parallel, trials one after another). Negative (unknown) when the campaign is not
// running, no job wall time was measured yet, or no worker is alive. Pure.
double EtaSeconds(const v1::Campaign& c, uint32_t planned, int jobs_per_trial,
                  int64_t workers_alive);

// GET /api/campaigns: {"campaigns":[summary...]}, newest first. Summary fields: id, name,
// state, trials, max_trials (the budget), planned_trials (PlannedTrials), progress (1 once
// succeeded, else trials / planned_trials, 0..1), penalised, best_objective
// (null before the first finished trial), best_trial_id, best {name: value}, stop_reason,
// error, mean_job_wall_s, eta_s (null when unknown), created_ms, updated_ms.
absl::StatusOr<std::string> CampaignsJson(campaign::CampaignEngine& engine, int64_t workers_alive);

// GET /api/campaigns/{id}: {"campaign": summary + parameters[] + experiments[] (x, mean,
// std: the experimental band) + objective_kind + algorithm, "trials": [seq, id, state,
// objective (null while running), best_so_far (lowest finished objective up to this seq, null
// before the first), params {name: value}, r2 {experiment: value or null when penalised},
// penalised, wall_s, job_ids], "best": null or {trial_id, seq, objective, params,
// curves: [experiment_id, x, mean, std]} (the best trial's replicate-averaged simulated curve on
// each experiment's grid)}.
absl::StatusOr<std::string> CampaignJson(campaign::CampaignEngine& engine, const std::string& id,
                                         int64_t workers_alive);

// GET /api/campaigns/{id}/trials/{seq}: {"trial": a trial as in CampaignJson's list (its
// best_so_far null), "curves": [experiment_id, x, mean, std]} (the trial's replicate-averaged
// simulated curves, one per experiment whose jobs succeeded). NOT_FOUND for an unknown
// campaign or seq.
absl::StatusOr<std::string> TrialJson(campaign::CampaignEngine& engine, const std::string& id,
                                      uint32_t seq);

}  // namespace bpmcal::server::http
