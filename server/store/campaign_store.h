// CampaignStore: the campaign tables of migrations/0004_campaigns.sql over SqliteStore. Writes
// go through SqliteStore's single writer (SqlMutation batches, durable: synchronous=FULL), one
// transaction per call, so the trials table is consistent after a kill -9 at any moment.
// Reads use SqliteStore's read-only connections. Thread-safe; `store` must outlive this.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "bpmcal/v1/campaign.pb.h"
#include "bpmcal/v1/service.pb.h"
#include "server/store/sqlite_store.h"

namespace bpmcal::server {

struct CampaignRecord {
  std::string id;  // "campaign-<n>"
  std::string name;
  v1::CampaignState state = v1::CAMPAIGN_STATE_RUNNING;
  v1::CampaignSpec spec;
  v1::JobRequirements requirements;
  std::string stop_reason;
  std::string error;
  double running_s = 0;  // running time of the optimizer summed over restarts
  int64_t created_ms = 0;
  int64_t updated_ms = 0;
};

struct TrialRecord {
  v1::Trial trial;   // without curves
  std::string hash;  // canonical hash of the optimizer point (params_hash)
};

// Aggregates over a campaign's finished trials.
struct CampaignSummary {
  uint32_t trials = 0;
  uint32_t penalised = 0;
  std::optional<TrialRecord> best;  // lowest objective, first reached on ties
  double mean_job_wall_s = 0;       // over the campaign's recorded job results
};

// "campaign-7" -> "trials_campaign_7": the per-campaign view with one column per parameter.
std::string TrialsViewName(const std::string& campaign_id);

class CampaignStore {
 public:
  explicit CampaignStore(SqliteStore* store) : store_(store) {}

  // Inserts the campaign, its experiments (curve and raw points) and its trials view in one
  // transaction. ALREADY_EXISTS if the id is taken.
  absl::Status CreateCampaign(const CampaignRecord& c, const std::vector<std::string>& param_names);
  absl::Status UpdateState(const std::string& id, v1::CampaignState state,
                           const std::string& stop_reason, const std::string& error,
                           int64_t now_ms);
  // A new trial row in state RUNNING.
  absl::Status InsertTrial(const TrialRecord& t, const std::vector<std::string>& param_names,
                           int64_t now_ms);
  struct JobLink {
    std::string experiment_id;
    uint32_t replicate = 0;
    std::string job_id;
  };
  // Links a trial's jobs (idempotent: links already present are kept).
  absl::Status LinkJobs(const std::string& trial_id, const std::vector<JobLink>& links);
  // The finished trial (state, objective, scores) and the campaign's running time raised by
  // `add_running_s`, in one transaction.
  absl::Status RecordTrial(const TrialRecord& t, const std::vector<std::string>& param_names,
                           double add_running_s, int64_t now_ms);

  absl::StatusOr<std::optional<CampaignRecord>> GetCampaign(const std::string& id);
  // Newest first; specs included.
  absl::StatusOr<std::vector<CampaignRecord>> ListCampaigns();
  // Ids of campaigns in state running or paused, oldest first.
  absl::StatusOr<std::vector<std::string>> UnfinishedCampaignIds();
  // Largest n of "campaign-<n>" ids (0 when none).
  absl::StatusOr<int64_t> MaxCampaignNumber();
  // Trials with seq > after_seq, by seq.
  absl::StatusOr<std::vector<TrialRecord>> ListTrials(const std::string& campaign_id,
                                                      uint32_t after_seq = 0);
  absl::StatusOr<std::optional<TrialRecord>> GetTrial(const std::string& trial_id);
  absl::StatusOr<std::vector<JobLink>> TrialJobs(const std::string& trial_id);
  absl::StatusOr<CampaignSummary> Summarize(const std::string& campaign_id);

 private:
  absl::Status Write(std::function<absl::Status(sqlite3*)> fn);
  SqliteStore* const store_;
};

}  // namespace bpmcal::server
