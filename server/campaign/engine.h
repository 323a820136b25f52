// CampaignEngine: runs calibration campaigns in the coordinator (docs/campaigns.md).
//
// Each campaign in state running or paused has one optimizer thread (optimizer.h; multi-start
// adds one thread per concurrent start). The optimizer asks for points in rounds; every point
// of a round not seen before is a trial, and the trials of a round run at once: its jobs
// (experiments x replicates) go into the job queue with the campaign id and an idempotency key
// "<trial id>/<experiment>/<r>", the thread waits for them, averages replicate curves, scores R²
// (objective.h) and records the trial in one transaction. A point already recorded is answered from
// memory (memoization by the hash of the point's bits).
//
// Bed experiments: before its optimizer starts, a campaign prepares each bed configuration once
// (a job whose spec is bed_prepare, idempotency key "<campaign>/bed/<experiment>/<r>"), records
// the bed file's hash in campaign_beds, and every trial's compaction jobs of that experiment
// name those hashes; a preparation that fails for good fails the campaign.
//
// Resume by replay (architecture.md principle 5): on start-up every unfinished campaign's
// optimizer runs again from the start; calls at recorded points are answered from the store
// without dispatch, a trial that was running when the coordinator died is re-attached to its
// jobs (the idempotency keys find them), and the first unknown point continues the campaign.
// The trial sequence is the one an undisturbed run makes because the optimizers are
// deterministic and see the same objective values.
//
// Pause: no new trial starts (the running one finishes); resume lifts it. Cancel: the running
// trial's jobs are cancelled, the campaign ends CANCELLED. Both are durable before returning.
//
// Thread safety: all public methods are thread-safe. `queue`, `store`, `clock` outlive it.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "bpmcal/v1/campaign.pb.h"
#include "server/queue/clock.h"
#include "server/queue/job_queue.h"
#include "server/store/campaign_beds.h"
#include "server/store/campaign_store.h"

namespace bpmcal::server::campaign {

struct EngineOptions {
  // How often a trial's jobs are checked for a final state (reads of committed rows).
  int64_t poll_ms = 20;
};

// sha256 (hex) of the optimizer point's IEEE-754 bit patterns (little-endian, in order): the
// canonical memoization key. Two points hash equal iff their doubles are bit-identical.
std::string PointHash(const std::vector<double>& u);

class CampaignEngine {
 public:
  CampaignEngine(JobQueue* queue, SqliteStore* store, const Clock* clock,
                 EngineOptions options = {});
  ~CampaignEngine();  // Shutdown()

  // Starts the optimizer threads of every running or paused campaign (replay). Once.
  absl::Status ResumeAll();

  // Stores a campaign whose spec has been validated (spec_check.h and the scenarios' physics)
  // and starts it. Returns its id.
  absl::StatusOr<std::string> Create(const v1::CampaignSpec& spec,
                                     const v1::JobRequirements& requirements);

  // NOT_FOUND for an unknown id. with_spec=false leaves Campaign.spec empty.
  absl::StatusOr<v1::Campaign> Get(const std::string& id, bool with_spec);
  absl::StatusOr<std::vector<v1::Campaign>> List();
  // running -> paused; paused stays paused. FAILED_PRECONDITION for a finished campaign.
  absl::StatusOr<v1::Campaign> Pause(const std::string& id);
  // paused -> running; running stays running. FAILED_PRECONDITION for a finished campaign.
  absl::StatusOr<v1::Campaign> Resume(const std::string& id);
  // running/paused -> cancelled; a finished campaign is returned unchanged.
  absl::StatusOr<v1::Campaign> Cancel(const std::string& id);

  absl::StatusOr<std::vector<v1::Trial>> ListTrials(const std::string& campaign_id,
                                                    uint32_t after_seq);
  // With the averaged simulated curve of each experiment whose jobs succeeded.
  absl::StatusOr<v1::Trial> GetTrial(const std::string& trial_id);

  // Blocks until the campaign changed (a trial recorded, a state change) after version `seen`,
  // or `timeout` passed, or shutdown; returns the current version (starts at 1).
  uint64_t WaitChange(const std::string& id, uint64_t seen, std::chrono::milliseconds timeout);

  bool IsShutdown();

  // Stops every optimizer thread, leaving campaigns in their stored state (a restart replays
  // them). Idempotent.
  void Shutdown();

 private:
  struct Run;
  struct Pending;
  void StartLocked(CampaignRecord record);
  void RunLoop(Run* run);
  // Bed experiments (docs/campaigns.md "Bed experiments"): every configuration's bed prepared
  // once (a bed-prepare job, or a bed already stored for the same recipe) and recorded in
  // campaign_beds; fills run->beds. False: shutdown or cancel, or run->error (a preparation
  // that failed for good).
  bool PrepareBeds(Run* run);
  // The compaction of every prepared bed, merged with it, checked by the solver's rules
  // (ValidateSpec: Δt against the bed's stability limit included) at the start and at both
  // corners of the box, as the service checks other scenarios at submission. False with
  // run->error naming the field, the configuration and the corner.
  bool CheckBedScenarios(Run* run);
  // One round of the optimizer (optimizer.h): the trials of its new points run at once.
  std::vector<std::optional<double>> EvaluateBatch(Run* run,
                                                   const std::vector<std::vector<double>>& points);
  bool NewTrial(Run* run, const std::string& hash, const std::vector<double>& values,
                TrialRecord* t);
  bool Dispatch(Run* run, Pending* p);
  bool WaitJobs(Run* run, std::vector<Pending>* pending);
  std::optional<double> Score(Run* run, Pending* p, double add_running_s);
  void Bump(const std::string& id);
  absl::StatusOr<v1::Campaign> ToProto(const CampaignRecord& rec, bool with_spec);
  absl::StatusOr<v1::Campaign> SetState(const std::string& id, v1::CampaignState from_a,
                                        v1::CampaignState from_b, v1::CampaignState to);

  JobQueue* const queue_;
  SqliteStore* const store_;
  CampaignStore campaigns_;
  CampaignBedStore beds_;
  const Clock* const clock_;
  const EngineOptions options_;

  std::mutex mu_;
  std::condition_variable cv_;  // control flags, versions, shutdown
  bool shutdown_ = false;
  bool resumed_ = false;
  int64_t next_number_ = 0;  // guarded by mu_; 0 = not loaded
  std::map<std::string, std::unique_ptr<Run>> runs_;
  std::map<std::string, uint64_t> versions_;
};

}  // namespace bpmcal::server::campaign
